"""The plant alone under torques held between controller ticks (the sampled-data loop).

:func:`held_torque_rhs` is a right-hand side for :func:`~snakepath.ode.dop853.make_integrator`:
``y = [x (N+2), xdot (N+2), tau_act (N-1, only with an actuator lag)]`` and ``p2`` the
actuator block::

    p2 = [lag_time (0: none), joint_limit, limit_stiffness, limit_damping, tau_cmd_1 .. tau_cmd_{N-1}]

Actuators: the applied torque follows the held command through a first-order lag,
``tau_act' = (tau_cmd - tau_act) / lag_time`` (``lag_time = 0``: applied at once). Joint
limits are physics, not clipping: past ``|q_i| > joint_limit`` a stiff one-sided
spring-damper acts on the joint, ``tau_lim = -k (q_i - q_max) - c q_i'`` (damping only while
moving further out), added to the actuator torque; ``joint_limit = inf`` leaves it out.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from ..model.kernels import ROW_TAU, forward_dynamics_rows
from .loop import NOT_FINITE, OK

LAG, LIMIT, STIFFNESS, DAMPING, TAU0 = 0, 1, 2, 3, 4

#: accepted integrator steps one tick may take; a normal tick takes one or two. Past it the
#: state is running away under the held torques (one tick at a very low rate can spin the
#: joints up) and the sampled loop stops with :data:`TICK_STEPS_EXCEEDED` instead of crawling
#: in ever smaller steps before the envelope check between ticks sees it.
TICK_STEPS = 100_000
TICK_STEPS_EXCEEDED = 7


@kernel
def joint_limit_torque(q, dq, limit, stiffness, damping):
    """The one-sided spring-damper of a joint past ``|q| = limit`` (0 inside), N m.

    Parameters
    ----------
    q : float
        Joint angle, rad.
    dq : float
        Joint angular velocity, rad/s.
    limit : float
        Joint limit ``q_max > 0``, rad.
    stiffness : float
        Spring constant ``k``, N m / rad.
    damping : float
        Damping ``c``, N m s / rad; acts only while the joint moves further out.

    Returns
    -------
    float
        ``-k (q - q_max) - c max(dq, 0)`` past ``+q_max``, ``-k (q + q_max) - c min(dq, 0)``
        past ``-q_max``, 0 inside, N m.
    """
    if q > limit:
        return -stiffness * (q - limit) - (damping * dq if dq > 0.0 else 0.0)
    if q < -limit:
        return -stiffness * (q + limit) - (damping * dq if dq < 0.0 else 0.0)
    return 0.0


@kernel
def held_torque_rhs(t, y, pp, p2, p3, p4, W, D, out):
    """``out = y'`` of the plant under the held actuator command in ``p2`` (see the module).

    Parameters
    ----------
    t : float
        Time, s (unused: the command is constant between ticks).
    y : ndarray, shape (2 (N+2),) or (2 (N+2) + N-1,)
        ``[x, xdot]`` with ``x = [q_1 .. q_{N-1}, theta_N, p_x, p_y]`` (rad, m) and ``xdot``
        (rad/s, m/s), then the applied torques ``tau_act`` (N m) when ``p2[LAG] > 0``.
    pp : ndarray
        Packed plant parameters (:func:`~snakepath.model.kernels.pack_robot`).
    p2 : ndarray, shape (4 + N-1,)
        Actuator block ``[lag_time (s), joint_limit (rad), limit_stiffness (N m / rad),
        limit_damping (N m s / rad), tau_cmd_1 .. tau_cmd_{N-1} (N m)]``; its length sets N.
    p3, p4 : ndarray
        Unused (the integrator's other parameter slots).
    W : ndarray, shape (N_WORK, N+2)
        Scratch (:func:`~snakepath.model.kernels.make_work`); overwritten.
    D : ndarray
        Diagnostics slot of the integrator; not written.
    out : ndarray, same shape as ``y``
        Receives ``y' = [xdot, xddot (eq. 11), tau_act']``, all NaN when ``y`` is not finite.

    Returns
    -------
    int
        ``OK`` (0), or ``NOT_FINITE`` when an entry of ``y`` is not finite.
    """
    lag = p2[LAG]
    n_j = p2.shape[0] - TAU0
    n = n_j + 1
    nq = n + 2
    for i in range(y.shape[0]):
        if not abs(y[i]) < math.inf:
            out[:] = np.nan
            return NOT_FINITE
    for i in range(n_j):
        applied = y[2 * nq + i] if lag > 0.0 else p2[TAU0 + i]
        if p2[LIMIT] < math.inf:
            applied += joint_limit_torque(y[i], y[nq + i], p2[LIMIT], p2[STIFFNESS], p2[DAMPING])
        W[ROW_TAU, i] = applied
        if lag > 0.0:
            out[2 * nq + i] = (p2[TAU0 + i] - y[2 * nq + i]) / lag
    for i in range(nq):
        out[i] = y[nq + i]
    forward_dynamics_rows(y, 0, y, nq, n, pp, W, out, nq)
    return OK
