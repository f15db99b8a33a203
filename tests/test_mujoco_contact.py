"""MuJoCo's own contact friction as a plant: the exported pairs, the plant, the gait, a closed loop."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from conftest import random_state  # noqa: E402
from snakepath import CoulombFriction, NoFriction, SnakeRobot, ViscousFriction  # noqa: E402
from snakepath.mujoco import export_mjcf  # noqa: E402
from snakepath.mujoco.contact import MujocoContactPlant, split_coulomb  # noqa: E402
from snakepath.mujoco.export import DEFAULT_MU_N, DEFAULT_MU_T, planar_indices  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import mujoco_contact as bench  # noqa: E402

MU_T, MU_N = 0.05, 0.5
COULOMB = SnakeRobot.paper().replace(friction=CoulombFriction(MU_T, MU_N))


def _sinusoidal_joint_excursion(xml: str, seconds: float = 2.0) -> float:
    """Largest |hinge angle| under the 0.1 N m sinusoidal torques ``0.1 sin(2 pi t + k)``."""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    joint = mujoco.mjtObj.mjOBJ_JOINT
    hinges = [model.jnt_qposadr[mujoco.mj_name2id(model, joint, f"q{i}")] for i in (1, 2, 3)]
    worst = 0.0
    for k in range(int(round(seconds / model.opt.timestep))):
        t = k * model.opt.timestep
        data.ctrl[:] = 0.1 * np.sin(2 * math.pi * t + np.arange(model.nu))
        mujoco.mj_step(model, data)
        worst = max(worst, float(np.abs(data.qpos[hinges]).max()))
    return worst


def test_exported_contact_friction_loads_steps_and_keeps_joints_bounded():
    robot = SnakeRobot.paper()
    xml = export_mjcf(robot, contact_friction=True, mu_t=0.2, mu_n=0.9)
    model = mujoco.MjModel.from_xml_string(xml)
    n = robot.n_links
    assert (model.nq, model.nv, model.nu, model.npair) == (n + 3, n + 3, n - 1, n)
    np.testing.assert_array_equal(model.pair_dim, 3)
    np.testing.assert_allclose(model.pair_friction[:, :2], [[0.2, 0.9]] * n)
    np.testing.assert_allclose(model.pair_solref, [[0.002, 1.0]] * n)
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert model.opt.gravity[2] == pytest.approx(-9.81)
    # only the explicit pairs collide: no geom has contype/conaffinity, so links never touch
    np.testing.assert_array_equal(model.geom_contype, 0)
    np.testing.assert_array_equal(model.geom_conaffinity, 0)
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "base_z") == 2
    assert planar_indices(n, True) == [0, 1, 3, 4, 5, 6]
    # the file with friction holds the joints; the frictionless one lets them run away
    assert _sinusoidal_joint_excursion(xml) < 0.2
    assert _sinusoidal_joint_excursion(export_mjcf(robot)) > 5.0


def test_export_contact_friction_rejects_bad_options():
    robot = SnakeRobot.paper()
    with pytest.raises(ValueError, match="mu_t"):
        export_mjcf(robot, contact_friction=True, mu_t=0.0)
    with pytest.raises(ValueError, match="mu_n"):
        export_mjcf(robot, contact_friction=True, mu_n=float("nan"))
    with pytest.raises(ValueError, match="timeconst must be >= 2 timestep"):
        export_mjcf(robot, contact_friction=True, solref=(0.002, 1.0), timestep=2e-3)
    with pytest.raises(ValueError, match="contact_half_length"):
        export_mjcf(robot, contact_friction=True, contact_half_length=1.0)


def _drag_rotated(heading: float, along_link: bool, speed: float = 0.05) -> float:
    """Friction (per m g) opposing a straight chain at heading ``heading`` slid along or across it."""
    plant = MujocoContactPlant(COULOMB)
    n = COULOMB.n_links
    direction = heading if along_link else heading + math.pi / 2
    v = speed * np.array([math.cos(direction), math.sin(direction)])
    x = np.zeros(n + 2)
    x[n - 1] = heading
    xdot = np.zeros(n + 2)
    xdot[n:] = v
    plant.set_state(x, xdot)
    forces = []
    for k in range(300):
        plant.data.qvel[[0, 1]] = v
        plant.data.qvel[3:] = 0.0
        plant.step(np.zeros(n - 1))
        if k >= 150:
            forces.append(plant.link_contact_forces().sum(axis=0))
    f = -np.mean(forces, axis=0) / (n * COULOMB.mass * 9.81)
    return float(f[0] if along_link else f[1])


@pytest.mark.parametrize("heading", [0.0, 0.7, 2.5])
def test_first_pair_coefficient_follows_the_capsule_axis(heading):
    """The frame turns with the link: mu_t along it, mu_n across it, at any heading."""
    assert _drag_rotated(heading, along_link=True) == pytest.approx(MU_T, rel=0.03)
    assert _drag_rotated(heading, along_link=False) == pytest.approx(MU_N, rel=0.03)


def test_stiff_solref_is_coulomb_at_gait_speeds_and_the_default_is_not():
    for speed in (0.02, 0.05, 0.1):
        along, _ = bench.drag_ratio(speed, 0.0, timeconst=0.002)
        _, across = bench.drag_ratio(speed, math.pi / 2, timeconst=0.002)
        assert along / MU_T == pytest.approx(1.0, abs=0.05)
        assert across / MU_N == pytest.approx(1.0, abs=0.05)
    # MuJoCo's default timeconst 0.02 s: lateral friction is still a damper at 2 cm/s
    _, soft = bench.drag_ratio(0.02, math.pi / 2, timeconst=0.02)
    assert soft / MU_N < 0.5


def test_split_coulomb_and_the_friction_the_plant_applies():
    both = ViscousFriction(1.0, 10.0) + CoulombFriction(0.1, 0.4, smoothing=0.01) + CoulombFriction(0.1, 0.2)
    coulomb, rest = split_coulomb(both)
    assert (coulomb.mu_t, coulomb.mu_n, coulomb.smoothing) == pytest.approx((0.2, 0.6, 0.0))
    assert rest == ViscousFriction(1.0, 10.0)
    assert split_coulomb(ViscousFriction(1.0, 2.0)) == (None, ViscousFriction(1.0, 2.0))
    assert split_coulomb(NoFriction()) == (None, NoFriction())
    with pytest.raises(ValueError, match="share one g"):
        split_coulomb(CoulombFriction(0.1, 0.2) + CoulombFriction(0.1, 0.2, g=1.6))

    paper = MujocoContactPlant(SnakeRobot.paper())  # viscous only: the documented defaults
    assert (paper.mu_t, paper.mu_n) == (DEFAULT_MU_T, DEFAULT_MU_N)
    assert paper.applied_friction == ViscousFriction(1.0, 10.0)
    own = MujocoContactPlant(SnakeRobot.paper().replace(friction=CoulombFriction(0.3, 0.6, g=5.0)))
    assert (own.mu_t, own.mu_n, own.g) == (0.3, 0.6, 5.0)
    assert own.model.opt.gravity[2] == pytest.approx(-5.0)
    assert isinstance(own.applied_friction, NoFriction)
    override = MujocoContactPlant(COULOMB, mu_t=0.07, mu_n=0.9)
    np.testing.assert_allclose(override.model.pair_friction[:, :2], [[0.07, 0.9]] * 4)


def test_viscous_part_is_applied_as_a_force():
    """Sliding along the links: the viscous part adds c_t v / m of deceleration."""
    ct = 2.0
    speeds = []
    for friction in (CoulombFriction(MU_T, MU_N), CoulombFriction(MU_T, MU_N) + ViscousFriction(ct, 0.0)):
        plant = MujocoContactPlant(COULOMB.replace(friction=friction))
        xdot = np.zeros(6)
        xdot[4] = 0.1
        with plant:
            plant.set_state(np.zeros(6), xdot)
            plant.step(np.zeros(3), 20)
        speeds.append(plant.state()[1][4])
    # d v / dt = -c_t v / m over 20 ms, with v ~ 0.1 m/s
    expected = ct / COULOMB.mass * 0.1 * 0.02
    assert speeds[0] - speeds[1] == pytest.approx(expected, rel=0.1)


def test_protocol_state_round_trip_time_and_the_weight_carried(rng):
    plant = MujocoContactPlant(COULOMB, timestep=5e-4)
    assert plant.timestep == 5e-4 and plant.solref == (1e-3, 1.0)
    x, xdot = random_state(rng, COULOMB)
    plant.set_state(x, xdot, t=3.0)
    got_x, got_xdot = plant.state()
    np.testing.assert_allclose(got_x, x, atol=1e-12)
    np.testing.assert_allclose(got_xdot, xdot, atol=1e-12)
    assert plant.time == 3.0
    plant.step(np.zeros(3), n_steps=7)
    assert plant.time == pytest.approx(3.0 + 7 * 5e-4)
    plant.refresh()
    np.testing.assert_allclose(plant.link_positions(), COULOMB.link_positions(plant.state()[0]), atol=1e-12)
    with pytest.raises(ValueError):
        plant.set_state(np.zeros(5), np.zeros(6))
    # at rest the contacts carry the weight (on average over the solver's chatter)
    plant.set_state(np.zeros(6), np.zeros(6))
    loads = []
    for _ in range(200):
        plant.step(np.zeros(3))
        loads.append(plant.link_contact_forces()[:, 2])
    loads = np.mean(loads, axis=0) / (COULOMB.mass * 9.81)
    assert loads.sum() == pytest.approx(COULOMB.n_links, rel=1e-3)
    np.testing.assert_allclose(loads, 1.0, atol=0.1)


def test_open_loop_gait_speed_matches_snakepath_smoothed_coulomb():
    """One gait period of start-up, one of measurement: within 15 % (the benchmark runs two)."""
    table = bench.gait_table(quick=True)
    ((_, reference),) = table["snakepath"]
    ((_, contact),) = table["mujoco"]
    assert reference > 0.05
    assert contact == pytest.approx(reference, rel=0.15)
    assert table["slip"]["above_t"] > 0.5


def test_vhc_robust_closes_on_the_line_on_the_contact_plant():
    """30 s at 100 Hz from 1 m off: the cross-track error shrinks steadily (converges in the benchmark)."""
    result = bench.closed_loop(bench.contact_scenario("paper", "vhc-robust"), 30.0)
    e, t = result["e"], result["t"]
    assert e[0] == pytest.approx(1.0)
    assert abs(e[-1]) < 0.5
    assert np.all(np.abs(e[t > 20.0]) < np.abs(e[t <= 20.0]).min() + 1e-9)
    assert result["max_joint"] < 1.5


def test_cli_export_contact_friction(tmp_path, capsys):
    from snakepath.cli import main

    out = tmp_path / "snake.xml"
    assert main(["export-mjcf", "--contact-friction", "--mu-t", "0.08", "--out", str(out)]) == 0
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.npair == 4
    np.testing.assert_allclose(model.pair_friction[:, :2], [[0.08, DEFAULT_MU_N]] * 4)
    capsys.readouterr()
    for argv, message in (
        (["--contact-friction", "--mu-n", "0"], "--mu-n must be in (0, 10]"),
        (["--mu-t", "0.1"], "only with --contact-friction"),
    ):
        with pytest.raises(SystemExit) as exc:
            main(["export-mjcf", *argv])
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_scenario_plant_mujoco_contact_runs_through_simulate():
    from snakepath import simulate
    from snakepath.scenario import Scenario, ScenarioError

    data = Scenario.paper().to_dict()
    data["plant"] = {"type": "mujoco-contact", "mu_t": 0.06}
    data["control"] = {"rate_hz": 100.0}
    data["controller"].update(type="vhc-robust", **bench.GAINS)
    data["simulation"].update(t_final=3.0, sample_dt=0.1)
    result = simulate(Scenario.from_dict(data))
    assert result.status == "completed", result.message
    assert result.metadata["engine"] == "mujoco-contact"
    assert "mu_t = 0.06, mu_n = 0.5" in result.metadata["engine_reason"]
    assert len(result.t) == 31 and np.all(np.isfinite(result.x))
    assert np.ptp(result.x[:, 0]) > 0.1  # the joints move

    for changes, field in (
        ({"plant": {"mu_n": 0.4}}, "plant.mu_n: used by plant.type = 'mujoco-contact' only"),
        ({"plant": {"type": "mujoco-contact"}, "actuators": {"lag_time": 0.01}}, "actuators.lag_time"),
        (
            {"plant": {"type": "mujoco-contact"}, "actuators": {"joint_limit": 1.0, "limit_stiffness": 9.0}},
            "actuators.limit_stiffness: snakepath's plant only",
        ),
        (
            {"plant": {"type": "mujoco-contact", "timestep": 3e-3}, "control": {"rate_hz": 100.0}},
            "whole number",
        ),
        ({"plant": {"type": "bullet"}}, "plant.type"),
        ({"plant": {"type": "mujoco-contact"}, "terrain": {"friction_steps": [[1.0, 2.0]]}}, "terrain"),
    ):
        with pytest.raises(ScenarioError, match=field.replace("(", r"\(").replace(")", r"\)")):
            Scenario.from_dict({**Scenario.paper().to_dict(), **changes})


def test_exported_joint_limits_stop_the_joints_in_mujoco():
    """``export_mjcf(joint_limit=...)``: every hinge limited; a torque that would fold the joints
    (unlimited: past 1 rad in 1 s) leaves them at the limit (MuJoCo's soft constraint)."""
    import mujoco

    from snakepath.mujoco.contact import MujocoContactPlant
    from snakepath.mujoco.export import export_mjcf

    robot = SnakeRobot.paper()
    xml = export_mjcf(robot, contact_friction=True, joint_limit=0.8)
    model = mujoco.MjModel.from_xml_string(xml)
    hinges = [
        j for j in range(model.njnt) if mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j).startswith("q")
    ]
    assert len(hinges) == robot.n_links - 1
    assert all(model.jnt_limited[j] for j in hinges)
    assert np.allclose(model.jnt_range[hinges], [-0.8, 0.8])
    with pytest.raises(ValueError, match="joint_limit"):
        export_mjcf(robot, joint_limit=4.0)
    reached = {}
    for limit in (None, 0.8):
        with MujocoContactPlant(robot, joint_limit=limit) as plant:
            plant.set_state(np.zeros(robot.n_links + 2), np.zeros(robot.n_links + 2))
            plant.step(np.full(robot.n_links - 1, 0.1), n_steps=1000)
            reached[limit] = np.abs(plant.state()[0][: robot.n_links - 1]).max()
    assert reached[None] > 1.0
    assert 0.79 < reached[0.8] < 0.82
