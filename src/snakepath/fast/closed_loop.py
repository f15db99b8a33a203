"""One fused, compiled right-hand side for plant + the paper's VHC controller (eq. 43-62),
optionally with the head swing of :class:`~snakepath.control.HeadSwingVHC`.

State ``s = [x (N+2), xdot (N+2), z (5)]`` with ``z = [phi_0, phi_0_dot, eta, Omega_1,
Omega_2]``, exactly as :func:`snakepath.sim.closed_loop_rhs` with a
:class:`~snakepath.control.VHCController` on a :class:`~snakepath.paths.StraightLine`.
The controller has its own model parameters (``pc``), the plant others (``pp``); both are
packed by :func:`~snakepath.fast.plant.pack_robot`. Controller settings are packed by
:func:`pack_controller` into::

    cp = [alpha, omega, delta, kp, kd, kp_head, kd_head, Delta, omega_n, psi_f,
          x0, y0, gamma, head (0 filtered, 1 exact), beta_tolerance, max_state,
          K, c_0, a_1 .. a_K, b_1 .. b_K]

The tail is the head swing ``H(eta) = c_0 + sum_k (a_k cos k eta + b_k sin k eta)`` of
:class:`~snakepath.control.HeadSwingVHC` (``Phi_N = Phi_LOS + H``): ``K = 0``, ``c_0 = 0`` for
the paper's controller, whose arithmetic then skips the swing entirely (a 16-entry ``cp``
without the tail is accepted too).

Other paths and guidance laws append a block of :data:`N_GUIDE` entries after the swing tail
(at ``18 + 2 K``; absent for plain LOS on a straight line, whose arithmetic is untouched)::

    [path (0 line, 1 closed circle), guidance (0 LOS, 1 integral LOS),
     cx, cy, R, d, start_angle, k_s, sigma, lead]

with the optional controller states of :class:`~snakepath.control.VHCController` after the
five: ``path_s`` (``s_hat``, circle only) then ``los_integral`` (integral LOS only). The
circle's projection is closed form as :meth:`snakepath.paths.Circle.project`: the polar
angle of ``p - c`` on the lap nearest ``s_hat``, ``e = d (R - |p - c|)``,
``gamma = start_angle + d s*/R + d pi/2``, ``kappa = d/R``, ``kappa' = 0``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .plant import _BETA, _R0, _TAU, _VAR, N_WORK, _fd, _lt_after, _pl, make_work, pack_robot, supports

#: Status codes returned by :func:`closed_loop_rhs` (0 = fine).
OK, NOT_FINITE, TOO_LARGE, BETA_VANISHED = 0, 1, 2, 3

# Rows of the work array used here, beyond the plant's.
_SS, _Y, _YD, _DIAG = _R0, _R0 + 1, _R0 + 2, _R0 + 3

HEAD_MODES = {"filtered": 0.0, "exact": 1.0}

#: Index of ``K`` (harmonics of the head swing) in ``cp``; ``c_0, a_k, b_k`` follow.
_SWING = 16
#: Largest number of harmonics of ``H`` compiled (the scenario allows up to 20).
MAX_HARMONICS = 20
#: Entries of the path / guidance block of ``cp`` (see the module docstring).
N_GUIDE = 10
PATH_KINDS = {"line": 0.0, "circle": 1.0}
GUIDANCE_KINDS = {"los": 0.0, "integral_los": 1.0}


def _head_swing_series(controller):
    """``(offset, cosines, sines)`` of ``controller``'s head swing, or None if it is not a
    Fourier series this module can evaluate exactly (checked against ``head_swing`` itself)."""
    from ..control.vhc import VHCController

    if type(controller).head_swing is VHCController.head_swing:
        return 0.0, (), ()
    swing = getattr(controller, "swing", None)
    try:
        cos = tuple(float(a) for a in swing.cosines)
        sin = tuple(float(b) for b in swing.sines)
        offset = float(getattr(swing, "offset", 0.0))
    except (AttributeError, TypeError, ValueError):
        return None
    if len(cos) != len(sin) or len(cos) > MAX_HARMONICS:
        return None
    if not all(math.isfinite(v) for v in (offset, *cos, *sin)):
        return None
    # The packed series must be what the controller evaluates (guards against a swing whose
    # call is not this series): compare at a few phases, to round-off.
    for eta in (0.0, 0.37, 1.9, -2.6, 5.1, 123.4):
        try:
            got = [float(v) for v in controller.head_swing(eta)]
        except Exception:  # anything unexpected: not compilable
            return None
        want = _series(offset, cos, sin, eta)
        scale = 1.0 + sum(abs(v) for v in (offset, *cos, *sin)) * (1 + len(cos)) ** 2
        if len(got) != 3 or any(abs(g - w) > 1e-12 * scale for g, w in zip(got, want, strict=True)):
            return None
    return offset, cos, sin


def _series(offset, cos, sin, eta):
    h, dh, ddh = offset, 0.0, 0.0
    for k, (a, b) in enumerate(zip(cos, sin, strict=True), start=1):
        c, s = math.cos(k * eta), math.sin(k * eta)
        h += a * c + b * s
        dh += k * (b * c - a * s)
        ddh -= k * k * (a * c + b * s)
    return h, dh, ddh


def _guide_kinds(controller):
    """``(path kind, guidance kind)`` (keys of :data:`PATH_KINDS`, :data:`GUIDANCE_KINDS`) when
    the guidance and path are ones compiled here exactly, else None."""
    from ..control.guidance import LOSGuidance
    from ..control.integral_los import IntegralLOSGuidance
    from ..paths import StraightLine
    from ..paths.circle import Circle

    guidance = controller.guidance
    path = getattr(guidance, "path", None)
    if type(path) is StraightLine and not getattr(path, "tracked", False):
        path_kind = "line"
    elif (
        type(path) is Circle
        and path.closed
        and path.sweep is None
        and path.tracked is True
        and type(path).project is Circle.project
        and abs(path.direction) == 1.0
    ):
        path_kind = "circle"
    else:
        return None
    if type(guidance) is LOSGuidance and tuple(guidance.state_names) == ():
        guide_kind = "los"
    elif type(guidance) is IntegralLOSGuidance and tuple(guidance.state_names) == ("los_integral",):
        guide_kind = "integral_los"
    else:
        return None
    names = ("phi_0", "dphi_0", "eta", "Omega_1", "Omega_2")
    names += ("path_s",) if path_kind == "circle" else ()
    names += ("los_integral",) if guide_kind != "los" else ()
    if tuple(controller.state_names) != names:
        return None
    if not math.isfinite(float(controller.path_tracking_gain)):
        return None
    return path_kind, guide_kind


def supports_controller(controller) -> bool:
    """True when ``controller`` is the paper's :class:`~snakepath.control.VHCController` or the
    head-swing :class:`~snakepath.control.HeadSwingVHC` as compiled here: exactly one of those
    classes (the head swing a Fourier series of at most :data:`MAX_HARMONICS` harmonics that
    reproduces ``head_swing``), exactly :class:`~snakepath.control.LOSGuidance` or
    :class:`~snakepath.control.integral_los.IntegralLOSGuidance` on exactly a
    :class:`~snakepath.paths.StraightLine` or a closed :class:`~snakepath.paths.Circle` (arcs,
    other paths and subclasses fall back), no speed loop, the state layout of
    :class:`~snakepath.control.VHCController` for those, and a compilable model
    (:func:`supports`)."""
    from ..control.headswing import HeadSwingVHC
    from ..control.vhc import VHCController

    return (
        type(controller) in (VHCController, HeadSwingVHC)
        and getattr(controller, "speed", None) is None
        and _guide_kinds(controller) is not None
        and controller.head_reference in HEAD_MODES
        and supports(controller.model)
        and _head_swing_series(controller) is not None
    )


def pack_controller(controller, max_state: float = 1e6) -> np.ndarray:
    """Settings of a :class:`~snakepath.control.VHCController` (or
    :class:`~snakepath.control.HeadSwingVHC`) as the float array ``cp``."""
    if not supports_controller(controller):
        name = type(controller).__name__
        raise TypeError(f"controller {name} cannot be compiled (see supports_controller)")
    g, k, lf = controller.gait, controller.gains, controller.reference_filter
    path = controller.guidance.path
    offset, cos, sin = _head_swing_series(controller)
    path_kind, guide_kind = _guide_kinds(controller)
    line = (path.origin[0], path.origin[1], path.angle) if path_kind == "line" else (0.0, 0.0, 0.0)
    block = []
    if (path_kind, guide_kind) != ("line", "los"):
        guidance = controller.guidance
        circle = path_kind == "circle"
        block = [
            PATH_KINDS[path_kind], GUIDANCE_KINDS[guide_kind],
            path.center[0] if circle else 0.0, path.center[1] if circle else 0.0,
            path.radius if circle else 0.0, path.direction if circle else 0.0,
            path.start_angle if circle else 0.0, float(controller.path_tracking_gain),
            getattr(guidance, "integral_gain", 0.0), getattr(guidance, "curvature_lead", 0.0),
        ]
    return np.array(
        [
            g.amplitude, g.frequency, g.phase_shift,
            k.kp, k.kd, k.kp_head, k.kd_head,
            controller.guidance.look_ahead, lf.natural_frequency, lf.damping,
            *line,
            HEAD_MODES[controller.head_reference], controller.beta_tolerance, max_state,
            len(cos), offset, *cos, *sin, *block,
        ],
        dtype=np.float64,
    )  # fmt: skip


def pack_gains(
    alpha=math.pi / 6, omega=80 * math.pi / 180, delta=math.pi / 2, kp=5.0, kd=4.0, kp_head=5.0,
    kd_head=5.0, look_ahead=3.0, omega_n=0.8, psi_f=0.8, origin=(0.0, 0.0), angle=0.0,
    head="filtered", beta_tolerance=1e-9, max_state=1e6, swing_cosines=(), swing_sines=(),
    swing_offset=0.0,
) -> np.ndarray:  # fmt: skip
    """``cp`` from plain numbers (defaults: Section V of the paper, no head swing)."""
    if len(swing_cosines) != len(swing_sines):
        raise ValueError("swing_cosines and swing_sines must have the same length")
    return np.array(
        [alpha, omega, delta, kp, kd, kp_head, kd_head, look_ahead, omega_n, psi_f,
         origin[0], origin[1], angle, HEAD_MODES[head], beta_tolerance, max_state,
         len(swing_cosines), swing_offset, *swing_cosines, *swing_sines],
        dtype=np.float64,
    )  # fmt: skip


@njit(cache=True)
def guide_block(cp):
    """``(index of the path / guidance block in cp or -1, number of states after the five)``."""
    if cp.shape[0] <= _SWING + 1:
        return -1, 0
    g = _SWING + 2 + 2 * int(cp[_SWING])
    if cp.shape[0] < g + N_GUIDE:
        return -1, 0
    return g, int(cp[g]) + int(cp[g + 1])


@njit(cache=True)
def _round_half_even(q):
    k = math.floor(q + 0.5)
    if k - q == 0.5 and k % 2.0 != 0.0:  # a tie: Python's round() goes to the even neighbour
        k -= 1.0
    return k


@njit(cache=True)
def closed_loop_rhs(t, s, pp, pc, cp, W, out):
    """``out = s_dot`` of plant + VHC controller; returns a status code (0 = fine).

    Status 1/2: ``s`` not finite / ``max|s| > max_state`` (checked on entry, like the
    reference RHS); status 3: ``|sum(beta)| <= beta_tolerance``, eq. (58) undefined (the sum
    is left in ``W[_DIAG, 0]``). On a nonzero status ``out`` is filled with NaN. ``W`` is
    scratch from :func:`~snakepath.fast.plant.make_work`.
    """
    nc = s.shape[0]
    gb, n_extra = guide_block(cp)
    n = (nc - 9 - n_extra) // 2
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
    z0 = 2 * nq
    phi0, dphi0, eta, om1, om2 = s[z0], s[z0 + 1], s[z0 + 2], s[z0 + 3], s[z0 + 4]
    alpha, omega, delta = cp[0], cp[1], cp[2]
    kp, kd, kph, kdh = cp[3], cp[4], cp[5], cp[6]
    big_d, wn, psi = cp[7], cp[8], cp[9]
    sg, cg = math.sin(cp[12]), math.cos(cp[12])

    # Joint constraints (43) and outputs (47), (49).
    for i in range(n - 1):
        ph = eta + i * delta
        S = alpha * math.sin(ph)
        W[_SS, i] = S
        W[_Y, i] = s[i] - (S + phi0)
        W[_YD, i] = s[nq + i] - (omega * alpha * math.cos(ph) + dphi0)

    # Partial feedback linearization of the controller's model (26)-(30).
    f_theta, f_x, f_y = _pl(s, 0, s, nq, n, pc, W)
    sb = 0.0
    for i in range(n - 1):
        sb += W[_BETA, i]
    W[_DIAG, 0] = sb
    if not abs(sb) > cp[14]:
        out[:] = np.nan
        return BETA_VANISHED

    if gb < 0:
        # Head constraint (44) on the line: e = n . (p - origin), Phi_N = gamma - atan(e / Delta).
        e = -sg * (s[n] - cp[10]) + cg * (s[n + 1] - cp[11])
        phi_n = cp[12] - math.atan(e / big_d)
        om2dot = -wn * wn * om1 - 2.0 * psi * wn * om2 + wn * wn * phi_n  # filter (62)
        if cp[13] == 0.0:
            ref, dref, ddref = om1, om2, om2dot
        else:
            edot = -sg * s[nq + n] + cg * s[nq + n + 1]
            eddot = -sg * f_x + cg * f_y
            r = big_d * big_d + e * e
            ref = phi_n
            dref = -big_d * edot / r
            ddref = -big_d * eddot / r + 2.0 * big_d * e * edot * edot / (r * r)
    else:
        # Projection on the path (line or closed circle), as the Path classes compute it.
        circle = cp[gb] == 1.0
        integral = cp[gb + 1] == 1.0
        px, py = s[n], s[n + 1]
        if circle:
            cx, cy, rad, d, a0 = cp[gb + 2], cp[gb + 3], cp[gb + 4], cp[gb + 5], cp[gb + 6]
            s_hat = s[z0 + 5]
            dx, dy = px - cx, py - cy
            rr = math.hypot(dx, dy)
            if rr == 0.0:  # every point is closest: stay at the hint
                s_star = s_hat
            else:
                s0 = d * rad * (math.atan2(dy, dx) - a0)
                lap = 2 * math.pi * rad
                s_star = s0 + lap * _round_half_even((s_hat - s0) / lap)
            e = d * (rad - rr)
            gam = a0 + d * s_star / rad + d * math.pi / 2
            kap = d / rad
        else:
            dx, dy = px - cp[10], py - cp[11]
            s_star = cg * dx + sg * dy
            e = -sg * dx + cg * dy
            gam = cp[12]
            kap = 0.0
        # LOS (44) or integral LOS and their exact derivatives (guidance.path_kinematics, kappa' = 0).
        ct, st_ = math.cos(gam), math.sin(gam)
        vx, vy = s[nq + n], s[nq + n + 1]
        scale = 1.0 - kap * e
        tv = ct * vx + st_ * vy
        sdot = tv / scale
        edot = -st_ * vx + ct * vy
        eddot = (-st_ * f_x + ct * f_y) - kap * sdot * tv
        sddot = (
            (kap * sdot * edot + (ct * f_x + st_ * f_y)) * scale + tv * (0.0 * sdot * e + kap * edot)
        ) / (scale * scale)
        gdot = kap * sdot
        gddot = 0.0 * sdot * sdot + kap * sddot
        if integral:
            sigma, lead = cp[gb + 8], cp[gb + 9]
            y_int = s[z0 + 5 + (1 if circle else 0)]
            eb = e + sigma * y_int
            phi_n = gam + lead * kap - math.atan(eb / big_d)
            r = big_d * big_d + eb * eb
            ydot = big_d * e / r
            ebdot = edot + sigma * ydot
            yddot = big_d * edot / r - 2 * big_d * e * eb * ebdot / (r * r)
            ebddot = eddot + sigma * yddot
            rate = gdot + lead * 0.0 * sdot - big_d * ebdot / r
            acc = gddot - big_d * ebddot / r + 2 * big_d * eb * ebdot * ebdot / (r * r)
        else:
            ydot = 0.0
            phi_n = gam - math.atan(e / big_d)
            r = big_d * big_d + e * e
            rate = gdot - big_d * edot / r
            acc = gddot - big_d * eddot / r + 2 * big_d * e * edot * edot / (r * r)
        om2dot = -wn * wn * om1 - 2.0 * psi * wn * om2 + wn * wn * phi_n  # filter (62)
        if cp[13] == 0.0:
            ref, dref, ddref = om1, om2, om2dot
        else:
            ref, dref, ddref = phi_n, rate, acc
        W[_DIAG, 3] = s_star
        if circle:
            out[z0 + 5] = sdot + cp[gb + 7] * (s_star - s_hat)
        if integral:
            out[z0 + 5 + (1 if circle else 0)] = ydot
    # Head swing: Phi_N = Phi_LOS + H(eta), d/dt = omega d/deta (eta'' = 0), as the reference.
    if cp.shape[0] > _SWING + 1:
        nh = int(cp[_SWING])
        if nh > 0 or cp[_SWING + 1] != 0.0:
            h, dh, ddh = cp[_SWING + 1], 0.0, 0.0
            for k in range(1, nh + 1):
                a, b = cp[_SWING + 1 + k], cp[_SWING + 1 + nh + k]
                c, sn = math.cos(k * eta), math.sin(k * eta)
                h += a * c + b * sn
                dh += k * (b * c - a * sn)
                ddh -= k * k * (a * c + b * sn)
            ref, dref, ddref = ref + h, dref + omega * dh, ddref + omega * omega * ddh
    y_n = s[n - 1] - ref
    yd_n = s[nq + n - 1] - dref
    W[_Y, n - 1] = y_n
    W[_YD, n - 1] = yd_n
    W[_DIAG, 1] = e
    W[_DIAG, 2] = phi_n

    # Dynamic compensator (58) and joint law (52) with d2Phi_i = -omega^2 S_i + phi0_ddot (57).
    w2 = omega * omega
    acc = 0.0
    for i in range(n - 1):
        acc += W[_BETA, i] * (w2 * W[_SS, i] + kp * W[_Y, i] + kd * W[_YD, i])
    phi0dd = (acc + ddref - f_theta - kph * y_n - kdh * yd_n) / sb
    for i in range(n - 1):
        W[_VAR, i] = -w2 * W[_SS, i] + phi0dd - kp * W[_Y, i] - kd * W[_YD, i]

    # Torques from the controller's model (24) into W[TAU], then the plant (11).
    _lt_after(W, n, pc)
    for i in range(nq):
        out[i] = s[nq + i]
    _fd(s, 0, s, nq, n, pp, W, out, nq)
    out[z0] = dphi0
    out[z0 + 1] = phi0dd
    out[z0 + 2] = omega
    out[z0 + 3] = om2
    out[z0 + 4] = om2dot
    return OK


@njit(cache=True)
def outputs_kernel(t, S, pp, pc, cp, tau, y, ydot, e, los, path_s):
    """Controller outputs at every sample ``S[k]`` (the arrays of :class:`snakepath.sim.Result`).

    ``tau`` (T, N-1), ``y, ydot`` (T, N) of eq. (47)-(49), cross-track error ``e``, LOS angle
    ``Phi_N(x)`` (44) and the arc length along the line; left as NaN where the controller is
    undefined (``sum(beta)`` vanished) or the state is not finite. ``cp[15]`` is ignored.
    """
    T, nc = S.shape
    gb, n_extra = guide_block(cp)
    n = (nc - 9 - n_extra) // 2
    W = np.empty((N_WORK, n + 2))
    out = np.empty(nc)
    cpi = cp.copy()
    cpi[15] = np.inf
    sg, cg = math.sin(cp[12]), math.cos(cp[12])
    for k in range(T):
        st = closed_loop_rhs(t[k], S[k], pp, pc, cpi, W, out)
        if st != OK:
            tau[k, :] = np.nan
            y[k, :] = np.nan
            ydot[k, :] = np.nan
            e[k] = np.nan
            los[k] = np.nan
            path_s[k] = np.nan
            continue
        for i in range(n - 1):
            tau[k, i] = W[_TAU, i]
        for i in range(n):
            y[k, i] = W[_Y, i]
            ydot[k, i] = W[_YD, i]
        e[k] = W[_DIAG, 1]
        los[k] = W[_DIAG, 2]
        if gb < 0:
            path_s[k] = cg * (S[k, n] - cp[10]) + sg * (S[k, n + 1] - cp[11])
        else:
            path_s[k] = W[_DIAG, 3]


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
        self.work = make_work(plant.n_links)

    @property
    def n_states(self) -> int:
        return 2 * self.n_links + 9 + guide_block(self.cp)[1]

    def rhs_into(self, t, s, out) -> int:
        """``out = s_dot``; returns the status code."""
        return closed_loop_rhs(t, s, self.pp, self.pc, self.cp, self.work, out)

    def rhs(self, t, s) -> np.ndarray:
        """``s_dot`` as a new array (NaN where the status is nonzero)."""
        out = np.empty(self.n_states)
        s = np.ascontiguousarray(s, dtype=np.float64)
        closed_loop_rhs(float(t), s, self.pp, self.pc, self.cp, self.work, out)
        return out
