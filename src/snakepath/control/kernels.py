"""Every control law of the package, written once, over plain arrays (Numba kernels).

The Python controller classes (:class:`~snakepath.control.VHCController`,
:class:`~snakepath.control.HeadSwingVHC`, :class:`~snakepath.control.ClassicLOSController`,
:class:`~snakepath.control.OpenLoopGait`) are frozen parameter objects whose ``pack()`` fills
the float array ``C`` laid out below; :func:`control_law` is the only place their mathematics
is written. The readable engine calls it from ``Controller.evaluate`` with the NumPy model's
partial linearization; the compiled engine calls it inside its fused right-hand side with the
O(N) kernels' (:mod:`snakepath.model.kernels`). What the engine supplies:

* the closed-loop state ``s = [x (N+2), xdot (N+2), z]``;
* the projection of the CM on the path, ``(s*, e, gamma, kappa, kappa')`` (the path kernels of
  :mod:`snakepath.paths.kernels`, or a Python path's ``project``), taken from the tracked arc
  length ``z[hint_index(C)]`` when the path needs one;
* the partial linearization of the controller's *own* model (eq. 26-30): ``f_theta, f_x,
  f_y`` and ``beta`` in row ``ROW_BETA`` of the work array ``W``.

It returns ``vartheta`` (the joint accelerations to impose, eq. 24's input) in row ``ROW_VARTHETA`` of
``W``, the outputs ``y, ydot`` (eq. 47, 49) in rows :data:`ROW_Y`, :data:`ROW_YD`, the
controller-state derivatives into ``out[zo:]`` and diagnostics in ``D`` (indices ``D_*``).

Layout of ``C`` (indices are the module constants)::

    KIND            0 vhc (Section IV, also the head-swing VHC), 1 classic LOS, 2 open loop
    ALPHA OMEGA DELTA            serpenoid (43)
    KP KD KP_HEAD KD_HEAD        joint law (52), compensator (58)
    LOOK_AHEAD                   Delta of (44)
    FILTER_WN FILTER_PSI         reference filter (62)
    HEAD_MODE       0 filtered (Omega_1, the paper), 1 exact Phi_N(x)
    BETA_TOL                     |sum beta| below which (58) is undefined
    HEADING_GAIN                 k_theta of the classic LOS baseline
    GUIDE           0 LOS (44), 1 integral LOS (Kelasidi et al. 2017)
    SIGMA LEAD                   integral gain, curvature lead d
    TRACKED K_S                  arc-length state s_hat and its gain
    SPEED           0 constant omega, 1 speed loop on omega
    V_KP V_KI OMEGA_MIN OMEGA_MAX SPEED_PER_OMEGA FILTER_TIME OMEGA_TIME N_STEPS
    N_HARM C0                    head swing H(eta) = c_0 + sum a_k cos k eta + b_k sin k eta
    DOB_GAIN N_DOB               disturbance observer of the robust VHC: bandwidth L (1/s) and
                                 its number of states (N, or 0 without one)
    SHAPE_LIMIT                  bound q_max on the commanded joint angles |Phi_i| (0: none)
    then a_1..a_K, b_1..b_K, then N_STEPS pairs (t_i, v_ref_i)

Controller states ``z``: ``[phi_0, phi_0', eta, Omega_1, Omega_2]`` for the VHC, ``[eta]``
for the baselines, then ``path_s`` (tracked paths), ``los_integral`` (integral LOS) and
``speed_lp1, speed_lp2, speed_integral, omega`` (speed loop) and the disturbance observer's
``dob_1 .. dob_{N-1}, dob_head`` (robust VHC), each only when used.

Angles on the right branch: the LOS angle is taken on the branch (``+ 2 pi k``) nearest the
angle it is compared with - the filter state ``Omega_1`` (filtered head reference), the head
angle (exact reference) or the mean link angle (baselines) - so no controller ever turns the
head the long way round; on the paper's runs ``k = 0`` throughout.
"""

from __future__ import annotations

import math

from .._jit import kernel
from ..model.kernels import ROW_BETA, ROW_FREE, ROW_VARTHETA

# -- layout of C ----------------------------------------------------------------------------
KIND, ALPHA, OMEGA, DELTA = 0, 1, 2, 3
KP, KD, KP_HEAD, KD_HEAD = 4, 5, 6, 7
LOOK_AHEAD, FILTER_WN, FILTER_PSI, HEAD_MODE, BETA_TOL, HEADING_GAIN = 8, 9, 10, 11, 12, 13
GUIDE, SIGMA, LEAD, TRACKED, K_S = 14, 15, 16, 17, 18
SPEED, V_KP, V_KI, OMEGA_MIN, OMEGA_MAX, SPEED_PER_OMEGA, FILTER_TIME, OMEGA_TIME, N_STEPS = (
    19, 20, 21, 22, 23, 24, 25, 26, 27,
)  # fmt: skip
N_HARM, C0 = 28, 29
DOB_GAIN, N_DOB = 30, 31
SHAPE_LIMIT = 32
HEADER = 33  # a_k start here

#: ``lambda`` (1/s) of the joint-limit barrier on ``phi_0`` (see :func:`offset_barrier`)
SHAPE_RATE = 10.0

VHC, CLASSIC_LOS, OPEN_LOOP = 0, 1, 2
KINDS = {"vhc": VHC, "classic-los": CLASSIC_LOS, "open-loop": OPEN_LOOP}
HEAD_MODES = {"filtered": 0.0, "exact": 1.0}
GUIDES = {"los": 0.0, "integral_los": 1.0}

# -- rows of W used here (beyond the plant kernels' rows) -----------------------------------
ROW_S, ROW_Y, ROW_YD, ROW_DQ = ROW_FREE, ROW_FREE + 1, ROW_FREE + 2, ROW_FREE + 3

# -- diagnostics in D -------------------------------------------------------------------------
D_CROSS_TRACK, D_LOS_ANGLE, D_PATH_S, D_PHI0_DDOT, D_BETA_SUM, D_HEAD_REF = 0, 1, 2, 3, 4, 5
D_PATH_RATE, D_V_REF, D_OMEGA, D_PHI0, D_DPHI0, D_DENOM = 6, 7, 8, 9, 10, 11
D_SHAPE_SATURATED = 12  # 1 while the joint-limit saturation acts on phi_0, else 0
N_DIAG = 13

# -- status codes (0 = fine); the engines add their own above these -------------------------
OK, BETA_VANISHED, OFFSET_SINGULAR = 0, 3, 5

TWO_PI = 2.0 * math.pi


@kernel
def n_base_states(C):
    """Controller states before the optional ones: 5 (VHC) or 1 (baselines).

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in the module docstring).

    Returns
    -------
    int
    """
    return 5 if C[KIND] == VHC else 1


@kernel
def n_states(C):
    """Number of controller states ``len(z)`` for the packed controller ``C``.

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in the module docstring).

    Returns
    -------
    int
        ``n_z``.
    """
    n = n_base_states(C)
    if C[TRACKED] != 0.0:
        n += 1
    if C[GUIDE] == 1.0:
        n += 1
    if C[SPEED] != 0.0:
        n += 4
    n += int(C[N_DOB])
    return n


@kernel
def hint_index(C):
    """Index in ``z`` of the tracked arc length ``s_hat`` (the projection's hint), or -1.

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in the module docstring).

    Returns
    -------
    int
    """
    return n_base_states(C) if C[TRACKED] != 0.0 else -1


@kernel
def _branch(angle, anchor):
    """``angle + 2 pi k`` nearest ``anchor`` (``k = 0`` exactly when within pi)."""
    return angle + TWO_PI * math.floor((anchor - angle) / TWO_PI + 0.5)


@kernel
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


@kernel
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


@kernel
def guidance_terms(C, proj, vx, vy, f_x, f_y, y_int):
    """LOS angle (44) or integral LOS, with exact first and second time derivatives.

    ``proj = (s*, e, gamma, kappa, kappa')``; ``(vx, vy)`` and ``(f_x, f_y)`` the CM velocity
    and acceleration (eq. 29-30). With ``t, n`` the tangent and normal at ``s*``:
    ``s' = t.p' / (1 - kappa e)``, ``e' = n.p'``, ``e'' = n.p'' - kappa s' t.p'``,
    ``gamma' = kappa s'``, ``gamma'' = kappa' s'^2 + kappa s''``. Integral LOS (Kelasidi et al.
    2017): ``Phi_N = gamma + d kappa - atan((e + sigma y_int) / Delta)``, ``y_int' = Delta e /
    ((e + sigma y_int)^2 + Delta^2)``; the lead's rate ``d kappa' s'`` is included, its
    acceleration neglected.

    Returns ``(Phi_N, Phi_N', Phi_N'', s', y_int')`` (the angle not yet on any branch).

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in the module docstring).
    proj : tuple of 5 float
        ``(s*, e, gamma, kappa, kappa')`` of the CM on the path (m, m, rad, 1/m, 1/m^2).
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
    s_star, e, gam, kap, dkap = proj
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
        phi_n = gam + lead * kap - math.atan(eb / big_d)
        r = big_d * big_d + eb * eb
        ydot_int = big_d * e / r
        ebdot = edot + sigma * ydot_int
        yddot = big_d * edot / r - 2.0 * big_d * e * eb * ebdot / (r * r)
        ebddot = eddot + sigma * yddot
        rate = gdot + lead * dkap * sdot - big_d * ebdot / r
        acc = gddot - big_d * ebddot / r + 2.0 * big_d * eb * ebdot * ebdot / (r * r)
    else:
        phi_n = gam - math.atan(e / big_d)
        r = big_d * big_d + e * e
        rate = gdot - big_d * edot / r
        acc = gddot - big_d * eddot / r + 2.0 * big_d * e * edot * edot / (r * r)
    return phi_n, rate, acc, sdot, ydot_int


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


@kernel
def control_law(t, s, nq, C, proj, f_theta, f_x, f_y, W, D, out, zo):
    """One evaluation of the packed controller ``C`` (see the module docstring).

    Parameters
    ----------
    t : float
        Time, s.
    s : ndarray, shape (2 (N+2) + n_z,)
        Closed-loop state ``[x, xdot, z]`` (rad, m, rad/s, m/s, controller states).
    nq : int
        ``N + 2``.
    C : ndarray
        Packed controller (layout in the module docstring).
    proj : tuple of 5 float
        ``(s*, e, gamma, kappa, kappa')`` of the CM on the path (m, m, rad, 1/m, 1/m^2).
    f_theta, f_x, f_y : float
        Eq. (26)-(30) of the controller's model, rad/s^2 and m/s^2; ``beta`` (eq. 28) is read
        from ``W[ROW_BETA, :N-1]``.
    W : ndarray, shape (32, N+2)
        Work array: ``vartheta`` (rad/s^2) is written to ``W[ROW_VARTHETA, :N-1]``, ``y`` and ``ydot``
        (eq. 47, 49) to rows :data:`ROW_Y` and :data:`ROW_YD`.
    D : ndarray, shape (N_DIAG,)
        Receives the diagnostics (indices ``D_*``).
    out : ndarray
        Receives the controller-state derivatives in ``out[zo : zo + n_z]``.
    zo : int
        Offset of ``z'`` in ``out`` (``2 (N+2)`` in the closed loop's ``s'``).

    Returns
    -------
    int
        ``OK``, ``BETA_VANISHED`` (eq. 58 undefined) or ``OFFSET_SINGULAR`` (the classic
        baseline's ``1 - k_theta sum c`` vanished).
    """
    n = nq - 2
    z0 = 2 * nq
    kind = C[KIND]
    vhc = kind == VHC
    nb = n_base_states(C)
    eta = s[z0 + 2] if vhc else s[z0]
    i = z0 + nb
    tracked = C[TRACKED] != 0.0
    ilos = C[GUIDE] == 1.0
    speed = C[SPEED] != 0.0
    i_track = i
    if tracked:
        i += 1
    i_int = i
    if ilos:
        i += 1
    i_speed = i
    i_dob = i + (4 if speed else 0)
    dob = C[N_DOB] != 0.0
    D[D_SHAPE_SATURATED] = 0.0

    # Gait frequency: constant (the paper) or the speed loop's state.
    v_ref = 0.0
    if speed:
        omega = s[i_speed + 3]
        domega, v_ref, _, _, _ = speed_terms(t, C, s[i_speed], s[i_speed + 1], s[i_speed + 2], omega, 0.0)
    else:
        omega = C[OMEGA]
        domega = 0.0
    alpha, delta = C[ALPHA], C[DELTA]
    kp, kd = C[KP], C[KD]

    s_star, e = proj[0], proj[1]
    vx, vy = s[nq + n], s[nq + n + 1]
    y_int = s[i_int] if ilos else 0.0
    phi_n, rate, acc, sdot, ydot_int = guidance_terms(C, proj, vx, vy, f_x, f_y, y_int)
    D[D_CROSS_TRACK] = e
    D[D_PATH_S] = s_star
    D[D_PATH_RATE] = sdot
    D[D_V_REF] = v_ref
    D[D_OMEGA] = omega

    # Joint constraints (43).
    for j in range(n - 1):
        W[ROW_S, j] = alpha * math.sin(eta + j * delta)

    if vhc:
        phi0, dphi0, om1, om2 = s[z0], s[z0 + 1], s[z0 + 3], s[z0 + 4]
        head_exact = C[HEAD_MODE] != 0.0
        phi_n = _branch(phi_n, s[n - 1] if head_exact else om1)
        D[D_LOS_ANGLE] = phi_n
        for j in range(n - 1):
            W[ROW_Y, j] = s[j] - (W[ROW_S, j] + phi0)
            W[ROW_YD, j] = s[nq + j] - (omega * alpha * math.cos(eta + j * delta) + dphi0)
        sb = 0.0
        for j in range(n - 1):
            sb += W[ROW_BETA, j]
        D[D_BETA_SUM] = sb
        om2dot = -C[FILTER_WN] * C[FILTER_WN] * om1 - 2.0 * C[FILTER_PSI] * C[FILTER_WN] * om2
        om2dot += C[FILTER_WN] * C[FILTER_WN] * phi_n  # filter (62)
        if head_exact:
            ref, dref, ddref = phi_n, rate, acc
        else:
            ref, dref, ddref = om1, om2, om2dot
        if int(C[N_HARM]) > 0 or C[C0] != 0.0:  # Phi_N = Phi_LOS + H(eta), d/dt = omega d/deta
            h, dh, ddh = head_swing(C, eta)
            ref += h
            dref += omega * dh
            ddref += omega * omega * ddh
            if speed:
                ddref += domega * dh
        y_n = s[n - 1] - ref
        yd_n = s[nq + n - 1] - dref
        W[ROW_Y, n - 1] = y_n
        W[ROW_YD, n - 1] = yd_n
        if not abs(sb) > C[BETA_TOL]:
            return BETA_VANISHED
        # Compensator (58) and joint law (52), d2Phi_i = -omega^2 S_i + phi0'' (57)
        # (+ omega' dS_i with the speed loop).
        w2 = omega * omega
        total = 0.0
        for j in range(n - 1):
            g = w2 * W[ROW_S, j]
            if speed:
                g -= domega * alpha * math.cos(eta + j * delta)
            W[ROW_S, j] = g  # the gait term from here on
            total += W[ROW_BETA, j] * (g + kp * W[ROW_Y, j] + kd * W[ROW_YD, j])
        if dob:
            # Robust VHC: the estimates d_hat = zeta + L * velocity of the acceleration the model
            # does not predict, d_q = q'' - vartheta and d_N = theta_N'' - f_theta - beta.vartheta,
            # are cancelled: vartheta -= d_q_hat, and (58) solves with d_N_hat and beta.d_q_hat.
            gain = C[DOB_GAIN]
            for j in range(n - 1):
                d_j = s[i_dob + j] + gain * s[nq + j]
                W[ROW_DQ, j] = d_j
                total += W[ROW_BETA, j] * d_j
            total -= s[i_dob + n - 1] + gain * s[nq + n - 1]
        phi0dd = (total + ddref - f_theta - C[KP_HEAD] * y_n - C[KD_HEAD] * yd_n) / sb
        phi0dd, clipped = offset_barrier(C, phi0, dphi0, phi0dd)
        D[D_SHAPE_SATURATED] = 1.0 if clipped else 0.0
        for j in range(n - 1):
            W[ROW_VARTHETA, j] = -W[ROW_S, j] + phi0dd - kp * W[ROW_Y, j] - kd * W[ROW_YD, j]
        if dob:
            # disturbance observer (Chen 2000): zeta' = -L (predicted acceleration + d_hat),
            # hence d_hat' = L (d - d_hat): each estimate follows its disturbance at bandwidth L
            gain = C[DOB_GAIN]
            head_pred = f_theta
            for j in range(n - 1):
                W[ROW_VARTHETA, j] -= W[ROW_DQ, j]
                head_pred += W[ROW_BETA, j] * W[ROW_VARTHETA, j]
                out[zo + (i_dob - z0) + j] = -gain * (W[ROW_VARTHETA, j] + W[ROW_DQ, j])
            d_n = s[i_dob + n - 1] + gain * s[nq + n - 1]
            out[zo + (i_dob - z0) + n - 1] = -gain * (head_pred + d_n)
        out[zo] = dphi0
        out[zo + 1] = phi0dd
        out[zo + 2] = omega
        out[zo + 3] = om2
        out[zo + 4] = om2dot
        D[D_HEAD_REF] = ref
    else:
        # Baselines: joints by computed-torque PD on S + phi_0 through (24).
        theta_bar = 0.0
        theta_bar_dot = 0.0
        acc_q = 0.0
        acc_dq = 0.0
        for j in range(n - 2, -1, -1):  # theta_i = theta_N + sum_{j >= i} q_j (eq. 1)
            acc_q += s[j]
            acc_dq += s[nq + j]
            theta_bar += acc_q
            theta_bar_dot += acc_dq
        theta_bar = s[n - 1] + theta_bar / n
        theta_bar_dot = s[nq + n - 1] + theta_bar_dot / n
        phi_n = _branch(phi_n, theta_bar)
        D[D_LOS_ANGLE] = phi_n
        phi0, dphi0, denom = 0.0, 0.0, 1.0
        kt = C[HEADING_GAIN]
        sig1, sig2 = 1.0, 0.0
        if kind == CLASSIC_LOS:  # phi_0 = k_theta (theta_bar - theta_ref), Liljebaeck et al. 2012
            u = kt * (theta_bar - phi_n)
            du = kt * (theta_bar_dot - rate)
            phi0, sig1, sig2 = offset_saturation(C, u)  # sigma(u): inside the joint limits
            dphi0 = sig1 * du
            c_sum = 0.0
            for j in range(n - 1):
                c_sum += (j + 1.0) / n + W[ROW_BETA, j]
            denom = 1.0 - sig1 * kt * c_sum
            D[D_SHAPE_SATURATED] = 1.0 if sig1 != 1.0 else 0.0
        D[D_DENOM] = denom
        w2 = omega * omega
        cb = 0.0
        for j in range(n - 1):
            dS = alpha * math.cos(eta + j * delta)
            y = s[j] - (W[ROW_S, j] + phi0)
            yd = s[nq + j] - (omega * dS + dphi0)
            W[ROW_Y, j] = y
            W[ROW_YD, j] = yd
            base = -w2 * W[ROW_S, j] - kp * y - kd * yd
            if speed:
                base += domega * dS
            W[ROW_VARTHETA, j] = base
            cb += ((j + 1.0) / n + W[ROW_BETA, j]) * base
        W[ROW_Y, n - 1] = s[n - 1] - phi_n
        W[ROW_YD, n - 1] = s[nq + n - 1] - rate
        phi0dd = 0.0
        if kind == CLASSIC_LOS:
            if not abs(denom) > 1e-9:
                return OFFSET_SINGULAR
            # theta_bar'' = c . vartheta + f_theta with vartheta = base + phi0'' (eq. 27-28, 1);
            # phi0'' = sigma'' u'^2 + sigma' k_theta (theta_bar'' - theta_ref'')
            phi0dd = (sig2 * du * du + sig1 * kt * (cb + f_theta - acc)) / denom
        for j in range(n - 1):
            W[ROW_VARTHETA, j] += phi0dd
        out[zo] = omega
        D[D_HEAD_REF] = phi_n

    # Optional states: arc length, integral LOS, speed loop.
    k = zo + nb
    if tracked:
        out[k] = sdot + C[K_S] * (s_star - s[i_track])
        k += 1
    if ilos:
        out[k] = ydot_int
        k += 1
    if speed:
        d_omega, _, d_lp1, d_lp2, d_int = speed_terms(
            t, C, s[i_speed], s[i_speed + 1], s[i_speed + 2], s[i_speed + 3], sdot
        )
        out[k] = d_lp1
        out[k + 1] = d_lp2
        out[k + 2] = d_int
        out[k + 3] = d_omega
    D[D_PHI0_DDOT] = phi0dd
    D[D_PHI0] = phi0
    D[D_DPHI0] = dphi0
    return OK
