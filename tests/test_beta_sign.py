"""READING-NOTES 6: the paper says beta_i(q_a) < 0 in every configuration (Section II.E) and
builds eq. (58) on sum(beta) != 0. Findings (docs/beta-sign.md):

* the individual claim is false for N >= 3: beta_i > 0 in many bent configurations;
* the sum is negative in every configuration we sampled or searched, which is what (58) needs.
"""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from snakepath import SnakeRobot


def _beta(robot, q):
    x = np.zeros(robot.n_coordinates)
    x[: robot.n_links - 1] = q
    return robot.partial_linearization(x, np.zeros_like(x)).beta


@st.composite
def robots_and_shapes(draw):
    n = draw(st.integers(min_value=2, max_value=20))
    inertia_ratio = draw(st.floats(min_value=1e-3, max_value=10.0))  # J / (m l^2)
    robot = SnakeRobot(n, 0.5, 0.15, inertia_ratio * 0.5 * 0.15**2)
    q = draw(st.lists(st.floats(min_value=-np.pi, max_value=np.pi), min_size=n - 1, max_size=n - 1))
    return robot, np.array(q)


@settings(max_examples=400, deadline=None)
@given(robots_and_shapes())
def test_sum_of_beta_is_negative(case):
    robot, q = case
    assert _beta(robot, q).sum() < 0


def test_straight_body_has_all_beta_negative():
    for n in range(2, 21):
        assert (_beta(SnakeRobot.paper().replace(n_links=n), np.zeros(n - 1)) < 0).all()


def test_individual_beta_is_not_always_negative():
    """A counterexample to the paper's claim, on the paper's own robot."""
    robot = SnakeRobot.paper()
    beta = _beta(robot, np.array([2.9, 3.0, 0.0]))
    assert beta.max() > 0.05, beta
    assert beta.sum() < 0


def test_sign_statistics_on_the_paper_robot():
    rng = np.random.default_rng(6)
    robot = SnakeRobot.paper()
    betas = np.array([_beta(robot, rng.uniform(-np.pi, np.pi, 3)) for _ in range(3000)])
    assert (betas.max(axis=1) > 0).mean() > 0.05  # the claim fails often
    assert betas.sum(axis=1).max() < -0.3  # the sum stays well away from zero
