"""The commanded joint shape is kept inside the joint limits (control/kernels.py: offset_barrier,
offset_saturation) and the paper's runs are untouched by it."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from snakepath import Scenario, simulate
from snakepath.control import VHCController
from snakepath.control import kernels as K
from snakepath.sim import SolverOptions, run_closed_loop


def _packed(q_max, alpha=0.5):
    C = np.zeros(K.HEADER)
    C[K.SHAPE_LIMIT], C[K.ALPHA] = q_max, alpha
    return C


@pytest.mark.parametrize("start", [(0.0, 0.0), (0.8, 0.5), (-1.0, -0.3), (1.1, 0.2)])
def test_barrier_keeps_the_offset_inside_even_when_pushed_out(start):
    """phi_0'' = +-1e3 (the compensator pushing out) clipped by the barrier: phi_0 approaches the
    bound b = q_max - |alpha| and never crosses it (h = b - phi_0 obeys h'' + 2 lam h' + lam^2 h >= 0)."""
    C = _packed(1.7, alpha=-0.5)
    b = 1.2
    barrier = K.offset_barrier.py_func
    for push in (1e3, -1e3):

        def rhs(t, y, push=push):
            return [y[1], barrier(C, y[0], y[1], push)[0]]

        sol = solve_ivp(rhs, (0, 20), list(start), rtol=1e-10, atol=1e-12, max_step=0.01)
        phi = sol.y[0]
        assert np.all(np.abs(phi) <= b + 1e-8)
        assert abs(phi[-1]) > 0.999 * b  # it does reach the bound: the clip is not over-conservative
        assert math.copysign(1, phi[-1]) == math.copysign(1, push)


def test_barrier_passes_an_inner_command_and_no_limit_unchanged():
    C = _packed(1.7)
    assert K.offset_barrier.py_func(C, 0.1, 0.0, 0.3) == (0.3, False)
    assert K.offset_barrier.py_func(_packed(0.0), 5.0, 5.0, 1e9) == (1e9, False)
    lam = K.SHAPE_RATE
    clipped, acted = K.offset_barrier.py_func(C, 1.1, 0.5, 100.0)
    assert acted and clipped == pytest.approx(lam**2 * (1.2 - 1.1) - 2 * lam * 0.5)


def test_offset_saturation_is_identity_inside_and_twice_differentiable():
    C = _packed(1.5, alpha=0.5)  # b = 1, identity up to 0.8
    sat = K.offset_saturation.py_func
    for u in (-0.8, -0.3, 0.0, 0.5, 0.8):
        assert sat(C, u) == (u, 1.0, 0.0)
    for u in np.linspace(-6, 6, 241):
        s, ds, dds = sat(C, u)
        assert abs(s) <= 1.0  # = b only where tanh rounds to 1
        h = 1e-5
        assert (sat(C, u + h)[0] - sat(C, u - h)[0]) / (2 * h) == pytest.approx(ds, abs=1e-7)
        assert (sat(C, u + h)[1] - sat(C, u - h)[1]) / (2 * h) == pytest.approx(dds, abs=1e-3)
    for side in (0.8, -0.8):  # sigma' and sigma'' continuous at the junction
        lo, hi = sat(C, side - 1e-9), sat(C, side + 1e-9)
        assert lo[1] == pytest.approx(hi[1], abs=1e-8) and lo[2] == pytest.approx(hi[2], abs=1e-6)
    assert sat(_packed(0.0), 7.0) == (7.0, 1.0, 0.0)


def _facing_away(kind, theta=math.pi / 2, t_final=30.0, **controller):
    d = Scenario.paper().with_controller(kind).to_dict()
    d["controller"].update(**controller)
    d["initial"]["theta_N"] = theta
    d["simulation"]["t_final"] = t_final
    return Scenario.from_dict(d)


def test_vhc_facing_away_without_the_limit_folds_its_joints_and_with_it_does_not():
    """The paper's VHC started at right angles to the path: its compensator alone drives phi_0
    past pi within ~1 s; with the scenario's default bound (0.9 pi) the joints stay inside."""
    sc = _facing_away("vhc")
    plant = sc.build_plant()
    unbounded = dataclasses.replace(sc.build_controller(plant), shape_limit=None)
    x0, xdot0 = sc.initial_state()
    free = run_closed_loop(plant, unbounded, x0, xdot0, 30.0, SolverOptions())
    assert free.status == "left_envelope"
    bounded = simulate(sc)
    assert bounded.status == "completed"
    q_max = sc.shape_limit()
    assert q_max == pytest.approx(0.9 * math.pi)
    n = bounded.n_links
    assert np.abs(bounded.state("phi_0")).max() <= q_max - sc.gait.amplitude + 1e-6
    assert np.abs(bounded.x[:, : n - 1]).max() < q_max + 0.05  # tracking error on top of the bound


@pytest.mark.parametrize("kind", ["classic-los", "vhc-headswing"])
def test_a_tight_limit_holds_for_every_controller(kind):
    sc = _facing_away(kind, theta=math.pi, t_final=40.0, shape_limit=1.0)
    r = simulate(sc)
    assert r.status == "completed"
    assert np.abs(r.x[:, : r.n_links - 1]).max() < 1.0 + 0.05  # joint tracking error on top of the bound


def test_a_limit_that_leaves_no_room_for_the_gait_is_refused():
    sc = Scenario.paper()
    with pytest.raises(ValueError, match="shape_limit must be in"):
        VHCController(sc.build_plant(), sc.gait.build(), shape_limit=0.4)
    d = sc.to_dict()
    d["actuators"] = {"joint_limit": 0.5}
    with pytest.raises(ValueError, match="leaves no room for the gait amplitude"):
        Scenario.from_dict(d)


@pytest.mark.parametrize("name", ["paper", "circle", "waypoints", "speed_step", "robot_loop"])
def test_no_joint_passes_the_bound_in_any_shipped_scenario(name):
    """Every shipped scenario, every steering controller, started turned a quarter and a half
    turn from its own start: no joint angle reaches the bound on the commanded shape."""
    from snakepath import scenarios

    base = scenarios.load(name)
    for kind in ("vhc", "vhc-headswing", "vhc-robust", "classic-los"):
        for turn in (math.pi / 2, math.pi):
            d = base.with_controller(kind).to_dict()
            d["initial"]["theta_N"] = base.initial.theta_N + turn
            d["simulation"]["t_final"] = 20.0
            sc = Scenario.from_dict(d)
            r = simulate(sc)
            assert r.status == "completed", (kind, turn, r.message)
            assert np.abs(r.x[:, : r.n_links - 1]).max() < sc.shape_limit() + 0.05, (kind, turn)


def test_touching_the_joint_stop_is_reported_in_the_metrics():
    """Sampled loop with a 0.7 rad joint stop: a controller allowed a 1.3 rad shape presses the
    stop (time reported, the stop's spring holds the joint near 0.7 rad); the default bound
    (0.9 x 0.7 rad) keeps it off the stop."""
    d = _facing_away("vhc-headswing", theta=math.pi, t_final=30.0).to_dict()
    d["control"] = {"rate_hz": 100.0}
    d["sensors"] = {"perfect": True}
    d["actuators"] = {"joint_limit": 0.7}
    d["controller"]["shape_limit"] = 1.3
    pressed = simulate(Scenario.from_dict(d)).metrics()
    assert pressed["joint_limit_time_s"] > 0.5
    assert 0.7 < pressed["joint_max_abs_rad"] < 0.85
    d["controller"]["shape_limit"] = None
    kept = simulate(Scenario.from_dict(d)).metrics()
    assert kept["joint_limit_time_s"] == 0.0
    assert kept["joint_max_abs_rad"] < 0.7
    assert simulate(_facing_away("vhc", t_final=5.0)).metrics()["joint_limit_time_s"] is None
