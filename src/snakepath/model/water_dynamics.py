"""The underwater snake's equations of motion in NumPy (the functions behind
:class:`~snakepath.model.water.UnderwaterSnake`; equations in :mod:`snakepath.model.water`)."""

from __future__ import annotations

import numpy as np

from . import dynamics
from .fluid import FluidModel
from .kinematics import (
    angle_map,
    centre_offsets,
    link_angles,
    link_jacobians,
    link_positions,
    link_velocities,
)


def _added_mass_world(theta: np.ndarray, fluid: FluidModel) -> np.ndarray:
    """``R_i A R_i^T`` per link, shape (N, 2, 2)."""
    c, s = np.cos(theta), np.sin(theta)
    mt, mn = fluid.added_mass_t, fluid.added_mass_n
    out = np.empty(theta.shape + (2, 2))
    out[..., 0, 0] = mt * c * c + mn * s * s
    out[..., 1, 1] = mt * s * s + mn * c * c
    out[..., 0, 1] = out[..., 1, 0] = (mt - mn) * c * s
    return out


def relative_link_velocities(x: np.ndarray, xdot: np.ndarray, robot) -> tuple[np.ndarray, np.ndarray]:
    """Link velocities relative to the current in each link's frame, ``u = R_i^T (v_i - V_c)``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        The robot (its ``fluid.current``).

    Returns
    -------
    u_t, u_n : ndarray, shape (N,)
        Along and across each link, m/s.
    """
    theta = link_angles(x)
    w = link_velocities(x, xdot, robot.half_length) - np.asarray(robot.fluid.current)
    c, s = np.cos(theta), np.sin(theta)
    return c * w[:, 0] + s * w[:, 1], -s * w[:, 0] + c * w[:, 1]


def link_drag(u_t: np.ndarray, u_n: np.ndarray, fluid: FluidModel) -> tuple[np.ndarray, np.ndarray]:
    """Drag vector of each link in its frame, pointing along the relative velocity it resists.

    Parameters
    ----------
    u_t, u_n : ndarray, shape (N,)
        Relative velocity along and across each link, m/s.
    fluid : FluidModel
        The coefficients.

    Returns
    -------
    f_t, f_n : ndarray, shape (N,)
        N; the force on the link is ``-R_i (f_t, f_n)``.
    """
    f_t = fluid.ct * u_t + fluid.ct_quad * u_t * np.abs(u_t)
    f_n = fluid.cn * u_n + fluid.cn_quad * u_n * np.abs(u_n)
    return f_t, f_n


def mass_matrix(x: np.ndarray, robot) -> np.ndarray:
    """``M_w = M + sum_i J_i^T R_i A R_i^T J_i + lambda_1 T^T T`` (angles), shape (N+2, N+2).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    ndarray, shape (N+2, N+2)
    """
    x = np.asarray(x, dtype=float)
    n = robot.n_links
    M = dynamics.mass_matrix(x, robot)
    jac = link_jacobians(x, robot.half_length)
    added = _added_mass_world(link_angles(x), robot.fluid)
    M += np.einsum("iak,iab,ibl->kl", jac, added, jac)
    T = angle_map(n)
    M[:n, :n] += robot.fluid.added_inertia * (T.T @ T)
    return M


def _centripetal(theta: np.ndarray, dtheta: np.ndarray, half_length: float) -> np.ndarray:
    """``c_i = a_i - J_i x_ddot = -l sum_j K_ij dtheta_j^2 (cos theta_j, sin theta_j)``, (N, 2)."""
    K = centre_offsets(len(theta))
    w = dtheta**2
    return -half_length * np.stack([K @ (w * np.cos(theta)), K @ (w * np.sin(theta))], axis=-1)


def _generalize(x: np.ndarray, forces: np.ndarray, torques: np.ndarray, robot) -> np.ndarray:
    """``sum_i J_i^T F_i + T^T tau_i``: world forces at the link centres and link torques."""
    n = robot.n_links
    out = np.zeros(n + 2)
    out += np.einsum("iak,ia->k", link_jacobians(x, robot.half_length), forces)
    out[:n] += angle_map(n).T @ torques
    return out


def drag_forces(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """The drag's share of ``h_w`` (minus the dissipative generalized force), shape (N+2,).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    ndarray, shape (N+2,)
    """
    x, xdot = np.asarray(x, dtype=float), np.asarray(xdot, dtype=float)
    fl = robot.fluid
    theta, dtheta = link_angles(x), link_angles(xdot)
    c, s = np.cos(theta), np.sin(theta)
    u_t, u_n = relative_link_velocities(x, xdot, robot)
    f_t, f_n = link_drag(u_t, u_n, fl)
    forces = np.stack([c * f_t - s * f_n, s * f_t + c * f_n], axis=-1)
    torques = fl.rot_linear * dtheta + fl.rot_quad * dtheta * np.abs(dtheta)
    return _generalize(x, forces, torques, robot)


def bias_forces(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """``h_w`` (module docstring) so that ``M_w x_ddot + h_w = B tau``, shape (N+2,).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    ndarray, shape (N+2,)
    """
    x, xdot = np.asarray(x, dtype=float), np.asarray(xdot, dtype=float)
    fl = robot.fluid
    theta, dtheta = link_angles(x), link_angles(xdot)
    c, s = np.cos(theta), np.sin(theta)
    u_t, u_n = relative_link_velocities(x, xdot, robot)
    dm = fl.added_mass_t - fl.added_mass_n
    # d/dt of the fluid impulse R A R^T u, less its J x_ddot part: R A R^T c_i + theta_dot R (S A - A S) u
    added = _added_mass_world(theta, fl)
    forces = np.einsum("iab,ib->ia", added, _centripetal(theta, dtheta, robot.half_length))
    g_t, g_n = dtheta * dm * u_n, dtheta * dm * u_t
    forces += np.stack([c * g_t - s * g_n, s * g_t + c * g_n], axis=-1)
    torques = -dm * u_t * u_n if fl.munk_moment else np.zeros_like(theta)
    h = dynamics.coriolis_forces(x, xdot, robot) + _generalize(x, forces, torques, robot)
    return h + drag_forces(x, xdot, robot)


def _blocks(x, xdot, robot):
    n = robot.n_links
    M = mass_matrix(x, robot)
    h = bias_forces(x, xdot, robot)
    a, u = slice(0, n - 1), slice(n - 1, n + 2)
    return M[a, a], M[a, u], M[u, a], M[u, u], h[a], h[u]


def drag_power(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """Power of the drag in the water's frame, ``-sum_i (f_i . u_i + tau_d,i theta_dot_i)``, W.

    Never positive. Without a current it equals ``-drag_forces . x_dot``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    float
        W, ``<= 0``.
    """
    fl = robot.fluid
    dtheta = link_angles(np.asarray(xdot, dtype=float))
    u_t, u_n = relative_link_velocities(x, xdot, robot)
    f_t, f_n = link_drag(u_t, u_n, fl)
    rot = fl.rot_linear * dtheta**2 + fl.rot_quad * np.abs(dtheta) ** 3
    return -float(np.sum(f_t * u_t + f_n * u_n + rot))


def kinetic_energy(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """``T_body + sum_i T_f,i``: the body's kinetic energy plus the fluid's (relative velocity), J.

    Without a current and drag it is conserved (torque-free).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    float
        J.
    """
    fl = robot.fluid
    dtheta = link_angles(np.asarray(xdot, dtype=float))
    u_t, u_n = relative_link_velocities(x, xdot, robot)
    fluid = 0.5 * float(
        np.sum(fl.added_mass_t * u_t**2 + fl.added_mass_n * u_n**2 + fl.added_inertia * dtheta**2)
    )
    return dynamics.kinetic_energy_direct(x, xdot, robot) + fluid


def jacobi_integral(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """``x_dot . dL/dx_dot - L``, J: conserved without drag even in a current.

    ``= T_body + 1/2 lambda_1 sum theta_dot^2 + 1/2 sum_i (v_i^T A_i v_i - V_c^T A_i V_c)``
    with ``A_i = R_i A R_i^T``; equal to :func:`kinetic_energy` when there is no current.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    float
        J.
    """
    fl = robot.fluid
    theta, dtheta = link_angles(x), link_angles(np.asarray(xdot, dtype=float))
    added = _added_mass_world(theta, fl)
    v = link_velocities(x, xdot, robot.half_length)
    vc = np.asarray(fl.current)
    quad = np.einsum("ia,iab,ib->", v, added, v) - np.einsum("a,iab,b->", vc, added, vc)
    body = dynamics.kinetic_energy_direct(x, xdot, robot)
    return body + 0.5 * fl.added_inertia * float(np.sum(dtheta**2)) + 0.5 * float(quad)


def linear_impulse(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """``dL/dp_dot = N m p_dot + sum_i R_i A R_i^T (v_i - V_c)``, kg m/s, shape (2,).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    ndarray, shape (2,)
    """
    n = robot.n_links
    xdot = np.asarray(xdot, dtype=float)
    w = link_velocities(x, xdot, robot.half_length) - np.asarray(robot.fluid.current)
    added = _added_mass_world(link_angles(x), robot.fluid)
    return n * robot.mass * xdot[n : n + 2] + np.einsum("iab,ib->a", added, w)


def angular_impulse(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """Angular impulse of body and fluid about the origin, kg m^2/s (conserved without drag
    and current): ``sum_i p_i x (m v_i + R_i A R_i^T v_i) + (J + lambda_1) theta_dot_i``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    float
    """
    p = link_positions(x, robot.half_length)
    v = link_velocities(x, xdot, robot.half_length)
    added = _added_mass_world(link_angles(x), robot.fluid)
    mom = robot.mass * v + np.einsum("iab,ib->ia", added, v)
    dtheta = link_angles(np.asarray(xdot, dtype=float))
    spin = (robot.inertia + robot.fluid.added_inertia) * dtheta.sum()
    return float(np.sum(p[:, 0] * mom[:, 1] - p[:, 1] * mom[:, 0]) + spin)
