"""State, force and body-index maps between the paper's coordinates and the exported MJCF.

Paper (eq. 1, 6): ``x = [q_1 .. q_{N-1}, theta_N, p_x, p_y]`` with ``(p_x, p_y)`` the centre
of mass of the robot. MuJoCo (:func:`snakepath.mujoco.export_mjcf`, head-rooted):
``qpos = [p_{x,N}, p_{y,N}, theta_N, q_{N-1}, ..., q_1]`` with ``(p_{x,N}, p_{y,N})`` the
head's centre, the origin of the base body's frame. The angles carry over with the same sign;
only the position changes, through the link-centre offsets of eq. (2)-(3) with (7)-(8):
``p_N = p + l sum_j K_Nj [cos theta_j, sin theta_j]``. All slide and hinge joints have
``qvel = d qpos / dt``, so velocities map by the time derivative of the same relation.

Generalized forces: the paper's ``B tau`` (eq. 10) is ``tau_i`` on ``q_i`` and nothing on
``theta_N, p``. Because ``q_i`` is the same function on both charts and ``B tau`` has no
position part, its MuJoCo image ``(dx/dqpos)^T B tau`` is ``tau_i`` on hinge ``q_i`` and zero on
the base: ``ctrl = tau`` (:func:`tau_to_ctrl`).
"""

from __future__ import annotations

import numpy as np

from ..model.kinematics import angle_map, centre_offsets, link_angles
from .export import link_body_name

__all__ = [
    "ctrl_to_tau",
    "generalized_force_from_mujoco",
    "link_body_ids",
    "mujoco_to_paper",
    "qacc_to_xddot",
    "qpos_to_x",
    "qvel_to_xdot",
    "tau_to_ctrl",
    "x_to_qpos",
    "xdot_to_qvel",
]


def _n_from_state(arr: np.ndarray) -> int:
    n = arr.shape[-1] - 2
    if n < 2:
        raise ValueError(f"state must have N+2 >= 4 entries (got {arr.shape[-1]})")
    return n


def _head_offset(theta: np.ndarray, half_length: float) -> np.ndarray:
    """Head centre minus CM, ``l sum_j K_Nj [cos, sin](theta_j)`` (eq. 2-3, 7-8), (..., 2)."""
    k = centre_offsets(theta.shape[-1])[-1]
    return half_length * np.stack([np.cos(theta) @ k, np.sin(theta) @ k], axis=-1)


def _head_offset_rate(theta: np.ndarray, dtheta: np.ndarray, half_length: float) -> np.ndarray:
    k = centre_offsets(theta.shape[-1])[-1]
    return half_length * np.stack([-(np.sin(theta) * dtheta) @ k, (np.cos(theta) * dtheta) @ k], axis=-1)


def _angles_to_mj(a: np.ndarray, n: int) -> np.ndarray:
    """``[q_1..q_{N-1}, theta_N]`` -> ``[theta_N, q_{N-1}..q_1]``."""
    return np.concatenate([a[..., n - 1 : n], a[..., n - 2 :: -1]], axis=-1)


def _angles_from_mj(a: np.ndarray, n: int) -> np.ndarray:
    """``[theta_N, q_{N-1}..q_1]`` -> ``[q_1..q_{N-1}, theta_N]``."""
    return np.concatenate([a[..., :0:-1], a[..., 0:1]], axis=-1)


def x_to_qpos(x, half_length: float) -> np.ndarray:
    """MuJoCo ``qpos`` of the paper's configuration ``x``, shape (..., N+2).

    Parameters
    ----------
    x : array_like, shape (..., N+2)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]`` (or a batch), rad and m.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (..., N+2)
        ``qpos``.
    """
    x = np.asarray(x, dtype=float)
    n = _n_from_state(x)
    head = x[..., n:] + _head_offset(link_angles(x), half_length)
    return np.concatenate([head, _angles_to_mj(x[..., :n], n)], axis=-1)


def qpos_to_x(qpos, half_length: float) -> np.ndarray:
    """The paper's ``x`` of a MuJoCo ``qpos``, shape (..., N+2) (inverse of :func:`x_to_qpos`).

    Parameters
    ----------
    qpos : array_like, shape (..., N+2)
        MuJoCo positions: head x, y, angle, then the hinges.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (..., N+2)
        ``x``.
    """
    qpos = np.asarray(qpos, dtype=float)
    n = _n_from_state(qpos)
    angles = _angles_from_mj(qpos[..., 2:], n)
    x = np.concatenate([angles, np.zeros(qpos.shape[:-1] + (2,))], axis=-1)
    x[..., n:] = qpos[..., :2] - _head_offset(link_angles(x), half_length)
    return x


def xdot_to_qvel(x, xdot, half_length: float) -> np.ndarray:
    """MuJoCo ``qvel`` of ``(x, xdot)``, shape (..., N+2).

    Parameters
    ----------
    x : array_like, shape (..., N+2)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]`` (or a batch), rad and m.
    xdot : array_like, same shape as ``x``
        Its time derivative.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (..., N+2)
        ``qvel``.
    """
    x = np.asarray(x, dtype=float)
    xdot = np.asarray(xdot, dtype=float)
    n = _n_from_state(x)
    head = xdot[..., n:] + _head_offset_rate(link_angles(x), link_angles(xdot), half_length)
    return np.concatenate([head, _angles_to_mj(xdot[..., :n], n)], axis=-1)


def qvel_to_xdot(qpos, qvel, half_length: float) -> np.ndarray:
    """The paper's ``xdot`` of MuJoCo ``(qpos, qvel)``, shape (..., N+2).

    Parameters
    ----------
    qpos : array_like, shape (..., N+2)
        MuJoCo positions: head x, y, angle, then the hinges.
    qvel : array_like, shape (..., N+2)
        MuJoCo velocities (same layout as ``qpos``).
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (..., N+2)
        ``xdot``.
    """
    qpos = np.asarray(qpos, dtype=float)
    qvel = np.asarray(qvel, dtype=float)
    n = _n_from_state(qpos)
    x = qpos_to_x(qpos, half_length)
    xdot = np.concatenate([_angles_from_mj(qvel[..., 2:], n), np.zeros(qvel.shape[:-1] + (2,))], axis=-1)
    xdot[..., n:] = qvel[..., :2] - _head_offset_rate(link_angles(x), link_angles(xdot), half_length)
    return xdot


def mujoco_to_paper(qpos, qvel, half_length: float) -> tuple[np.ndarray, np.ndarray]:
    """``(x, xdot)`` of a MuJoCo state.

    Parameters
    ----------
    qpos : array_like, shape (..., N+2)
        MuJoCo positions: head x, y, angle, then the hinges.
    qvel : array_like, shape (..., N+2)
        MuJoCo velocities (same layout as ``qpos``).
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    x, xdot : ndarray, shape (..., N+2)
        State and its time derivative.
    """
    return qpos_to_x(qpos, half_length), qvel_to_xdot(qpos, qvel, half_length)


def qacc_to_xddot(qpos, qvel, qacc, half_length: float) -> np.ndarray:
    """The paper's ``xddot`` of MuJoCo accelerations, shape (N+2,).

    Angles map linearly; the CM acceleration is the head's minus the second derivative of the
    head offset, ``l sum_j K_Nj (-cos th_j dth_j^2 - sin th_j ddth_j, -sin th_j dth_j^2 + cos th_j ddth_j)``.

    Parameters
    ----------
    qpos : array_like, shape (..., N+2)
        MuJoCo positions: head x, y, angle, then the hinges.
    qvel : array_like, shape (..., N+2)
        MuJoCo velocities (same layout as ``qpos``).
    qacc : array_like, shape (N+2,)
        MuJoCo accelerations (same layout as ``qvel``).
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (N+2,)
        ``xddot``.
    """
    qpos, qvel, qacc = (np.asarray(a, dtype=float) for a in (qpos, qvel, qacc))
    n = _n_from_state(qpos)
    x, xdot = mujoco_to_paper(qpos, qvel, half_length)
    xddot = np.concatenate([_angles_from_mj(qacc[..., 2:], n), np.zeros(qacc.shape[:-1] + (2,))], axis=-1)
    th, dth, ddth = link_angles(x), link_angles(xdot), link_angles(xddot)
    k = centre_offsets(n)[-1]
    c, s = np.cos(th), np.sin(th)
    offset_acc = half_length * np.stack([(-c * dth**2 - s * ddth) @ k, (-s * dth**2 + c * ddth) @ k], axis=-1)
    xddot[..., n:] = qacc[..., :2] - offset_acc
    return xddot


def tau_to_ctrl(tau) -> np.ndarray:
    """Motor controls of the paper's joint torques ``tau`` (eq. 10): the identity, (N-1,).

    Parameters
    ----------
    tau : array_like, shape (N-1,)
        Joint torques, N m.

    Returns
    -------
    ndarray, shape (N-1,)
        ``ctrl``.
    """
    return np.array(tau, dtype=float)


def ctrl_to_tau(ctrl) -> np.ndarray:
    """Joint torques ``tau`` of motor controls (inverse of :func:`tau_to_ctrl`), (N-1,).

    Parameters
    ----------
    ctrl : array_like, shape (N-1,)
        MuJoCo motor controls.

    Returns
    -------
    ndarray, shape (N-1,)
        ``tau``, N m.
    """
    return np.array(ctrl, dtype=float)


def generalized_force_from_mujoco(qpos, qfrc, half_length: float) -> np.ndarray:
    """A MuJoCo generalized force (e.g. ``qfrc_actuator``) in the paper's coordinates, (N+2,).

    Forces are covectors: ``Q_x = (dqpos/dx)^T Q_mj`` with ``qpos = x_to_qpos(x)``. The head
    centre depends on every angle, so a force on the base slides also shows up on ``q, theta_N``.

    Parameters
    ----------
    qpos : array_like, shape (..., N+2)
        MuJoCo positions: head x, y, angle, then the hinges.
    qfrc : array_like, shape (N+2,)
        A MuJoCo generalized force (``qvel`` layout).
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (N+2,)
        The force on ``x``.
    """
    qpos = np.asarray(qpos, dtype=float)
    qfrc = np.asarray(qfrc, dtype=float)
    n = _n_from_state(qpos)
    x = qpos_to_x(qpos, half_length)
    th = link_angles(x)
    k = centre_offsets(n)[-1]
    # d(head)/d(theta_j) = l K_Nj (-sin, cos)(theta_j); theta = T @ x[:n] (eq. 1).
    d_theta = half_length * k * (-np.sin(th) * qfrc[0] + np.cos(th) * qfrc[1])

    out = np.empty(n + 2)
    out[:n] = angle_map(n).T @ d_theta + _angles_from_mj(qfrc[2:], n)
    out[n:] = qfrc[:2]
    return out


def link_body_ids(model) -> np.ndarray:
    """MuJoCo body ids of links 1 .. N (tail first), shape (N,); needs ``mujoco``.

    Parameters
    ----------
    model : mujoco.MjModel
        A model exported by :func:`snakepath.mujoco.export_mjcf`.

    Returns
    -------
    ndarray of int, shape (N,)
    """
    import mujoco

    n = model.nu + 1
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, link_body_name(i)) for i in range(1, n + 1)]
    if min(ids) < 0:
        raise ValueError("model was not made by snakepath.mujoco.export_mjcf (link bodies missing)")
    return np.asarray(ids)
