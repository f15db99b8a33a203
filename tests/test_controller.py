"""The paper's controller, eq. (45)-(62): closed-form error decay, invariance of the
constraint manifold, convergence of the paper scenario."""

import math
import warnings

import numpy as np
import pytest

from helpers import assert_outputs_decay_in_closed_form, second_order_response
from snakepath import (
    CoulombFriction,
    Scenario,
    ScenarioError,
    SnakeRobot,
    ViscousFriction,
    simulate,
    simulate_system,
)
from snakepath.control import ControllerError, LOSGuidance, VHCController
from snakepath.sim import SolverOptions

TIGHT = SolverOptions(rtol=1e-11, atol=1e-12, sample_dt=0.1)


def _paper_parts():
    sc = Scenario.paper()
    plant = sc.build_plant()
    return sc, plant, sc.build_controller(plant)


@pytest.mark.parametrize("head_reference", ["filtered", "exact"])
def test_outputs_follow_the_closed_form_decay(head_reference):
    """(53) and (59): y'' + k_d y' + k_p y = 0 for every joint and for the head."""
    sc, plant, ctrl = _paper_parts()
    ctrl = ctrl.replace(head_reference=head_reference)
    x0, xdot0 = sc.initial_state()
    res = simulate_system(plant, ctrl, x0, xdot0, 10.0, TIGHT)
    assert res.ok, res.message
    assert_outputs_decay_in_closed_form(res, ctrl.gains, tol=1e-6)
    # the initial errors were not small: the test is not trivially satisfied
    assert np.abs(res.y[0]).max() > 0.3


def test_initial_outputs_are_the_canonical_ones():
    sc, plant, ctrl = _paper_parts()
    x0, xdot0 = sc.initial_state()
    z0 = ctrl.initial_state(x0, xdot0)
    np.testing.assert_allclose(z0, [0, 0, 0, -math.atan(1 / 3), 0])
    out = ctrl.evaluate(0.0, x0, xdot0, z0)
    alpha, delta = sc.gait.amplitude, sc.gait.phase_shift
    np.testing.assert_allclose(out.y[:-1], -alpha * np.sin(np.arange(3) * delta), atol=1e-15)
    assert out.y[-1] == pytest.approx(math.atan(1 / 3))
    assert out.cross_track == 1.0 and out.los_angle == pytest.approx(-math.atan(1 / 3))


def test_start_on_the_constraint_manifold_stays_on_it():
    sc, plant, ctrl = _paper_parts()
    n = plant.n_links
    alpha, omega, delta = sc.gait.amplitude, sc.gait.frequency, sc.gait.phase_shift
    x0, xdot0 = sc.initial_state()
    phases = np.arange(n - 1) * delta
    x0[: n - 1] = alpha * np.sin(phases)
    xdot0[: n - 1] = alpha * omega * np.cos(phases)
    x0[n - 1] = -math.atan(x0[n + 1] / sc.controller.look_ahead)
    res = simulate_system(plant, ctrl, x0, xdot0, 10.0, TIGHT)
    assert res.ok
    assert np.abs(res.y).max() <= 1e-8
    assert np.abs(res.ydot).max() <= 1e-7


def test_controller_uses_its_own_model():
    """With a wrong model the decay is no longer exact (the plant is not the model)."""
    sc, plant, _ = _paper_parts()
    wrong = VHCController(model=plant.replace(mass=0.6, friction=ViscousFriction(1.0, 8.0)))
    x0, xdot0 = sc.initial_state()
    res = simulate_system(plant, wrong, x0, xdot0, 10.0, SolverOptions(rtol=1e-10, atol=1e-11))
    g = wrong.gains
    expected = second_order_response(res.y[0, 0], res.ydot[0, 0], g.kp, g.kd, res.t)
    assert np.abs(res.y[:, 0] - expected).max() > 1e-4


def test_coulomb_plant_with_viscous_model_runs_with_bounded_errors():
    """Unmodelled Coulomb friction is a torque disturbance: the paper's low gains leave joint
    errors of several tenths of a radian (docs/controller.md), but the loop stays bounded."""
    sc, plant, ctrl = _paper_parts()
    coulomb_plant = plant.replace(
        friction=ViscousFriction(1.0, 10.0) + CoulombFriction(0.05, 0.2, smoothing=0.01)
    )
    x0, xdot0 = sc.initial_state()
    res = simulate_system(coulomb_plant, ctrl, x0, xdot0, 15.0, SolverOptions())
    assert res.ok
    late = res.t > 10
    assert 0.05 < np.abs(res.y[late, :-1]).max() < 1.0
    assert np.abs(res.y[late, -1]).max() < 0.3


def test_sum_of_beta_vanishing_stops_with_a_named_reason():
    sc, plant, _ = _paper_parts()
    ctrl = VHCController(model=plant, beta_tolerance=10.0)  # |sum beta| ~ 0.5 < 10
    x0, xdot0 = sc.initial_state()
    res = simulate_system(plant, ctrl, x0, xdot0, 5.0)
    assert res.status == "controller_error"
    assert "sum of beta" in res.message
    assert len(res.t) >= 1


def test_divergence_keeps_the_data_computed_before_it():
    class Failing(VHCController):
        def evaluate(self, t, x, xdot, z):
            out = super().evaluate(t, x, xdot, z)
            if t > 2.0:
                out.tau = out.tau * 1e12
            return out

    sc, plant, _ = _paper_parts()
    x0, xdot0 = sc.initial_state()
    res = simulate_system(plant, Failing(model=plant), x0, xdot0, 10.0, SolverOptions(max_state=1e3))
    assert res.status in {"diverged", "solver_failed"}
    assert "t =" in res.message
    assert 1.9 <= res.t[-1] <= 2.2
    assert np.isfinite(res.x).all()


def test_bad_controller_options_are_rejected():
    with pytest.raises(ValueError, match="head_reference"):
        VHCController(model=SnakeRobot.paper(), head_reference="smoothed")
    with pytest.raises(ValueError, match="look_ahead"):
        LOSGuidance(look_ahead=0.0)
    with pytest.raises(TypeError, match="model"):
        VHCController(model="paper")


def test_controller_error_type_is_exported():
    assert issubclass(ControllerError, RuntimeError)


@pytest.fixture(scope="module")
def paper_result():
    return simulate(Scenario.paper())


def test_paper_scenario_converges_to_the_path(paper_result):
    res = paper_result
    assert res.ok
    assert res.t[-1] == pytest.approx(300.0)
    p_y = res.x[:, res.n_links + 1]
    assert abs(p_y[-1]) < 0.1
    late, later = np.abs(p_y[(res.t > 200) & (res.t <= 250)]), np.abs(p_y[res.t > 250])
    assert later.max() < late.max()  # still shrinking
    assert np.abs(res.state("phi_0")).max() < 1.0  # bounded (Fig. 2)
    assert res.x[-1, res.n_links] > 5.0  # it moved forward along the path
    m = res.metrics()
    assert m["joint_error_rms_after_20s_rad"] < 1e-6
    assert m["status"] == "completed"


def test_default_tolerance_is_tight_enough():
    sc = Scenario.paper()
    short = Scenario.from_dict(
        {**sc.to_dict(), "simulation": {**sc.to_dict()["simulation"], "t_final": 40.0}}
    )
    tighter = Scenario.from_dict(
        {**short.to_dict(), "simulation": {**short.to_dict()["simulation"], "rtol": 1e-11, "atol": 1e-12}}
    )
    a, b = simulate(short), simulate(tighter)
    assert np.abs(a.x - b.x).max() < 1e-5


def test_auto_engine_is_the_fast_one_and_agrees_with_the_reference():
    sc = Scenario.from_dict({**Scenario.paper().to_dict(), "simulation": {"t_final": 20.0}})
    fast, ref = simulate(sc), simulate(sc, engine="reference")
    assert fast.metadata["engine"] == "fast" and ref.metadata["engine"] == "reference"
    np.testing.assert_allclose(fast.x, ref.x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.tau, ref.tau, rtol=0, atol=1e-9)
    assert fast.metrics()["status"] == ref.metrics()["status"] == "completed"


def test_engine_falls_back_to_the_reference_where_fast_does_not_apply():
    data = Scenario.paper().to_dict()
    data["simulation"] = {"t_final": 2.0, "method": "RK45"}
    assert simulate(Scenario.from_dict(data)).metadata["engine"] == "reference"
    with pytest.raises(ValueError, match="engine"):
        simulate(Scenario.paper(), engine="gpu")


def test_fast_engine_refuses_what_it_does_not_cover():
    data = Scenario.paper().to_dict()
    data["simulation"] = {"t_final": 1.0, "method": "RK45", "engine": "fast"}
    with pytest.raises(ScenarioError, match="simulation.engine"):
        simulate(Scenario.from_dict(data))


def test_exact_coulomb_plant_warns_that_the_run_may_crawl():
    sc, plant, ctrl = _paper_parts()
    exact = plant.replace(friction=CoulombFriction(0.1, 0.3, smoothing=0.0))
    x0, xdot0 = sc.initial_state()
    # the warning is raised before integrating; as an error it stops the run that would crawl
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(RuntimeWarning, match="smoothing"):
            simulate_system(exact, ctrl, x0, xdot0, 0.05)
