"""MuJoCo as an independent engine: export, coordinate maps, accelerations, trajectories (issue 6)."""

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from conftest import random_robot, random_state  # noqa: E402
from snakepath import CoulombFriction, NoFriction, SnakeRobot, ViscousFriction  # noqa: E402
from snakepath.mujoco import export_mjcf, mapping  # noqa: E402
from snakepath.mujoco.friction import passive_friction  # noqa: E402
from snakepath.mujoco.plant import MujocoPlant  # noqa: E402
from snakepath.mujoco.validate import format_table, run_case  # noqa: E402

MIXED = ViscousFriction(ct=1.3, cn=7.0) + CoulombFriction(mu_t=0.3, mu_n=0.6, smoothing=0.05)


def _load(robot, **kw):
    return mujoco.MjModel.from_xml_string(export_mjcf(robot, **kw))


@pytest.mark.parametrize("n", [2, 3, 4, 8])
def test_export_dimensions_masses_inertias(rng, n):
    robot = random_robot(rng, n)
    model = _load(robot)
    assert (model.nq, model.nv, model.nu) == (n + 2, n + 2, n - 1)
    ids = mapping.link_body_ids(model)
    np.testing.assert_allclose(model.body_mass[ids], robot.mass, rtol=1e-15)
    np.testing.assert_allclose(model.body_inertia[ids, 2], robot.inertia, rtol=1e-15)
    np.testing.assert_allclose(model.body_ipos[ids], 0.0)
    assert model.body_mass.sum() == pytest.approx(robot.total_mass, rel=1e-14)
    np.testing.assert_array_equal(model.dof_damping, 0.0)
    np.testing.assert_array_equal(model.dof_armature, 0.0)
    np.testing.assert_array_equal(model.actuator_gear[:, 0], 1.0)
    assert not model.actuator_ctrllimited.any()
    np.testing.assert_array_equal(model.opt.gravity, 0.0)
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4


def test_export_options_and_top_level_name():
    import snakepath

    robot = SnakeRobot.paper()
    assert snakepath.export_mjcf is export_mjcf
    model = _load(robot, gravity=True, contact=True, timestep=2e-4)
    assert model.opt.gravity[2] == pytest.approx(-9.81)
    assert not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert model.opt.timestep == 2e-4
    with pytest.raises(ValueError, match="timestep"):
        export_mjcf(robot, timestep=0.0)


@pytest.mark.parametrize("n", [2, 3, 5, 9])
def test_state_maps_round_trip_and_match_mujoco_kinematics(rng, n):
    robot = random_robot(rng, n)
    model = _load(robot)
    data = mujoco.MjData(model)
    ids = mapping.link_body_ids(model)
    l = robot.half_length
    for _ in range(5):
        x, xdot = random_state(rng, robot)
        qpos, qvel = mapping.x_to_qpos(x, l), mapping.xdot_to_qvel(x, xdot, l)
        back_x, back_xdot = mapping.mujoco_to_paper(qpos, qvel, l)
        np.testing.assert_allclose(back_x, x, rtol=0, atol=1e-12)
        np.testing.assert_allclose(back_xdot, xdot, rtol=0, atol=1e-12)
        np.testing.assert_allclose(mapping.x_to_qpos(back_x, l), qpos, rtol=0, atol=1e-12)
        # MuJoCo's own kinematics puts the links where eq. (2)-(8) does, moving as eq. (4)-(5).
        data.qpos[:], data.qvel[:] = qpos, qvel
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(data.xpos[ids, :2], robot.link_positions(x), rtol=0, atol=1e-12)
        angles = np.arctan2(data.xmat[ids, 3], data.xmat[ids, 0])
        np.testing.assert_allclose(np.angle(np.exp(1j * (angles - robot.link_angles(x)))), 0.0, atol=1e-12)
        assert data.energy[1] == pytest.approx(robot.kinetic_energy(x, xdot), rel=1e-12)
    # batches map like single states
    X = np.stack([random_state(rng, robot)[0] for _ in range(3)])
    np.testing.assert_allclose(mapping.qpos_to_x(mapping.x_to_qpos(X, l), l), X, atol=1e-12)


@pytest.mark.parametrize("n", [2, 4, 7])
def test_motor_force_is_the_generalized_force_on_q(rng, n):
    """``ctrl = tau`` gives ``B tau`` (eq. 10): tau_i on q_i, nothing on theta_N, p_x, p_y."""
    robot = random_robot(rng, n)
    model = _load(robot)
    data = mujoco.MjData(model)
    x, xdot = random_state(rng, robot)
    tau = rng.normal(size=n - 1)
    data.qpos[:], data.qvel[:] = (
        mapping.x_to_qpos(x, robot.half_length),
        mapping.xdot_to_qvel(x, xdot, robot.half_length),
    )
    data.ctrl[:] = mapping.tau_to_ctrl(tau)
    mujoco.mj_forward(model, data)
    q_force = mapping.generalized_force_from_mujoco(data.qpos, data.qfrc_actuator, robot.half_length)
    np.testing.assert_allclose(q_force, np.concatenate([tau, np.zeros(3)]), atol=1e-13)
    # the same power on both sides
    assert float(data.qfrc_actuator @ data.qvel) == pytest.approx(float(tau @ xdot[: n - 1]), rel=1e-12)


@pytest.mark.parametrize("n", [2, 3, 4, 8])
def test_accelerations_match_forward_dynamics_with_friction(rng, n):
    robot = random_robot(rng, n, friction=MIXED)
    plant = MujocoPlant(robot)
    frictionless = robot.replace(friction=NoFriction())
    for _ in range(4):
        x, xdot = random_state(rng, robot)
        tau = rng.normal(size=n - 1)
        expected = robot.forward_dynamics(x, xdot, tau)
        got = plant.accelerations(x, xdot, tau)
        scale = np.abs(expected).max()
        assert np.abs(got - expected).max() <= 1e-8 * scale
        # friction really acted (the callback was installed)
        assert np.abs(frictionless.forward_dynamics(x, xdot, tau) - expected).max() > 1e-3 * scale


def test_passive_callback_is_scoped_and_nestable():
    robot = SnakeRobot.paper()
    model = _load(robot)
    assert mujoco.get_mjcb_passive() is None
    with passive_friction(model, robot) as outer:
        installed = mujoco.get_mjcb_passive()
        with passive_friction(model, robot.replace(friction=NoFriction())):
            assert mujoco.get_mjcb_passive() is installed
        assert outer.robot is robot
    assert mujoco.get_mjcb_passive() is None


def test_free_motion_agrees_to_round_off():
    row = run_case("free", 3, duration=1.0)
    assert row.passed, row
    assert row.max_position_deviation < 1e-10


def test_viscous_open_loop_link_positions_within_1e_5_m():
    """Case (b): sinusoidal torques, the paper's viscous friction, 10 s."""
    row = run_case("viscous", 4)
    assert row.duration == 10.0
    assert row.max_position_deviation <= 1e-5, row
    assert row.passed
    table = format_table([row])
    assert table.splitlines()[-1].startswith("worst case: viscous N=4")


def test_closed_loop_short_run_agrees():
    row = run_case("closed-loop", 4, duration=2.0)
    assert row.passed, row


def test_cli_export_and_missing_mujoco(tmp_path, monkeypatch, capsys):
    from snakepath.cli import mujoco as cli

    out = tmp_path / "robot.xml"
    parser_args = type(
        "A", (), {"scenario": None, "out": str(out), "timestep": 1e-3, "gravity": False, "contact": False}
    )
    assert cli.cmd_export_mjcf(parser_args) == 0
    assert mujoco.MjModel.from_xml_path(str(out)).nv == 6

    monkeypatch.setitem(__import__("sys").modules, "mujoco", None)
    args = type("A", (), {"links": [3], "cases": None, "timestep": 1e-3, "json": False})
    with pytest.raises(SystemExit) as exc:
        cli.cmd_validate(args)
    assert exc.value.code == 2
    assert "pip install -e '.[mujoco]'" in capsys.readouterr().err
