"""The metrics against the trajectory they summarize (docs/metrics.md).

Two kinds of check, both through the public functions only (``Result.metrics()``, the
studies' run summary :func:`~snakepath.metrics.summarize`, the objectives'
:func:`~snakepath.tuning.evaluate` and compare's :func:`~snakepath.comparison.case_row`):

* a hand-built :class:`~snakepath.sim.Result` whose every metric is known in closed form
  (piecewise-constant cross-track error, linear joint rates, a torque spike, a known
  ``phi_0``), so a metric that returns a constant, zero or the wrong sample fails;
* simulated runs, each metric recomputed here from the saved arrays (energy as the trapezoidal
  integral of ``sum |tau_i q_i'|``, the documented actuator work).
"""

import math

import numpy as np
import pytest

from snakepath import Scenario, simulate
from snakepath.comparison import Case, case_row
from snakepath.metrics import summarize
from snakepath.paths import Polyline
from snakepath.sim import Result
from snakepath.tuning import METRICS, evaluate

DT = 0.5
T = np.arange(0.0, 40.0 + DT / 2, DT)  # 81 samples, 0 .. 40 s
N = 4  # the paper's robot: 3 joints


def _cross_track(t):
    """0.3 m, then inside the band from 5 s (first entry), out again 8-12 s at -0.1 m, inside
    from 12 s on (the last entry: converged at 12 s)."""
    return np.select([t < 5, t < 8, t < 12], [0.3, 0.02, -0.1], 0.01)


PHI0_PEAK = 0.37  # |phi_0| peak, at t = 7 s (negative there)


def _built(metadata=None, path_length=4.0):
    """A 4-link run on the 0.5 s grid whose metrics are known (see the test below)."""
    k = len(T)
    gait = Scenario.paper().gait.build()
    eta = 1.2 * T
    phi0 = 0.1 * np.sin(0.3 * T)
    phi0[T == 7.0] = -PHI0_PEAK
    y = np.zeros((k, N))
    y[:, 0] = np.where(T >= 20, 0.1, 5.0)
    y[:, 1] = np.where(T >= 20, -0.2, -5.0)
    y[:, 2] = np.where(T >= 20, 0.0, 5.0)
    q = y[:, :3] + np.array([gait.value(3, e) for e in eta]) + phi0[:, None]  # so q - y - S = phi_0
    x = np.zeros((k, N + 2))
    x[:, :3] = q
    x[:, 4] = 0.05 * T  # p_x
    x[:, 5] = _cross_track(T)
    xdot = np.zeros((k, N + 2))
    xdot[:, 0] = (T - 20.0) / 40.0  # |tau_1 q_1'| = 2 |t - 20| / 40
    xdot[:, 1] = -0.5  # |tau_2 q_2'| = 0.5
    xdot[:, 2] = 0.0  # tau_3 does no work
    tau = np.zeros((k, N - 1))
    tau[:, 0] = 2.0
    tau[:, 1] = -1.0
    tau[:, 2] = 1.5
    tau[T == 30.0, 0] = -3.0  # the peak torque, and 0.125 J more work (below)
    z = np.column_stack([phi0, np.zeros(k), eta, np.zeros(k), np.zeros(k)])
    return Result(
        t=T.copy(),
        x=x,
        xdot=xdot,
        z=z,
        tau=tau,
        y=y,
        ydot=np.zeros((k, N)),
        cross_track=_cross_track(T),
        los_angle=np.zeros(k),
        path_s=0.05 * T,
        state_names=("phi_0", "phi_0_dot", "eta", "Omega_1", "Omega_2"),
        controller="vhc",
        metadata=metadata or {},
        path_length=path_length,
    )


#: the closed-form answers of :func:`_built`
ENERGY = 20.0 + 20.0 + DT * (3.0 - 2.0) * 10.0 / 40.0  # int 2|t-20|/40 + int 0.5 + the spike
AFTER_FIRST = np.r_[np.full(6, 0.02), np.full(8, 0.1), np.full(57, 0.01)]  # samples from 5 s on
EXPECTED = {
    "converged_at_s": 12.0,
    "first_entry_s": 5.0,
    "cross_track_final_m": 0.01,
    "cross_track_rms_after_convergence_m": 0.01,
    "cross_track_max_after_convergence_m": 0.01,
    "cross_track_rms_after_first_entry_m": math.sqrt(np.mean(AFTER_FIRST**2)),
    "cross_track_max_after_first_entry_m": 0.1,
    "mean_forward_speed_mps": 0.05,
    "phi0_max_abs_rad": PHI0_PEAK,
    "joint_error_rms_after_20s_rad": math.sqrt((0.1**2 + 0.2**2 + 0.0) / 3),
    "peak_torque_Nm": 3.0,
    "energy_J": ENERGY,
    "status": "completed",
    "speed_error_rel_after_settling": None,
    "path_fraction_completed": 0.5,
    "joint_limit_time_s": None,
}


def test_a_built_trajectory_has_the_metrics_worked_out_by_hand():
    m = _built().metrics()
    for key, value in EXPECTED.items():
        if value is None or isinstance(value, str):
            assert m[key] == value, key
        else:
            assert m[key] == pytest.approx(value, rel=1e-12, abs=1e-15), key
    res = _built()
    assert m["joint_max_abs_rad"] == pytest.approx(np.abs(res.x[:, :3]).max(), rel=1e-15)
    assert m["joint_max_abs_rad"] > 0.5
    assert m["cross_track_max_per_segment_m"] is None  # no path given, none in the metadata


def test_energy_counts_the_work_of_each_joint_with_its_sign_dropped():
    """``int sum |tau_i q_i'| dt``: negative work counts as spent, joints add up."""
    res = _built()
    res.tau[:, 1] *= -1.0  # tau_2 q_2' changes sign: |.| the same
    assert res.metrics()["energy_J"] == pytest.approx(ENERGY, rel=1e-12)
    res.tau[:, 2] = 4.0
    res.xdot[:, 2] = 0.25  # a third joint doing 1 W for 40 s
    assert res.metrics()["energy_J"] == pytest.approx(ENERGY + 40.0, rel=1e-12)
    res.t = res.t * 2.0  # twice as long at the same power: twice the work
    assert res.metrics()["energy_J"] == pytest.approx(2 * (ENERGY + 40.0), rel=1e-12)


def test_joint_limit_time_counts_the_samples_at_or_past_the_limit():
    res = _built(metadata={"joint_limit_rad": 0.8})
    res.x[:, :3] = 0.1
    res.x[T == 10.0, 1] = -0.9
    res.x[T == 10.5, 0] = 0.8  # at the limit counts
    res.x[T == 40.0, 2] = 2.0  # the last sample has no interval after it
    assert res.metrics()["joint_limit_time_s"] == pytest.approx(2 * DT)


def test_per_segment_maxima_follow_the_pieces_of_the_path():
    """A polyline has leg, fillet, leg: each sample's |e| counts in the piece holding its s."""
    path = Polyline([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], corner_radius=0.3)
    res = _built()
    res.cross_track = res.cross_track.copy()
    res.cross_track[T == 20.0] = 0.04  # s = 1.0: on the fillet (0.7 .. 1.17)
    res.cross_track[T == 30.0] = -0.045  # s = 1.5: on the second leg
    got = res.metrics(path=path)["cross_track_max_per_segment_m"]
    starts = [start for _, start, _ in path.pieces]
    s = np.clip(res.path_s, 0.0, path.length)
    piece = np.searchsorted(starts, s, side="right") - 1
    after = T >= 5.0
    expected = [np.abs(res.cross_track[after & (piece == i)]).max() for i in range(3)]
    assert got == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx([0.1, 0.04, 0.045])


def test_converged_and_first_entry_move_with_the_data():
    res = _built()
    res.cross_track = res.cross_track.copy()
    res.cross_track[T == 39.5] = 0.2  # leaves the band once more at the end
    m = res.metrics()
    assert m["converged_at_s"] == 40.0 and m["first_entry_s"] == 5.0
    res.cross_track[T < 30] = 0.5
    m = res.metrics()
    assert m["first_entry_s"] == 30.0
    res.cross_track[:] = 0.06
    m = res.metrics()
    assert m["first_entry_s"] is None and m["converged_at_s"] is None
    assert m["cross_track_rms_after_first_entry_m"] is None


def test_no_phi0_state_gives_no_phi0_metric():
    res = _built()
    res.state_names = ("a", "b", "eta", "c", "d")
    assert res.metrics()["phi0_max_abs_rad"] is None


# -- compare's columns and the tuning objectives -------------------------------------------


def test_compare_columns_of_the_built_run():
    res = _built()
    row = case_row(res, Scenario.paper(), Case("vhc"))
    for key, value in EXPECTED.items():
        if isinstance(value, float):
            assert row[key] == pytest.approx(value, rel=1e-12), key
    assert row["cross_track_max_per_segment_m"] == pytest.approx([0.1])  # the line: one segment
    assert row["distance_along_path_m"] == pytest.approx(2.0)
    assert row["energy_per_metre_J_per_m"] == pytest.approx(ENERGY / 2.0)
    assert row["p_x_final_m"] == pytest.approx(2.0)
    assert row["torque_rms_Nm"] == pytest.approx(math.sqrt(np.mean(res.tau**2)), rel=1e-12)
    assert row["joint_offset_max_abs_rad"] == pytest.approx(PHI0_PEAK, rel=1e-9)
    assert row["initial_offset_m"] == 1.0 and row["controller"] == "vhc"


def test_tuning_summary_and_objectives_of_the_built_run():
    res = _built()
    sc = Scenario.paper()
    summary = summarize(sc, res)  # what a study keeps of a run
    assert summary["energy_J"] == pytest.approx(ENERGY)
    assert summary["energy_per_metre_J_per_m"] == pytest.approx(ENERGY / 2.0)
    assert summary["distance_along_path_m"] == pytest.approx(2.0)
    assert summary["joint_amplitude_rad"] == pytest.approx(np.abs(res.x[:, :3]).max())
    assert summary["t_final_s"] == sc.simulation.t_final
    names = ("converge_time", "speed", "energy_per_m", "energy", "peak_torque", "joint_amplitude")
    outcome = evaluate(names, (), [summary])
    expected = (12.0, 0.05, ENERGY / 2.0, ENERGY, 3.0, np.abs(res.x[:, :3]).max())
    assert outcome.values == pytest.approx(expected, rel=1e-12)
    assert [METRICS[n].column for n in names] == [
        "converged_at_s",
        "mean_forward_speed_mps",
        "energy_per_metre_J_per_m",
        "energy_J",
        "peak_torque_Nm",
        "joint_amplitude_rad",
    ]
    # the converged-band constraint: final |e| 0.01 inside the 0.05 band
    assert outcome.constraints["converged"] == pytest.approx((0.01 - 0.05) / 0.05)


# -- simulated runs, recomputed from their arrays --------------------------------------------


def _recomputed(res, path=None):
    t, e = res.t, res.cross_track
    inside = np.abs(e) < 0.05
    first = t[np.argmax(inside)] if inside.any() else None
    outside = np.flatnonzero(~inside)
    conv = t[0] if len(outside) == 0 else (t[outside[-1] + 1] if outside[-1] + 1 < len(t) else None)
    qdot = res.xdot[:, : res.n_links - 1]
    power = np.abs(res.tau * qdot).sum(axis=1)
    energy = float(np.sum((power[1:] + power[:-1]) / 2 * np.diff(t)))
    out = {
        "first_entry_s": first,
        "converged_at_s": conv,
        "energy_J": energy,
        "peak_torque_Nm": np.abs(res.tau).max(),
        "mean_forward_speed_mps": (res.path_s[-1] - res.path_s[0]) / (t[-1] - t[0]),
        "cross_track_final_m": abs(e[-1]),
        "joint_max_abs_rad": np.abs(res.x[:, : res.n_links - 1]).max(),
    }
    if "phi_0" in res.state_names:
        out["phi0_max_abs_rad"] = np.abs(res.z[:, res.state_names.index("phi_0")]).max()
    if first is not None:
        out["cross_track_max_after_first_entry_m"] = np.abs(e[t >= first]).max()
        out["cross_track_rms_after_first_entry_m"] = math.sqrt(np.mean(e[t >= first] ** 2))
    return out


@pytest.fixture(scope="module")
def circle_run():
    sc = Scenario.from_dict(
        {
            "path": {"type": "circle", "radius": 3.0, "center": [0.0, 3.0]},
            "initial": {"p": [0.0, 0.1]},
            "simulation": {"t_final": 40.0, "sample_dt": 0.1},
        }
    )
    return simulate(sc)


def test_a_simulated_run_has_the_metrics_of_its_arrays(circle_run):
    res = circle_run
    assert res.ok, res.message
    m = res.metrics()
    for key, value in _recomputed(res).items():
        if value is None:
            assert m[key] is None, key
        else:
            assert m[key] == pytest.approx(value, rel=1e-9), key
    # the quantities are not trivial on this run
    assert m["energy_J"] > 0.01 and m["phi0_max_abs_rad"] > 0.01 and m["first_entry_s"] > 0
    assert m["peak_torque_Nm"] > 0.01 and m["mean_forward_speed_mps"] > 0.01


def test_a_simulated_run_energy_is_the_actuator_work_at_a_finer_grid(circle_run):
    """The sample grid's trapezoid is close to the work on a 10x finer grid of the same run."""
    sc = Scenario.from_dict(
        {
            "path": {"type": "circle", "radius": 3.0, "center": [0.0, 3.0]},
            "initial": {"p": [0.0, 0.1]},
            "simulation": {"t_final": 40.0, "sample_dt": 0.01},
        }
    )
    fine = simulate(sc)
    assert fine.metrics()["energy_J"] == pytest.approx(_recomputed(fine)["energy_J"], rel=1e-9)
    assert circle_run.metrics()["energy_J"] == pytest.approx(fine.metrics()["energy_J"], rel=0.02)


# -- the edges: no samples, one sample, a run inside the band from its start -----------------


def _first(res, k):
    """``res`` cut to its first ``k`` samples."""
    cut = {f: getattr(res, f)[:k] for f in ("t", "x", "xdot", "z", "tau", "y", "ydot", "cross_track")}
    cut.update(los_angle=res.los_angle[:k], path_s=res.path_s[:k])
    return Result(**cut, state_names=res.state_names, path_length=res.path_length)


def test_a_run_without_samples_has_no_metrics_but_its_status():
    m = _first(_built(), 0).metrics()
    assert m.pop("status") == "completed"
    assert set(m.values()) == {None}


def test_a_run_of_one_sample():
    m = _first(_built(), 1).metrics()
    assert m["energy_J"] == 0.0
    assert m["cross_track_final_m"] == pytest.approx(0.3)
    assert m["mean_forward_speed_mps"] is None and m["path_fraction_completed"] is None
    assert m["peak_torque_Nm"] == 2.0 and m["phi0_max_abs_rad"] == pytest.approx(0.0, abs=1e-15)
    assert m["first_entry_s"] is None and m["converged_at_s"] is None


def test_inside_the_band_from_the_start_or_after_one_sample():
    res = _built()
    res.cross_track = np.full(len(T), 0.01)
    assert res.metrics()["converged_at_s"] == 0.0 and res.metrics()["first_entry_s"] == 0.0
    res.cross_track[0] = 0.2  # one sample outside: converged (and first in) at the second
    m = res.metrics()
    assert m["converged_at_s"] == DT and m["first_entry_s"] == DT
    res.cross_track[-1] = 0.2  # outside at the end: never converged
    assert res.metrics()["converged_at_s"] is None


def test_the_band_is_open_and_the_convergence_sample_counts():
    res = _built()
    res.cross_track = _cross_track(T)
    res.cross_track[T == 5.0] = 0.05  # on the band's edge: not inside (|e| < 0.05)
    assert res.metrics()["first_entry_s"] == 5.5
    res.cross_track[T == 12.0] = 0.04  # the first sample of the converged stretch
    m = res.metrics()
    assert m["converged_at_s"] == 12.0
    assert m["cross_track_max_after_convergence_m"] == pytest.approx(0.04)
    assert m["cross_track_rms_after_convergence_m"] == pytest.approx(math.sqrt((0.04**2 + 56 * 0.01**2) / 57))


def test_only_the_joints_count_as_joint_angles():
    res = _built()
    res.x[:, :3] = 0.2
    res.x[T == 3.0, 1] = -0.3
    res.x[:, 3] = 3.0  # theta_N, the head angle, is no joint
    res.x[:, 4] = 7.0
    assert res.metrics()["joint_max_abs_rad"] == pytest.approx(0.3)


def test_convergence_of_a_run_without_samples():
    empty = _first(_built(), 0)
    assert empty.converged_at() is None and empty.first_entry() is None
