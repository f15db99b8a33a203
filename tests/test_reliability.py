"""Nothing lost or mixed up when a run, a sweep or a worker dies (docs/reliability.md).

* output folders: all-or-nothing, never two runs' files side by side, foreign folders refused;
* sweeps: each finished run stored at once; killed (SIGKILL at random moments, three times)
  and resumed, a sweep of 20 runs ends with 20 distinct rows and no run computed twice;
* workers: a dead worker's run is retried once then reported; no worker outlives its parent;
* determinism: the same scenario writes the same bytes, on both engines.
"""

from __future__ import annotations

import csv
import json
import os
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from snakepath import Scenario
from snakepath.cli import main
from snakepath.cli.common import MANIFEST
from snakepath.store import STORE_FILE, RunStore, run_key
from snakepath.sweep import WORKER_DIED, FailedRun, StoredRun, simulate_many

ROOT = Path(__file__).resolve().parents[1]
SRC = str(ROOT / "src")


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _short(t_final=2.0, engine="auto", **initial) -> Scenario:
    data = Scenario.paper().to_dict()
    data["simulation"]["t_final"] = t_final
    data["simulation"]["engine"] = engine
    data["initial"].update(initial)
    return Scenario.from_dict(data)


def _write(tmp_path, scenario: Scenario, name="sc.toml") -> Path:
    path = tmp_path / name
    path.write_text(scenario.to_toml())
    return path


def _files(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


# -- output folders -------------------------------------------------------------------------


def test_a_run_replaces_the_folder_of_the_previous_run(tmp_path, capsys):
    out = tmp_path / "out"
    circle = ROOT / "src" / "snakepath" / "scenarios" / "circle.toml"
    assert main(["run", circle, "--t-final", "2", "--out", out, "--quiet", "--json"]) == 0
    first = _files(out)
    assert MANIFEST in first and len(first) > 6  # the circle's path figures too
    assert main(["run", "--t-final", "2", "--out", out, "--quiet", "--json"]) == 0
    second = _files(out)
    manifest = json.loads((out / MANIFEST).read_text())
    assert second == set(manifest["files"]) | {MANIFEST} and manifest["status"] == "complete"
    assert first - second, "the line run keeps none of the circle run's own figures"
    assert "paper" in (out / "scenario.toml").read_text()
    assert not [p for p in tmp_path.iterdir() if "partial" in p.name]  # nothing left beside it


def test_a_nested_output_folder_survives_the_replacement_of_its_parent(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", "--t-final", "2", "--out", out, "--quiet", "--json"]) == 0
    argv = ["sweep", "--set", "simulation.t_final=2", "--set", "controller.look_ahead=2,3", "--workers", "1"]
    assert main([*argv, "--out", out / "sweep", "--quiet", "--json"]) == 0
    stored = (out / "sweep" / STORE_FILE).read_bytes()
    assert main(["run", "--t-final", "3", "--out", out, "--quiet", "--json"]) == 0
    assert (out / "sweep" / STORE_FILE).read_bytes() == stored
    assert "t_final = 3.0" in (out / "scenario.toml").read_text()


def test_a_foreign_folder_is_refused_before_simulating_unless_forced(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my notes")
    assert main(["run", "--t-final", "2", "--out", out, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "notes.txt" in err and "--force" in err and len(err.strip().splitlines()) == 1
    assert _files(out) == {"notes.txt"}
    assert main(["run", "--t-final", "2", "--out", out, "--quiet", "--force", "--json"]) == 0
    assert (out / "notes.txt").read_text() == "my notes"  # --force writes beside, never deletes
    assert {"result.npz", "metrics.json", MANIFEST} <= _files(out)
    assert "notes.txt" not in json.loads((out / MANIFEST).read_text())["files"]


def test_another_subcommands_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", "--t-final", "2", "--out", out, "--quiet", "--json"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    for argv in (["compare", "--t-final", "2"], ["sweep", "--set", "robot.mass=0.5"]):
        assert main([*argv, "--out", out, "--quiet"]) == 2
        err = capsys.readouterr().err
        assert "snakepath run" in err and "--force" in err and len(err.strip().splitlines()) == 1
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert main(["reproduce", "--t-final", "2", "--out", out, "--quiet"]) == 0  # a run replaces a run
    assert "report.md" in _files(out) and "summary.png" not in _files(out)


def test_an_interrupted_write_leaves_the_old_output(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    assert main(["run", "--t-final", "2", "--out", out, "--quiet", "--json"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    from snakepath.sim import Result

    def interrupted(self, path):
        Path(path).write_text("half a csv")
        raise KeyboardInterrupt

    monkeypatch.setattr(Result, "to_csv", interrupted)
    assert main(["run", "--t-final", "3", "--out", out, "--quiet", "--json"]) == 130
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert not [p for p in tmp_path.iterdir() if p.name != "out"]  # the partial folder is gone


def test_a_killed_write_leaves_the_old_output_and_a_marked_partial_folder(tmp_path):
    out = tmp_path / "out"
    assert main(["run", "--t-final", "2", "--out", out, "--quiet", "--json"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    script = textwrap.dedent(f"""
        import sys, time
        from snakepath.sim import Result
        def slow(self, path):
            open(path, "w").write("half")
            print("writing", flush=True)
            time.sleep(60)
        Result.to_csv = slow
        from snakepath.cli import main
        main(["run", "--t-final", "3", "--out", {str(out)!r}, "--quiet", "--json"])
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], env=_env(), stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "writing"
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    partial = [p.name for p in tmp_path.iterdir() if p.name != "out"]
    assert len(partial) == 1 and partial[0].startswith(".out.snakepath-partial-")
    assert main(["run", "--t-final", "2", "--out", out, "--quiet", "--json"]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # the stale partial folder is removed


def test_plot_into_its_own_run_folder_keeps_the_run(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", "--t-final", "2", "--out", out, "--quiet", "--json"]) == 0
    result = (out / "result.npz").read_bytes()
    assert main(["plot", out / "result.npz", "--out", out]) == 0
    assert (out / "result.npz").read_bytes() == result
    files = set(json.loads((out / MANIFEST).read_text())["files"])
    assert {"result.npz", "fig5_path.png", "summary.png", "trajectory.csv"} <= files
    assert _files(out) == files | {MANIFEST}


# -- determinism ----------------------------------------------------------------------------


@pytest.mark.parametrize("engine", ["reference", "auto"])
def test_the_same_scenario_writes_the_same_bytes(tmp_path, capsys, engine):
    scenario = _write(tmp_path, _short(t_final=3.0, engine=engine))
    for name in ("a", "b"):
        assert main(["run", scenario, "--out", tmp_path / name, "--quiet", "--json"]) == 0
        if name == "a":
            time.sleep(2.1)  # a zip member stamped with the clock would now differ
    used = json.loads(__import__("numpy").load(tmp_path / "a" / "result.npz")["meta"].item())["metadata"][
        "engine"
    ]
    assert used == ("reference" if engine == "reference" else "fast")
    for name in ("result.npz", "trajectory.csv", "metrics.json", "scenario.toml", "summary.png", MANIFEST):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name


# -- the run store --------------------------------------------------------------------------


def test_store_ignores_a_line_cut_short_and_keys_ignore_labels(tmp_path):
    store = RunStore(tmp_path / STORE_FILE)
    store.add({"key": "a", "status": "completed", "metrics": {"x": float("nan")}})
    with (tmp_path / STORE_FILE).open("a") as fh:
        fh.write('{"key": "b", "status": "compl')  # killed mid-line
    again = RunStore(tmp_path / STORE_FILE)
    assert "a" in again and "b" not in again and again.get("a")["metrics"] == {"x": None}
    again.add({"key": "c", "status": "completed"})
    assert {r["key"] for r in RunStore(tmp_path / STORE_FILE).records()} == {"a", "c"}
    one, other = _short(), _short().model_copy(update={"name": "renamed", "description": "x"})
    assert run_key(one) == run_key(other) != run_key(_short(t_final=3.0))
    assert run_key(one) != run_key(one, engine="reference")


def test_simulate_many_resumes_from_the_store(tmp_path):
    scenarios = [_short(p=[0.0, y]) for y in (0.5, 1.0, 1.5)]
    store = RunStore.in_folder(tmp_path)
    first = simulate_many(scenarios[:2], workers=1, store=store)
    assert all(r.ok for r in first) and store.lines() == 2
    again = simulate_many(scenarios, workers=2, store=RunStore.in_folder(tmp_path))
    assert [type(r) for r in again][:2] == [StoredRun, StoredRun] and again[2].ok
    assert again[0].metrics() == {**first[0].metrics()}
    assert RunStore.in_folder(tmp_path).lines() == 3  # nothing computed twice


# -- dead workers ---------------------------------------------------------------------------


def test_a_dead_workers_run_is_retried_once_then_reported(tmp_path, monkeypatch):
    import snakepath.sweep as sweep

    real = sweep.simulate
    marker = tmp_path / "died-once"

    def dying(scenario, engine=None):
        if scenario.name == "die-once" and not marker.exists():
            marker.write_text("x")
            os.kill(os.getpid(), signal.SIGKILL)
        if scenario.name == "die-always":
            os.kill(os.getpid(), signal.SIGKILL)
        return real(scenario, engine=engine)

    monkeypatch.setattr(sweep, "simulate", dying)  # the workers are forked: they see it
    if sweep.multiprocessing.get_start_method() != "fork":
        pytest.skip("needs forked workers")
    names = ["ok-1", "die-once", "die-always", "ok-2", "ok-3"]
    scenarios = [_short(p=[0.0, 0.5 + k]).model_copy(update={"name": n}) for k, n in enumerate(names)]
    store = RunStore.in_folder(tmp_path)
    results = simulate_many(scenarios, workers=2, store=store)
    assert [r.ok for r in results] == [True, True, False, True, True]
    failed = results[2]
    assert isinstance(failed, FailedRun) and failed.error_type == WORKER_DIED and failed.attempts == 2
    assert "SIGKILL" in failed.message
    assert marker.exists()
    assert store.lines() == 4 and run_key(scenarios[2]) not in store  # retried by the next resume
    assert store.get(run_key(scenarios[1]))["attempts"] == 2  # the retry is counted
    assert store.get(run_key(scenarios[0]))["attempts"] == 1


# -- killed sweeps --------------------------------------------------------------------------

SWEEP_VALUES = ",".join(f"{0.5 + 0.1 * k:.1f}" for k in range(20))


def _sweep_cmd(out: Path) -> list[str]:
    return [
        sys.executable, "-m", "snakepath", "sweep",
        "--set", f"controller.look_ahead={SWEEP_VALUES}",
        "--set", "simulation.t_final=4", "--set", "simulation.engine=reference",
        "--workers", "2", "--quiet", "--out", str(out),
    ]  # fmt: skip


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


def _gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return True
    return state in ("Z", "X")


def _wait_gone(pids, timeout=10.0) -> list[int]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not all(_gone(p) for p in pids):
        time.sleep(0.05)
    return [p for p in pids if not _gone(p)]


def _stored_lines(out: Path) -> int:
    try:
        return sum(1 for line in (out / STORE_FILE).read_bytes().split(b"\n") if line.strip())
    except FileNotFoundError:
        return 0


def _kill_when(out: Path, at_least: int, sig, rng) -> tuple[int, list[int], int]:
    """Start the sweep, send ``sig`` once ``at_least`` runs are stored plus a random delay;
    return (runs stored at the kill, the worker pids seen, exit code)."""
    proc = subprocess.Popen(_sweep_cmd(out), env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    workers: set[int] = set()
    try:
        while _stored_lines(out) < at_least and proc.poll() is None:
            workers.update(_children(proc.pid))
            time.sleep(0.02)
        deadline = time.monotonic() + rng.uniform(0.0, 0.4)
        while time.monotonic() < deadline and proc.poll() is None:
            workers.update(_children(proc.pid))
            time.sleep(0.02)
        workers.update(_children(proc.pid))
        assert proc.poll() is None, "the sweep ended before the kill"
        proc.send_signal(sig)
        code = proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return _stored_lines(out), sorted(workers), code


def test_a_sweep_killed_three_times_then_completed(tmp_path, capsys):
    rng = random.Random(os.environ.get("SNAKEPATH_KILL_SEED", "20261213"))
    out = tmp_path / "sweep"
    trials = []
    for _ in range(3):
        target = min(17, _stored_lines(out) + rng.randint(1, 4))
        stored, workers, code = _kill_when(out, target, signal.SIGKILL, rng)
        assert code == -signal.SIGKILL
        assert workers, "the sweep had started its worker processes"
        assert _wait_gone(workers) == [], "a worker outlived its SIGKILLed parent"
        trials.append((stored, len(workers)))
    final = subprocess.run(_sweep_cmd(out), env=_env(), capture_output=True, text=True, timeout=300)
    assert final.returncode == 0, final.stderr
    with (out / "sweep.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 20 and all(r["status"] == "completed" for r in rows)
    assert len({r["controller.look_ahead"] for r in rows}) == 20
    keys = [json.loads(line)["key"] for line in (out / STORE_FILE).read_text().splitlines()]
    assert len(keys) == 20 and len(set(keys)) == 20  # each run computed (and stored) exactly once
    assert f"{trials[-1][0]} of 20 runs already" in final.stderr
    with capsys.disabled():
        shown = ", ".join(
            f"kill {k + 1} at {s}/20 stored ({w} workers, all gone)" for k, (s, w) in enumerate(trials)
        )
        print(f"\nsweep kill/resume: {shown}; resumed to 20/20 rows, 20 store records, 20 distinct keys")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_no_worker_outlives_its_parent(tmp_path, sig):
    """Two runs far longer than the wait (1e5 simulated s on the reference engine: well over
    an hour each): a worker still there after the generous wait below outlived its parent, it
    cannot merely be finishing its run. No wall time is asserted."""
    cmd = [
        sys.executable, "-m", "snakepath", "sweep", "--set", "controller.look_ahead=2,3",
        "--set", "simulation.t_final=100000", "--set", "simulation.sample_dt=10",
        "--set", "simulation.engine=reference",
        "--workers", "2", "--quiet", "--out", str(tmp_path / "sweep"),
    ]  # fmt: skip
    proc = subprocess.Popen(cmd, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while len(_children(proc.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)  # the workers are computing now
        workers = _children(proc.pid)
        assert len(workers) == 2 and proc.poll() is None
        proc.send_signal(sig)
        code = proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert _wait_gone(workers, timeout=120.0) == [], f"a worker outlived its parent ({sig.name})"
    expected = {signal.SIGKILL: -signal.SIGKILL, signal.SIGTERM: 128 + signal.SIGTERM, signal.SIGINT: 130}
    assert code == expected[sig]
    assert _stored_lines(tmp_path / "sweep") == 0


# -- compare --------------------------------------------------------------------------------


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_controller_is_a_failed_row_not_an_aborted_table(monkeypatch, workers, tmp_path, capsys):
    import snakepath.sweep as sweep
    from snakepath.comparison import markdown_table, run_comparison

    real = sweep.simulate

    def flaky(scenario, engine=None):
        if scenario.controller.type == "classic-los":
            raise RuntimeError("the baseline broke")
        return real(scenario, engine=engine)

    monkeypatch.setattr(sweep, "simulate", flaky)
    sc = _short(t_final=2.0)
    rows, traces = run_comparison(sc, controllers=("vhc", "classic-los", "open-loop"), workers=workers,
                                  progress=False)  # fmt: skip
    assert [r["status"] for r in rows] == ["completed", "error", "completed"]
    assert rows[1]["error"] == "RuntimeError: the baseline broke" and traces[1] is None
    assert set(rows[0]) <= set(rows[1]) and rows[1]["initial_offset_m"] == 1.0
    assert len(markdown_table(rows).splitlines()) == 5
    argv = ["compare", "--t-final", "2", "--controllers", "vhc", "classic-los"]
    code = main([*argv, "--workers", str(workers), "--out", tmp_path / "c", "--json"])
    assert code == 1
    assert "the baseline broke" in (tmp_path / "c" / "compare.md").read_text()
    assert [r["status"] for r in json.loads(capsys.readouterr().out)] == ["completed", "error"]


def test_the_store_works_on_dask_too(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    scenarios = [_short(p=[0.0, y]) for y in (0.5, 1.5)]
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None) as c:
        first = simulate_many(scenarios[:1], client=c, store=RunStore.in_folder(tmp_path))
        both = simulate_many(scenarios, client=c, store=RunStore.in_folder(tmp_path))
    assert first[0].ok and isinstance(both[0], StoredRun) and both[1].ok
    assert RunStore.in_folder(tmp_path).lines() == 2
