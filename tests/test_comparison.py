"""Baselines (classic LOS, open-loop gait) and ``snakepath compare``."""

import json
import math

import numpy as np
import pytest
from scipy.linalg import expm

from snakepath import Scenario, scenarios, simulate, simulate_system
from snakepath.cli import main
from snakepath.comparison import CONTROLLERS, EXTRA_KEYS, markdown_table, run_comparison
from snakepath.control import ClassicLOSController, Controller, ControlOutput, Serpenoid
from snakepath.sim import SolverOptions

TIGHT = SolverOptions(rtol=1e-11, atol=1e-12, sample_dt=0.1)


def _scenario(kind, t_final=None):
    data = {"controller": {"type": kind}}
    if t_final is not None:
        data["simulation"] = {"t_final": t_final}
    return Scenario.from_dict(data)


@pytest.fixture(scope="module")
def classic_paper_run():
    """The classic baseline on the paper scenario, 300 s (shared: ~20 s)."""
    return simulate(_scenario("classic-los"))


def test_positive_offset_turns_clockwise():
    """The sign convention of baselines.py: a constant positive joint offset turns the gait
    clockwise (the mean link angle decreases), a negative one counter-clockwise."""

    class ConstantOffset(Controller):
        """The serpenoid plus a constant offset, computed-torque PD (a user-written controller)."""

        state_names = ("eta",)
        name = "constant-offset"

        def __init__(self, model, offset):
            self.model, self.offset, self.gait = model, offset, Serpenoid()

        def initial_state(self, x0, xdot0):
            return np.zeros(1)

        def evaluate(self, t, x, xdot, z):
            n, w = self.model.n_links, self.gait.frequency
            S, dS = self.gait.value(n - 1, z[0]), self.gait.d_eta(n - 1, z[0])
            vartheta = -(w**2) * S - 5.0 * (x[: n - 1] - S - self.offset) - 4.0 * (xdot[: n - 1] - w * dS)
            tau = self.model.linearizing_torque(x, xdot, vartheta)
            return ControlOutput(tau, np.array([w]), np.zeros(n), np.zeros(n), 0.0, 0.0, 0.0)

    sc = Scenario.paper()
    plant = sc.build_plant()
    x0, xdot0 = sc.initial_state()
    turn = {}
    for offset in (-0.1, 0.0, 0.1):
        ctrl = ConstantOffset(plant, offset)
        res = simulate_system(plant, ctrl, x0, xdot0, 18.0, SolverOptions(sample_dt=0.5))
        theta_bar = plant.link_angles(res.x[-1]).mean() - plant.link_angles(res.x[0]).mean()
        turn[offset] = theta_bar
    assert turn[0.1] < -0.2 and turn[-0.1] > 0.2 and abs(turn[0.0]) < 0.05


def test_classic_joint_errors_follow_the_closed_form_decay():
    """The offset's derivatives are exact, so the joints obey y'' + k_d y' + k_p y = 0."""
    sc = Scenario.paper()
    plant = sc.build_plant()
    ctrl = ClassicLOSController(model=plant)
    x0, xdot0 = sc.initial_state()
    res = simulate_system(plant, ctrl, x0, xdot0, 10.0, TIGHT)
    assert res.ok
    A = np.array([[0.0, 1.0], [-ctrl.gains.kp, -ctrl.gains.kd]])
    for i in range(plant.n_links - 1):
        expected = [(expm(A * t) @ [res.y[0, i], res.ydot[0, i]])[0] for t in res.t]
        assert np.abs(res.y[:, i] - expected).max() <= 1e-6
    assert np.abs(res.y[0, :-1]).max() > 0.3


def test_classic_baseline_converges_on_the_paper_scenario(classic_paper_run):
    m = classic_paper_run.metrics()
    assert classic_paper_run.ok
    assert m["converged_at_s"] is not None and m["converged_at_s"] < 200
    assert m["mean_forward_speed_mps"] > 0.045  # near the free gait's 0.0515 m/s
    assert abs(classic_paper_run.cross_track[-1]) < 0.05


def test_open_loop_gait_is_the_floor():
    """No steering: the robot walks straight on at its initial offset."""
    res = simulate(_scenario("open-loop", t_final=60.0))
    assert res.ok
    m = res.metrics()
    assert m["converged_at_s"] is None
    assert np.abs(res.cross_track[-1] - 1.0) < 0.1
    assert m["mean_forward_speed_mps"] > 0.045


def test_compare_table_has_one_row_per_controller():
    sc = _scenario("vhc", t_final=3.0)
    rows, traces = run_comparison(sc, workers=2, progress=False)
    assert [r["controller"] for r in rows] == list(CONTROLLERS)
    metric_keys = set(simulate(sc).metrics())
    for row, trace in zip(rows, traces, strict=True):
        assert metric_keys | set(EXTRA_KEYS) <= set(row)
        assert row["status"] == "completed"
        for key in ("mean_forward_speed_mps", "peak_torque_Nm", "energy_J", *EXTRA_KEYS):
            assert row[key] is not None and math.isfinite(row[key]), key
        assert row["initial_offset_m"] == 1.0 and len(trace["t"]) == len(trace["cross_track"])
    table = markdown_table(rows)
    assert len(table.splitlines()) == 2 + len(CONTROLLERS)


def test_compare_cli_json_and_files(tmp_path, capsys):
    code = main(
        ["compare", "--t-final", "2", "--out", str(tmp_path), "--json", "--workers", "1",
         "--offsets", "0.5", "2", "--controllers", "vhc-headswing", "classic-los"]
    )  # fmt: skip
    assert code == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["controller"], r["initial_offset_m"]) for r in rows] == [
        ("vhc-headswing", 0.5),
        ("classic-los", 0.5),
        ("vhc-headswing", 2.0),
        ("classic-los", 2.0),
    ]
    assert (tmp_path / "compare.md").is_file() and (tmp_path / "compare.png").is_file()


def test_compare_cli_user_errors(tmp_path, capsys):
    assert main(["compare", "--workers", "0", "--out", str(tmp_path)]) == 2
    assert "--workers" in capsys.readouterr().err
    assert main(["compare", str(tmp_path / "missing.toml"), "--out", str(tmp_path)]) == 2


def test_classic_baseline_circles_a_closed_path_without_2pi_jumps():
    """On a circle the nearest point's tangent angle jumps by 2 pi a lap; the classic baseline's
    reference and the reported arc length must not (the projection of the start lies at s = 0 = L)."""
    from snakepath import Scenario, simulate

    data = scenarios.load("circle").to_dict()
    data["controller"] = {"type": "classic-los", "look_ahead": 1.0}
    data["simulation"]["t_final"] = 300.0
    res = simulate(Scenario.from_dict(data))
    assert res.ok, res.message
    assert res.state_names == ("eta", "path_s", "los_integral")  # the scenario's integral LOS, tracked s
    assert np.abs(np.diff(res.los_angle)).max() < 0.1
    assert np.abs(np.diff(res.path_s)).max() < 0.1
    assert res.path_s[-1] - res.path_s[0] > 10.0  # most of a lap, with no wrap of s at the start
    # with the same guidance as the VHC (integral LOS + curvature lead) the baseline converges too;
    # with plain LOS it keeps a ~0.6 m offset outside the circle
    assert res.metrics()["converged_at_s"] is not None and res.metrics()["converged_at_s"] < 250
    data["guidance"] = {"type": "los"}
    plain = simulate(Scenario.from_dict(data))
    assert np.abs(plain.cross_track[plain.t > 200]).min() > 0.3
