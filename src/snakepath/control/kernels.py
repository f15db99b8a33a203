"""Every control law of the package, written once, over plain arrays (Numba kernels).

The Python controller classes (:class:`~snakepath.control.VHCController`,
:class:`~snakepath.control.HeadSwingVHC`, :class:`~snakepath.control.ClassicLOSController`,
:class:`~snakepath.control.OpenLoopGait`) are frozen parameter objects whose ``pack()`` fills
the float array ``C`` laid out in :mod:`snakepath.control.layout`; :func:`control_law` is the
only place their mathematics is written. The readable engine calls it from
``Controller.evaluate`` with the NumPy model's partial linearization; the compiled engine
calls it inside its fused right-hand side with the O(N) kernels' (:mod:`snakepath.model.kernels`).
What the engine supplies:

* the closed-loop state ``s = [x (N+2), xdot (N+2), z]``;
* the projection of the CM on the path, ``(s*, e, gamma, kappa, kappa', kbar, kbar')``
  (:func:`guidance_projection` over the path kernels of :mod:`snakepath.paths.kernels`, or a
  Python path's ``project`` and :meth:`~snakepath.control.LOSGuidance.previewed`), taken from the
  tracked arc length ``z[hint_index(C)]`` when the path needs one; ``kbar`` is the curvature the
  integral-LOS lead multiplies (:func:`previewed_curvature`);
* the partial linearization of the controller's *own* model (eq. 26-30): ``f_theta, f_x,
  f_y`` and ``beta`` in row ``ROW_BETA`` of the work array ``W``.

It returns ``vartheta`` (the joint accelerations to impose, eq. 24's input) in row
``ROW_VARTHETA`` of ``W``, the outputs ``y, ydot`` (eq. 47, 49) in rows :data:`ROW_Y`,
:data:`ROW_YD`, the controller-state derivatives into ``out[zo:]`` and diagnostics in ``D`` (indices ``D_*``).

Angles on the right branch: the LOS angle is taken on the branch (``+ 2 pi k``) nearest the
angle it is compared with - the filter state ``Omega_1`` (filtered head reference), the head
angle (exact reference) or the mean link angle (baselines) - so no controller ever turns the
head the long way round; on the paper's runs ``k = 0`` throughout.
"""

from __future__ import annotations

import math

from .._jit import kernel
from ..model.kernels import ROW_BETA, ROW_VARTHETA
from .law_terms import (
    current_compensation,
    guidance_projection,
    guidance_terms,
    head_swing,
    observer_rates,
    offset_barrier,
    offset_saturation,
    previewed_curvature,
    speed_command,
    speed_reference,
    speed_terms,
)
from .layout import (
    ALPHA,
    BETA_TOL,
    BETA_VANISHED,
    C0,
    CLASSIC_LOS,
    D_BETA_SUM,
    D_CROSS_TRACK,
    D_DENOM,
    D_DPHI0,
    D_HEAD_REF,
    D_LOS_ANGLE,
    D_OMEGA,
    D_PATH_RATE,
    D_PATH_S,
    D_PHI0,
    D_PHI0_DDOT,
    D_SHAPE_SATURATED,
    D_V_REF,
    DELTA,
    DOB_GAIN,
    FILTER_PSI,
    FILTER_TIME,
    FILTER_WN,
    GAIT_PROFILE,
    GUIDE,
    GUIDES,
    HEAD_MODE,
    HEAD_MODES,
    HEADER,
    HEADING_GAIN,
    K_S,
    KD,
    KD_HEAD,
    KIND,
    KINDS,
    KP,
    KP_HEAD,
    LEAD,
    LOOK_AHEAD,
    N_DIAG,
    N_DOB,
    N_HARM,
    N_OBSERVER,
    N_STEPS,
    OBS_K1,
    OBS_K2,
    OBS_SPEED0,
    OBS_SPEED_MIN,
    OBS_TIME,
    OFFSET_SINGULAR,
    OK,
    OMEGA,
    OMEGA_MAX,
    OMEGA_MIN,
    OMEGA_TIME,
    OPEN_LOOP,
    PREVIEW,
    ROW_AMP,
    ROW_DQ,
    ROW_S,
    ROW_Y,
    ROW_YD,
    SHAPE_LIMIT,
    SHAPE_RATE,
    SIGMA,
    SPEED,
    SPEED_PER_OMEGA,
    TRACKED,
    TWO_PI,
    V_KI,
    V_KP,
    VHC,
)

#: the layout constants (:mod:`.layout`) and the law's pieces (:mod:`.law_terms`) are re-exported:
#: callers read them all as ``kernels.NAME``
__all__ = [
    "ALPHA",
    "BETA_TOL",
    "BETA_VANISHED",
    "C0",
    "CLASSIC_LOS",
    "DELTA",
    "DOB_GAIN",
    "D_BETA_SUM",
    "D_CROSS_TRACK",
    "D_DENOM",
    "D_DPHI0",
    "D_HEAD_REF",
    "D_LOS_ANGLE",
    "D_OMEGA",
    "D_PATH_RATE",
    "D_PATH_S",
    "D_PHI0",
    "D_PHI0_DDOT",
    "D_SHAPE_SATURATED",
    "D_V_REF",
    "FILTER_PSI",
    "GAIT_PROFILE",
    "FILTER_TIME",
    "FILTER_WN",
    "GUIDE",
    "GUIDES",
    "HEADER",
    "HEADING_GAIN",
    "HEAD_MODE",
    "HEAD_MODES",
    "KD",
    "KD_HEAD",
    "KIND",
    "KINDS",
    "KP",
    "KP_HEAD",
    "K_S",
    "LEAD",
    "LOOK_AHEAD",
    "N_DIAG",
    "N_DOB",
    "N_HARM",
    "N_OBSERVER",
    "N_STEPS",
    "OBS_K1",
    "OBS_K2",
    "OBS_SPEED0",
    "OBS_SPEED_MIN",
    "OBS_TIME",
    "OFFSET_SINGULAR",
    "OK",
    "OMEGA",
    "OMEGA_MAX",
    "OMEGA_MIN",
    "OMEGA_TIME",
    "OPEN_LOOP",
    "PREVIEW",
    "ROW_AMP",
    "ROW_DQ",
    "ROW_S",
    "ROW_Y",
    "ROW_YD",
    "SHAPE_LIMIT",
    "SHAPE_RATE",
    "SIGMA",
    "SPEED",
    "SPEED_PER_OMEGA",
    "TRACKED",
    "TWO_PI",
    "VHC",
    "V_KI",
    "V_KP",
    "control_law",
    "current_compensation",
    "guidance_projection",
    "guidance_terms",
    "head_swing",
    "hint_index",
    "n_base_states",
    "n_states",
    "observer_index",
    "observer_rates",
    "offset_barrier",
    "offset_saturation",
    "previewed_curvature",
    "speed_command",
    "speed_reference",
    "speed_terms",
]

#: small index arithmetic, inlined in Numba IR into its callers (no compiled function of its own)
_inline = kernel(inline="always")


@_inline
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


@_inline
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
    elif C[GUIDE] == 2.0:
        n += N_OBSERVER
    if C[SPEED] != 0.0:
        n += 4
    n += int(C[N_DOB])
    return n


@_inline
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


@_inline
def observer_index(C):
    """Index in ``z`` of the current observer's first state (GUIDE 2), or -1 without one.

    Parameters
    ----------
    C : ndarray
        Packed controller (layout in the module docstring).

    Returns
    -------
    int
    """
    if C[GUIDE] != 2.0:
        return -1
    return n_base_states(C) + (1 if C[TRACKED] != 0.0 else 0)


@_inline
def _branch(angle, anchor):
    """``angle + 2 pi k`` nearest ``anchor`` (``k = 0`` exactly when within pi)."""
    return angle + TWO_PI * math.floor((anchor - angle) / TWO_PI + 0.5)


@_inline
def gait_amplitude(C, j, n):
    """Joint ``j``'s (0-based, from the tail) gait amplitude: ``alpha`` (lateral undulation, eq. 43)
    or ``alpha (N - 1 - j)/(N + 1)`` (eel-like motion, ``C[GAIT_PROFILE] = 1``), rad.

    Parameters
    ----------
    C : ndarray
        The packed controller.
    j : int
        Joint index, 0 at the tail.
    n : int
        Number of links N.

    Returns
    -------
    float
    """
    if C[GAIT_PROFILE] == 1.0:
        return C[ALPHA] * (n - 1.0 - j) / (n + 1.0)
    return C[ALPHA]


# One function on purpose: Numba compiles it into the fused closed loop and the sampled tick,
# and every controller kind shares its state layout and early returns.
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
    proj : tuple of 7 float
        ``(s*, e, gamma, kappa, kappa', kbar, kbar')`` of the CM on the path (m, m, rad, 1/m,
        1/m^2, 1/m, 1/m^2; :func:`guidance_projection`).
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
    obs = C[GUIDE] == 2.0
    speed = C[SPEED] != 0.0
    i_track = i
    if tracked:
        i += 1
    i_int = i
    if ilos:
        i += 1
    elif obs:
        i += N_OBSERVER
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
    delta = C[DELTA]
    kp, kd = C[KP], C[KD]

    s_star, e = proj[0], proj[1]
    vx, vy = s[nq + n], s[nq + n + 1]
    y_int = s[i_int] if ilos else 0.0
    phi_n, rate, acc, sdot, ydot_int = guidance_terms(C, proj, vx, vy, f_x, f_y, y_int)
    if obs:  # LOS through the water: the estimated current's crab angle (Kohl et al. 2016)
        d_angle, d_rate = current_compensation(C, proj, sdot, s[i_int + 2], s[i_int + 3], s[i_int + 4])
        phi_n += d_angle
        rate += d_rate
    D[D_CROSS_TRACK] = e
    D[D_PATH_S] = s_star
    D[D_PATH_RATE] = sdot
    D[D_V_REF] = v_ref
    D[D_OMEGA] = omega

    # Joint constraints (43); eel-like motion scales joint j's amplitude.
    for j in range(n - 1):
        amp = gait_amplitude(C, j, n)
        W[ROW_AMP, j] = amp
        W[ROW_S, j] = amp * math.sin(eta + j * delta)

    if vhc:
        phi0, dphi0, om1, om2 = s[z0], s[z0 + 1], s[z0 + 3], s[z0 + 4]
        head_exact = C[HEAD_MODE] != 0.0
        phi_n = _branch(phi_n, s[n - 1] if head_exact else om1)
        D[D_LOS_ANGLE] = phi_n
        for j in range(n - 1):
            W[ROW_Y, j] = s[j] - (W[ROW_S, j] + phi0)
            W[ROW_YD, j] = s[nq + j] - (omega * W[ROW_AMP, j] * math.cos(eta + j * delta) + dphi0)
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
                g -= domega * W[ROW_AMP, j] * math.cos(eta + j * delta)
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
            dS = W[ROW_AMP, j] * math.cos(eta + j * delta)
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
    elif obs:  # the engine's observer_rates() fills these (they need the model's CM acceleration)
        for j in range(N_OBSERVER):
            out[k + j] = 0.0
        k += N_OBSERVER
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
