import numpy as np
import pytest

from snakepath import SnakeRobot, ViscousFriction


def random_robot(rng, n_links, friction=None):
    return SnakeRobot(
        n_links=n_links,
        mass=rng.uniform(0.1, 2.0),
        half_length=rng.uniform(0.05, 0.5),
        inertia=rng.uniform(1e-4, 1e-1),
        friction=friction
        if friction is not None
        else ViscousFriction(ct=rng.uniform(0, 3), cn=rng.uniform(0, 30)),
    )


def random_state(rng, robot, angle=np.pi, speed=1.0):
    n = robot.n_links
    x = np.concatenate([rng.uniform(-angle, angle, n), rng.normal(size=2)])
    xdot = speed * rng.normal(size=n + 2)
    return x, xdot


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


import os  # noqa: E402

from hypothesis import settings  # noqa: E402

# The suite's workers (pytest -n 2) already use both cores: no kernel is compiled aside in a
# forked process (snakepath._aside.compile_aside) unless a test asks for it.
os.environ.setdefault("SNAKEPATH_COMPILE_ASIDE", "0")

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
