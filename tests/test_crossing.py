"""The body-crossing test (snakepath.model.crossing) against an independent one, and the gym
environment's termination on it."""

import itertools

import numpy as np
import pytest

from snakepath.model.crossing import crosses_itself
from snakepath.model.kinematics import joint_positions


def _crosses_by_solving(x, half_length=0.07):
    """Independent: the body from the package's kinematics (eq. (1)-(8), at a position and size),
    each pair of non-adjacent links intersected by solving ``a + s (b - a) = c + t (d - c)``."""
    pts = joint_positions(np.asarray(x, dtype=float), half_length)
    n = len(pts) - 1
    for i, j in itertools.combinations(range(n), 2):
        if j < i + 2:
            continue
        a, b, c, d = pts[i], pts[i + 1], pts[j], pts[j + 1]
        m = np.column_stack([b - a, c - d])
        if abs(np.linalg.det(m)) < 1e-12:
            continue
        s, t = np.linalg.solve(m, c - a)
        if 0.0 < s < 1.0 and 0.0 < t < 1.0:
            return True
    return False


def test_the_kernel_agrees_with_solving_every_pair_on_random_shapes():
    rng = np.random.default_rng(7)
    seen = {True: 0, False: 0}
    for _ in range(600):
        n = int(rng.integers(3, 9))
        x = np.concatenate([rng.uniform(-3.0, 3.0, n - 1), rng.uniform(-np.pi, np.pi, 1), rng.normal(size=2)])
        expected = _crosses_by_solving(x)
        assert crosses_itself(x) == expected, x
        seen[expected] += 1
    assert seen[True] > 50 and seen[False] > 50  # both kinds were tried


def test_straight_and_gait_shapes_do_not_cross_and_a_curl_does():
    assert not crosses_itself(np.zeros(12))
    eta = np.arange(9) * 0.7
    assert not crosses_itself(np.concatenate([0.52 * np.sin(eta), [0.3, 1.0, -2.0]]))  # the serpenoid (43)
    assert crosses_itself([2.6, 2.6, 2.6, 0.0, 0.0, 0.0])  # links 1 and 3 of four, curled
    assert not crosses_itself([2.0, 2.0, 0.0, 0.0, 0.0])  # three links: no non-adjacent pair crosses


def test_heading_and_position_do_not_matter():
    x = np.array([2.6, 2.6, 2.6, 0.0, 0.0, 0.0])
    for heading, p in [(1.0, (3.0, -2.0)), (-2.5, (0.0, 10.0))]:
        assert crosses_itself(np.concatenate([x[:3], [heading], p]))


def test_a_bad_state_is_refused():
    with pytest.raises(ValueError, match="N\\+2 >= 4"):
        crosses_itself([0.0, 0.0, 0.0])


def _fold(env, steps=400):
    """Drive every joint to its torque limit one way; the reason the episode ended, or None."""
    env.reset(seed=0)
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(np.ones(env.action_space.shape))
        if terminated or truncated:
            return info.get("termination")
    return None


def test_the_env_ends_an_episode_when_the_body_crosses_itself():
    gym = pytest.importorskip("gymnasium")  # noqa: F841
    from snakepath.gym import EnvConfigError, SnakePathEnv

    ended = SnakePathEnv(max_cross_track=50.0)
    reason = _fold(ended)
    assert reason is not None and "crossed" in reason
    assert crosses_itself(ended.unwrapped.batch.REC_X[0, ended.unwrapped.batch.TICK[0], : ended.task.nq])
    allowed = _fold(SnakePathEnv(max_cross_track=50.0, body_crossing="allow"))
    assert allowed is None or "crossed" not in allowed
    with pytest.raises(EnvConfigError, match="body_crossing must be one of"):
        SnakePathEnv(body_crossing="bounce")
