"""The controller as it runs on a robot: the sampled-data loop, sensors and actuators."""

import math

import numpy as np
import pytest

from snakepath import Scenario, scenarios, simulate
from snakepath.control.sampled import AlphaBeta, Measurement, SampledController
from snakepath.sim.sampled import Actuators, SensorModel, run_sampled


def _paper(t_final=30.0, **controller):
    data = Scenario.paper().with_controller(controller.get("type", "vhc")).to_dict()
    data["controller"].update(controller)
    data["simulation"]["t_final"] = t_final
    return Scenario.from_dict(data)


def test_the_sampled_loop_tends_to_the_continuous_one():
    """Perfect sensors: the deviation from the continuous loop shrinks with the tick period."""
    sc = _paper(20.0)
    plant, ctrl = sc.build_plant(), sc.build_controller()
    x0, xdot0 = sc.initial_state()
    continuous = simulate(sc)
    errors = []
    for rate in (10.0, 20.0, 40.0, 80.0):
        run = run_sampled(plant, ctrl, x0, xdot0, 20.0, rate)
        assert run.status == "completed"
        errors.append(np.abs(run.x - continuous.x).max())
    assert all(b < 0.75 * a for a, b in zip(errors, errors[1:], strict=False)), errors
    assert errors[-1] < 0.02


def test_the_deviation_shrinks_like_the_period_squared():
    """The midpoint is predicted with the controller's model (position AND velocity), so the
    deviation from the continuous loop is second order in the period (with the velocity held at
    its tick value it was first order: 1.75 / 0.83 / 0.40 mm at 100 / 200 / 400 Hz)."""
    sc = _paper(20.0)
    plant, ctrl = sc.build_plant(), sc.build_controller()
    x0, xdot0 = sc.initial_state()
    continuous = simulate(sc)
    errors = [
        np.abs(run_sampled(plant, ctrl, x0, xdot0, 20.0, rate).x - continuous.x).max()
        for rate in (25, 50, 100)
    ]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert (orders > 1.7).all(), (errors, orders)


def _variants():
    robot_loop = scenarios.load("robot_loop").to_dict()
    robot_loop["simulation"]["t_final"] = 10.0
    limited = _paper(8.0, type="classic-los").to_dict()
    limited["control"] = {"rate_hz": 50.0}
    limited["sensors"] = {"encoder_counts": 1024, "encoder_noise_deg": 0.2, "imu_noise_deg": 0.5,
                          "position_noise_m": 0.01, "position_rate_hz": 10.0, "position_latency_s": 0.1,
                          "seed": 3}  # fmt: skip
    limited["actuators"] = {"torque_limit": 0.05, "lag_time": 0.03, "joint_limit": 0.6}
    circle = scenarios.load("circle").with_controller("vhc-robust").to_dict()
    circle["simulation"]["t_final"] = 8.0
    circle["control"] = {"rate_hz": 200.0}
    circle["sensors"] = {"imu_noise_deg": 0.2, "position_noise_m": 0.002, "seed": 5}
    return {"robot_loop": robot_loop, "limits-lag-late": limited, "circle-robust": circle}


@pytest.mark.parametrize("name", ["robot_loop", "limits-lag-late", "circle-robust"])
def test_the_compiled_loop_is_the_python_step(name):
    """The compiled tick loop against SampledController.step tick by tick (noise on: both draw
    the same seeded numbers), with saturation, lag, joint stops, a late slow tracker, a tracked
    path, integral LOS and a disturbance observer among the variants."""
    sc = Scenario.from_dict(_variants()[name])
    fast, ref = simulate(sc, engine="fast"), simulate(sc, engine="reference")
    assert fast.metadata["engine"] == "fast" and ref.metadata["engine"] == "reference"
    assert fast.status == ref.status == "completed"
    for key in ("x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s"):
        np.testing.assert_allclose(getattr(fast, key), getattr(ref, key), rtol=0, atol=1e-10, err_msg=key)
    if name == "limits-lag-late":
        assert np.nanmax(np.abs(fast.tau)) == pytest.approx(0.05)


def test_a_python_controller_runs_the_python_tick_and_says_why():
    from snakepath.control import VHCController

    class Mine(VHCController):
        def evaluate(self, t, x, xdot, z, *, model=None):
            return super().evaluate(t, x, xdot, z, model=model)

    sc = _paper(2.0)
    plant, ctrl = sc.build_plant(), sc.build_controller()
    mine = Mine(**{f.name: getattr(ctrl, f.name) for f in __import__("dataclasses").fields(ctrl)})
    x0, xdot0 = sc.initial_state()
    run = run_sampled(plant, mine, x0, xdot0, 2.0, 50.0)
    assert (
        run.metadata["engine"] == "reference" and "Mine is written in Python" in run.metadata["engine_reason"]
    )
    same = run_sampled(plant, ctrl, x0, xdot0, 2.0, 50.0)
    assert same.metadata["engine"] == "fast"
    np.testing.assert_allclose(run.x, same.x, rtol=0, atol=1e-10)
    with pytest.raises(TypeError, match="engine 'fast' cannot run"):
        run_sampled(plant, mine, x0, xdot0, 2.0, 50.0, engine="fast")


def test_the_scenario_runs_the_sampled_loop_and_records_it():
    data = _paper(5.0).to_dict()
    data["control"] = {"rate_hz": 50.0}
    run = simulate(Scenario.from_dict(data))
    assert run.status == "completed" and run.metadata["loop"] == "sampled" and run.metadata["rate_hz"] == 50.0
    # the torques are held: piecewise constant over each 20 ms tick
    changes = np.flatnonzero(np.any(np.diff(run.tau, axis=0) != 0, axis=1))
    assert len(changes) <= len(run.t) and np.all(np.diff(run.t[changes + 1]) >= 0.02 - 1e-9)


def test_noise_is_seeded_and_reproducible():
    data = scenarios.load("robot_loop").to_dict()
    data["simulation"]["t_final"] = 3.0
    a, b = (simulate(Scenario.from_dict(data)) for _ in range(2))
    np.testing.assert_array_equal(a.x, b.x)
    data["sensors"]["seed"] = 2
    c = simulate(Scenario.from_dict(data))
    assert np.abs(c.x - a.x).max() > 0


def test_torque_limit_is_respected():
    data = scenarios.load("robot_loop").to_dict()
    data["simulation"]["t_final"] = 5.0
    data["actuators"]["torque_limit"] = 0.05
    run = simulate(Scenario.from_dict(data))
    assert np.nanmax(np.abs(run.tau)) <= 0.05 + 1e-12


def test_joint_limits_are_a_stiff_spring_not_clipping():
    """Commanded far past the limit, the joint stops just beyond it (a spring), not at it exactly."""
    sc = _paper(10.0)
    plant = sc.build_plant()
    data = sc.to_dict()
    data["gait"]["amplitude"] = 1.2  # alpha + phi_0 beyond the 1.0 rad limit
    sc = Scenario.from_dict(data)
    ctrl = sc.build_controller()
    x0, xdot0 = sc.initial_state()
    free = run_sampled(plant, ctrl, x0, xdot0, 10.0, 100.0)
    stops = Actuators(joint_limit=1.0, limit_stiffness=200.0, limit_damping=2.0)
    limited = run_sampled(plant, ctrl, x0, xdot0, 10.0, 100.0, actuators=stops)
    q_free = np.abs(free.x[:, :3]).max()
    q_lim = np.abs(limited.x[:, :3]).max()
    assert q_free > 1.15 and 1.0 < q_lim < 1.1


def test_step_interface_on_a_tick_loop():
    """The minimal robot tick of docs/robot-loop.md: measure, step, hold."""
    sc = _paper()
    plant, ctrl = sc.build_plant(), sc.build_controller()
    x, xdot = sc.initial_state()
    n = plant.n_links
    loop = SampledController(ctrl, rate_hz=50.0, estimator=AlphaBeta(joints=20.0, head=20.0, position=5.0))
    loop.reset(0.0, Measurement(0.0, q=x[: n - 1], theta_N=x[n - 1], p=x[n:]))
    for k in range(10):
        t = k * loop.period
        tau = loop.step(t, Measurement(t, q=x[: n - 1], theta_N=x[n - 1], p=x[n:]))
        assert tau.shape == (n - 1,) and np.isfinite(tau).all()
        xddot = plant.forward_dynamics(x, xdot, tau)  # one crude explicit step of the plant
        x, xdot = x + loop.period * xdot, xdot + loop.period * xddot
    assert loop.z.shape == (len(ctrl.state_names),)


def test_alpha_beta_estimates_a_ramp_exactly():
    gains = AlphaBeta.gains(30.0, 0.01)
    assert 0 < gains[1] < gains[0] <= 1
    sc = _paper()
    ctrl = sc.build_controller()
    loop = SampledController(ctrl, 100.0)
    q = lambda t: np.array([0.1, -0.2, 0.3]) * t  # noqa: E731 - constant joint rates
    start = Measurement(0.0, q=q(0.0), theta_N=0.0, p=np.zeros(2))
    loop.reset(0.0, start, xdot0=np.array([0.1, -0.2, 0.3, 0, 0, 0]))
    for k in range(1, 50):
        loop.observe(Measurement(k * 0.01, q=q(k * 0.01), theta_N=0.0, p=np.zeros(2)))
    _, v = loop.estimate(0.49)
    np.testing.assert_allclose(v[:3], [0.1, -0.2, 0.3], atol=1e-9)


@pytest.mark.parametrize("field, value", [("rate_hz", 0.0), ("rate_hz", -5.0), ("rate_hz", math.inf)])
def test_bad_rates_are_refused(field, value):
    from snakepath.scenario import ScenarioError

    data = Scenario.paper().to_dict()
    data["control"] = {field: value}
    with pytest.raises(ScenarioError, match="control.rate_hz"):
        Scenario.from_dict(data)
    with pytest.raises(ValueError):
        SensorModel(encoder_counts=2)


def test_a_change_of_ground_mid_run():
    """[terrain] friction_steps: from t on the plant's friction is scaled; the run restarts its
    integrator exactly there, and before it nothing differs from the unchanged ground."""
    data = Scenario.paper().with_controller("vhc-robust").to_dict()
    data["simulation"]["t_final"] = 40.0
    steady = simulate(Scenario.from_dict(data))
    data["terrain"] = {"friction_steps": [[20.0, 4.0]]}
    stepped = simulate(Scenario.from_dict(data))
    assert stepped.status == "completed"
    before = stepped.t < 20.0
    np.testing.assert_array_equal(stepped.x[before], steady.x[before])
    assert np.abs(stepped.x[~before] - steady.x[~before]).max() > 1e-3
    with pytest.raises(Exception, match="terrain.friction_steps"):
        simulate(Scenario.from_dict(data), engine="reference")
    data["terrain"] = {"friction_steps": [[20.0, 4.0], [10.0, 2.0]]}
    from snakepath.scenario import ScenarioError

    with pytest.raises(ScenarioError, match="times must increase"):
        Scenario.from_dict(data)


@pytest.mark.parametrize("engine", ["fast", "reference"])
def test_a_tick_that_leaves_the_envelope_stops_the_run_at_once(engine):
    """vhc at 1 Hz: the held torque of one tick spins the joints up; the plant's guard (twice the
    envelope) stops the integration inside that tick instead of letting it crawl in ever
    smaller steps, and the run ends left_envelope with the samples computed so far."""
    d = Scenario.paper().to_dict()
    d["control"] = {"rate_hz": 1.0}
    d["simulation"]["t_final"] = 30.0
    r = simulate(Scenario.from_dict(d), engine=engine)
    assert r.status == "left_envelope", r.message
    assert 0 < len(r.t) and r.t[-1] < 10.0
