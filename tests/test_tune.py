"""``snakepath tune``: search spaces, objectives and constraints, the exact 2-D hypervolume, a
study that resumes after SIGKILL with no trial lost or repeated, and the CLI's outputs (a front
point runs with ``snakepath run``)."""

from __future__ import annotations

import csv
import itertools
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

optuna = pytest.importorskip("optuna")

from snakepath import Scenario  # noqa: E402
from snakepath.cli import main  # noqa: E402
from snakepath.scenario import ScenarioError  # noqa: E402
from snakepath.store import RunStore  # noqa: E402
from snakepath.tuning import (  # noqa: E402
    CONVERGED,
    Constraint,
    SearchSpace,
    TuneError,
    TuneSpec,
    default_space,
    evaluate,
    hypervolume_2d,
    hypervolume_table,
    nondominated,
    optimize,
    pareto_rows,
    trial_rows,
)

ROOT = Path(__file__).resolve().parents[1]


def short(t_final=20.0, controller="classic-los") -> Scenario:
    data = Scenario.paper().with_controller(controller).to_dict()
    data["simulation"]["t_final"] = t_final
    return Scenario.from_dict(data)


SMALL_SPACE = {
    "params": {
        "gait.frequency": {"low": 1.0, "high": 2.0},
        "controller.look_ahead": {"low": 0.8, "high": 4.0, "log": True},
        "controller.heading_gain": [0.05, 0.6],
    }
}


# -- search spaces ----------------------------------------------------------------------------


@pytest.mark.parametrize("controller", ["vhc", "vhc-headswing", "classic-los", "open-loop"])
def test_every_controller_has_a_default_space_that_contains_the_paper_settings(controller):
    base = short(controller=controller)
    space = default_space(controller, base)
    assert "gait.amplitude" in space.fields and "gait.frequency" in space.fields
    values = space.values_of(base)
    assert values is not None  # the paper's gait and gains lie inside every default range
    scenario = space.apply(base, values)
    assert scenario.to_dict() == base.to_dict() | {"name": base.name}


def test_space_ranges_take_the_type_of_the_field():
    base = short(controller="vhc-headswing")
    space = SearchSpace.from_dict(
        {"params": {
            "controller.swing_harmonics": {"low": 1, "high": 3},
            "gait.amplitude": [0.3, 0.7],
            "guidance.type": {"choices": ["los", "integral_los"]},
            "controller.look_ahead": {"low": 1, "high": 3, "step": 0.5},
        }},
        base,
    )  # fmt: skip
    kinds = {p.field: p.kind for p in space.params}
    assert kinds == {
        "controller.swing_harmonics": "int",
        "gait.amplitude": "float",
        "guidance.type": "categorical",
        "controller.look_ahead": "float",
    }
    dists = space.distributions()
    assert isinstance(dists["controller.swing_harmonics"], optuna.distributions.IntDistribution)
    assert dists["controller.look_ahead"].step == 0.5
    assert space.params[1].contains(0.5) and not space.params[1].contains(0.8)
    scenario = space.apply(base, {"controller.swing_harmonics": 2, "guidance.type": "integral_los"})
    assert scenario.controller.swing_harmonics == 2 and scenario.guidance.type == "integral_los"
    assert space.values_of(base) == {
        "controller.swing_harmonics": 1, "gait.amplitude": base.gait.amplitude, "guidance.type": "los",
        "controller.look_ahead": 3.0,
    }  # fmt: skip
    outside = SearchSpace.from_dict({"params": {"gait.amplitude": [0.6, 0.7]}}, base)
    assert outside.values_of(base) is None


@pytest.mark.parametrize(
    "params, message",
    [
        ({"gait.amplitud": [0.1, 0.5]}, "'gait.amplitud' is not a scenario field"),
        ({"gait.amplitude": [0.5, 0.1]}, "low must be < high"),
        ({"gait.amplitude": [0.1]}, "a range is [low, high]"),
        ({"gait.amplitude": {"low": 0.1}}, "needs both low and high"),
        ({"gait.amplitude": {"low": 0.0, "high": 1.0, "log": True}}, "log = true needs low > 0"),
        ({"gait.amplitude": {"low": 0.1, "high": 1.0, "scale": 2}}, "unknown key(s) scale"),
        ({"controller.swing_harmonics": [1.0, 2.5]}, "the field holds an integer"),
        ({"controller.head_reference": [1, 2]}, "give choices"),
        ({"gait.amplitude": {"choices": []}}, "choices must be a non-empty list"),
        ({"gait.amplitude": "wide"}, "give { low = ..., high = ... }"),
        ({}, "[params] is empty"),
    ],
)
def test_bad_space_entries_name_the_entry(params, message):
    with pytest.raises(ScenarioError) as err:
        SearchSpace.from_dict({"params": params}, short(controller="vhc-headswing"), source="tune.toml")
    assert message in str(err.value) and str(err.value).startswith("tune.toml")
    assert "\n" not in str(err.value)


def test_a_space_file_with_another_table_is_refused():
    with pytest.raises(ScenarioError, match="one table, \\[params\\]"):
        SearchSpace.from_dict({"params": {"gait.amplitude": [0.2, 0.4]}, "gait": {}}, short())


# -- objectives and constraints ---------------------------------------------------------------


def test_constraints_parse_and_measure_relative_violation():
    c = Constraint.parse("peak_torque<=0.2")
    assert (c.metric, c.op, c.limit, c.text) == ("peak_torque", "<=", 0.2, "peak_torque<=0.2")
    assert c.violation(0.1) == pytest.approx(-0.5) and c.violation(0.3) == pytest.approx(0.5)
    assert c.violation(None) == 1.0
    low = Constraint.parse(" speed >= 0.05 ")
    assert low.violation(0.06) < 0 < low.violation(0.04)
    for bad, message in [
        ("torque<=0.2", "unknown metric 'torque'"),
        ("peak_torque<0.2", "NAME<=LIMIT"),
        ("peak_torque<=abc", "not a number"),
        ("peak_torque<=inf", "must be finite"),
    ]:
        with pytest.raises(ValueError, match=message):
            Constraint.parse(bad)


def summary(converged=50.0, final=0.01, speed=0.05, energy=1.5, torque=0.15, status="completed"):
    return {
        "status": status, "converged_at_s": converged, "cross_track_final_m": final,
        "mean_forward_speed_mps": speed, "energy_per_metre_J_per_m": energy, "peak_torque_Nm": torque,
        "t_final_s": 300.0,
    }  # fmt: skip


def test_a_run_that_does_not_converge_is_infeasible_but_ranked_by_its_distance():
    objectives = ("converge_time", "speed", "energy_per_m")
    limits = (Constraint.parse("peak_torque<=0.2"),)
    good = evaluate(objectives, limits, [summary()])
    assert good.values == (50.0, 0.05, 1.5) and good.feasible
    assert good.constraints[CONVERGED] == pytest.approx((0.01 - 0.05) / 0.05)
    far = evaluate(objectives, limits, [summary(converged=None, final=0.5)])
    near = evaluate(objectives, limits, [summary(converged=None, final=0.08)])
    assert far.values[0] == 300.0 and not far.feasible and not near.feasible
    assert far.constraints[CONVERGED] > near.constraints[CONVERGED] > 0
    heavy = evaluate(objectives, limits, [summary(torque=0.3)])
    assert not heavy.feasible and heavy.constraints["peak_torque<=0.2"] == pytest.approx(0.5)
    # speed and energy need no convergence: no such constraint
    assert CONVERGED not in evaluate(("speed", "energy_per_m"), (), [summary(converged=None)]).constraints


def test_failed_runs_and_undefined_objectives_fail_the_trial():
    out = evaluate(("converge_time",), (), [summary(status="diverged")])
    assert out.values is None and "diverged" in out.error
    out = evaluate(("energy_per_m",), (), [summary(energy=None)])
    assert out.values is None and "energy_per_m is undefined" in out.error


def test_worst_case_friction_is_the_slowest_of_the_friction_runs():
    runs = [summary(converged=40.0), summary(converged=70.0), summary(converged=55.0)]
    out = evaluate(("worst_case_friction", "energy_per_m"), (), runs, friction_scales=(0.7, 1.0, 1.4))
    assert out.values == (70.0, 1.5)
    assert out.metrics["converged_at_s_friction_0.7"] == 70.0
    assert out.metrics["converged_at_s_friction_1"] == 40.0
    assert out.metrics["converged_at_s_friction_1.4"] == 55.0
    limit = (Constraint.parse("peak_torque<=0.2"),)
    runs[1] = summary(converged=70.0, torque=0.3)  # the nominal run keeps to the limit, 0.7x does not
    out = evaluate(("worst_case_friction",), limit, runs, friction_scales=(0.7, 1.0, 1.4))
    assert out.constraints["peak_torque<=0.2"] == pytest.approx(0.5) and not out.feasible
    assert evaluate(("converge_time",), limit, runs[:1]).feasible
    runs[2] = summary(converged=None, final=0.2)
    out = evaluate(("worst_case_friction",), (), runs, friction_scales=(0.7, 1.0, 1.4))
    assert out.values == (300.0,) and out.constraints[CONVERGED] > 0


def test_friction_runs_scale_the_plant_and_keep_the_controller_model():
    base = short(t_final=2.0)
    spec = TuneSpec(base, "classic-los", ("worst_case_friction",), default_space("classic-los", base))
    runs = spec.run_scenarios(base)
    assert [r.robot.friction.viscous.ct for r in runs] == pytest.approx([1.0, 0.7, 1.4])
    assert [r.robot.friction.viscous.cn for r in runs] == pytest.approx([10.0, 7.0, 14.0])
    for run in runs[1:]:
        assert run.controller.model.friction.viscous.ct == 1.0
        assert run.controller.model.friction.viscous.cn == 10.0
        plant = run.build_plant()
        model = run.build_controller_model(plant)
        assert model.friction != plant.friction


# -- fronts and hypervolume -------------------------------------------------------------------


def test_nondominated_matches_brute_force(rng):
    points = rng.integers(0, 6, size=(40, 3)).astype(float)  # ties and duplicates on purpose
    keep = nondominated(points)
    for i, p in enumerate(points):
        dominated = any(np.all(q <= p) and np.any(q < p) for q in points)
        first_copy = next(j for j, q in enumerate(points) if np.array_equal(q, p)) == i
        assert (i in keep) == (not dominated and first_copy)


def test_hypervolume_2d_is_exact(rng):
    assert hypervolume_2d([[1.0, 3.0], [2.0, 1.0]], (4.0, 4.0)) == pytest.approx(3 * 1 + 2 * 2)
    assert hypervolume_2d([[5.0, 1.0]], (4.0, 4.0)) == 0.0  # outside the reference box
    for _ in range(20):
        pts = rng.uniform(0, 1, size=(rng.integers(1, 15), 2))
        ref = (1.1, 1.2)
        # exact union of the boxes [p, ref] on the grid of their corners
        xs = np.unique(np.concatenate([pts[:, 0], [ref[0]]]))
        ys = np.unique(np.concatenate([pts[:, 1], [ref[1]]]))
        area = 0.0
        cells = itertools.product(zip(xs[:-1], xs[1:], strict=True), zip(ys[:-1], ys[1:], strict=True))
        for (x0, x1), (y0, y1) in cells:
            if np.any((pts[:, 0] <= x0) & (pts[:, 1] <= y0)):
                area += (x1 - x0) * (y1 - y0)
        assert hypervolume_2d(pts, ref) == pytest.approx(area, rel=1e-12)
        try:
            from optuna._hypervolume import compute_hypervolume
        except ImportError:
            continue
        assert hypervolume_2d(pts, ref) == pytest.approx(compute_hypervolume(pts, np.array(ref)), rel=1e-9)


def test_hypervolume_table_uses_one_reference_for_every_controller():
    def row(t, e, feasible=True):
        return {"converge_time": t, "energy_per_m": e, "feasible": feasible}

    rows = {
        "a": [row(50, 2.0), row(80, 1.0), row(10, 0.1, feasible=False)],
        "b": [row(100, 2.0)],
    }
    table = hypervolume_table(rows, ("converge_time", "energy_per_m"), t_final=300.0)
    ref_y = 2.0 + 0.1 * (2.0 - 1.0)
    assert {r["reference_x"] for r in table} == {300.0} and {r["reference_y"] for r in table} == {ref_y}
    a, b = table
    assert a["hypervolume"] == pytest.approx((300 - 50) * (ref_y - 2.0) + (300 - 80) * (2.0 - 1.0))
    assert b["hypervolume"] == pytest.approx((300 - 100) * (ref_y - 2.0))
    assert a["ratio_vs_b"] == pytest.approx(a["hypervolume"] / b["hypervolume"])
    assert a["front_points"] == 2 and a["feasible_trials"] == 2
    fixed = hypervolume_table(rows, ("converge_time", "energy_per_m"), 300.0, fixed={"energy_per_m": 3.0})
    assert fixed[1]["hypervolume"] == pytest.approx(200 * 1.0)


def test_speed_is_maximised_in_fronts_and_hypervolume():
    rows = [
        {"trial": 0, "speed": 0.05, "energy_per_m": 1.0, "feasible": True},
        {"trial": 1, "speed": 0.08, "energy_per_m": 2.0, "feasible": True},
        {"trial": 2, "speed": 0.04, "energy_per_m": 1.5, "feasible": True},  # dominated
    ]
    assert [r["trial"] for r in pareto_rows(rows, ("speed", "energy_per_m"))] == [1, 0]
    (hv,) = hypervolume_table({"x": rows}, ("speed", "energy_per_m"), 300.0, fixed={"energy_per_m": 3.0})
    assert hv["reference_x"] == 0.0
    assert hv["hypervolume"] == pytest.approx(0.08 * 1.0 + 0.05 * 1.0)


# -- studies ----------------------------------------------------------------------------------


def small_spec(t_final=20.0, **kw) -> TuneSpec:
    base = short(t_final=t_final)
    space = SearchSpace.from_dict(SMALL_SPACE, base)
    limits = (Constraint.parse("peak_torque<=0.2"),)
    return TuneSpec(base, "classic-los", ("converge_time", "energy_per_m"), space, limits, population=6, **kw)


def test_a_study_starts_from_the_scenario_and_records_every_trial(tmp_path):
    spec = small_spec()
    store = RunStore.in_folder(tmp_path)
    url = f"sqlite:///{tmp_path / 'study.db'}"
    study = optimize(spec, 10, storage=url, study_name="s", workers=1, store=store)
    trials = study.get_trials()
    assert [t.number for t in trials] == list(range(10))
    assert all(t.state.is_finished() for t in trials)
    first = trials[0]
    assert first.user_attrs["origin"] == "scenario"
    assert first.params == {"gait.frequency": spec.base.gait.frequency, "controller.look_ahead": 3.0,
                            "controller.heading_gain": 0.2}  # fmt: skip
    rows = trial_rows(spec, study)
    direct = Scenario.from_dict(store.get(first.user_attrs["result"]["run_keys"][0])["scenario"])
    assert direct.controller.type == "classic-los" and direct.simulation.t_final == 20.0
    assert (
        rows[0]["converged_at_s"]
        == store.get(first.user_attrs["result"]["run_keys"][0])["metrics"]["converged_at_s"]
    )
    assert store.lines() == len(store)  # no run computed twice
    # a larger budget extends the same study; the same budget again computes nothing
    lines = store.lines()
    optimize(spec, 10, storage=url, study_name="s", workers=1, store=store)
    assert store.lines() == lines
    study = optimize(spec, 13, storage=url, study_name="s", workers=1, store=store)
    assert [t.number for t in study.get_trials()] == list(range(13))


def test_nsga2_asks_one_generation_at_a_time_and_tops_up_failed_trials(tmp_path, monkeypatch):
    """Default batches: a generation (population 6) at a time; when trials of a generation fail,
    the next batch asks only the missing ones, so a generation grows by its failures only."""
    import snakepath.tuning.study as study_module

    spec = small_spec()
    original = spec.outcome
    failing = {2, 3}  # the outcome of the 3rd and 4th evaluated trials is a failure
    seen = []

    def outcome(self, summaries):
        seen.append(1)
        out = original(summaries)
        return (
            study_module.TrialOutcome(None, {}, out.metrics, "made to fail") if len(seen) in failing else out
        )

    monkeypatch.setattr(TuneSpec, "outcome", outcome)
    batches = []
    real = study_module._generation_room
    monkeypatch.setattr(
        study_module, "_generation_room", lambda m, p: batches.append(real(m, p)) or batches[-1]
    )
    url = f"sqlite:///{tmp_path / 'study.db'}"
    study = optimize(spec, 18, storage=url, study_name="s", workers=1)
    trials = study.get_trials()
    assert [t.number for t in trials] == list(range(18))
    assert sum(t.state.name == "FAIL" for t in trials) == 2
    # trial 0 is the scenario's own settings (enqueued: no generation, as Optuna's NSGA-II has it);
    # generation 0 lost two trials, so the second batch asks the three it still needs
    assert batches[:3] == [6, 3, 6]
    generations = [t.system_attrs.get("NSGAIISampler:generation") for t in trials]
    assert generations[:15] == [None] + [0] * 8 + [1] * 6


def test_storage_writes_keep_their_order_and_raise_their_errors():
    from snakepath.tuning.study import _Writer

    done = []
    writer = _Writer()
    for k in range(50):
        writer.put(lambda k=k: done.append(k))
    writer.close()
    assert done == list(range(50))
    failing = _Writer()
    failing.put(lambda: 1 / 0)
    failing.put(lambda: done.append("after"))  # not run: the storage stops at its first error
    with pytest.raises(ZeroDivisionError):
        failing.close()
    assert done[-1] == 49


def test_a_second_writer_of_the_same_study_is_refused(tmp_path):
    """One process per study: trials another process adds in between are detected (the storage
    numbers trials in creation order), not silently renumbered."""
    url = f"sqlite:///{tmp_path / 'study.db'}"

    def intrude(number, outcome, resumed):
        if number == 0:
            other = optuna.load_study(study_name="s", storage=url)
            other.add_trial(optuna.trial.create_trial(state=optuna.trial.TrialState.FAIL))

    with pytest.raises(TuneError, match="another process added trials to study 's'"):
        optimize(small_spec(), 6, storage=url, study_name="s", workers=1, batch=2, on_trial=intrude)


def test_a_study_does_not_resume_with_other_settings(tmp_path):
    url = f"sqlite:///{tmp_path / 'study.db'}"
    optimize(small_spec(), 2, storage=url, study_name="s", workers=1)
    with pytest.raises(TuneError, match="--seed: differs from study 's'"):
        optimize(small_spec(seed=3), 4, storage=url, study_name="s", workers=1)
    other = TuneSpec(short(t_final=25.0), "classic-los", ("converge_time", "energy_per_m"),
                     SearchSpace.from_dict(SMALL_SPACE, short()), (Constraint.parse("peak_torque<=0.2"),),
                     population=6)  # fmt: skip
    with pytest.raises(TuneError, match="SCENARIO"):
        optimize(other, 4, storage=url, study_name="s", workers=1)


def test_a_study_runs_its_trials_on_a_dask_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    spec = small_spec(t_final=10.0)
    url = f"sqlite:///{tmp_path / 'study.db'}"
    with distributed.Client(
        processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None
    ) as client:
        study = optimize(
            spec, 6, storage=url, study_name="s", client=client, store=RunStore.in_folder(tmp_path)
        )
    trials = study.get_trials()
    assert [t.number for t in trials] == list(range(6)) and all(t.state.name == "COMPLETE" for t in trials)
    assert all(t.user_attrs["result"]["metrics"]["t_final_s"] == 10.0 for t in trials)


def test_worst_case_friction_runs_every_scale_through_the_study(tmp_path):
    base = short(t_final=10.0)
    space = SearchSpace.from_dict(SMALL_SPACE, base)
    spec = TuneSpec(
        base,
        "classic-los",
        ("worst_case_friction", "energy_per_m"),
        space,
        population=4,
        friction_scales=(0.8, 1.0, 1.25),
    )  # fmt: skip  (0.5x leaves the envelope: a failed trial)
    store = RunStore.in_folder(tmp_path)
    study = optimize(
        spec, 3, storage=f"sqlite:///{tmp_path / 's.db'}", study_name="s", workers=1, store=store
    )
    assert len(store) == 3 * 3  # the nominal run and two scaled plants per trial
    scaled = sorted({r["scenario"]["robot"]["friction"]["viscous"]["ct"] for r in store.records()})
    assert scaled == [0.8, 1.0, 1.25]
    for t in study.get_trials():
        metrics = t.user_attrs["result"]["metrics"]
        times = [metrics[f"converged_at_s_friction_{s}"] for s in ("0.8", "1", "1.25")]
        worst = None if None in times else max(times)
        assert metrics["worst_case_friction_s"] == worst
        assert t.values[0] == (worst if worst is not None else 10.0)


class Killed(Exception):
    pass


def test_trials_running_when_the_process_died_are_finished_first_from_the_run_store(tmp_path):
    """A study interrupted inside a batch leaves RUNNING trials in the storage; the next start
    evaluates exactly those (same parameters) before asking new ones, and takes their finished
    runs from the run store instead of computing them again."""
    spec = small_spec()
    store = RunStore.in_folder(tmp_path)
    url = f"sqlite:///{tmp_path / 'study.db'}"
    told = []

    def die_after_five(number, outcome, resumed):
        told.append(number)
        if len(told) == 5:
            raise Killed

    with pytest.raises(Killed):
        optimize(spec, 12, storage=url, study_name="s", workers=1, store=store, batch=4,
                 on_trial=die_after_five)  # fmt: skip
    before = {t.number: t for t in optuna.load_study(study_name="s", storage=url).get_trials()}
    running = sorted(n for n, t in before.items() if t.state.name == "RUNNING")
    assert running == [5, 6, 7] and len(before) == 8
    finished_runs = store.lines()
    resumed = []
    study = optimize(spec, 12, storage=url, study_name="s", workers=1, store=store, batch=4,
                     on_trial=lambda n, o, r: resumed.append((n, r)))  # fmt: skip
    after = {t.number: t for t in study.get_trials()}
    assert sorted(after) == list(range(12)) and all(t.state.is_finished() for t in after.values())
    assert [n for n, r in resumed if r] == running == [n for n, _ in resumed[:3]]
    for n, t in before.items():
        assert after[n].params == t.params
        if t.state.is_finished():
            assert after[n].values == t.values and after[n].datetime_complete == t.datetime_complete
    assert store.lines() == len(store)  # nothing computed twice
    assert store.lines() - finished_runs == 12 - 6  # trials 5 (stored run), 6, 7 ... 11


def test_sigkilled_study_resumes_with_no_trial_lost_or_repeated(tmp_path):
    out = tmp_path / "tune"
    scenario = tmp_path / "short.toml"
    scenario.write_text(short(t_final=40.0).to_toml())
    space = tmp_path / "space.toml"
    space.write_text(
        '[params]\n"gait.frequency" = [1.0, 2.0]\n'
        '"controller.look_ahead" = { low = 0.8, high = 4.0, log = true }\n'
        '"controller.heading_gain" = [0.05, 0.6]\n'
    )
    n_trials = 60
    cmd = [sys.executable, "-m", "snakepath", "tune", str(scenario), "--controller", "classic-los",
           "--objectives", "converge_time,energy_per_m", "--constraint", "peak_torque<=0.2",
           "--space", str(space), "--trials", str(n_trials), "--population", "8", "--workers", "2",
           "--batch", "4", "--out", str(out), "--quiet"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    db = out / "study.db"

    def finished() -> int:
        try:
            with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as con:
                return con.execute(
                    "select count(*) from trials where state in ('COMPLETE', 'FAIL')"
                ).fetchone()[0]
        except sqlite3.Error:
            return 0

    deadline = time.monotonic() + 240
    while finished() < 12 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    assert proc.poll() is None, proc.stderr.read().decode()
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    url = f"sqlite:///{db}"
    killed = {t.number: t for t in optuna.load_study(study_name="tune-classic-los", storage=url).get_trials()}
    done_at_kill = [n for n, t in killed.items() if t.state.is_finished()]
    assert 12 <= len(done_at_kill) < n_trials
    rerun = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    trials = optuna.load_study(study_name="tune-classic-los", storage=url).get_trials()
    assert [t.number for t in trials] == list(range(n_trials))  # none lost, none repeated
    assert all(t.state.is_finished() for t in trials)
    for n in done_at_kill:  # finished trials kept as they were
        assert trials[n].values == killed[n].values and trials[n].params == killed[n].params
    for n, t in killed.items():  # trials asked before the kill were finished with their parameters
        assert trials[n].params == t.params
    store = RunStore.in_folder(out)
    assert store.lines() == len(store)  # no run computed twice
    with (out / "trials.csv").open() as fh:
        assert len(list(csv.DictReader(fh))) == n_trials


# -- the command ------------------------------------------------------------------------------


def compare_args(scenario, space, out, *extra):
    return ["tune", str(scenario), "--compare", "classic-los,vhc",
            "--objectives", "converge_time,energy_per_m", "--constraint", "peak_torque<=0.25",
            "--space", str(space), "--trials", "8", "--population", "4",
            "--workers", "1", "--out", str(out), *extra]  # fmt: skip


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    out = tmp_path_factory.mktemp("tune") / "out"
    scenario = out.parent / "short.toml"
    scenario.write_text(short(t_final=150.0).to_toml())  # classic-los converges at 125.5 s
    space = out.parent / "space.toml"
    space.write_text('[params]\n"gait.frequency" = [1.0, 2.0]\n"controller.look_ahead" = [0.8, 4.0]\n')
    code = main(compare_args(scenario, space, out, "--quiet"))
    assert code == 0
    return out


def test_compare_writes_fronts_hypervolume_and_runnable_scenarios(compared, capsys):
    out = compared
    for name in ("study.db", "runs.jsonl", "trials.csv", "pareto.csv", "pareto.json", "hypervolume.csv",
                 "hypervolume.md", "front.png", "tune.md", "snakepath-manifest.json"):  # fmt: skip
        assert (out / name).is_file(), name
    with (out / "trials.csv").open() as fh:
        trials = list(csv.DictReader(fh))
    assert sorted({r["controller"] for r in trials}) == ["classic-los", "vhc"] and len(trials) == 16
    front = json.loads((out / "pareto.json").read_text())
    with (out / "pareto.csv").open() as fh:
        assert len(list(csv.DictReader(fh))) == len(front)
    assert front, "the scenario's own settings are feasible for classic-los, so its front is not empty"
    for row in front:
        assert row["feasible"] and row["peak_torque_Nm"] <= 0.25 and row["converged_at_s"] < 150.0
        assert row["converge_time"] == row["converged_at_s"]
        assert row["energy_per_m"] == row["energy_per_metre_J_per_m"]
        assert {"gait.frequency", "controller.look_ahead"} <= set(row)
        assert (out / row["scenario_file"]).is_file()
    with (out / "hypervolume.csv").open() as fh:
        table = list(csv.DictReader(fh))
    assert {r["controller"] for r in table} == {"classic-los", "vhc"}
    assert {float(r["reference_x"]) for r in table} == {150.0}
    assert "Hypervolume over converge_time × energy_per_m" in (out / "hypervolume.md").read_text()
    # a front point is a scenario `snakepath run` reproduces
    row = front[0]
    code = main(["run", str(out / row["scenario_file"]), "--out", str(out.parent / "run"), "--json"])
    assert code == 0
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert printed["converged_at_s"] == pytest.approx(row["converged_at_s"])
    assert printed["energy_J"] == pytest.approx(row["energy_J"])


def test_the_same_command_again_resumes_without_running(compared, capsys):
    out = compared
    before = RunStore.in_folder(out).lines()
    scenario, space = out.parent / "short.toml", out.parent / "space.toml"
    code = main(compare_args(scenario, space, out))
    assert code == 0
    assert "resuming tune-classic-los: 8 of 8 trials" in capsys.readouterr().err
    assert RunStore.in_folder(out).lines() == before


def test_print_space_prints_the_default_space(capsys):
    assert main(["tune", "--controller", "vhc-headswing", "--print-space"]) == 0
    text = capsys.readouterr().out
    assert '"controller.swing_scale"' in text and "[params]" in text


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--objectives", "converge_time,speedy"], "--objectives: unknown speedy"),
        (["--objectives", "speed,speed"], "each objective once"),
        (["--constraint", "peak_torque<0.2"], "--constraint 'peak_torque<0.2': write NAME<=LIMIT"),
        (["--trials", "0"], "--trials must be >= 1"),
        (["--workers", "0"], "--workers must be >= 1"),
        (["--batch", "0"], "--batch must be >= 1"),
        (["--space", "/nonexistent/tune.toml"], "cannot read"),
        (["--compare", "vhc,fast-vhc"], "--compare: unknown controller 'fast-vhc'"),
        (["--friction-scales", "1,-2", "--objectives", "worst_case_friction"], "--friction-scales"),
        (["--reference", "energy=x"], "--reference 'energy=x'"),
        (["--storage", "nosuchdb://x"], "--storage nosuchdb://x: cannot open"),
    ],
)
def test_bad_options_are_one_line_errors(tmp_path, capsys, extra, message):
    code = main(["tune", "--trials", "2", "--out", str(tmp_path / "o"),
                 "--t-final", "2", *extra])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_a_bad_space_file_is_a_one_line_error(tmp_path, capsys):
    space = tmp_path / "tune.toml"
    space.write_text('[params]\n"gait.amplitud" = [0.1, 0.5]\n')
    code = main(["tune", "--controller", "vhc", "--space", str(space), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert (
        code == 2 and "'gait.amplitud' is not a scenario field" in err and len(err.strip().splitlines()) == 1
    )


def test_resuming_with_other_objectives_is_refused(tmp_path, capsys):
    args = ["tune", "--controller", "classic-los", "--trials", "2", "--t-final", "5", "--workers", "1",
            "--out", str(tmp_path / "o"), "--quiet"]  # fmt: skip
    assert main(args) == 0
    capsys.readouterr()
    code = main([*args, "--objectives", "converge_time,speed"])
    err = capsys.readouterr().err
    assert code == 2 and "--objectives: differs from study 'tune-classic-los'" in err
