"""Euler-Lagrange dynamics of the snake, eq. (9)-(11) and (18), and the partial feedback
linearization of eq. (20)-(30).

These are the *readable reference* implementation: vectorized NumPy, no loops over links.
Each function takes ``robot``, anything with ``n_links, mass, half_length, inertia,
friction`` (normally a :class:`snakepath.SnakeRobot`).

Structure used throughout (derivation in ``docs/model.md``): because the link centres are
measured from the CM, the kinetic energy (9) splits into ``1/2 N m |p_dot|^2`` plus a
rotational part, so ``M = blockdiag(M_a, N m I_2)`` with

    M_a = T^T (J I + m l^2 V o cos(theta_i - theta_j)) T,     V = K^T K,

and the Coriolis/centrifugal forces are ``T^T m l^2 (V o sin(theta_i - theta_j)) dtheta^2``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .kinematics import (
    angle_map,
    centre_offsets,
    link_angles,
    link_frame_velocities,
    link_positions,
    link_velocities,
)


def _gram(n: int) -> np.ndarray:
    K = centre_offsets(n)
    return K.T @ K


def _link_inertia(theta: np.ndarray, robot) -> np.ndarray:
    """Inertia in absolute link angles, ``J I + m l^2 V o cos(theta_i - theta_j)``, (N, N)."""
    n = robot.n_links
    diff = theta[:, None] - theta[None, :]
    return robot.inertia * np.eye(n) + robot.mass * robot.half_length**2 * _gram(n) * np.cos(diff)


def mass_matrix(x: np.ndarray, robot) -> np.ndarray:
    """Inertia matrix ``M(q_a)`` of eq. (11), symmetric positive definite, shape (N+2, N+2).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    ndarray, shape (N+2, N+2)
        ``M(q_a)``, kg m^2 in the angular block, kg in the CM block.
    """
    x = np.asarray(x, dtype=float)
    n = robot.n_links
    T = angle_map(n)
    M = np.zeros((n + 2, n + 2))
    M[:n, :n] = T.T @ _link_inertia(link_angles(x), robot) @ T
    M[n, n] = M[n + 1, n + 1] = n * robot.mass
    return M


def coriolis_forces(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """Coriolis and centrifugal forces ``C(x, x_dot) x_dot`` of eq. (11), shape (N+2,).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    ndarray, shape (N+2,)
        ``C(x, x_dot) x_dot``.
    """
    x = np.asarray(x, dtype=float)
    n = robot.n_links
    theta = link_angles(x)
    dtheta = link_angles(np.asarray(xdot, dtype=float))
    diff = theta[:, None] - theta[None, :]
    c_theta = robot.mass * robot.half_length**2 * (_gram(n) * np.sin(diff)) @ dtheta**2
    out = np.zeros(n + 2)
    out[:n] = angle_map(n).T @ c_theta
    return out


def link_friction_global(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """Friction vector of every link in the global frame, ``R_i f^{link,i}`` (eq. 17), (N, 2).

    It points along the velocity it resists; the force on the link is its negative.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    ndarray, shape (N, 2)
        One row per link (tail first), N.
    """
    v_t, v_n = link_frame_velocities(x, xdot, robot.half_length)
    f_t, f_n = robot.friction.link_forces(v_t, v_n, robot.mass)
    theta = link_angles(x)
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([c * f_t - s * f_n, s * f_t + c * f_n], axis=-1)


def friction_forces(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """Generalized friction forces ``tau_f = sum_i J_i^T f^{link,i}_global`` (eq. 18), (N+2,).

    Computed without forming the Jacobians: the angular part is
    ``T^T l (-sin(theta) o K^T f_x + cos(theta) o K^T f_y)``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    ndarray, shape (N+2,)
        ``tau_f``, N m on the angles, N on the CM.
    """
    x = np.asarray(x, dtype=float)
    n = robot.n_links
    f = link_friction_global(x, xdot, robot)
    theta = link_angles(x)
    K = centre_offsets(n)
    on_theta = robot.half_length * (-np.sin(theta) * (K.T @ f[:, 0]) + np.cos(theta) * (K.T @ f[:, 1]))
    out = np.empty(n + 2)
    out[:n] = angle_map(n).T @ on_theta
    out[n] = f[:, 0].sum()
    out[n + 1] = f[:, 1].sum()
    return out


def friction_power(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """Power delivered by ground friction, ``-tau_f . x_dot`` in W (never positive).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    float
        Power, W, ``<= 0``.
    """
    return -float(friction_forces(x, xdot, robot) @ np.asarray(xdot, dtype=float))


def bias_forces(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """``h = C(x, x_dot) x_dot + tau_f`` so that ``M x_ddot + h = B tau`` (eq. 11), (N+2,).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    ndarray, shape (N+2,)
        ``h``.
    """
    return coriolis_forces(x, xdot, robot) + friction_forces(x, xdot, robot)


def forward_dynamics(x: np.ndarray, xdot: np.ndarray, tau: np.ndarray, robot) -> np.ndarray:
    """Accelerations ``x_ddot = M^{-1} (B tau - h)`` (eq. 11), shape (N+2,).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    tau : array_like, shape (N-1,)
        Joint torques, N m.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    ndarray, shape (N+2,)
        ``x_ddot``.
    """
    n = robot.n_links
    tau = np.asarray(tau, dtype=float)
    if tau.shape != (n - 1,):
        raise ValueError(f"tau must have shape ({n - 1},) for {n} links (got {tau.shape})")
    rhs = -bias_forces(x, xdot, robot)
    rhs[: n - 1] += tau
    return np.linalg.solve(mass_matrix(x, robot), rhs)


def inverse_dynamics(x: np.ndarray, xdot: np.ndarray, xddot: np.ndarray, robot) -> np.ndarray:
    """Generalized force ``Q = M x_ddot + h`` that produces ``x_ddot``, shape (N+2,).

    ``Q[:N-1]`` are the joint torques; ``x_ddot`` is reachable with the robot's actuators only
    if ``Q[N-1:]`` vanishes (the system is underactuated, eq. 21).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    xddot : array_like, shape (N+2,)
        Accelerations, rad/s^2 and m/s^2.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    ndarray, shape (N+2,)
        ``Q``.
    """
    return mass_matrix(x, robot) @ np.asarray(xddot, dtype=float) + bias_forces(x, xdot, robot)


class PartialLinearization(NamedTuple):
    """Drift and input coupling of the unactuated coordinates, eq. (26)-(30).

    ``theta_N_ddot = f_theta + beta @ vartheta``, ``p_x_ddot = f_x``, ``p_y_ddot = f_y``.

    Parameters
    ----------
    f_theta : float
        Drift of the head-angle acceleration, rad/s^2.
    f_x : float
        CM acceleration along x, m/s^2 (eq. 29).
    f_y : float
        CM acceleration along y, m/s^2 (eq. 30).
    beta : ndarray, shape (N-1,)
        Coupling of the joint accelerations into ``theta_N_ddot`` (eq. 28).
    """

    f_theta: float
    f_x: float
    f_y: float
    beta: np.ndarray


def _blocks(x, xdot, robot):
    n = robot.n_links
    M = mass_matrix(x, robot)
    h = bias_forces(x, xdot, robot)
    a, u = slice(0, n - 1), slice(n - 1, n + 2)
    return M[a, a], M[a, u], M[u, a], M[u, u], h[a], h[u]


def partial_linearization(x: np.ndarray, xdot: np.ndarray, robot) -> PartialLinearization:
    """``D = -m22^{-1} h2 = [f_theta, f_x, f_y]`` and ``beta``, the first row of
    ``C = -m22^{-1} m21`` (eq. 22, 26). ``h`` holds Coriolis *and* friction terms (eq. 20-21).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    PartialLinearization
        ``(f_theta, f_x, f_y, beta)``.
    """
    _, _, m21, m22, _, h2 = _blocks(x, xdot, robot)
    drift = -np.linalg.solve(m22, h2)
    coupling = -np.linalg.solve(m22, m21)
    return PartialLinearization(float(drift[0]), float(drift[1]), float(drift[2]), coupling[0].copy())


def linearizing_torque(x: np.ndarray, xdot: np.ndarray, vartheta: np.ndarray, robot) -> np.ndarray:
    """Joint torques of eq. (24) that make ``q_a_ddot = vartheta`` (eq. 25), shape (N-1,).

    ``psi = (m11 - m12 m22^{-1} m21) vartheta - m12 m22^{-1} h2 + h1``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    vartheta : array_like, shape (N-1,)
        Commanded joint accelerations ``q_a_ddot`` (eq. 25), rad/s^2.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    ndarray, shape (N-1,)
        ``psi``, N m.
    """
    m11, m12, m21, m22, h1, h2 = _blocks(x, xdot, robot)
    schur = m11 - m12 @ np.linalg.solve(m22, m21)
    return schur @ np.asarray(vartheta, dtype=float) - m12 @ np.linalg.solve(m22, h2) + h1


def kinetic_energy(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """Kinetic energy (9), J: ``1/2 x_dot^T M x_dot``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    float
        J.
    """
    xdot = np.asarray(xdot, dtype=float)
    return 0.5 * float(xdot @ mass_matrix(x, robot) @ xdot)


def kinetic_energy_direct(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """Kinetic energy summed link by link as written in eq. (9), J (independent of ``M``).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    float
        J.
    """
    v = link_velocities(x, xdot, robot.half_length)
    dtheta = link_angles(np.asarray(xdot, dtype=float))
    return 0.5 * robot.mass * float(np.sum(v**2)) + 0.5 * robot.inertia * float(np.sum(dtheta**2))


def linear_momentum(xdot: np.ndarray, robot) -> np.ndarray:
    """Total linear momentum ``N m p_dot``, kg m/s, shape (2,).

    Parameters
    ----------
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    ndarray, shape (2,)
        kg m/s.
    """
    n = robot.n_links
    return n * robot.mass * np.asarray(xdot, dtype=float)[n : n + 2]


def angular_momentum(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """Angular momentum about the world origin, kg m^2/s: ``sum m p_i x v_i + J dtheta_i``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia, friction``.

    Returns
    -------
    float
        kg m^2/s.
    """
    p = link_positions(x, robot.half_length)
    v = link_velocities(x, xdot, robot.half_length)
    dtheta = link_angles(np.asarray(xdot, dtype=float))
    orbital = np.sum(p[:, 0] * v[:, 1] - p[:, 1] * v[:, 0])
    return float(robot.mass * orbital + robot.inertia * dtheta.sum())
