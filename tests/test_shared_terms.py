"""The closed loop computes the link angles and, when the plant is the controller's model, the
friction forces once per call (snakepath.model.kernels.plant_after_model_rows): its
accelerations must equal, to the bit, the plant's forward dynamics under the loop's torques."""

import numpy as np
import pytest

from snakepath import CoulombFriction, SnakeRobot, ViscousFriction
from snakepath.control import VHCController
from snakepath.fast import CompiledLoop
from snakepath.model.kernels import ROW_TAU, forward_dynamics_kernel, make_work
from snakepath.model.packing import same_model

GROUND = ViscousFriction(0.5, 5.0) + CoulombFriction(0.05, 0.3, 0.0055)


def loop_and_states(plant, model, count=5, seed=3):
    controller = VHCController(model)
    loop = CompiledLoop(plant, controller)
    rng = np.random.default_rng(seed)
    n, nq = plant.n_links, plant.n_links + 2
    states = []
    for _ in range(count):
        x = np.concatenate([rng.uniform(-0.6, 0.6, n - 1), rng.uniform(-1, 1, 3)])
        v = rng.uniform(-0.05, 0.05, nq)
        states.append(np.concatenate([x, v, controller.initial_state(x, v)]))
    return loop, states


@pytest.mark.parametrize(
    "model_friction",
    [None, ViscousFriction(0.7, 4.0) + CoulombFriction(0.05, 0.3, 0.0055), ViscousFriction(0.5, 5.0)],
    ids=["plant-is-model", "other-coulomb", "viscous-model"],
)
def test_accelerations_equal_the_plants_forward_dynamics_to_the_bit(model_friction):
    plant = SnakeRobot(6, 1.0, 0.07, 0.0016, GROUND)
    model = plant if model_friction is None else SnakeRobot(6, 1.0, 0.07, 0.0016, model_friction)
    loop, states = loop_and_states(plant, model)
    assert same_model(loop.pp, loop.pc) == (model_friction is None)
    nq = plant.n_links + 2
    out, ref, W = np.empty(len(states[0])), np.empty(nq), make_work(plant.n_links)
    for s in states:
        assert loop.rhs_into(0.3, s, out) == 0
        forward_dynamics_kernel(s[:nq], s[nq : 2 * nq], loop.work[ROW_TAU, :5].copy(), loop.pp, W, ref)
        np.testing.assert_array_equal(out[nq : 2 * nq], ref)


def test_same_model_is_entry_for_entry():
    p = np.array([1.0, 0.07, 0.0, 0.5, 5.0, 1.0, 0.05, 0.3, 0.0055, 9.81])
    assert same_model(p, p.copy())
    for i, value in ((2, -0.0), (8, np.nan), (4, 5.000000000000001)):
        q = p.copy()
        q[i] = value
        assert not same_model(p, q)
    assert not same_model(p, p[:6])
