"""Kinematics, eq. (1)-(8) and (19): closure, CM, finite differences."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from snakepath import SnakeRobot
from snakepath.model import kinematics

N_LINKS = st.integers(min_value=2, max_value=12)
SEEDS = st.integers(min_value=0, max_value=2**32 - 1)


def _robot_and_state(n, seed):
    rng = np.random.default_rng(seed)
    robot = SnakeRobot(n, rng.uniform(0.1, 2), rng.uniform(0.05, 0.5), rng.uniform(1e-4, 0.1))
    x = np.concatenate([rng.uniform(-np.pi, np.pi, n), rng.normal(size=2)])
    xdot = rng.normal(size=n + 2)
    return robot, x, xdot


@settings(max_examples=60, deadline=None)
@given(N_LINKS, SEEDS)
def test_chain_closes_and_cm_is_the_mean(n, seed):
    robot, x, _ = _robot_and_state(n, seed)
    theta = robot.link_angles(x)
    centres = robot.link_positions(x)
    direction = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    head_ends = centres + robot.half_length * direction
    tail_ends = centres - robot.half_length * direction
    np.testing.assert_allclose(head_ends[:-1], tail_ends[1:], atol=1e-12)
    np.testing.assert_allclose(centres.mean(axis=0), x[n:], atol=1e-12)
    points = robot.joint_positions(x)
    np.testing.assert_allclose(np.linalg.norm(np.diff(points, axis=0), axis=1), 2 * robot.half_length)
    np.testing.assert_allclose(robot.head_position(x), head_ends[-1], atol=1e-12)
    np.testing.assert_allclose(robot.tail_position(x), tail_ends[0], atol=1e-12)


def test_link_angles_eq1_and_relative_joint_angles():
    x = np.array([0.1, 0.2, 0.3, 0.4, 0.0, 0.0])  # N = 4
    theta = kinematics.link_angles(x)
    np.testing.assert_allclose(theta, [1.0, 0.9, 0.7, 0.4])
    # q_i = theta_i - theta_{i+1}
    np.testing.assert_allclose(theta[:-1] - theta[1:], x[:3])


def test_straight_robot_along_x():
    robot = SnakeRobot(3, 1.0, 0.5, 0.1)
    centres = robot.link_positions(robot.straight_state(position=(2.0, -1.0)))
    np.testing.assert_allclose(centres, [[1.0, -1.0], [2.0, -1.0], [3.0, -1.0]], atol=1e-14)
    # the tail is link 1 and the head link N: head at the +x end when theta_N = 0
    np.testing.assert_allclose(robot.head_position(robot.straight_state()), [1.5, 0.0], atol=1e-14)


@settings(max_examples=60, deadline=None)
@given(N_LINKS, SEEDS)
def test_link_velocities_match_finite_differences(n, seed):
    robot, x, xdot = _robot_and_state(n, seed)
    h = 1e-6
    fd = (robot.link_positions(x + h * xdot) - robot.link_positions(x - h * xdot)) / (2 * h)
    np.testing.assert_allclose(robot.link_velocities(x, xdot), fd, atol=1e-8)


@settings(max_examples=60, deadline=None)
@given(N_LINKS, SEEDS)
def test_jacobians_match_finite_differences_and_velocities(n, seed):
    robot, x, xdot = _robot_and_state(n, seed)
    jac = robot.link_jacobians(x)
    h = 1e-6
    fd = np.empty_like(jac)
    for j in range(n + 2):
        e = np.zeros(n + 2)
        e[j] = h
        fd[:, :, j] = (robot.link_positions(x + e) - robot.link_positions(x - e)) / (2 * h)
    np.testing.assert_allclose(jac, fd, atol=1e-8)
    np.testing.assert_allclose(jac @ xdot, robot.link_velocities(x, xdot), atol=1e-12)


def test_batched_states_match_single_states(rng):
    robot = SnakeRobot(5, 0.5, 0.1, 1e-3)
    xs = rng.normal(size=(7, 7))
    batched = robot.link_positions(xs)
    for k in range(7):
        np.testing.assert_allclose(batched[k], robot.link_positions(xs[k]))
