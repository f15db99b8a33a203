"""Dynamics, eq. (9)-(30): mass matrix, Coriolis, friction, PFL, each against an
independent construction (Jacobians, finite differences of the Lagrangian, energy balance)."""

from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snakepath import CoulombFriction, FrictionModel, NoFriction, SnakeRobot, ViscousFriction
from snakepath.model import dynamics, kinematics

N_LINKS = st.integers(min_value=2, max_value=12)
SEEDS = st.integers(min_value=0, max_value=2**32 - 1)


@dataclass(frozen=True)
class DirectionalFriction(FrictionModel):
    """A user-written law: different tangential coefficients forwards and backwards."""

    forward: float
    backward: float
    cn: float

    def link_forces(self, v_t, v_n, link_mass):
        return np.where(v_t > 0, self.forward, self.backward) * v_t, self.cn * v_n


FRICTIONS = [
    NoFriction(),
    ViscousFriction(ct=1.0, cn=10.0),
    CoulombFriction(mu_t=0.1, mu_n=0.6, smoothing=0.0),
    CoulombFriction(mu_t=0.1, mu_n=0.6, smoothing=1e-2),
    ViscousFriction(ct=0.5, cn=3.0) + CoulombFriction(mu_t=0.2, mu_n=0.4, smoothing=1e-3),
    DirectionalFriction(forward=0.5, backward=4.0, cn=8.0),
]


def _setup(n, seed, friction=None):
    rng = np.random.default_rng(seed)
    robot = SnakeRobot(
        n,
        rng.uniform(0.1, 2),
        rng.uniform(0.05, 0.5),
        rng.uniform(1e-4, 0.1),
        friction if friction is not None else ViscousFriction(rng.uniform(0, 3), rng.uniform(0, 30)),
    )
    x = np.concatenate([rng.uniform(-np.pi, np.pi, n), rng.normal(size=2)])
    return robot, x, rng.normal(size=n + 2), rng


@settings(max_examples=60, deadline=None)
@given(N_LINKS, SEEDS)
def test_mass_matrix_is_spd_and_equals_the_jacobian_sum(n, seed):
    robot, x, _, _ = _setup(n, seed)
    M = robot.mass_matrix(x)
    np.testing.assert_allclose(M, M.T, atol=1e-14)
    assert np.linalg.eigvalsh(M).min() > 0
    jac = robot.link_jacobians(x)
    dtheta_dx = np.hstack([kinematics.angle_map(n), np.zeros((n, 2))])
    independent = robot.mass * np.einsum("kai,kaj->ij", jac, jac) + robot.inertia * dtheta_dx.T @ dtheta_dx
    np.testing.assert_allclose(M, independent, atol=1e-12 * np.abs(M).max())


@settings(max_examples=40, deadline=None)
@given(N_LINKS, SEEDS)
def test_kinetic_energy_matches_eq9_link_by_link(n, seed):
    robot, x, xdot, _ = _setup(n, seed)
    assert robot.kinetic_energy(x, xdot) == pytest.approx(
        dynamics.kinetic_energy_direct(x, xdot, robot), rel=1e-12
    )


@settings(max_examples=40, deadline=None)
@given(N_LINKS, SEEDS)
def test_coriolis_equals_euler_lagrange_by_finite_differences(n, seed):
    """C xdot = (dM/dt) xdot - 1/2 d/dx (xdot^T M xdot), the Euler-Lagrange terms of eq. (10)."""
    robot, x, xdot, _ = _setup(n, seed)
    h = 1e-6
    dM_dt = (robot.mass_matrix(x + h * xdot) - robot.mass_matrix(x - h * xdot)) / (2 * h)
    grad = np.empty(n + 2)
    for k in range(n + 2):
        e = np.zeros(n + 2)
        e[k] = h
        grad[k] = (robot.kinetic_energy(x + e, xdot) - robot.kinetic_energy(x - e, xdot)) / (2 * h)
    expected = dM_dt @ xdot - grad
    np.testing.assert_allclose(
        robot.coriolis_forces(x, xdot), expected, atol=1e-7 * (1 + np.abs(expected).max())
    )


@pytest.mark.parametrize("friction", FRICTIONS, ids=lambda f: type(f).__name__)
@settings(max_examples=30, deadline=None)
@given(n=N_LINKS, seed=SEEDS)
def test_friction_forces_are_eq18_and_never_inject_power(friction, n, seed):
    robot, x, xdot, _ = _setup(n, seed, friction)
    jac = robot.link_jacobians(x)
    f_global = dynamics.link_friction_global(x, xdot, robot)
    np.testing.assert_allclose(
        robot.friction_forces(x, xdot), np.einsum("kai,ka->i", jac, f_global), atol=1e-10
    )
    assert robot.friction_power(x, xdot) <= 1e-12


@settings(max_examples=40, deadline=None)
@given(N_LINKS, SEEDS)
def test_viscous_friction_power_closed_form(n, seed):
    robot, x, xdot, _ = _setup(n, seed)
    v_t, v_n = kinematics.link_frame_velocities(x, xdot, robot.half_length)
    expected = -np.sum(robot.friction.ct * v_t**2 + robot.friction.cn * v_n**2)
    assert robot.friction_power(x, xdot) == pytest.approx(expected, rel=1e-10, abs=1e-14)


@pytest.mark.parametrize("friction", FRICTIONS[:2] + FRICTIONS[3:5], ids=lambda f: type(f).__name__)
@settings(max_examples=25, deadline=None)
@given(n=N_LINKS, seed=SEEDS)
def test_energy_balance(friction, n, seed):
    """dE/dt = tau . q_a_dot + friction power along the forward dynamics."""
    robot, x, xdot, rng = _setup(n, seed, friction)
    tau = rng.normal(size=n - 1)
    xddot = robot.forward_dynamics(x, xdot, tau)
    h = 1e-6
    dE = (
        robot.kinetic_energy(x + h * xdot, xdot + h * xddot)
        - robot.kinetic_energy(x - h * xdot, xdot - h * xddot)
    ) / (2 * h)
    expected = tau @ xdot[: n - 1] + robot.friction_power(x, xdot)
    assert dE == pytest.approx(expected, rel=1e-6, abs=1e-7)


@settings(max_examples=40, deadline=None)
@given(N_LINKS, SEEDS)
def test_inverse_dynamics_inverts_forward_dynamics(n, seed):
    robot, x, xdot, rng = _setup(n, seed)
    tau = rng.normal(size=n - 1)
    Q = robot.inverse_dynamics(x, xdot, robot.forward_dynamics(x, xdot, tau))
    np.testing.assert_allclose(Q[: n - 1], tau, atol=1e-9)
    np.testing.assert_allclose(Q[n - 1 :], 0.0, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(N_LINKS, SEEDS)
def test_partial_feedback_linearization(n, seed):
    """Eq. (24) gives q_a_ddot = vartheta (25); the rest follows (28)-(30)."""
    robot, x, xdot, rng = _setup(n, seed)
    vartheta = rng.normal(size=n - 1)
    tau = robot.linearizing_torque(x, xdot, vartheta)
    xddot = robot.forward_dynamics(x, xdot, tau)
    np.testing.assert_allclose(xddot[: n - 1], vartheta, atol=1e-8)
    pfl = robot.partial_linearization(x, xdot)
    assert xddot[n - 1] == pytest.approx(pfl.f_theta + pfl.beta @ vartheta, abs=1e-8)
    assert xddot[n] == pytest.approx(pfl.f_x, abs=1e-9)
    assert xddot[n + 1] == pytest.approx(pfl.f_y, abs=1e-9)
    # C(q_a) = [beta; 0; 0] (eq. 26): the joints do not push the CM directly (Remark II).
    M = robot.mass_matrix(x)
    np.testing.assert_allclose(M[n:, : n - 1], 0.0)
    # f_x, f_y are friction only: zero without friction.
    frictionless = robot.replace(friction=NoFriction())
    free = frictionless.partial_linearization(x, xdot)
    assert free.f_x == 0.0 and free.f_y == 0.0


def test_beta_depends_only_on_the_shape():
    robot = SnakeRobot.paper()
    x = np.array([0.4, -0.7, 0.2, 1.3, 5.0, -2.0])
    other = x.copy()
    other[3:] = [-2.0, 0.3, 0.9]
    v = np.arange(6.0)
    np.testing.assert_allclose(
        robot.partial_linearization(x, v).beta, robot.partial_linearization(other, 0 * v).beta, atol=1e-15
    )
