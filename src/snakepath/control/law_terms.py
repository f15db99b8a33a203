"""The pieces of the control law (Numba kernels over the packed array ``C``): the speed
reference and loop, the LOS guidance terms, the head swing ``H(eta)`` and the joint-limit
barrier and saturation on ``phi_0``. :func:`snakepath.control.kernels.control_law` assembles
them; the Python classes call them for their own methods.
"""

from __future__ import annotations

import math

from .._jit import kernel
from ..paths.kernels import path_eval, path_project
from .layout import (
    ALPHA,
    C0,
    FILTER_TIME,
    GUIDE,
    HEADER,
    LEAD,
    LOOK_AHEAD,
    N_HARM,
    N_STEPS,
    OBS_K1,
    OBS_K2,
    OBS_SPEED_MIN,
    OBS_TIME,
    OMEGA_MAX,
    OMEGA_MIN,
    OMEGA_TIME,
    PREVIEW,
    SHAPE_LIMIT,
    SHAPE_RATE,
    SIGMA,
    SPEED_PER_OMEGA,
    V_KI,
    V_KP,
)

#: the pieces with one compiled caller (:func:`speed_terms`, :func:`guidance_projection`), inlined
#: in Numba IR into it; called from Python they compile as any kernel
_inline = kernel(inline="always")


@_inline
def speed_reference(t, C):
    """``v_ref(t)`` of the speed loop's steps (each value holds from its time on), m/s.

    Parameters
    ----------
    t : float
        Time, s.
    C : ndarray
        Packed controller (layout in the module docstring).

    Returns
    -------
    float
        m/s.
    """
    first = HEADER + 2 * int(C[N_HARM])
    k = int(C[N_STEPS])
    v = C[first + 1]
    for i in range(1, k):
        if C[first + 2 * i] <= t:
            v = C[first + 2 * i + 1]
        else:
            break
    return v


@_inline
def speed_command(t, C, lp2, integral):
    """``(v_ref, error, raw, omega_cmd)`` of the speed loop's PI law with feed-forward.

    Parameters
    ----------
    t : float
        Time, s.
    C : ndarray
        Packed controller (layout in the module docstring).
    lp2 : float
        The filtered speed along the path, m/s.
    integral : float
        The integral of the speed error, m.

    Returns
    -------
    v_ref : float
        The command, m/s.
    error : float
        ``v_ref - lp2``, m/s.
    raw : float
        The unclipped frequency command, rad/s.
    omega_cmd : float
        ``raw`` clipped to ``[OMEGA_MIN, OMEGA_MAX]``, rad/s.
    """
    v_ref = speed_reference(t, C)
    error = v_ref - lp2
    raw = v_ref / C[SPEED_PER_OMEGA] + C[V_KP] * error + C[V_KI] * integral
    cmd = min(C[OMEGA_MAX], max(C[OMEGA_MIN], raw))
    return v_ref, error, raw, cmd


@_inline
def previewed_curvature(P, C, s_star, kappa, dkappa):
    """The curvature the integral-LOS lead multiplies: ``kappa(s*)`` and its slope, or with a
    preview window ``p = C[PREVIEW] > 0`` the mean curvature over ``[s*, s* + p]``,
    ``kbar = (gamma(s* + p) - gamma(s*)) / p``, and its slope ``(kappa(s* + p) - kappa(s*)) / p``
    (so that ``p kbar`` is the path's turn over the window; on a circle ``kbar = kappa``).

    Parameters
    ----------
    P : ndarray
        Packed path (:mod:`snakepath.paths.kernels`).
    C : ndarray
        Packed controller (layout in :mod:`snakepath.control.layout`).
    s_star : float
        Arc length of the projection, m.
    kappa, dkappa : float
        ``kappa(s*)`` and ``kappa'(s*)`` of the projection, 1/m and 1/m^2.

    Returns
    -------
    kbar, dkbar : float
        1/m and 1/m^2 (``kappa, dkappa`` exactly when the preview is off).
    """
    p = C[PREVIEW]
    if not p > 0.0:
        return kappa, dkappa
    _, _, g0, k0, _ = path_eval(P, s_star)
    _, _, g1, k1, _ = path_eval(P, s_star + p)
    return (g1 - g0) / p, (k1 - k0) / p


@kernel
def guidance_projection(P, C, px, py, s_hint, use_hint):
    """The projection the control law reads: :func:`~snakepath.paths.kernels.path_project`'s
    ``(s*, e, gamma, kappa, kappa')`` followed by :func:`previewed_curvature`'s ``(kbar, kbar')``.

    Parameters
    ----------
    P : ndarray
        Packed path.
    C : ndarray
        Packed controller.
    px, py : float
        CM position, m.
    s_hint : float
        Tracked arc length, m (read when ``use_hint``).
    use_hint : bool
        Local projection around ``s_hint``.

    Returns
    -------
    tuple of 7 float
        ``(s*, e, gamma, kappa, kappa', kbar, kbar')``.
    """
    s_star, e, gam, kap, dkap = path_project(P, px, py, s_hint, use_hint)
    kb, dkb = previewed_curvature(P, C, s_star, kap, dkap)
    return s_star, e, gam, kap, dkap, kb, dkb


@kernel
def guidance_terms(C, proj, vx, vy, f_x, f_y, y_int):
    """LOS angle (44) or integral LOS, with exact first and second time derivatives.

    ``proj = (s*, e, gamma, kappa, kappa', kbar, kbar')``; ``(vx, vy)`` and ``(f_x, f_y)`` the CM velocity
    and acceleration (eq. 29-30). With ``t, n`` the tangent and normal at ``s*``:
    ``s' = t.p' / (1 - kappa e)``, ``e' = n.p'``, ``e'' = n.p'' - kappa s' t.p'``,
    ``gamma' = kappa s'``, ``gamma'' = kappa' s'^2 + kappa s''``. Integral LOS (Kelasidi et al.
    2017): ``Phi_N = gamma + d kbar - atan((e + sigma y_int) / Delta)``, ``y_int' = Delta e /
    ((e + sigma y_int)^2 + Delta^2)``, with ``kbar`` the curvature at ``s*`` or its mean over
    the preview window ahead (:func:`previewed_curvature`); the lead's rate ``d kbar' s'`` is
    included, its acceleration neglected.

    Returns ``(Phi_N, Phi_N', Phi_N'', s', y_int')`` (the angle not yet on any branch).

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in the module docstring).
    proj : tuple of 7 float
        ``(s*, e, gamma, kappa, kappa', kbar, kbar')`` of the CM on the path (m, m, rad, 1/m,
        1/m^2, 1/m, 1/m^2; :func:`guidance_projection`).
    vx, vy : float
        CM velocity, m/s.
    f_x, f_y : float
        CM acceleration (eq. 29-30), m/s^2.
    y_int : float
        The integral LOS state, m (unused by plain LOS).

    Returns
    -------
    phi_n : float
        ``Phi_N``, rad.
    rate, acc : float
        ``Phi_N'`` and ``Phi_N''``, rad/s and rad/s^2.
    sdot : float
        ``s'``, m/s.
    ydot_int : float
        ``y_int'``, m/s (0 for plain LOS).
    """
    s_star, e, gam, kap, dkap, kbar, dkbar = proj
    ct, st_ = math.cos(gam), math.sin(gam)
    scale = 1.0 - kap * e
    tv = ct * vx + st_ * vy
    sdot = tv / scale
    edot = -st_ * vx + ct * vy
    eddot = (-st_ * f_x + ct * f_y) - kap * sdot * tv
    sddot = ((kap * sdot * edot + (ct * f_x + st_ * f_y)) * scale + tv * (dkap * sdot * e + kap * edot)) / (
        scale * scale
    )
    gdot = kap * sdot
    gddot = dkap * sdot * sdot + kap * sddot
    big_d = C[LOOK_AHEAD]
    ydot_int = 0.0
    if C[GUIDE] == 1.0:
        sigma, lead = C[SIGMA], C[LEAD]
        eb = e + sigma * y_int
        phi_n = gam + lead * kbar - math.atan(eb / big_d)
        r = big_d * big_d + eb * eb
        ydot_int = big_d * e / r
        ebdot = edot + sigma * ydot_int
        yddot = big_d * edot / r - 2.0 * big_d * e * eb * ebdot / (r * r)
        ebddot = eddot + sigma * yddot
        rate = gdot + lead * dkbar * sdot - big_d * ebdot / r
        acc = gddot - big_d * ebddot / r + 2.0 * big_d * eb * ebdot * ebdot / (r * r)
    else:
        phi_n = gam - math.atan(e / big_d)
        r = big_d * big_d + e * e
        rate = gdot - big_d * edot / r
        acc = gddot - big_d * eddot / r + 2.0 * big_d * e * edot * edot / (r * r)
    return phi_n, rate, acc, sdot, ydot_int


@kernel
def current_compensation(C, proj, sdot, cx, cy, speed):
    """The current observer's guidance terms: curvature lead and crab angle, with their rates.

    The LOS angle (44) is for the direction of the robot's motion *through the water*; a current
    ``V_c`` adds ``V_n = n . V_c`` across the path to the ground velocity, which the heading
    cancels by turning ``asin(V_n / U)`` into it (``U`` the speed through the water): ``Phi_N =
    gamma + d kappa_w - atan(e / Delta) - asin(V_n_hat / U_hat)``, with the observer's estimates
    ``V_c_hat`` and ``U_hat`` (:func:`observer_rates`). The curvature lead is taken on the curve
    the body swims through the water, ``kappa_w = kappa (sqrt(U^2 - V_n^2) + V_t) / U``
    (``V_t`` the current along the path: the same arc is swept faster downstream). The ratio
    ``V_n / U`` is clipped to 0.9 (a current faster than the robot cannot be cancelled) and
    ``U_hat`` floored at :data:`OBS_SPEED_MIN`.
    The rate includes ``gamma'`` acting on ``V_n_hat`` and the lead's ``d kappa' s'``; the
    estimates' own rates and the acceleration of the term are neglected (they only matter for
    ``head_reference = "exact"``).

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in :mod:`snakepath.control.layout`).
    proj : tuple of 5 float
        ``(s*, e, gamma, kappa, kappa')`` of the CM on the path.
    sdot : float
        ``s'``, m/s.
    cx, cy : float
        The estimated current, m/s.
    speed : float
        The estimated speed through the water, m/s.

    Returns
    -------
    angle, rate : float
        Added to ``Phi_N`` (rad) and ``Phi_N'`` (rad/s).
    """
    gam, kap, dkap = proj[2], proj[3], proj[4]
    ct, st_ = math.cos(gam), math.sin(gam)
    u = max(speed, OBS_SPEED_MIN)
    r = (-st_ * cx + ct * cy) / u
    dr = -kap * sdot * (ct * cx + st_ * cy) / u
    if r > 0.9:
        r, dr = 0.9, 0.0
    elif r < -0.9:
        r, dr = -0.9, 0.0
    # the lead d kappa is for the curve the body swims through the water: its curvature is the
    # path's times (speed along the path) / (speed through the water), both from the estimates
    ratio = math.sqrt(1.0 - r * r) + (ct * cx + st_ * cy) / u
    lead = C[LEAD] * ratio
    return lead * kap - math.asin(r), lead * dkap * sdot - dr / math.sqrt(1.0 - r * r)


@kernel
def observer_rates(C, s, nq, io, ax, ay, heading, out, oo):
    """The current observer's state rates into ``out[oo : oo + N_OBSERVER]``.

    States ``[v_hat (2), V_c_hat (2), U_hat]`` at ``s[io:]``. From the CM velocity model - the
    controller's model of the robot in the estimated current ``V_c_hat``, which predicts the
    CM acceleration ``a_hat = (ax, ay)`` under the torques applied - the observer

        v_hat' = a_hat + k_1 (p' - v_hat),      V_c_hat' = k_2 (p' - v_hat),

    compares the measured CM velocity ``p'`` with its prediction. Linearized about the true
    current, with ``D = -d a / d V_c`` (the drag's sensitivity, positive definite while the
    robot moves through the water), the errors obey ``v_err' = D V_err - k_1 v_err``,
    ``V_err' = -k_2 v_err``: ``s^2 + k_1 s + k_2 D``, stable for any ``k_1, k_2 > 0``, and zero
    is an equilibrium exactly when the model is right. ``U_hat' = ((p' - V_c_hat) . h - U_hat)
    / T`` low-passes the speed through the water along the direction ``h`` the controller steers
    (its head reference: the head angle of the VHC, the mean link angle of the classic LOS
    baseline, at steady state), which is the direction of the mean motion through the water.

    Parameters
    ----------
    C : ndarray
        Packed controller.
    s : ndarray
        Closed-loop state ``[x, xdot, z]``.
    nq : int
        ``N + 2``.
    io : int
        Index of the observer's first state in ``s``.
    ax, ay : float
        The model's CM acceleration in the estimated current, m/s^2.
    heading : float
        The controller's heading reference, rad.
    out : ndarray
        Receives the rates.
    oo : int
        Offset of the rates in ``out``.
    """
    n = nq - 2
    vx, vy = s[nq + n], s[nq + n + 1]
    ex, ey = vx - s[io], vy - s[io + 1]
    k1, k2 = C[OBS_K1], C[OBS_K2]
    out[oo] = ax + k1 * ex
    out[oo + 1] = ay + k1 * ey
    out[oo + 2] = k2 * ex
    out[oo + 3] = k2 * ey
    u = (vx - s[io + 2]) * math.cos(heading) + (vy - s[io + 3]) * math.sin(heading)
    out[oo + 4] = (u - s[io + 4]) / C[OBS_TIME]


@kernel
def speed_terms(t, C, lp1, lp2, integral, omega, speed):
    """The speed loop on the gait frequency (after Mohammadi et al., IEEE TCST 2016).

    States ``lp1, lp2`` (two first-order filters of the speed along the path, time constant
    ``FILTER_TIME`` each), ``integral`` and ``omega``; ``omega_cmd = clip(v_ref /
    speed_per_omega + k_p (v_ref - lp2) + k_i integral)``; the integral stops while the command
    is clipped and the error pushes further out; ``omega' = (omega_cmd - omega) / OMEGA_TIME``.

    Returns ``(omega', v_ref, lp1', lp2', integral')``.

    Parameters
    ----------
    t : float
        Time, s.
    C : ndarray
        Packed controller (layout in the module docstring).
    lp1, lp2 : float
        The two filtered speeds, m/s.
    integral : float
        The integral of the speed error, m.
    omega : float
        The gait frequency, rad/s.
    speed : float
        The measured speed along the path ``s'``, m/s.

    Returns
    -------
    domega : float
        ``omega'``, rad/s^2.
    v_ref : float
        m/s.
    dlp1, dlp2 : float
        The filters' rates, m/s^2.
    dintegral : float
        The integral's rate, m/s (0 while winding out).
    """
    v_ref, error, raw, cmd = speed_command(t, C, lp2, integral)
    winding_out = (raw > C[OMEGA_MAX] and error > 0) or (raw < C[OMEGA_MIN] and error < 0)
    T = C[FILTER_TIME]
    domega = (cmd - omega) / C[OMEGA_TIME]
    return domega, v_ref, (speed - lp1) / T, (lp1 - lp2) / T, 0.0 if winding_out else error


@kernel
def head_swing(C, eta):
    """``H(eta), dH/deta, d2H/deta2`` of the packed Fourier series (zero without one).

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in the module docstring).
    eta : float
        Gait phase, rad.

    Returns
    -------
    h, dh, ddh : float
        ``H`` (rad) and its first and second derivatives in ``eta``.
    """
    nh = int(C[N_HARM])
    h, dh, ddh = C[C0], 0.0, 0.0
    for k in range(1, nh + 1):
        a, b = C[HEADER + k - 1], C[HEADER + nh + k - 1]
        c, sn = math.cos(k * eta), math.sin(k * eta)
        h += a * c + b * sn
        dh += k * (b * c - a * sn)
        ddh -= k * k * (a * c + b * sn)
    return h, dh, ddh


@kernel
def offset_barrier(C, phi0, dphi0, phi0dd):
    """The VHC's ``phi_0''`` kept inside the joint limits: a second-order barrier.

    The commanded joint angles ``Phi_i = S_i + phi_0`` (43) stay in ``[-q_max, q_max]`` when
    ``|phi_0| <= b = q_max - |alpha|``. With ``h = b -+ phi_0`` the barrier condition
    ``h'' + 2 lambda h' + lambda^2 h >= 0`` keeps ``h >= 0`` for all time once it holds at the
    start (``h(0) >= 0``, ``h'(0) + lambda h(0) >= 0``; ``phi_0 = phi_0' = 0`` at rest); it
    bounds ``phi_0''`` to ``[-lambda^2 (b + phi_0) - 2 lambda phi_0', lambda^2 (b - phi_0) -
    2 lambda phi_0']``, a non-empty interval. ``phi_0''`` of (58) is clipped to it, so the joints
    still obey (53) about the saturated shape; only the head constraint (59) is given up while
    the clip acts, and the robot turns at the largest curvature its joints allow.
    ``lambda`` = :data:`SHAPE_RATE`. Without a limit (``C[SHAPE_LIMIT] = 0``) ``phi_0''``
    passes unchanged.

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in the module docstring).
    phi0, dphi0 : float
        ``phi_0`` (rad) and ``phi_0'`` (rad/s).
    phi0dd : float
        ``phi_0''`` of (58), rad/s^2.

    Returns
    -------
    phi0dd : float
        The clipped ``phi_0''``, rad/s^2.
    saturated : bool
        Whether the clip acted.
    """
    q_max = C[SHAPE_LIMIT]
    if q_max == 0.0:
        return phi0dd, False
    b = q_max - abs(C[ALPHA])
    lam = SHAPE_RATE
    hi = lam * lam * (b - phi0) - 2.0 * lam * dphi0
    lo = -lam * lam * (b + phi0) - 2.0 * lam * dphi0
    if phi0dd > hi:
        return hi, True
    if phi0dd < lo:
        return lo, True
    return phi0dd, False


@kernel
def offset_saturation(C, u):
    """``sigma(u), sigma'(u), sigma''(u)``: the classic baseline's offset kept inside the limits.

    ``phi_0 = sigma(k_theta (theta_bar - theta_ref))`` with ``sigma`` the identity for ``|u| <=
    u_0 = 0.8 b`` and ``sign(u) (u_0 + (b - u_0) tanh((|u| - u_0) / (b - u_0)))`` beyond (twice
    continuously differentiable, ``|sigma| < b = q_max - |alpha|``), so ``|Phi_i| < q_max``.
    Without a limit ``sigma`` is the identity.

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in the module docstring).
    u : float
        The unsaturated offset, rad.

    Returns
    -------
    sigma, dsigma, ddsigma : float
        rad, 1, 1/rad.
    """
    q_max = C[SHAPE_LIMIT]
    if q_max == 0.0:
        return u, 1.0, 0.0
    b = q_max - abs(C[ALPHA])
    u0 = 0.8 * b
    au = abs(u)
    if au <= u0:
        return u, 1.0, 0.0
    w = b - u0
    th = math.tanh((au - u0) / w)
    sech2 = 1.0 - th * th
    sg = 1.0 if u > 0 else -1.0
    return sg * (u0 + w * th), sech2, -sg * 2.0 * th * sech2 / w
