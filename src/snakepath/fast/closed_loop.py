"""One fused, compiled right-hand side for plant + the paper's VHC controller (eq. 43-62).

State ``s = [x (N+2), xdot (N+2), z (5)]`` with ``z = [phi_0, phi_0_dot, eta, Omega_1,
Omega_2]``, exactly as :func:`snakepath.sim.closed_loop_rhs` with a
:class:`~snakepath.control.VHCController` on a :class:`~snakepath.paths.StraightLine`.
The controller has its own model parameters (``pc``), the plant others (``pp``); both are
packed by :func:`~snakepath.fast.plant.pack_robot`. Controller settings are packed by
:func:`pack_controller` into::

    cp = [alpha, omega, delta, kp, kd, kp_head, kd_head, Delta, omega_n, psi_f,
          x0, y0, gamma, head (0 filtered, 1 exact), beta_tolerance, max_state]
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .plant import (
    N_WORK,
    forward_dynamics_kernel,
    linearizing_torque_after,
    pack_robot,
    partial_linearization_kernel,
    supports,
)

#: Status codes returned by :func:`closed_loop_rhs` (0 = fine).
OK, NOT_FINITE, TOO_LARGE, BETA_VANISHED = 0, 1, 2, 3

#: Rows of the controller work array (each of length N+2).
N_CWORK = 8
_H, _BETA, _VAR, _TAU, _S, _Y, _YD, _DIAG = 0, 1, 2, 3, 4, 5, 6, 7

HEAD_MODES = {"filtered": 0.0, "exact": 1.0}


def supports_controller(controller) -> bool:
    """True when ``controller`` is exactly the paper's :class:`~snakepath.control.VHCController`
    (no overridden ``head_swing``) on a straight line, with a compilable model."""
    from ..control.vhc import VHCController
    from ..paths import StraightLine

    return (
        type(controller) is VHCController
        and type(controller.guidance.path) is StraightLine
        and controller.head_reference in HEAD_MODES
        and supports(controller.model)
    )


def pack_controller(controller, max_state: float = 1e6) -> np.ndarray:
    """Settings of a :class:`~snakepath.control.VHCController` as the float array ``cp``."""
    if not supports_controller(controller):
        name = type(controller).__name__
        raise TypeError(f"controller {name} cannot be compiled (see supports_controller)")
    g, k, lf = controller.gait, controller.gains, controller.reference_filter
    path = controller.guidance.path
    return np.array(
        [
            g.amplitude, g.frequency, g.phase_shift,
            k.kp, k.kd, k.kp_head, k.kd_head,
            controller.guidance.look_ahead, lf.natural_frequency, lf.damping,
            path.origin[0], path.origin[1], path.angle,
            HEAD_MODES[controller.head_reference], controller.beta_tolerance, max_state,
        ],
        dtype=np.float64,
    )  # fmt: skip


def pack_gains(
    alpha=math.pi / 6, omega=80 * math.pi / 180, delta=math.pi / 2, kp=5.0, kd=4.0, kp_head=5.0,
    kd_head=5.0, look_ahead=3.0, omega_n=0.8, psi_f=0.8, origin=(0.0, 0.0), angle=0.0,
    head="filtered", beta_tolerance=1e-9, max_state=1e6,
) -> np.ndarray:  # fmt: skip
    """``cp`` from plain numbers (defaults: Section V of the paper)."""
    return np.array(
        [alpha, omega, delta, kp, kd, kp_head, kd_head, look_ahead, omega_n, psi_f,
         origin[0], origin[1], angle, HEAD_MODES[head], beta_tolerance, max_state],
        dtype=np.float64,
    )  # fmt: skip


def make_work(n_links: int) -> tuple[np.ndarray, np.ndarray]:
    """Scratch arrays ``(work, cwork)`` for :func:`closed_loop_rhs`."""
    return np.empty((N_WORK, n_links)), np.empty((N_CWORK, n_links + 2))


@njit(cache=True)
def closed_loop_rhs(t, s, pp, pc, cp, work, cwork, out):
    """``out = s_dot`` of plant + VHC controller; returns a status code (0 = fine).

    Status 1/2: ``s`` not finite / ``max|s| > max_state`` (checked on entry, like the
    reference RHS); status 3: ``|sum(beta)| <= beta_tolerance``, eq. (58) undefined (the value
    is left in ``cwork[7, 0]``). On a nonzero status ``out`` is filled with NaN.
    """
    nc = s.shape[0]
    n = (nc - 9) // 2
    nq = n + 2
    big = 0.0
    for i in range(nc):
        a = abs(s[i])
        if not a < math.inf:  # nan or inf
            out[:] = np.nan
            return NOT_FINITE
        if a > big:
            big = a
    if big > cp[15]:
        out[:] = np.nan
        return TOO_LARGE
    x = s[:nq]
    xd = s[nq : 2 * nq]
    phi0, dphi0, eta, om1, om2 = s[2 * nq], s[2 * nq + 1], s[2 * nq + 2], s[2 * nq + 3], s[2 * nq + 4]
    alpha, omega, delta = cp[0], cp[1], cp[2]
    kp, kd, kph, kdh = cp[3], cp[4], cp[5], cp[6]
    big_d, wn, psi = cp[7], cp[8], cp[9]
    sg, cg = math.sin(cp[12]), math.cos(cp[12])

    # Joint constraints (43) and outputs (47), (49).
    S, y, yd = cwork[_S], cwork[_Y], cwork[_YD]
    for i in range(n - 1):
        ph = eta + i * delta
        S[i] = alpha * math.sin(ph)
        y[i] = x[i] - (S[i] + phi0)
        yd[i] = xd[i] - (omega * alpha * math.cos(ph) + dphi0)

    # Partial feedback linearization of the controller's model (26)-(30).
    h, beta = cwork[_H], cwork[_BETA]
    f_theta, f_x, f_y = partial_linearization_kernel(x, xd, pc, work, h, beta)
    sb = 0.0
    for i in range(n - 1):
        sb += beta[i]
    cwork[_DIAG, 0] = sb
    if not abs(sb) > cp[14]:
        out[:] = np.nan
        return BETA_VANISHED

    # Head constraint (44) on the line: e = n . (p - origin), Phi_N = gamma - atan(e / Delta).
    e = -sg * (x[n] - cp[10]) + cg * (x[n + 1] - cp[11])
    phi_n = cp[12] - math.atan(e / big_d)
    om2dot = -wn * wn * om1 - 2.0 * psi * wn * om2 + wn * wn * phi_n  # filter (62)
    if cp[13] == 0.0:
        ref, dref, ddref = om1, om2, om2dot
    else:
        edot = -sg * xd[n] + cg * xd[n + 1]
        eddot = -sg * f_x + cg * f_y
        r = big_d * big_d + e * e
        ref = phi_n
        dref = -big_d * edot / r
        ddref = -big_d * eddot / r + 2.0 * big_d * e * edot * edot / (r * r)
    y_n = x[n - 1] - ref
    yd_n = xd[n - 1] - dref

    # Dynamic compensator (58) and joint law (52) with d2Phi_i = -omega^2 S_i + phi0_ddot (57).
    w2 = omega * omega
    acc = 0.0
    for i in range(n - 1):
        acc += beta[i] * (w2 * S[i] + kp * y[i] + kd * yd[i])
    phi0dd = (acc + ddref - f_theta - kph * y_n - kdh * yd_n) / sb
    var = cwork[_VAR]
    for i in range(n - 1):
        var[i] = -w2 * S[i] + phi0dd - kp * y[i] - kd * yd[i]

    # Torques from the controller's model (24), then the plant (11).
    tau = cwork[_TAU][: n - 1]
    linearizing_torque_after(n, pc, work, h, var, tau)
    for i in range(nq):
        out[i] = xd[i]
    forward_dynamics_kernel(x, xd, tau, pp, work, out[nq : 2 * nq])
    out[2 * nq] = dphi0
    out[2 * nq + 1] = phi0dd
    out[2 * nq + 2] = omega
    out[2 * nq + 3] = om2
    out[2 * nq + 4] = om2dot
    return OK


class FastClosedLoop:
    """Compiled plant + VHC controller: packed parameters and a ``rhs(t, s)`` for SciPy.

    Parameters
    ----------
    plant : SnakeRobot
    controller : VHCController
        Must satisfy :func:`supports_controller`; ``plant`` must satisfy :func:`supports`.
    max_state : float
        Largest ``|s|`` before the run counts as diverged.
    """

    def __init__(self, plant, controller, max_state: float = 1e6):
        if controller.model.n_links != plant.n_links:
            raise ValueError("controller model and plant must have the same number of links")
        self.n_links = plant.n_links
        self.pp = pack_robot(plant)
        self.pc = pack_robot(controller.model)
        self.cp = pack_controller(controller, max_state)
        self.work, self.cwork = make_work(plant.n_links)

    @property
    def n_states(self) -> int:
        return 2 * self.n_links + 9

    def rhs_into(self, t, s, out) -> int:
        """``out = s_dot``; returns the status code."""
        return closed_loop_rhs(t, s, self.pp, self.pc, self.cp, self.work, self.cwork, out)

    def rhs(self, t, s) -> np.ndarray:
        """``s_dot`` as a new array (NaN where the status is nonzero)."""
        out = np.empty(self.n_states)
        closed_loop_rhs(float(t), np.ascontiguousarray(s, dtype=np.float64), self.pp, self.pc, self.cp,
                        self.work, self.cwork, out)  # fmt: skip
        return out
