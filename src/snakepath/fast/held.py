"""The plant alone under torques held between controller ticks (the sampled-data loop).

:func:`held_torque_rhs` is a right-hand side for :func:`~.integrator.make_integrator`:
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
from ..model.kernels import _TAU, _fd
from .loop import NOT_FINITE, OK

LAG, LIMIT, STIFFNESS, DAMPING, TAU0 = 0, 1, 2, 3, 4


@kernel
def joint_limit_torque(q, dq, limit, stiffness, damping):
    """The one-sided spring-damper of a joint past ``|q| = limit`` (0 inside), N m."""
    if q > limit:
        return -stiffness * (q - limit) - (damping * dq if dq > 0.0 else 0.0)
    if q < -limit:
        return -stiffness * (q + limit) - (damping * dq if dq < 0.0 else 0.0)
    return 0.0


@kernel
def held_torque_rhs(t, y, pp, p2, p3, p4, W, D, out):
    """``out = y'`` of the plant under the held actuator command in ``p2`` (see the module)."""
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
        W[_TAU, i] = applied
        if lag > 0.0:
            out[2 * nq + i] = (p2[TAU0 + i] - y[2 * nq + i]) / lag
    for i in range(nq):
        out[i] = y[nq + i]
    _fd(y, 0, y, nq, n, pp, W, out, nq)
    return OK
