"""The compiled fast path (snakepath.fast) against the readable reference model and SciPy."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from conftest import random_robot, random_state
from snakepath import CoulombFriction, FrictionModel, NoFriction, SnakeRobot, ViscousFriction, scenarios
from snakepath.control import (
    HeadSwing,
    HeadSwingVHC,
    LOSGuidance,
    ReferenceFilter,
    Serpenoid,
    VHCController,
    VHCGains,
)
from snakepath.control.integral_los import IntegralLOSGuidance
from snakepath.control.speed import SpeedRegulator
from snakepath.fast import FastModel, pack_robot, supports
from snakepath.fast.closed_loop import (
    FastClosedLoop,
    closed_loop_rhs,
    pack_controller,
    pack_gains,
    supports_controller,
)
from snakepath.fast.integrator import integrate_closed_loop, run_closed_loop, sample_grid, simulate_system
from snakepath.paths import CubicSplinePath, Polyline, StraightLine
from snakepath.paths.circle import Circle
from snakepath.runner import simulate
from snakepath.scenario import Scenario
from snakepath.sim import SolverOptions
from snakepath.sim import closed_loop_rhs as reference_rhs
from snakepath.sim import simulate_system as reference_simulate_system

FRICTIONS = {
    "none": NoFriction(),
    "viscous": ViscousFriction(ct=1.3, cn=8.0),
    "coulomb": CoulombFriction(mu_t=0.2, mu_n=0.7),
    "coulomb-smooth": CoulombFriction(mu_t=0.3, mu_n=0.5, smoothing=0.05, g=9.7),
    "sum": ViscousFriction(0.5, 4.0) + CoulombFriction(0.1, 0.4, 0.02) + CoulombFriction(0.2, 0.3)
    + ViscousFriction(0.2, 1.0),
}
SIZES = [2, 3, 4, 5, 8, 13, 20]


def close(actual, expected, rtol=1e-10):
    """Normwise relative agreement: ``max|a - e| <= rtol max|e|``."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    assert actual.shape == expected.shape
    scale = max(np.max(np.abs(expected)), 1e-300)
    err = np.max(np.abs(actual - expected)) / scale
    assert err <= rtol, f"relative error {err:.3e} > {rtol:.1e}"


class Sticky(FrictionModel):
    def link_forces(self, v_tangential, v_normal, link_mass):
        return 2.0 * v_tangential, 3.0 * v_normal


def test_kernels_are_cached_on_disk():
    from snakepath.fast import closed_loop, integrator, plant

    kernels = [
        plant.mass_matrix_kernel, plant.bias_kernel, plant.forward_dynamics_kernel,
        plant.partial_linearization_kernel, plant.linearizing_torque_kernel, closed_loop.closed_loop_rhs,
        closed_loop.outputs_kernel, integrator._dop853_closed_loop,
    ]  # fmt: skip
    for kernel in kernels:
        assert type(kernel._cache).__name__ == "FunctionCache", kernel


def paper_start(plant, controller):
    x0 = plant.straight_state(0.0, (0.0, 1.0))
    xdot0 = np.zeros(plant.n_coordinates)
    return np.concatenate([x0, xdot0, controller.initial_state(x0, xdot0)])


# -- support and packing ---------------------------------------------------------------------
def test_supports_builtin_friction_only():
    for friction in FRICTIONS.values():
        assert supports(SnakeRobot(4, 0.5, 0.15, 0.0016, friction))
    custom = SnakeRobot(4, 0.5, 0.15, 0.0016, Sticky())
    assert not supports(custom)
    assert not supports(SnakeRobot(4, 0.5, 0.15, 0.0016, ViscousFriction(1, 2) + Sticky()))
    with pytest.raises(TypeError, match="cannot be compiled"):
        pack_robot(custom)


def test_friction_sum_packs_one_viscous_and_each_coulomb():
    p = pack_robot(SnakeRobot(3, 1.0, 0.1, 0.01, FRICTIONS["sum"]))
    np.testing.assert_allclose(p[:6], [1.0, 0.1, 0.01, 0.7, 5.0, 2.0])
    np.testing.assert_allclose(p[6:], [0.1, 0.4, 0.02, 9.81, 0.2, 0.3, 0.0, 9.81])


def test_supports_controller():
    plant = SnakeRobot.paper()
    assert supports_controller(VHCController(plant))
    assert not supports_controller(VHCController(plant.replace(friction=Sticky())))

    class Swing(VHCController):
        def head_swing(self, eta):
            return 0.1 * math.sin(eta), 0.1 * math.cos(eta), -0.1 * math.sin(eta)

    assert not supports_controller(Swing(plant))
    assert not supports_controller(VHCController(plant, speed=SpeedRegulator()))
    # integral LOS and closed circles are compiled; arcs, other paths, subclasses and the speed
    # loop fall back to the reference engine
    assert supports_controller(VHCController(plant, guidance=IntegralLOSGuidance()))
    circle = Circle(radius=5.0)
    assert supports_controller(VHCController(plant, guidance=LOSGuidance(3.0, circle)))
    assert supports_controller(VHCController(plant, guidance=IntegralLOSGuidance(3.0, circle, 0.1, 0.4)))
    assert supports_controller(VHCController(plant, guidance=LOSGuidance(3.0, Circle(clockwise=True))))
    circle_speed = VHCController(plant, guidance=LOSGuidance(3.0, circle), speed=SpeedRegulator())
    assert not supports_controller(circle_speed)
    integral_speed = VHCController(plant, guidance=IntegralLOSGuidance(3.0, circle), speed=SpeedRegulator())
    assert not supports_controller(integral_speed)
    assert not supports_controller(VHCController(plant, guidance=LOSGuidance(3.0, Circle(sweep=2.0))))
    waypoints = Polyline([(0, 0), (5, 0), (5, 5)])
    spline = CubicSplinePath([(0, 0), (3, 1), (6, 0), (9, 2)])
    for path in (waypoints, spline, Polyline([(0, 0), (5, 0), (5, 5)], closed=True)):
        assert not supports_controller(VHCController(plant, guidance=LOSGuidance(3.0, path)))
        assert not supports_controller(VHCController(plant, guidance=IntegralLOSGuidance(3.0, path)))

    class MyCircle(Circle):
        pass

    class MyIntegral(IntegralLOSGuidance):
        pass

    assert not supports_controller(VHCController(plant, guidance=LOSGuidance(3.0, MyCircle())))
    assert not supports_controller(VHCController(plant, guidance=MyIntegral(3.0, circle)))
    with pytest.raises(TypeError, match="cannot be compiled"):
        pack_controller(VHCController(plant, guidance=LOSGuidance(3.0, waypoints)))


def random_swing(rng, harmonics):
    return HeadSwing(
        cosines=tuple(rng.normal(scale=0.3, size=harmonics)),
        sines=tuple(rng.normal(scale=0.3, size=harmonics)),
        offset=float(rng.normal(scale=0.1)),
        speed=float(rng.uniform(0.02, 0.2)),
    )


def test_supports_head_swing_controller(rng):
    plant = SnakeRobot.paper()
    swing = random_swing(rng, 3)
    controller = HeadSwingVHC(plant, swing=swing)
    assert supports_controller(controller)
    cp = pack_controller(controller)
    np.testing.assert_array_equal(cp[16:], [3, swing.offset, *swing.cosines, *swing.sines])
    assert not supports_controller(HeadSwingVHC(plant, swing=swing, speed=SpeedRegulator()))
    assert supports_controller(HeadSwingVHC(plant, swing=swing, guidance=IntegralLOSGuidance()))
    assert not supports_controller(HeadSwingVHC(plant, swing=random_swing(rng, 21)))  # > MAX_HARMONICS

    class Doubled(HeadSwing):  # a swing whose call is not its series
        def __call__(self, eta):
            return tuple(2 * v for v in super().__call__(eta))

    assert not supports_controller(HeadSwingVHC(plant, swing=Doubled(swing.cosines, swing.sines, speed=0.1)))

    class Sub(HeadSwingVHC):
        pass

    assert not supports_controller(Sub(plant, swing=swing))
    # The paper's controller packs an empty swing, and its RHS is bit-identical with or
    # without the tail (the swing arithmetic is skipped).
    plain = VHCController(plant)
    cp = pack_controller(plain)
    np.testing.assert_array_equal(cp[16:], [0.0, 0.0])
    np.testing.assert_array_equal(cp, pack_gains())
    s = paper_start(plant, plain) + rng.normal(scale=0.3, size=17)
    pp = pc = pack_robot(plant)
    W = FastClosedLoop(plant, plain).work
    out_full, out_short = np.empty(17), np.empty(17)
    assert closed_loop_rhs(0.4, s, pp, pc, cp, W, out_full) == 0
    assert closed_loop_rhs(0.4, s, pp, pc, cp[:16].copy(), W, out_short) == 0
    np.testing.assert_array_equal(out_full, out_short)


# -- model kernels -----------------------------------------------------------------------------
@pytest.mark.parametrize("friction", list(FRICTIONS), ids=list(FRICTIONS))
def test_model_equals_reference(rng, friction):
    for n in SIZES:
        for _ in range(3):
            robot = random_robot(rng, n, FRICTIONS[friction])
            fast = FastModel(robot)
            x, xdot = random_state(rng, robot)
            tau = rng.normal(size=n - 1)
            vartheta = rng.normal(size=n - 1)
            close(fast.mass_matrix(x), robot.mass_matrix(x))
            close(fast.bias_forces(x, xdot), robot.bias_forces(x, xdot))
            close(fast.forward_dynamics(x, xdot, tau), robot.forward_dynamics(x, xdot, tau))
            pl, ref = fast.partial_linearization(x, xdot), robot.partial_linearization(x, xdot)
            close([pl.f_theta, pl.f_x, pl.f_y], [ref.f_theta, ref.f_x, ref.f_y])
            close(pl.beta, ref.beta)
            close(fast.linearizing_torque(x, xdot, vartheta), robot.linearizing_torque(x, xdot, vartheta))


def test_forward_dynamics_inverts_inverse_dynamics(rng):
    robot = random_robot(rng, 50, FRICTIONS["sum"])
    x, xdot = random_state(rng, robot)
    tau = rng.normal(size=49)
    xddot = FastModel(robot).forward_dynamics(x, xdot, tau)
    q = robot.inverse_dynamics(x, xdot, xddot)
    close(q, np.concatenate([tau, np.zeros(3)]), rtol=1e-9)


def test_model_rejects_bad_shapes():
    fast = FastModel(SnakeRobot.paper())
    with pytest.raises(ValueError):
        fast.forward_dynamics(np.zeros(6), np.zeros(6), np.zeros(4))
    with pytest.raises(ValueError):
        fast.mass_matrix(np.zeros(5))


def _random_line_controller(rng, cls, n, friction, head, swing=None, **options):
    """A random plant and a ``cls`` controller on a random straight line, with its own, different
    model (viscous) and random gait, gains, look-ahead and filter; ``swing`` draws the head swing."""
    plant = random_robot(rng, n, friction)
    model = random_robot(rng, n, FRICTIONS["viscous"])
    path = StraightLine((rng.normal(), rng.normal()), rng.uniform(-3, 3))
    gait = Serpenoid(rng.uniform(0.1, 1), rng.uniform(0.2, 3), rng.uniform(0, 2))
    gains = VHCGains(*rng.uniform(0.5, 8, 4))
    guidance = LOSGuidance(rng.uniform(0.5, 5), path)
    reference_filter = ReferenceFilter(rng.uniform(0.2, 2), rng.uniform(0.3, 1.2))
    if swing is not None:
        options["swing"] = swing()
    return plant, cls(model, gait, gains, guidance, reference_filter, head_reference=head, **options)


# -- fused closed-loop RHS -------------------------------------------------------------------
@pytest.mark.parametrize("head", ["filtered", "exact"])
def test_closed_loop_rhs_equals_reference_controller(rng, head):
    for n in SIZES:
        for friction in FRICTIONS.values():
            plant, controller = _random_line_controller(rng, VHCController, n, friction, head)
            fast = FastClosedLoop(plant, controller)
            ref = reference_rhs(plant, controller)
            x, xdot = random_state(rng, plant)
            s = np.concatenate([x, xdot, rng.normal(size=5)])
            close(fast.rhs(0.7, s), ref(0.7, s))


@pytest.mark.parametrize("head", ["filtered", "exact"])
@pytest.mark.parametrize("design", ["triple-pole", "paper"])
def test_closed_loop_rhs_equals_reference_head_swing(rng, head, design):
    for n in SIZES:
        for friction in FRICTIONS.values():
            plant, controller = _random_line_controller(
                rng, HeadSwingVHC, n, friction, head,
                swing=lambda: random_swing(rng, int(rng.integers(1, 9))), reference_design=design,
            )  # fmt: skip
            fast = FastClosedLoop(plant, controller)
            ref = reference_rhs(plant, controller)
            x, xdot = random_state(rng, plant)
            z = rng.normal(size=5)
            z[2] *= 30  # the gait phase grows with time
            s = np.concatenate([x, xdot, z])
            close(fast.rhs(0.7, s), ref(0.7, s))


@pytest.mark.parametrize("head", ["filtered", "exact"])
@pytest.mark.parametrize("path_kind", ["line", "ccw", "cw"])
@pytest.mark.parametrize("guide", ["los", "integral"])
def test_closed_loop_rhs_equals_reference_circle_and_integral_los(rng, head, path_kind, guide):
    """Circles (both directions, several radii, the tracked s_hat many laps on) and integral LOS
    (with curvature lead) against the reference controller at random states."""
    if path_kind == "line" and guide == "los":
        pytest.skip("covered by test_closed_loop_rhs_equals_reference_controller")
    for n in (2, 3, 5, 13):
        for friction in ("none", "coulomb-smooth", "sum"):
            for radius in (0.7, 2.0, 15.0):
                plant = random_robot(rng, n, FRICTIONS[friction])
                model = random_robot(rng, n, FRICTIONS["viscous"])
                if path_kind == "line":
                    path = StraightLine((rng.normal(), rng.normal()), rng.uniform(-3, 3))
                else:
                    path = Circle(rng.normal(size=2), radius, path_kind == "cw", rng.uniform(-7, 7))
                look_ahead = rng.uniform(0.5, 5)
                if guide == "los":
                    guidance = LOSGuidance(look_ahead, path)
                else:
                    guidance = IntegralLOSGuidance(look_ahead, path, rng.uniform(0, 0.5), rng.uniform(0, 1))
                cls = HeadSwingVHC if radius == 2.0 else VHCController
                extra = {"swing": random_swing(rng, 2)} if cls is HeadSwingVHC else {}
                controller = cls(
                    model,
                    Serpenoid(rng.uniform(0.1, 1), rng.uniform(0.2, 3), rng.uniform(0, 2)),
                    VHCGains(*rng.uniform(0.5, 8, 4)),
                    guidance,
                    ReferenceFilter(rng.uniform(0.2, 2), rng.uniform(0.3, 1.2)),
                    head_reference=head,
                    path_tracking_gain=rng.uniform(0.1, 3),
                    **extra,
                )
                assert supports_controller(controller)
                fast = FastClosedLoop(plant, controller)
                ref = reference_rhs(plant, controller)
                x, xdot = random_state(rng, plant)
                x[n:] = rng.normal(scale=radius, size=2) + (path.center if path_kind != "line" else 0.0)
                z = rng.normal(size=len(controller.state_names))
                z[2] *= 30
                if path_kind != "line":  # s_hat near the projection, a few laps on (or back)
                    proj = path.project(x[n:])
                    laps = 2 * math.pi * radius * rng.integers(-3, 4)
                    z[5] = proj.s + laps + rng.normal(scale=0.2 * radius)
                s = np.concatenate([x, xdot, z])
                assert fast.n_states == len(s)
                close(fast.rhs(0.7, s), ref(0.7, s))


def test_closed_loop_rhs_flags():
    plant = SnakeRobot.paper()
    s = paper_start(plant, VHCController(plant))
    fast = FastClosedLoop(plant, VHCController(plant, beta_tolerance=1e9))
    out = np.empty(17)
    assert fast.rhs_into(0.0, s, out) == 3 and np.isnan(out).all()
    fast = FastClosedLoop(plant, VHCController(plant), max_state=0.5)
    assert fast.rhs_into(0.0, s, out) == 2
    s[3] = np.nan
    assert fast.rhs_into(0.0, s, out) == 1


# -- integrator ----------------------------------------------------------------------------------
def paper_loop(head="filtered"):
    plant = SnakeRobot.paper()
    controller = VHCController(plant, head_reference=head)
    return plant, controller, FastClosedLoop(plant, controller), paper_start(plant, controller)


def test_integrator_equals_scipy_dop853():
    for head in ("filtered", "exact"):
        _, _, loop, s0 = paper_loop(head)
        info = {}
        t, S, status, message = integrate_closed_loop(
            loop.pp, loop.pc, loop.cp, s0, 5.0, 0.05, 1e-8, 1e-9, info=info
        )
        grid = sample_grid(5.0, 0.05)
        sol = solve_ivp(loop.rhs, (0, 5.0), s0, method="DOP853", rtol=1e-8, atol=1e-9, t_eval=grid)
        assert status == "completed" and message == "reached t_final"
        assert info["nfev"] == sol.nfev
        np.testing.assert_array_equal(t, sol.t)
        np.testing.assert_allclose(S, sol.y.T, rtol=0, atol=1e-11)


def test_integrator_equals_scipy_dop853_head_swing(rng):
    """Also guards the on-disk cache: the integrator inlines the RHS of another file."""
    plant = SnakeRobot.paper()
    controller = HeadSwingVHC(plant, swing=random_swing(rng, 4))
    loop = FastClosedLoop(plant, controller)
    s0 = paper_start(plant, controller)
    info = {}
    t, S, status, _ = integrate_closed_loop(loop.pp, loop.pc, loop.cp, s0, 4.0, 0.05, 1e-8, 1e-9, info=info)
    sol = solve_ivp(loop.rhs, (0, 4.0), s0, method="DOP853", rtol=1e-8, atol=1e-9, t_eval=t)
    assert status == "completed" and info["nfev"] == sol.nfev
    np.testing.assert_allclose(S, sol.y.T, rtol=0, atol=1e-11)


def test_fast_run_matches_reference_model_with_scipy():
    plant, controller, loop, s0 = paper_loop()
    t, S, status, _ = integrate_closed_loop(loop.pp, loop.pc, loop.cp, s0, 10.0, 0.05, 1e-8, 1e-9)
    sol = solve_ivp(reference_rhs(plant, controller), (0, 10.0), s0, method="DOP853", rtol=1e-8, atol=1e-9,
                    t_eval=t)  # fmt: skip
    assert status == "completed"
    np.testing.assert_allclose(S, sol.y.T, rtol=0, atol=1e-9)  # measured 3.5e-13: the same steps


def test_paper_scenario_converged():
    """300 s at rtol 1e-8 against rtol 1e-11: the final CM agrees to 1e-6 m."""
    _, _, loop, s0 = paper_loop()
    p = (loop.pp, loop.pc, loop.cp)
    runs = [integrate_closed_loop(*p, s0, 300.0, 0.5, r, r / 10) for r in (1e-8, 1e-11)]
    for t, _, status, _ in runs:
        assert status == "completed" and t[-1] == 300.0
    (_, coarse, _, _), (_, fine, _, _) = runs
    assert np.max(np.abs(coarse[-1, 4:6] - fine[-1, 4:6])) < 1e-6
    assert abs(fine[-1, 5]) < 0.05  # on the path (cross-track error p_y)
    assert fine[-1, 4] > 5.0  # and moving along it


def test_run_closed_loop_uses_solver_options():
    plant, controller, _, s0 = paper_loop()
    t, S, status, message = run_closed_loop(plant, controller, s0, 2.0, SolverOptions(sample_dt=0.1))
    assert status.value == "completed" and len(t) == 21
    with pytest.raises(ValueError, match="DOP853"):
        run_closed_loop(plant, controller, s0, 2.0, SolverOptions(method="RK45"))


def test_failures_keep_samples():
    plant, controller, loop, s0 = paper_loop()
    t_ok, S_ok, _, _ = integrate_closed_loop(loop.pp, loop.pc, loop.cp, s0, 3.0, 0.05)
    # eta = omega t passes max_state = 2 near t = 1.43 s.
    small = pack_gains(max_state=2.0)
    t, S, status, message = integrate_closed_loop(loop.pp, loop.pc, small, s0, 3.0, 0.05)
    assert status == "diverged" and message.startswith("state exceeded 2 at t = ")
    assert 1.0 < t[-1] < 2.0 / loop.cp[1]
    np.testing.assert_allclose(S, S_ok[: len(t)], rtol=0, atol=1e-12)
    vanishing = pack_gains(beta_tolerance=1e9)
    t, S, status, message = integrate_closed_loop(loop.pp, loop.pc, vanishing, s0, 3.0, 0.05)
    assert status == "controller_error" and "sum of beta vanished" in message and len(t) == 0


@pytest.mark.parametrize("head", ["filtered", "exact"])
def test_simulate_system_equals_reference(head):
    scenario = Scenario.paper()
    smooth = ViscousFriction(1, 9) + FRICTIONS["coulomb-smooth"]  # the reference crawls through exact sign()
    plant = scenario.build_plant().replace(mass=0.6, friction=smooth)
    guidance = LOSGuidance(2.0, StraightLine((1.0, -0.5), 0.3))
    controller = VHCController(scenario.build_plant(), guidance=guidance, head_reference=head)
    x0, xdot0 = scenario.initial_state()
    options = SolverOptions(sample_dt=0.1)
    fast = simulate_system(plant, controller, x0, xdot0, 3.0, options, metadata={"engine": "fast"})
    ref = reference_simulate_system(plant, controller, x0, xdot0, 3.0, options, metadata={"engine": "fast"})
    assert (fast.status, fast.message, fast.state_names, fast.controller) == (
        ref.status, ref.message, ref.state_names, ref.controller
    )  # fmt: skip
    assert fast.metadata == ref.metadata and fast.v_ref is None and fast.path_length == ref.path_length
    np.testing.assert_array_equal(fast.t, ref.t)
    for name in ("x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s"):
        np.testing.assert_allclose(getattr(fast, name), getattr(ref, name), rtol=0, atol=1e-7, err_msg=name)
    # On the same samples, the compiled outputs equal the controller's to round-off.
    for k in range(0, len(fast.t), 7):
        out = controller.evaluate(fast.t[k], fast.x[k], fast.xdot[k], fast.z[k])
        close(fast.tau[k], out.tau)
        close(np.append(fast.y[k], fast.ydot[k]), np.append(out.y, out.ydot))
        got = [fast.cross_track[k], fast.los_angle[k], fast.path_s[k]]
        close(got, [out.cross_track, out.los_angle, out.path_s])


def test_head_swing_scenario_equals_reference():
    """20 s of the head-swing VHC (free-gait H, triple-pole start at the body's heading):
    engine "auto" takes the compiled engine, which agrees with the reference to 1e-9."""
    scenario = Scenario.from_dict({"controller": {"type": "vhc-headswing"}, "simulation": {"t_final": 20.0}})
    fast = simulate(scenario)
    ref = simulate(scenario, engine="reference")
    assert fast.metadata["engine"] == "fast" and ref.metadata["engine"] == "reference"
    assert fast.controller == ref.controller == "vhc-headswing"
    assert fast.status == ref.status == "completed" and fast.state_names == ref.state_names
    np.testing.assert_array_equal(fast.t, ref.t)
    np.testing.assert_array_equal(fast.z[0], ref.z[0])  # the controller's own initial state
    for name in ("x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s"):
        close(getattr(fast, name), getattr(ref, name), rtol=1e-9)  # measured 8e-12 (xdot)
    controller = scenario.build_controller()
    for k in range(0, len(fast.t), 37):
        out = controller.evaluate(fast.t[k], fast.x[k], fast.xdot[k], fast.z[k])
        close(fast.tau[k], out.tau)
        # y decays to ~1e-11 on the manifold: round-off, not relative, agreement
        np.testing.assert_allclose(np.append(fast.y[k], fast.ydot[k]), np.append(out.y, out.ydot), rtol=0,
                                   atol=1e-13)  # fmt: skip


def _circle_scenario(**changes):
    data = scenarios.load("circle").to_dict()
    for section, values in changes.items():
        data[section] = {**data.get(section, {}), **values}
    return Scenario.from_dict(data)


@pytest.mark.parametrize(
    "changes",
    [
        {},  # the shipped circle scenario: integral LOS with curvature lead, R = 2 m
        # plain LOS clockwise, exact head reference, started just below the atan2 cut of the
        # polar angle (phi ~ -pi + 0.02) and 0.1 m before s = L: the run crosses both
        {
            "path": {"center": [2.5, -0.45], "clockwise": True, "start_angle": -math.pi - 0.03},
            "guidance": {"type": "los"},
            "controller": {"head_reference": "exact"},
        },
    ],
    ids=["circle.toml", "cw-los-lap"],
)
def test_circle_scenario_equals_reference(changes):
    scenario = _circle_scenario(simulation={"t_final": 30.0}, **changes)
    if changes:  # start heading along the (continuous) tangent angle at the start
        heading = scenario.build_controller().guidance.path.project(np.array([0.0, -0.5])).tangent_angle
        scenario = _circle_scenario(simulation={"t_final": 30.0}, initial={"theta_N": heading}, **changes)
    fast = simulate(scenario, engine="fast")
    ref = simulate(scenario, engine="reference")
    assert fast.metadata["engine"] == "fast" and ref.metadata["engine"] == "reference"
    assert fast.status == ref.status == "completed" and fast.message == ref.message
    assert fast.state_names == ref.state_names and "path_s" in fast.state_names
    assert fast.path_length == ref.path_length == pytest.approx(4 * math.pi)
    np.testing.assert_array_equal(fast.t, ref.t)
    np.testing.assert_array_equal(fast.z[0], ref.z[0])
    for name in ("x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s"):
        close(getattr(fast, name), getattr(ref, name), rtol=1e-8)
    if changes:  # the lap boundary was crossed: s_hat and s* went past L = 4 pi continuously
        lap = 4 * math.pi
        assert fast.path_s[0] < lap < fast.path_s[-1]
        assert np.max(np.abs(np.diff(fast.path_s))) < 0.05
        np.testing.assert_allclose(fast.z[:, 5], fast.path_s, rtol=0, atol=0.05)
    controller = scenario.build_controller()
    for k in range(0, len(fast.t), 37):
        out = controller.evaluate(fast.t[k], fast.x[k], fast.xdot[k], fast.z[k])
        close(fast.tau[k], out.tau)
        got = [fast.cross_track[k], fast.los_angle[k], fast.path_s[k]]
        close(got, [out.cross_track, out.los_angle, out.path_s])


def test_numba_cache_folder_is_keyed_by_the_sources(monkeypatch, tmp_path):
    """A stale cache cannot be loaded after any file of snakepath.fast changes."""
    import snakepath.fast as fast

    if fast.CACHE_DIR is None:
        pytest.skip("NUMBA_CACHE_DIR set by the user")
    assert fast.CACHE_DIR.endswith(f"numba-{fast._source_digest()}")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert fast._cache_dir().startswith(str(tmp_path / "snakepath" / "numba-"))
