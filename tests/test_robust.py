"""vhc-robust: the head-swing VHC with a disturbance observer and a speed hold (docs/robust.md)."""

from dataclasses import replace

import numpy as np
import pytest

from helpers import assert_outputs_decay_in_closed_form
from snakepath import Scenario, simulate
from snakepath.control import HeadSwingVHC, RobustVHC
from snakepath.sim import SolverOptions, simulate_system

TIGHT = SolverOptions(rtol=1e-10, atol=1e-12, sample_dt=0.05)


def _ground(controller, ct=1.0, cn=1.0, t_final=300.0):
    """The paper scenario; the plant's c_t, c_n scaled, the controller's model at the paper's."""
    data = Scenario.paper().to_dict()
    data["controller"] = {"type": controller, "model": {"friction": {"viscous": {"ct": 1.0, "cn": 10.0}}}}
    data["robot"]["friction"] = {"viscous": {"ct": 1.0 * ct, "cn": 10.0 * cn}}
    data["simulation"]["t_final"] = t_final
    return Scenario.from_dict(data)


def test_on_its_own_ground_the_outputs_decay_in_closed_form():
    """d = 0, so the observer estimates nothing and (53), (59) hold exactly."""
    sc = _ground("vhc-robust")
    plant = sc.build_plant()
    ctrl = sc.build_controller(plant)
    assert isinstance(ctrl, RobustVHC) and ctrl.state_names[-4:] == ("dob_1", "dob_2", "dob_3", "dob_head")
    x0, xdot0 = sc.initial_state()
    res = simulate_system(plant, ctrl, x0, xdot0, 10.0, TIGHT)
    assert res.ok, res.message
    assert_outputs_decay_in_closed_form(res, ctrl.gains, tol=1e-6)


def _ground_with(controller, ct=1.0, cn=1.0, t_final=300.0, coulomb=None, **fields):
    data = _ground(controller, ct, cn, t_final).to_dict()
    data["controller"].update(fields)
    if coulomb is not None:
        data["robot"]["friction"]["coulomb"] = {"mu_t": coulomb[0], "mu_n": coulomb[1], "smoothing": 0.01}
    return Scenario.from_dict(data)


def test_without_the_speed_hold_the_nominal_run_is_the_head_swing_vhc():
    """The observer alone changes nothing on the model's ground (d = 0)."""
    robust = simulate(_ground_with("vhc-robust", frequency_range=[1.0, 1.0]))
    headswing = simulate(_ground("vhc-headswing"))
    assert "omega" not in robust.state_names
    n = robust.x.shape[1]
    assert np.abs(robust.x - headswing.x[:, :n]).max() < 1e-8
    assert robust.metrics()["converged_at_s"] == pytest.approx(headswing.metrics()["converged_at_s"])


def test_nominal_ground_the_speed_hold_keeps_the_gait_and_converges_as_early():
    sc = _ground("vhc-robust")
    ctrl = sc.build_controller()
    omega = ctrl.gait.frequency
    loop = ctrl.speed_loop_used()
    assert loop.reference(0.0) == ctrl.swing.speed and loop.speed_per_omega == ctrl.swing.speed / omega
    assert (loop.omega_min, loop.omega_max) == pytest.approx((0.2 * omega, 6 * omega))
    robust, headswing = simulate(sc), simulate(_ground("vhc-headswing"))
    assert robust.converged_at() <= 1.1 * headswing.converged_at()
    late = robust.t > 150.0
    assert robust.state("omega")[late] == pytest.approx(omega, rel=0.05)  # the gait's own frequency
    assert robust.metrics()["mean_forward_speed_mps"] == pytest.approx(ctrl.swing.speed, rel=0.1)


@pytest.mark.parametrize(
    "ct, cn, faster",
    [
        (3.0, 1.0, True),
        (2.0, 0.5, True),
        (3.0, 0.5, True),
        (1.0, 0.3, True),
        (2.0, 0.3, True),
        (0.3, 3.0, False),
    ],
)
def test_low_anisotropy_ground_the_speed_hold_raises_the_frequency_and_converges(ct, cn, faster):
    """c_n / c_t of 1.5-3.3 instead of 10: the gait at its own frequency moves at 0.3-1.7 cm/s and
    does not reach the band in 300 s; holding the speed converges. On ground with more thrust
    (anisotropy 100) the frequency goes down instead."""
    sc = _ground("vhc-robust", ct, cn)
    omega = sc.build_controller().gait.frequency
    res = simulate(sc)
    assert res.ok, res.message
    assert np.abs(res.x[:, :3]).max() < 1.5
    assert res.converged_at() is not None and res.converged_at() < 250
    assert res.metrics()["cross_track_rms_after_convergence_m"] < 0.05
    final = res.state("omega")[-1]
    assert 0.2 * omega - 1e-9 <= final <= 6 * omega + 1e-9
    assert (final > 1.5 * omega) if faster else (final < omega)
    if faster:  # without the speed hold it is short of the band at 300 s
        still = simulate(_ground_with("vhc-robust", ct, cn, frequency_range=[1.0, 1.0]))
        assert still.converged_at() is None and abs(still.cross_track[-1]) > 0.1


def test_unmodelled_coulomb_friction_converges():
    res = simulate(_ground_with("vhc-robust", coulomb=(0.05, 0.15)))
    assert res.ok, res.message
    assert np.abs(res.x[:, :3]).max() < 1.5
    assert res.converged_at() is not None and res.converged_at() < 200
    assert res.metrics()["cross_track_rms_after_convergence_m"] < 0.05


@pytest.mark.parametrize("controller", ["vhc-robust", "vhc", "open-loop"])
def test_on_isotropic_ground_no_controller_moves_the_centre_of_mass(controller):
    """c_t = c_n = c: the friction forces sum to -c N p', so N m p'' = -c N p' whatever the joint
    torques (they are internal): the CM starts at rest and stays where it is."""
    sc = _ground(controller, ct=3.0, cn=0.3, t_final=60.0)  # c_t = c_n = 3
    res = simulate(sc)
    if controller == "vhc-robust":  # it runs to the end without moving the CM: named as such
        assert res.status == "stalled" and "mean speed" in res.message, res.message
    else:  # these over-cancel the friction and spin the joints up within a second: still no CM motion
        assert res.status == "left_envelope" and len(res.t) > 10
    n = res.n_links
    assert np.ptp(res.x[:, 0]) > 0.5  # the joints do move
    assert np.abs(res.x[:, n : n + 2] - res.x[0, n : n + 2]).max() < 1e-7
    assert np.abs(res.xdot[:, n : n + 2]).max() < 1e-7


def test_frequency_range_is_validated_and_a_given_speed_loop_wins():
    from snakepath.control import SpeedRegulator
    from snakepath.scenario import ScenarioError

    ctrl = _ground("vhc-robust").build_controller()
    for bad in ((2.0, 3.0), (0.5, 0.9), (0.0, 2.0), (1.0,), "fast"):
        with pytest.raises(ValueError, match="frequency_range"):
            ctrl.replace(frequency_range=bad)
    assert ctrl.replace(frequency_range=None).speed_loop_used() is None
    still = ctrl.replace(
        swing=replace(ctrl.swing, speed=0.0, design=None), reference_design="paper", frequency_range=None
    )  # a given swing without its speed: fine without the hold, refused with it
    assert still.speed_loop_used() is None and np.isfinite(still.packed).all()
    with pytest.raises(ValueError, match="swing's speed U > 0"):
        still.replace(frequency_range=(0.2, 6.0))
    mine = SpeedRegulator(v_ref=0.03)
    assert ctrl.replace(speed=mine).speed_loop_used() is mine
    with pytest.raises(ScenarioError, match=r"controller.frequency_range: needs 0 < low <= 1 <= high"):
        _ground_with("vhc-robust", frequency_range=[1.5, 3.0])
    backwards = _ground("vhc-robust").to_dict()
    backwards["gait"]["frequency"] *= -1
    with pytest.raises(ScenarioError, match=r"gait.frequency: must be > 0 for the speed hold"):
        Scenario.from_dict(backwards)
    backwards["controller"]["frequency_range"] = [1.0, 1.0]
    assert Scenario.from_dict(backwards).build_controller().speed_loop_used() is None


def test_disturbance_bandwidth_is_validated_and_replace_keeps_the_design():
    sc = _ground("vhc-robust")
    ctrl = sc.build_controller()
    with pytest.raises(ValueError, match="disturbance_bandwidth"):
        ctrl.replace(disturbance_bandwidth=0.0)
    faster = ctrl.replace(disturbance_bandwidth=30.0)
    assert faster.swing == ctrl.swing and isinstance(faster, HeadSwingVHC)
    assert faster.packed[30] == 30.0


def test_friction_four_times_at_150_s_never_takes_it_out_of_the_band():
    data = _ground("vhc-robust").to_dict()
    data["terrain"] = {"friction_steps": [[150.0, 4.0]]}
    res = simulate(Scenario.from_dict(data))
    assert res.ok, res.message
    after = res.t >= 150.0
    assert res.converged_at() < 150.0
    assert np.abs(res.cross_track[after]).max() < 0.05


def test_the_speed_hold_runs_through_the_sampled_loop():
    """Perfect sensors at 400 Hz on low-thrust ground: the same frequency rise as the continuous loop."""
    from snakepath.sim.sampled import run_sampled

    sc = _ground("vhc-robust", 2.0, 0.3, t_final=30.0)
    plant, ctrl = sc.build_plant(), sc.build_controller()
    x0, xdot0 = sc.initial_state()
    continuous = simulate(sc)
    sampled = run_sampled(plant, ctrl, x0, xdot0, 30.0, 400.0)
    assert sampled.status == "completed", sampled.message
    omega = ctrl.gait.frequency
    assert continuous.state("omega")[-1] > 3 * omega
    # the controller's model is not this ground, so its midpoint prediction is off by O(T): the
    # deviation is first order here (4 % at 100 Hz, 1 % at 400 Hz), second order on nominal ground
    assert sampled.state("omega")[-1] == pytest.approx(continuous.state("omega")[-1], rel=0.03)
    # the gait phase integrates omega, so the joints drift apart in phase; the CM does not
    assert np.abs(sampled.x[:, 4:6] - continuous.x[:, 4:6]).max() < 0.01
    assert np.abs(sampled.x[:, :3]).max() == pytest.approx(np.abs(continuous.x[:, :3]).max(), abs=0.02)
