"""Kinematics of the planar N-link snake in the paper's coordinates, eq. (1)-(8) and (19).

The generalized coordinates are ``x = [q_1 ... q_{N-1}, theta_N, p_x, p_y]`` (as in the paper):
link N is the head, link 1 the tail, ``(p_x, p_y)`` the centre of mass of the whole robot.
Every function accepts a single state of shape ``(N+2,)`` or a batch ``(..., N+2)``.

Two constant matrices carry all the structure:

* ``T = angle_map(N)`` (N x N, upper triangular ones) gives the absolute link angles from the
  angular coordinates, ``theta = T @ x[:N]`` (eq. 1).
* ``K = centre_offsets(N)`` gives the link centres relative to the CM,
  ``r_i = l * sum_j K_ij [cos theta_j, sin theta_j]``: eq. (2)-(3) with the tail position
  replaced through eq. (7)-(8). Its columns sum to zero, which is eq. (6).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=64)
def angle_map(n_links: int) -> np.ndarray:
    """The matrix ``T`` with ``theta = T @ [q_1..q_{N-1}, theta_N]`` (eq. 1), shape (N, N)."""
    T = np.triu(np.ones((n_links, n_links)))
    T.setflags(write=False)
    return T


@lru_cache(maxsize=64)
def centre_offsets(n_links: int) -> np.ndarray:
    """The matrix ``K`` of link-centre offsets from the CM in units of ``l``, shape (N, N).

    ``L_ij = 2`` for ``j < i``, ``1`` for ``j = i`` is eq. (2)-(3) measured from the tail;
    subtracting the mean row is the change of coordinates (7)-(8).
    """
    L = np.tril(2.0 * np.ones((n_links, n_links)), k=-1) + np.eye(n_links)
    K = L - L.mean(axis=0, keepdims=True)
    K.setflags(write=False)
    return K


def _n_links(x: np.ndarray) -> int:
    n = np.shape(x)[-1] - 2
    if n < 2:
        raise ValueError(f"state must have N+2 >= 4 entries (got {np.shape(x)[-1]})")
    return n


def link_angles(x: np.ndarray) -> np.ndarray:
    """Absolute link angles ``theta_i`` (eq. 1), rad, shape (..., N).

    Parameters
    ----------
    x : array_like, shape (N+2,) or (..., N+2)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.

    Returns
    -------
    ndarray, shape (..., N)
        ``theta_i``, rad.
    """
    x = np.asarray(x, dtype=float)
    n = _n_links(x)
    return x[..., :n] @ angle_map(n).T


def link_angular_velocities(xdot: np.ndarray) -> np.ndarray:
    """Absolute link angular velocities ``dtheta_i/dt``, rad/s, shape (..., N).

    Parameters
    ----------
    xdot : array_like, shape (..., N+2)
        Time derivative of the state.

    Returns
    -------
    ndarray, shape (..., N)
        rad/s.
    """
    return link_angles(xdot)


def link_positions(x: np.ndarray, half_length: float) -> np.ndarray:
    """Link centre positions (eq. 2-3 with 7-8), m, shape (..., N, 2).

    Parameters
    ----------
    x : array_like, shape (N+2,) or (..., N+2)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (..., N, 2)
        Link centres, tail first, m.
    """
    x = np.asarray(x, dtype=float)
    n = _n_links(x)
    theta = link_angles(x)
    K = centre_offsets(n)
    px = x[..., n, None] + half_length * (np.cos(theta) @ K.T)
    py = x[..., n + 1, None] + half_length * (np.sin(theta) @ K.T)
    return np.stack([px, py], axis=-1)


def link_velocities(x: np.ndarray, xdot: np.ndarray, half_length: float) -> np.ndarray:
    """Link centre velocities (eq. 4-5 with the time derivative of 7-8), m/s, (..., N, 2).

    Parameters
    ----------
    x : array_like, shape (N+2,) or (..., N+2)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.
    xdot : array_like, same shape as ``x``
        Its time derivative, rad/s and m/s.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (..., N, 2)
        m/s.
    """
    x = np.asarray(x, dtype=float)
    xdot = np.asarray(xdot, dtype=float)
    n = _n_links(x)
    theta = link_angles(x)
    dtheta = link_angles(xdot)
    K = centre_offsets(n)
    vx = xdot[..., n, None] - half_length * ((np.sin(theta) * dtheta) @ K.T)
    vy = xdot[..., n + 1, None] + half_length * ((np.cos(theta) * dtheta) @ K.T)
    return np.stack([vx, vy], axis=-1)


def link_frame_velocities(x: np.ndarray, xdot: np.ndarray, half_length: float):
    """Velocities in each link's own frame, ``v^{link,i} = R_i^T v_i`` (eq. 12-13).


    Parameters
    ----------
    x : array_like, shape (N+2,) or (..., N+2)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.
    xdot : array_like, same shape as ``x``
        Its time derivative, rad/s and m/s.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    v_t, v_n : ndarray, shape (..., N)
        Along the link (towards the head) and across it, m/s.
    """
    theta = link_angles(x)
    v = link_velocities(x, xdot, half_length)
    c, s = np.cos(theta), np.sin(theta)
    v_t = c * v[..., 0] + s * v[..., 1]
    v_n = -s * v[..., 0] + c * v[..., 1]
    return v_t, v_n


def link_jacobians(x: np.ndarray, half_length: float) -> np.ndarray:
    """Jacobians of the link centres, ``d(p_dot_i)/d(x_dot)`` (eq. 19), shape (N, 2, N+2).

    ``link_velocities(x, xdot) == link_jacobians(x) @ xdot`` for every ``xdot``; eq. (19)
    writes the transpose of each ``(2, N+2)`` block.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (N, 2, N+2)
        One ``(2, N+2)`` block per link.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise ValueError("link_jacobians takes a single state of shape (N+2,)")
    n = _n_links(x)
    theta = link_angles(x)
    K = centre_offsets(n)
    T = angle_map(n)
    jac = np.zeros((n, 2, n + 2))
    # d(v_x,i)/d(dtheta_j) = -l K_ij sin(theta_j); chain through dtheta = T @ xdot[:N].
    jac[:, 0, :n] = -half_length * (K * np.sin(theta)) @ T
    jac[:, 1, :n] = half_length * (K * np.cos(theta)) @ T
    jac[:, 0, n] = 1.0
    jac[:, 1, n + 1] = 1.0
    return jac


def joint_positions(x: np.ndarray, half_length: float) -> np.ndarray:
    """The N+1 points along the body, tail end first, head end last, m, shape (..., N+1, 2).

    Point ``i`` (0-based) is the tail end of link ``i+1``; the last is the head tip.

    Parameters
    ----------
    x : array_like, shape (N+2,) or (..., N+2)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (..., N+1, 2)
        m.
    """
    theta = link_angles(x)
    centres = link_positions(x, half_length)
    direction = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    tails = centres - half_length * direction
    head = centres[..., -1, :] + half_length * direction[..., -1, :]
    return np.concatenate([tails, head[..., None, :]], axis=-2)


def head_position(x: np.ndarray, half_length: float) -> np.ndarray:
    """Head tip (front end of link N), m, shape (..., 2).

    Parameters
    ----------
    x : array_like, shape (N+2,) or (..., N+2)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (..., 2)
        m.
    """
    return joint_positions(x, half_length)[..., -1, :]


def tail_position(x: np.ndarray, half_length: float) -> np.ndarray:
    """Tail tip (rear end of link 1), ``(p_x0, p_y0)`` of eq. (7)-(8), m, shape (..., 2).

    Parameters
    ----------
    x : array_like, shape (N+2,) or (..., N+2)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (..., 2)
        m.
    """
    return joint_positions(x, half_length)[..., 0, :]
