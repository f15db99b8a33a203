"""Exact stick-slip (snakepath.sim.stickslip): Moreau-Jean time-stepping with the set-valued sign.

A single link and a rigid chain against the closed forms of Coulomb's law (sticking below
``mu m g``, sliding with deceleration ``mu g``), dissipation, convergence in the step, the
regularized law as its smoothing tends to 0, MuJoCo's contact plant, and the scenario switch
``simulation.method = "moreau"``.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from snakepath import CoulombFriction, Scenario, SnakeRobot, ViscousFriction, simulate
from snakepath.scenario import ScenarioError
from snakepath.sim.stickslip import PGS_SWEEPS, MoreauPlant, MoreauStepper, solve_box_lcp, split_friction

G = 9.81
M, L, J = 0.5, 0.15, 0.0016
MU_T, MU_N = 0.1, 0.4


def _link_step(v, force, h, angle=0.0):
    """One Moreau step of a single free link (M = diag(m, m, J)) under a force at its centre."""
    c, s = math.cos(angle), math.sin(angle)
    Minv = np.diag([1 / M, 1 / M, 1 / J])
    Gm = np.array([[c, s, 0.0], [-s, c, 0.0]])
    v_free = v + h * Minv @ force
    W = Gm @ Minv @ Gm.T
    b = Gm @ v_free
    P = np.zeros(2)
    solve_box_lcp(W, b, np.array([MU_T, MU_N]) * M * G * h, P, PGS_SWEEPS, 1e-15)
    return v_free - Minv @ Gm.T @ P, b - W @ P, P


@pytest.mark.parametrize("angle", [0.0, 0.7])
@pytest.mark.parametrize("fraction", [0.0, 0.5, 0.99])
def test_single_link_under_a_sub_threshold_force_sticks_exactly(angle, fraction):
    c, s = math.cos(angle), math.sin(angle)
    along = np.array([c, s, 0.0])
    across = np.array([-s, c, 0.0])
    force = fraction * M * G * (MU_T * along + MU_N * across)  # inside the box of eq. (15)
    v = np.zeros(3)
    for _ in range(1000):
        v, u, P = _link_step(v, force, 1e-3, angle)
        assert np.abs(u).max() <= 1e-15
        assert np.abs(v[:2]).max() <= 1e-15
    np.testing.assert_allclose(P, fraction * np.array([MU_T, MU_N]) * M * G * 1e-3, rtol=1e-12)


def test_single_link_pushed_past_mu_m_g_slides_with_the_closed_form_acceleration():
    h = 1e-3
    force = np.array([2.0 * MU_T * M * G, 0.0, 0.0])  # twice the tangential threshold
    v = np.zeros(3)
    for k in range(1, 501):
        v, u, P = _link_step(v, force, h)
        assert v[0] == pytest.approx(MU_T * G * k * h, rel=1e-12)  # (F - mu m g) / m = mu g
        assert P[0] == pytest.approx(MU_T * M * G * h, rel=1e-12)  # slip: on the boundary


def test_single_link_sliding_decelerates_by_mu_g_and_stops_for_good():
    h = 1e-3
    v = np.array([0.0, 0.5, 0.0])  # across the link: mu_n
    stop = 0.5 / (MU_N * G)
    for k in range(1, 400):
        v, u, P = _link_step(v, np.zeros(3), h)
        t = k * h
        expected = max(0.5 - MU_N * G * t, 0.0)
        assert v[1] == pytest.approx(expected, abs=1e-12), t
        assert P @ u >= 0.0  # the impulse never does positive work
    assert stop < 399 * h and v[1] == 0.0 and np.all(u == 0.0)


def _chain(friction=None, n=3):
    return SnakeRobot(n, M, L, J, friction or CoulombFriction(MU_T, MU_N))


def test_straight_chain_sliding_along_its_links_stops_at_v0_over_mu_g():
    """The whole robot: every link slides along itself, friction N mu_t m g on N m."""
    robot = _chain()
    plant = MoreauPlant(robot, timestep=1e-3)
    v0 = 0.3
    xdot = np.zeros(robot.n_coordinates)
    xdot[robot.n_links] = v0
    plant.set_state(np.zeros(robot.n_coordinates), xdot)
    speeds = []
    for _ in range(400):
        plant.step(np.zeros(robot.n_links - 1))
        speeds.append(plant.state()[1][robot.n_links])
    t = np.arange(1, 401) * 1e-3
    np.testing.assert_allclose(speeds, np.maximum(v0 - MU_T * G * t, 0.0), atol=1e-12)
    x, _ = plant.state()
    stop = v0 / (MU_T * G)
    assert x[robot.n_links] == pytest.approx(v0**2 / (2 * MU_T * G), rel=2e-3)  # to O(h)
    assert stop < t[-1]
    # sum P . u+ is the friction's work; the kinetic energy lost is that plus the scheme's own
    # 1/2 |dv|_M^2 per step (theta = 1), so it lies just below the kinetic energy at the start
    energy = 0.5 * robot.n_links * M * v0**2
    assert energy * (1 - 1e-2) < plant.dissipated <= energy


def test_chain_under_a_sub_threshold_push_sticks_and_past_it_slides():
    robot = _chain()
    n = robot.n_links
    threshold = n * MU_T * M * G  # along the straight chain
    for push, expected in ((0.9 * threshold, 0.0), (1.5 * threshold, 0.5 * threshold / (n * M))):
        plant = MoreauPlant(robot, timestep=1e-3)
        plant.set_state(np.zeros(n + 2), np.zeros(n + 2))
        external = np.zeros(n + 2)
        external[n] = push  # a force on the CM along the links
        plant.step(np.zeros(n - 1), 200, external=external)
        x, v = plant.state()
        assert v[n] == pytest.approx(expected * 0.2, abs=1e-12)
        if expected == 0.0:
            assert np.abs(v).max() <= 1e-13 and np.abs(x).max() <= 1e-13


def _gait_controller(robot):
    from snakepath.control import JointPDGains, OpenLoopGait

    return OpenLoopGait(
        model=robot.replace(friction=_regularized(robot, 0.01)), gains=JointPDGains(400.0, 40.0)
    )


def _regularized(robot, eps):
    mu_g_t, mu_g_n, smooth = split_friction(robot.friction)
    coulomb = CoulombFriction(mu_g_t / G, mu_g_n / G, eps)
    return coulomb if smooth.__class__.__name__ == "NoFriction" else smooth + coulomb


def _run_gait(plant, controller, seconds, rate_hz=100.0):
    """The fixed-rate loop of benchmarks/mujoco_contact.py: torques held over a tick."""
    n = plant.robot.n_links
    steps = int(round(1.0 / (rate_hz * plant.timestep)))
    z = np.asarray(controller.initial_state(np.zeros(n + 2), np.zeros(n + 2)), dtype=float)
    plant.set_state(np.zeros(n + 2), np.zeros(n + 2))
    work = []
    for k in range(int(round(seconds * rate_hz))):
        x, xdot = plant.state()
        out = controller.evaluate(k / rate_hz, x, xdot, z)
        before = plant.dissipated
        plant.step(out.tau, steps)
        work.append(plant.dissipated - before)
        z = z + np.asarray(out.zdot) / rate_hz
    return plant.state(), np.array(work)


def test_gait_dissipation_is_never_negative():
    robot = _chain(ViscousFriction(0.5, 5.0) + CoulombFriction(MU_T, MU_N), n=4)
    plant = MoreauPlant(robot, timestep=1e-3)
    (x, _), work = _run_gait(plant, _gait_controller(robot), 3.0)
    assert np.all(work >= -1e-12)
    assert plant.dissipated > 0.0
    assert np.isfinite(x).all() and np.ptp(x[:3]) > 0.05  # the joints moved


def test_moreau_converges_as_the_step_shrinks():
    robot = _chain(n=4)
    controller = _gait_controller(robot)
    finals = {}
    for h in (2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4):
        (x, _), _ = _run_gait(MoreauPlant(robot, timestep=h), controller, 2.0)
        finals[h] = x
    ref = finals.pop(1.25e-4)
    errors = [np.abs(finals[h] - ref).max() for h in (2e-3, 1e-3, 5e-4, 2.5e-4)]
    assert all(b < a for a, b in zip(errors, errors[1:], strict=False)), errors
    assert errors[-1] < 0.25 * errors[0], errors  # first order: / 8 ideally over three halvings


def _open_loop_scenario(method, smoothing=None, t_final=6.0):
    coulomb = {"mu_t": 0.05, "mu_n": 0.5}
    if smoothing is not None:
        coulomb["smoothing"] = smoothing
    return Scenario.from_dict(
        {
            "robot": {"n_links": 4, "friction": {"coulomb": coulomb}},
            "controller": {  # the same controller in every run: its model's smoothing is fixed
                "type": "open-loop",
                "kp": 400.0,
                "kd": 40.0,
                "model": {"friction": {"coulomb": {**coulomb, "smoothing": 0.01}}},
            },  # fmt: skip
            "simulation": {"t_final": t_final, "method": method, "time_step": 1e-3, "sample_dt": 0.1},
        }
    )


def test_regularized_law_tends_to_the_exact_one_as_the_smoothing_shrinks():
    exact = simulate(_open_loop_scenario("moreau"))
    assert exact.status == "completed" and exact.metadata["engine"] == "moreau"
    travelled = np.linalg.norm(exact.x[-1, -2:] - exact.x[0, -2:])
    assert travelled > 0.3
    gaps = []
    for eps in (0.03, 0.003, 0.0003):
        smooth = simulate(_open_loop_scenario("DOP853", eps))
        gaps.append(np.linalg.norm(smooth.x[-1, -2:] - exact.x[-1, -2:]) / travelled)
    # measured: 0.41, 0.029, 0.021 of the distance travelled (h = 1 ms: the first-order
    # step error of the exact scheme is a part of what is left)
    assert gaps[0] > 0.2, gaps
    assert max(gaps[1:]) < 0.05, gaps


def test_agrees_with_mujoco_contact_plant_on_open_loop_gait_speed():
    pytest.importorskip("mujoco")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import mujoco_contact as bench

    controller = bench.open_loop_gait(bench.coulomb_robot(4, 0.01))
    exact, _ = bench.gait_run(MoreauPlant(bench.coulomb_robot(4), timestep=1e-3), controller, 1)
    from snakepath.mujoco.contact import MujocoContactPlant

    contact, _ = bench.gait_run(MujocoContactPlant(bench.coulomb_robot(4)), controller, 1)
    assert exact > 0.05
    assert exact == pytest.approx(contact, rel=0.15)


def test_scenario_exact_sign_is_refused_on_adaptive_solvers_with_the_way_out():
    data = {"robot": {"friction": {"coulomb": {"mu_t": 0.1, "mu_n": 0.3, "smoothing": 0.0}}}}
    with pytest.raises(ScenarioError) as exc:
        Scenario.from_dict(data)
    message = str(exc.value)
    assert "robot.friction.coulomb.smoothing" in message and "moreau" in message
    assert "\n" not in message
    data["simulation"] = {"method": "moreau", "t_final": 0.5}
    result = simulate(Scenario.from_dict(data))
    assert result.status == "completed" and result.metadata["engine"] == "moreau"
    assert len(result.t) == 11


def test_scenario_default_smoothing_is_the_gaits_and_stated():
    from snakepath.model.regularization import SMOOTHING_FRACTION, gait_slip_speed

    data = {
        "robot": {"friction": {"coulomb": {"mu_t": 0.1, "mu_n": 0.3}}},
        "simulation": {"t_final": 1.0},
    }
    scenario = Scenario.from_dict(data)
    g = scenario.gait
    expected = SMOOTHING_FRACTION * gait_slip_speed(g.amplitude, g.frequency, scenario.robot.half_length)
    assert scenario.build_plant().friction.smoothing == pytest.approx(expected)
    result = simulate(scenario)
    assert result.metadata["engine"] == "fast"
    assert f"{expected:.3g} m/s" in result.metadata["ground"]
    for method, problem in (
        ({"plant": {"type": "mujoco-contact"}}, "snakepath's plant only"),
        ({"control": {"rate_hz": 100.0}}, "continuous loop only"),
        ({"simulation": {"method": "moreau", "engine": "fast"}}, "simulation.engine"),
    ):
        bad = {**data, **method}
        bad["simulation"] = {**data["simulation"], "method": "moreau", **method.get("simulation", {})}
        with pytest.raises(ScenarioError, match=problem):
            Scenario.from_dict(bad)


def test_stepper_rejects_a_bad_step():
    with pytest.raises(ValueError, match="time_step"):
        MoreauStepper(_chain(), 0.0)
