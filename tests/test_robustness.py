"""snakepath robustness: the study's plants, the verdict on each run, the files, resume after a
kill, the same rows on Dask, and one-line errors for bad options."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from snakepath import Scenario, simulate
from snakepath import robustness as study
from snakepath.cli import main
from snakepath.robustness import judging
from snakepath.scenario import CONTROLLER_TYPES
from snakepath.sim import Result
from snakepath.store import STORE_FILE, RunStore
from snakepath.sweep import StoredRun, SummarizedRun, simulate_many

ROOT = Path(__file__).resolve().parents[1]


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _rows(folder: Path) -> list[dict]:
    with (folder / "robustness.csv").open() as fh:
        return list(csv.DictReader(fh))


# -- the plants -----------------------------------------------------------------------------


def test_the_default_study_is_the_75_cell_grid_plus_draws_coulomb_and_step():
    cases = study.study_cases(samples=7, seed=3)
    grid = [c for c in cases if c.kind == "grid"]
    assert len(grid) == 75 and len({(c.ct_scale, c.cn_scale, c.mass_scale) for c in grid}) == 75
    assert {c.ct_scale for c in grid} == {c.cn_scale for c in grid} == set(study.GRID_SCALES)
    assert {c.mass_scale for c in grid} == set(study.MASS_SCALES)
    draws = [c for c in cases if c.kind == "sample"]
    assert [c.sample for c in draws] == list(range(7))
    assert draws == [c for c in study.study_cases(samples=7, seed=3) if c.kind == "sample"]  # seeded
    assert draws != [c for c in study.study_cases(samples=7, seed=4) if c.kind == "sample"]
    assert draws[:3] == [c for c in study.study_cases(samples=3, seed=3) if c.kind == "sample"]
    assert [c.kind for c in cases[-2:]] == ["coulomb", "step"]
    assert cases[-2].coulomb == (0.05, 0.15) and cases[-1].step == (150.0, 4.0)
    kinds = {c.kind for c in study.study_cases(coulomb=None, step=None)}
    assert kinds == {"grid"}


def test_draws_are_log_uniform_over_the_stated_range():
    draws = [c for c in study.study_cases(samples=4000, seed=1, grid=(), coulomb=None, step=None)]
    scales = np.log(np.array([[c.ct_scale, c.cn_scale] for c in draws]))
    lo, hi = np.log(study.SAMPLE_SCALE_RANGE)
    assert scales.min() >= lo and scales.max() <= hi
    u = (scales - lo) / (hi - lo)  # uniform on [0, 1] if log-uniform: mean 1/2, variance 1/12
    assert np.allclose(u.mean(axis=0), 0.5, atol=0.02) and np.allclose(u.var(axis=0), 1 / 12, atol=0.01)
    masses = np.array([c.mass_scale for c in draws])
    assert masses.min() >= 0.8 and masses.max() <= 1.2 and abs(masses.mean() - 1.0) < 0.01


def test_the_controller_keeps_the_nominal_model_while_the_plant_changes():
    base = Scenario.paper()
    case = study.PlantCase("grid", ct_scale=0.5, cn_scale=3.0, mass_scale=1.2, coulomb=(0.05, 0.15))
    sc = study.case_scenario(base, "classic-los", case)
    assert sc.controller.type == "classic-los"
    plant = sc.build_plant()
    model = sc.build_controller_model(plant)
    assert (plant.friction.models[0].ct, plant.friction.models[0].cn) == (0.5, 30.0)
    assert plant.friction.models[1].mu_t == 0.05 and plant.friction.models[1].mu_n == 0.15
    assert plant.friction.models[1].smoothing == study.COULOMB_SMOOTHING
    assert plant.mass == pytest.approx(0.6) and plant.inertia == base.robot.inertia
    assert model.friction == base.build_plant().friction and model.mass == 0.5
    assert sc.simulation == base.simulation  # the envelope stops a run that spins up
    # a scenario that already overrides part of the controller's model keeps that part
    data = base.to_dict()
    data["controller"]["model"] = {"mass": 0.4}
    sc = study.case_scenario(Scenario.from_dict(data), "vhc", study.PlantCase("grid", 2.0, 2.0))
    model = sc.build_controller_model(sc.build_plant())
    assert model.mass == 0.4 and model.friction == base.build_plant().friction
    assert sc.build_plant().friction.ct == 2.0


def test_a_robot_without_viscous_friction_is_refused():
    data = Scenario.paper().to_dict()
    data["robot"]["friction"] = {"coulomb": {"mu_t": 0.1, "mu_n": 0.3, "smoothing": 0.01}}
    with pytest.raises(ValueError, match="robot.friction.viscous"):
        study.case_scenario(Scenario.from_dict(data), "vhc", study.PlantCase("grid"))


# -- the verdict ----------------------------------------------------------------------------


def _fake(scenario: Scenario, t, q, e, status="completed") -> Result:
    """A Result with the given joint angles and cross-track error (other arrays benign)."""
    n = scenario.robot.n_links
    T = len(t)
    x = np.zeros((T, n + 2))
    x[:, : n - 1] = q[:, None]
    x[:, n] = 0.05 * t
    x[:, n + 1] = e
    return Result(
        t=t, x=x, xdot=np.zeros_like(x), z=np.zeros((T, 0)), tau=np.zeros((T, n - 1)),
        y=np.zeros((T, n)), ydot=np.zeros((T, n)), cross_track=e, los_angle=np.zeros(T),
        path_s=0.05 * t, status=status,
    )  # fmt: skip


def test_judge_bounded_converged_and_diverged_from_the_arrays():
    sc = Scenario.paper()
    t = np.linspace(0.0, 100.0, 1001)
    e = np.where(t < 40.0, 0.5, 0.01)
    ok = study.judge(sc, _fake(sc, t, 0.5 * np.sin(t), e))
    assert ok["outcome"] == "converged" and ok["bounded"] and ok["converged"]
    assert ok["converged_at_s"] == pytest.approx(40.0) and ok["cross_track_rms_after_convergence_m"] == 0.01
    assert ok["joint_angle_max_abs_rad"] == pytest.approx(0.5, abs=1e-3)
    assert ok["mean_forward_speed_mps"] == pytest.approx(0.05) and ok["recovery_time_s"] is None
    q = np.where((t > 10) & (t < 11), 1.6, 0.3)  # one excursion past 1.5 rad: not bounded, however it ends
    spike = study.judge(sc, _fake(sc, t, q, e))
    assert spike["outcome"] == "diverged" and not spike["bounded"] and spike["converged"]
    far = study.judge(sc, _fake(sc, t, 0.3 * np.ones_like(t), np.full_like(t, 0.2)))
    assert far["outcome"] == "bounded" and far["converged_at_s"] is None
    assert far["cross_track_rms_after_convergence_m"] is None
    for status in ("diverged", "left_envelope"):  # the run ran away: not bounded, whatever |q| was
        blown = study.judge(sc, _fake(sc, t[:50], np.full(50, 1.0), e[:50], status=status))
        assert blown["outcome"] == "diverged" and not blown["bounded"]
    stopped = study.judge(sc, _fake(sc, t[:50], np.full(50, 0.2), e[:50], status="controller_error"))
    assert stopped["outcome"] == "failed" and stopped["bounded"] and not stopped["converged"]


def test_recovery_after_the_friction_step(monkeypatch):
    sc = Scenario.paper()
    t = np.linspace(0.0, 300.0, 3001)
    monkeypatch.setattr(judging, "friction_step_of", lambda scenario: (150.0, 4.0))
    e = np.where(t < 30, 0.5, np.where((t > 150) & (t < 190), 0.1, 0.0))
    back = study.judge(sc, _fake(sc, t, 0.3 * np.ones_like(t), e))
    assert back["recovery_time_s"] == pytest.approx(40.0, abs=0.11) and back["recovered"] is True
    e = np.where(t < 30, 0.5, np.where((t > 150) & (t < 230), 0.1, 0.0))
    late = study.judge(sc, _fake(sc, t, 0.3 * np.ones_like(t), e))
    assert late["recovery_time_s"] == pytest.approx(80.0, abs=0.11) and late["recovered"] is False
    never = study.judge(sc, _fake(sc, t, 0.3 * np.ones_like(t), np.where(t < 150, 0.0, 0.2)))
    assert never["recovery_time_s"] is None and never["recovered"] is False
    steady = study.judge(sc, _fake(sc, t, 0.3 * np.ones_like(t), np.zeros_like(t)))
    assert steady["recovery_time_s"] == 0.0 and steady["recovered"] is True


def _short(t_final=3.0, **simulation) -> Scenario:
    data = Scenario.paper().to_dict()
    data["simulation"].update(t_final=t_final, **simulation)
    return Scenario.from_dict(data)


@pytest.mark.parametrize("workers", [1, 2])
def test_summaries_are_computed_in_the_worker_and_kept_in_the_store(tmp_path, workers):
    scenarios = [_short(), _short(4.0)]
    first = simulate_many(scenarios[:1], workers=workers, store=RunStore.in_folder(tmp_path),
                          summarize=study.judge)  # fmt: skip
    assert isinstance(first[0], SummarizedRun) and first[0].ok
    assert first[0].summary == study.judge(scenarios[0], simulate(scenarios[0]))
    assert first[0].metrics()["converged_at_s"] is None and first[0].metadata["engine"] == "fast"
    both = simulate_many(
        scenarios, workers=workers, store=RunStore.in_folder(tmp_path), summarize=study.judge
    )
    assert isinstance(both[0], StoredRun) and both[0].summary == first[0].summary
    assert isinstance(both[1], SummarizedRun) and both[1].summary["outcome"] == "bounded"
    assert RunStore.in_folder(tmp_path).lines() == 2


# -- the command ----------------------------------------------------------------------------

SMALL = ["--grid", "0.5,1", "--masses", "1", "--samples", "2", "--t-final", "20", "--quiet"]


def test_the_command_writes_the_csv_json_report_and_a_heatmap_per_controller(tmp_path, capsys):
    out = tmp_path / "rob"
    step = ["--friction-step", "10,4"]
    argv = ["robustness", "--controllers", "vhc,classic-los", *SMALL, *step, "--workers", "2", "--out", out]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "vhc" in printed and "classic-los" in printed and "in " in printed
    files = {p.name for p in out.iterdir()}
    assert {"robustness.csv", "robustness.json", "report.md", "heatmap-vhc.png", "heatmap-classic-los.png",
            STORE_FILE, "snakepath-manifest.json"} <= files  # fmt: skip
    rows = _rows(out)
    per = 4 + 2 + 1 + (1 if step else 0)  # grid, draws, Coulomb, step
    assert len(rows) == 2 * per and list(rows[0]) == list(study.COLUMNS)
    assert [r["controller"] for r in rows[:2]] == ["vhc", "classic-los"]
    for r in rows:
        assert r["outcome"] in study.OUTCOMES
        if r["outcome"] == "diverged":
            assert r["status"] in study.RUNAWAY or float(r["joint_angle_max_abs_rad"]) >= study.BOUND_RAD
        if r["bounded"] == "True":
            assert float(r["joint_angle_max_abs_rad"]) < study.BOUND_RAD
        assert float(r["wall_time_s"]) > 0 and r["engine"] == "fast"
    low_cn = [r for r in rows if r["case"] == "grid" and r["cn_scale"] == "0.5"]
    assert low_cn and all(r["outcome"] == "diverged" for r in low_cn)  # over-cancelled normal friction
    document = json.loads((out / "robustness.json").read_text())
    assert document["runs"] == json.loads(json.dumps(document["runs"])) and len(document["runs"]) == len(rows)
    grid = [r for r in document["runs"] if r["controller"] == "vhc" and r["case"] == "grid"]
    pct = 100 * sum(r["bounded"] for r in grid) / len(grid)
    assert document["summary"]["vhc"]["grid_bounded_pct"] == pytest.approx(pct)
    assert document["study"]["grid_cells"] == 4 and document["study"]["model_cn"] == 10.0
    report = (out / "report.md").read_text()
    assert "| vhc |" in report and "## classic-los" in report and "| c_n scale \\ c_t scale |" in report
    assert (out / "heatmap-vhc.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    if step:
        assert [r for r in rows if r["case"] == "step"][0]["recovered"] in ("True", "False")


def test_the_heatmap_colours_each_cell_by_its_outcome():
    from matplotlib.colors import to_hex
    from matplotlib.patches import Rectangle

    outcomes = {
        (0.5, 0.5): "diverged",
        (1.0, 0.5): "diverged",
        (0.5, 1.0): "bounded",
        (1.0, 1.0): "converged",
    }
    rows = [
        {**dict.fromkeys(study.COLUMNS), "controller": "vhc", "case": "grid", "ct_scale": ct, "cn_scale": cn,
         "mass_scale": 1.0, "outcome": o, "converged_at_s": 100.0 if o == "converged" else None}
        for (ct, cn), o in outcomes.items()
    ]  # fmt: skip
    fig = study.heatmap(rows, "vhc", 300.0)
    cells = [p for p in fig.axes[0].patches if isinstance(p, Rectangle)]
    colours = [to_hex(p.get_facecolor()) for p in cells]
    assert len(cells) == 4
    assert (
        colours.count(study.OUTCOME_COLOURS["diverged"]) == 2
        and colours.count(study.OUTCOME_COLOURS["bounded"]) == 1
    )
    assert fig.axes[0].get_xscale() == "log" and fig.axes[0].get_yscale() == "log"


def test_unknown_controller_and_bad_options_are_one_line_errors(tmp_path, capsys):
    cases = [
        (["--controllers", "vhc,warp-drive"], "warp-drive"),
        (["--controllers", ","], "--controllers"),
        (["--samples", "-1"], "--samples"),
        (["--grid", "a,b"], "--grid"),
        (["--masses", "0,1"], "--masses"),
        (["--coulomb", "0.1"], "--coulomb"),
        (["--workers", "0"], "--workers"),
        (["--workers", "2", "--dask", "tcp://127.0.0.1:1"], "--dask"),
        (["--t-final", "nan"], "--t-final"),
        (["--sensor-seeds", "2"], "[control] rate_hz"),  # the paper's scenario has no sampled loop
        (["--sensor-seeds", "0"], "--sensor-seeds"),
    ]
    cases.append((["--t-final", "100", "--friction-step", "150,4"], "--friction-step"))
    for extra, needle in cases:
        code = main(["robustness", *extra, "--out", tmp_path / "r"])
        err = capsys.readouterr().err
        assert code == 2, extra
        assert needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert not (tmp_path / "r").exists()  # nothing computed or written
    code = main(["robustness", "--controllers", "nope", "--out", tmp_path / "r"])
    err = capsys.readouterr().err
    assert all(name in err for name in CONTROLLER_TYPES)  # the choices are named


def test_the_default_controllers_are_those_this_version_has():
    from snakepath.cli.robustness import _controllers

    expected = [c for c in ("vhc", "vhc-robust", "classic-los") if c in CONTROLLER_TYPES]
    assert _controllers(None) == expected and "vhc" in expected and "classic-los" in expected
    assert _controllers("classic-los, vhc,vhc") == ["classic-los", "vhc"]


def test_the_same_rows_on_dask(tmp_path, capsys):
    distributed = pytest.importorskip("dask.distributed")
    argv = ["robustness", "--controllers", "vhc,classic-los", *SMALL, "--friction-step", "none"]
    assert main([*argv, "--workers", "1", "--out", tmp_path / "local"]) == 0
    with distributed.LocalCluster(
        processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None
    ) as cluster:
        assert main([*argv, "--dask", cluster.scheduler_address, "--out", tmp_path / "dask"]) == 0
    local, dask = _rows(tmp_path / "local"), _rows(tmp_path / "dask")
    strip = [{k: v for k, v in r.items() if k != "wall_time_s"} for r in local]
    assert strip == [{k: v for k, v in r.items() if k != "wall_time_s"} for r in dask]
    assert len(RunStore.in_folder(tmp_path / "dask")) == len(dask)


# -- kill and resume ------------------------------------------------------------------------


def _stored_lines(out: Path) -> int:
    try:
        return sum(1 for line in (out / STORE_FILE).read_bytes().split(b"\n") if line.strip())
    except FileNotFoundError:
        return 0


def test_a_study_killed_mid_way_resumes_without_losing_or_recomputing_a_run(tmp_path):
    # the readable engine makes each run slow enough (about a second) to kill the study mid-way
    scenario = tmp_path / "sc.toml"
    scenario.write_text(_short(4.0, engine="reference").to_toml())
    out = tmp_path / "rob"
    cmd = [
        sys.executable, "-m", "snakepath", "robustness", str(scenario), "--controllers", "vhc,classic-los",
        "--grid", "0.5,1,2", "--masses", "1", "--samples", "3", "--coulomb", "none",
        "--friction-step", "none", "--workers", "2", "--quiet", "--out", str(out),
    ]  # fmt: skip
    total = 2 * (9 + 3)
    proc = subprocess.Popen(cmd, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 240
        while _stored_lines(out) < 4 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert proc.poll() is None, "the study ended before the kill"
        proc.send_signal(signal.SIGKILL)
        assert proc.wait(timeout=30) == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    at_kill = _stored_lines(out)
    before = {json.loads(line)["key"]: line for line in (out / STORE_FILE).read_text().splitlines() if line}
    assert 4 <= at_kill < total and not (out / "robustness.csv").exists()
    final = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=300)
    assert final.returncode == 0, final.stderr
    lines = [line for line in (out / STORE_FILE).read_text().splitlines() if line]
    keys = [json.loads(line)["key"] for line in lines]
    assert len(keys) == total and len(set(keys)) == total  # each run computed (and stored) exactly once
    assert all(line in lines for line in before.values())  # the finished runs are kept as they were
    rows = _rows(out)
    assert len(rows) == total and all(r["outcome"] in study.OUTCOMES for r in rows)
    assert all(r["engine"] == "reference" and float(r["wall_time_s"]) > 0 for r in rows)
    document = json.loads((out / "robustness.json").read_text())
    assert document["study"]["runs_from_store"] == len(before)


def test_the_friction_step_case_runs_and_is_judged(tmp_path, capsys):
    argv = [
        "robustness", "--controllers", "vhc", "--grid", "1", "--masses", "1", "--samples", "0",
        "--coulomb", "none", "--t-final", "30", "--friction-step", "15,4", "--quiet", "--workers", "1",
    ]  # fmt: skip
    assert main([*argv, "--out", tmp_path / "r"]) == 0
    step = [r for r in _rows(tmp_path / "r") if r["case"] == "step"]
    assert len(step) == 1 and step[0]["step_time_s"] == "15.0" and step[0]["step_factor"] == "4.0"
    sc = study.case_scenario(_short(30.0), "vhc", study.PlantCase("step", step=(15.0, 4.0)))
    assert study.friction_step_of(sc) == (15.0, 4.0)


def test_a_run_that_raises_is_a_failed_row_and_exit_code_1(tmp_path, capsys, monkeypatch):
    import snakepath.sweep as sweep

    real = sweep.simulate

    def flaky(scenario, engine=None):
        if scenario.controller.type == "classic-los" and scenario.robot.friction.viscous.cn == 5.0:
            raise RuntimeError("the baseline broke")
        return real(scenario, engine=engine)

    monkeypatch.setattr(sweep, "simulate", flaky)
    argv = ["robustness", "--controllers", "vhc,classic-los", *SMALL, "--friction-step", "none"]
    assert main([*argv, "--workers", "1", "--out", tmp_path / "r"]) == 1
    rows = _rows(tmp_path / "r")
    broken = [r for r in rows if r["error"] == "RuntimeError: the baseline broke"]
    assert len(broken) == 2 and all(r["outcome"] == "failed" and r["status"] == "error" for r in broken)
    assert all(r["controller"] == "classic-los" and r["cn_scale"] == "0.5" for r in broken)
    assert "the baseline broke" in (tmp_path / "r" / "report.md").read_text()
    assert all(r["outcome"] != "failed" for r in rows if r not in broken)


def test_a_folder_of_another_command_or_foreign_files_is_refused_unless_forced(tmp_path, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    argv = [
        "robustness", "--controllers", "vhc", "--grid", "1", "--masses", "1", "--samples", "0",
        "--coulomb", "none", "--friction-step", "none", "--t-final", "5", "--quiet", "--workers", "1",
    ]  # fmt: skip
    assert main([*argv, "--out", mine]) == 2
    err = capsys.readouterr().err
    assert "notes.txt" in err and "--force" in err and len(err.strip().splitlines()) == 1
    assert main([*argv, "--out", mine, "--force"]) == 0
    assert (mine / "notes.txt").read_text() == "keep me" and (mine / "robustness.csv").exists()
    swept = tmp_path / "swept"
    assert main(["sweep", "--set", "simulation.t_final=2", "--workers", "1", "--quiet", "--out", swept]) == 0
    capsys.readouterr()
    assert main([*argv, "--out", swept]) == 2
    assert "snakepath sweep" in capsys.readouterr().err


def test_sensor_seeds_repeat_each_plant_on_the_sampled_loop(tmp_path, capsys):
    argv = [
        "robustness", "robot_loop", "--controllers", "vhc-robust", "--grid", "1", "--masses", "1",
        "--samples", "0", "--coulomb", "none", "--friction-step", "none", "--sensor-seeds", "2",
        "--t-final", "4", "--quiet", "--workers", "1", "--out", str(tmp_path / "r"),
    ]  # fmt: skip
    assert main(argv) == 0
    rows = _rows(tmp_path / "r")
    base = Scenario.from_toml(ROOT / "src" / "snakepath" / "scenarios" / "robot_loop.toml")
    assert [int(r["sensor_seed"]) for r in rows] == [base.sensors.seed, base.sensors.seed + 1]
    assert rows[0]["cross_track_final_m"] != rows[1]["cross_track_final_m"]  # another noise realization
    document = json.loads((tmp_path / "r" / "robustness.json").read_text())
    assert document["study"]["sensor_seeds"] == [base.sensors.seed, base.sensors.seed + 1]
    sc = study.case_scenario(base, "vhc", study.PlantCase("grid", sensor_seed=7))
    assert sc.sensors.seed == 7 and sc.control.rate_hz == base.control.rate_hz
    with pytest.raises(ValueError, match="sensors.seed"):
        study.case_scenario(Scenario.paper(), "vhc", study.PlantCase("grid", sensor_seed=7))


def test_a_plant_with_several_seeds_shows_its_worst_run():
    def r(seed, outcome, at=None):
        out = dict.fromkeys(study.COLUMNS)
        out.update(controller="vhc", case="grid", ct_scale=1.0, cn_scale=1.0, mass_scale=1.0)
        out.update(sensor_seed=seed, outcome=outcome, converged_at_s=at)
        return {**out, "bounded": outcome != "diverged", "converged": at is not None}

    assert "| 120 s |" in study.outcome_grid_table(
        [r(0, "converged", 100.0), r(1, "converged", 120.0)], "vhc", 1.0
    )
    assert "| diverged |" in study.outcome_grid_table(
        [r(0, "converged", 100.0), r(1, "diverged")], "vhc", 1.0
    )
    summary = study.summarize_study([r(0, "converged", 100.0), r(1, "bounded")])["vhc"]
    assert summary["grid_converged_pct"] == 50.0 and summary["nominal_converged_at_s"] is None
