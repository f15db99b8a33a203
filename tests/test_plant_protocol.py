"""Every plant of the package is a :class:`snakepath.sim.plant.Plant`: it declares the protocol,
passes ``isinstance`` (runtime_checkable), and behaves as it says: ``set_state`` then ``state``
round-trips, ``step`` advances ``time`` by ``timestep`` per step, ``with plant:`` returns it."""

from __future__ import annotations

import numpy as np
import pytest

from snakepath import SnakeRobot
from snakepath.sim.plant import Plant, SnakePlant
from snakepath.sim.sensors import Actuators


def _snake(robot):
    return SnakePlant(robot, Actuators(), 1e-9, 1e-10, timestep=0.01)


def _reference(robot):
    from snakepath.mujoco.plant import ReferencePlant

    return ReferencePlant(robot, timestep=0.01, rtol=1e-9, atol=1e-10)


def _mujoco(robot):
    pytest.importorskip("mujoco")
    from snakepath.mujoco.plant import MujocoPlant

    return MujocoPlant(robot, timestep=0.01)


def _mujoco_contact(robot):
    pytest.importorskip("mujoco")
    from snakepath.mujoco.contact import MujocoContactPlant

    return MujocoContactPlant(robot, timestep=0.01)


PLANTS = {"snake": _snake, "reference": _reference, "mujoco": _mujoco, "mujoco-contact": _mujoco_contact}


@pytest.fixture(params=sorted(PLANTS))
def plant(request):
    return PLANTS[request.param](SnakeRobot.paper())


def test_every_plant_declares_and_satisfies_the_protocol(plant):
    assert isinstance(plant, Plant)
    assert Plant in type(plant).__mro__  # declared, not only matching by shape


def test_set_state_then_state_round_trips(plant):
    n = plant.robot.n_links if hasattr(plant, "robot") else plant.n
    x = np.zeros(n + 2)
    x[: n - 1] = [0.2, -0.1, 0.3, -0.25, 0.15, 0.05, -0.2, 0.1, -0.05][: n - 1]
    x[n - 1], x[n], x[n + 1] = 0.4, 1.5, -2.0
    xdot = np.linspace(-0.3, 0.3, n + 2)
    plant.set_state(x, xdot, 1.25)
    got_x, got_xdot = plant.state()
    np.testing.assert_allclose(got_x, x, atol=1e-12)
    np.testing.assert_allclose(got_xdot, xdot, atol=1e-12)
    assert plant.time == pytest.approx(1.25)


def test_step_advances_time_by_the_timestep(plant):
    n = plant.robot.n_links if hasattr(plant, "robot") else plant.n
    x = np.zeros(n + 2)
    x[: n - 1] = 0.1
    plant.set_state(x, np.zeros(n + 2), 0.5)
    with plant as entered:
        assert entered is plant
        plant.step(np.full(n - 1, 0.5))
        assert plant.time == pytest.approx(0.5 + plant.timestep, abs=1e-12)
        plant.step(np.full(n - 1, 0.5), 3)
    assert plant.time == pytest.approx(0.5 + 4 * plant.timestep, abs=1e-12)
    x1, _ = plant.state()
    assert np.all(np.isfinite(x1)) and not np.allclose(x1[: n - 1], x[: n - 1])  # the torque moved it
