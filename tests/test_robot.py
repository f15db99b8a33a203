"""Construction and validation of SnakeRobot and the friction models."""

import math

import numpy as np
import pytest

from snakepath import CoulombFriction, FrictionSum, NoFriction, SnakeRobot, ViscousFriction


def test_paper_robot_matches_section_v():
    r = SnakeRobot.paper()
    assert (r.n_links, r.mass, r.half_length, r.inertia) == (4, 0.5, 0.15, 0.0016)
    assert r.friction == ViscousFriction(ct=1.0, cn=10.0)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(n_links=1), "n_links"),
        (dict(n_links=0), "n_links"),
        (dict(n_links=4.0), "n_links"),
        (dict(n_links=True), "n_links"),
        (dict(mass=0.0), "mass"),
        (dict(mass=-1.0), "mass"),
        (dict(mass=math.nan), "mass"),
        (dict(half_length=math.inf), "half_length"),
        (dict(half_length="0.1"), "half_length"),
        (dict(inertia=-1e-3), "inertia"),
        (dict(friction=3.0), "friction"),
    ],
)
def test_bad_parameters_name_the_parameter(kwargs, name):
    params = dict(n_links=4, mass=0.5, half_length=0.15, inertia=0.0016, friction=NoFriction())
    params.update(kwargs)
    with pytest.raises((ValueError, TypeError), match=name):
        SnakeRobot(**params)


@pytest.mark.parametrize(
    "factory, name",
    [
        (lambda: ViscousFriction(ct=-1.0, cn=1.0), "ct"),
        (lambda: ViscousFriction(ct=1.0, cn=math.nan), "cn"),
        (lambda: CoulombFriction(mu_t=-0.1, mu_n=0.5), "mu_t"),
        (lambda: CoulombFriction(mu_t=0.1, mu_n=0.5, smoothing=-1e-3), "smoothing"),
        (lambda: CoulombFriction(mu_t=0.1, mu_n=0.5, g=0.0), "g"),
    ],
)
def test_bad_friction_names_the_coefficient(factory, name):
    with pytest.raises(ValueError, match=name):
        factory()


def test_robot_is_immutable():
    r = SnakeRobot.paper()
    with pytest.raises(AttributeError):
        r.mass = 1.0  # type: ignore[misc]


def test_friction_models_add():
    total = ViscousFriction(1.0, 10.0) + CoulombFriction(0.1, 0.5, smoothing=1e-3)
    assert isinstance(total, FrictionSum) and len(total.models) == 2
    total3 = total + ViscousFriction(0.5, 0.5)
    assert len(total3.models) == 3
    v_t, v_n = np.array([1.0, -2.0]), np.array([0.5, 0.0])
    f_t, f_n = total3.link_forces(v_t, v_n, 0.5)
    expect_t = 1.5 * v_t + 0.5 * 9.81 * 0.1 * np.tanh(v_t / 1e-3)
    np.testing.assert_allclose(f_t, expect_t)
    np.testing.assert_allclose(f_n, 10.5 * v_n + 0.5 * 9.81 * 0.5 * np.tanh(v_n / 1e-3))


def test_exact_coulomb_is_the_sign_law_with_given_gravity():
    f = CoulombFriction(mu_t=0.2, mu_n=0.6, smoothing=0.0, g=1.62)
    f_t, f_n = f.link_forces(np.array([3.0, -1e-9, 0.0]), np.array([-2.0, 0.0, 1.0]), 2.0)
    np.testing.assert_allclose(f_t, [2 * 1.62 * 0.2, -2 * 1.62 * 0.2, 0.0])
    np.testing.assert_allclose(f_n, [-2 * 1.62 * 0.6, 0.0, 2 * 1.62 * 0.6])
    assert not f.is_smooth


def test_state_shape_is_checked():
    r = SnakeRobot.paper()
    with pytest.raises(ValueError, match="6 entries"):
        r.mass_matrix(np.zeros(5))
    with pytest.raises(ValueError, match="tau"):
        r.forward_dynamics(np.zeros(6), np.zeros(6), np.zeros(4))
