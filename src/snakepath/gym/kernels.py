"""The compiled step of a batch of path-following environments: one call steps them all.

:func:`step_envs` runs, for every active environment ``b`` of a batch, one control tick of
the sampled loop of :mod:`snakepath.sim.sampled` with the action in place of the controller:

1. the action becomes the torques to hold (``torque``: ``tau = a lim``; ``gait``: the joint
   law (52) of the VHC tracking the serpenoid (43) with the commanded offset ``phi_0`` and
   frequency ``omega``, :func:`gait_torque`), saturated to the torque limit;
2. the plant is integrated over the tick under the held torques by the compiled DOP853 of
   :func:`snakepath.fast.held.held_torque_rhs`, restarted at the tick as the sampled loop's is
   (:func:`snakepath.fast.sampled.run_ticks` takes exactly these steps), or with
   ``BD[B_INTEGRATOR] = RK4`` by ``BD[B_SUBSTEPS]`` fixed steps of :func:`rk4_tick`;
3. the sensors of :func:`snakepath.fast.sampled.sense` and the alpha-beta estimator of
   :mod:`snakepath.control.sampled` turn the new true state into the estimate the next action
   is chosen on, and :func:`observe` writes the observation from that estimate;
4. the reward, the termination and the records come from the TRUE state.

Every array of a batch lives in three buffers, so that one call unboxes a handful of arrays
whatever the number of environments: the shared parameters ``SH`` (1D float64), the
per-environment floats ``S`` (shape (B, NF), one row per environment) and integers ``I``
(shape (N_INT, B): tick, termination code, truncation flag). The integer table ``L`` gives
each field's place: field ``k`` is ``L[3k]`` (offset), ``L[3k + 1]`` rows and ``L[3k + 2]``
columns; :class:`snakepath.gym.batch.Batch` builds the layout and NumPy views on it with the
fields' names. A tick allocates nothing but the DOP853 stepper's own stage arrays.

Shared parameter arrays (indices are the module constants)::

    G   [alpha, delta, omega_0, kp, kd, phi0_max, log_frequency_ratio]   gait action
    RW  [progress, cross_track, torque]                                   reward weights
    BD  [joint, angular_rate, speed, cross_track, curvature, ahead_spacing, path_length, closed,
         tracked, episode_steps, integrator (DOP853 or RK4), substeps,
         crossing (1: a body crossing itself ends the episode)]           bounds and task
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import kernel
from ..control.sampled import HEAD, JOINTS, POSITION, alpha_beta_update, predict_estimate
from ..fast.held import TAU0, TICK_STEPS, TICK_STEPS_EXCEEDED, held_torque_rhs
from ..fast.loop import NOT_FINITE
from ..fast.sampled import CFG_PERFECT, sense
from ..model.crossing import body_crosses_itself
from ..model.kernels import forward_dynamics_kernel, linearizing_torque_kernel
from ..ode.dop853 import K_OUT, make_integrator
from ..paths.kernels import path_eval, path_project, wrap_angle

__all__ = [
    "TORQUE",
    "GAIT",
    "RUNNING",
    "REASONS",
    "gait_torque",
    "observe",
    "rk4_tick",
    "step_envs",
    "step_envs_parallel",
]

#: action kinds
TORQUE, GAIT = 0, 1

#: layout of G (gait action)
G_ALPHA, G_DELTA, G_OMEGA0, G_KP, G_KD, G_PHI0_MAX, G_LOG_RATIO = 0, 1, 2, 3, 4, 5, 6
N_G = 7
#: layout of RW (reward weights)
W_PROGRESS, W_CROSS_TRACK, W_TORQUE = 0, 1, 2
N_RW = 3
#: layout of BD (bounds and task)
(B_JOINT, B_RATE, B_SPEED, B_CROSS, B_CURVATURE, B_AHEAD, B_LENGTH, B_CLOSED, B_TRACKED, B_STEPS,
 B_INTEGRATOR, B_SUBSTEPS, B_CROSSING) = range(13)  # fmt: skip
N_BD = 13

#: integrators of the tick (``BD[B_INTEGRATOR]``)
DOP853, RK4 = 0, 1

#: why an episode ended (``CODE``); 0 while it runs
RUNNING, JOINT_LIMIT, ANGULAR_RATE, SPEED, LOST_PATH, DIVERGED, PATH_END, CROSSED = 0, 1, 2, 3, 4, 5, 6, 7
REASONS = {
    JOINT_LIMIT: "a joint angle left the physical envelope",
    ANGULAR_RATE: "an angular rate left the physical envelope",
    SPEED: "the centre-of-mass speed left the physical envelope",
    LOST_PATH: "the cross-track error exceeded max_cross_track",
    DIVERGED: "the plant's state is not finite (or the integration ran away within a tick)",
    PATH_END: "the robot reached the end of the path",
    CROSSED: "two links of the body crossed each other (the plant has no contact between links)",
}

#: observation entries after the 2 (N-1) joint angles and rates, before the curvatures ahead
N_OBS_FIXED = 7

_held_step = make_integrator(held_torque_rhs)


@kernel
def _gait_law(x, v, eta, phi0, omega, G, pc, W, vartheta, tau):
    """Torques of eq. (24) of the controller's model that impose the joint law (52) on the
    serpenoid (43) offset by ``phi0`` (held: ``phi0' = phi0'' = 0``) at frequency ``omega``."""
    n = x.shape[0] - 2
    alpha, delta, kp, kd = G[G_ALPHA], G[G_DELTA], G[G_KP], G[G_KD]
    for j in range(n - 1):
        s = alpha * math.sin(eta + j * delta)
        ds = omega * alpha * math.cos(eta + j * delta)
        vartheta[j] = -omega * omega * s - kp * (x[j] - s - phi0) - kd * (v[j] - ds)
    linearizing_torque_kernel(x, v, vartheta, pc, W, tau)


@kernel
def gait_torque(xh, vh, eta, phi0, omega, period, G, pc, W, lim, tau, scratch):
    """The gait action's torques for one tick: the joint law at the tick's midpoint.

    As :func:`snakepath.fast.sampled.tick` does for a controller: the law at the start of the
    tick on the estimate, the midpoint predicted with the controller's model under those
    (saturated) torques, ``x_m = x + T/2 v + T^2/8 a``, ``v_m = v + T/2 a``,
    ``eta_m = eta + T/2 omega``, and the law there, saturated.

    Parameters
    ----------
    xh, vh : ndarray, shape (N+2,)
        Estimated state and velocities (rad, m, rad/s, m/s).
    eta : float
        Gait phase at the start of the tick, rad.
    phi0 : float
        Joint offset ``phi_0`` of (43), rad.
    omega : float
        Gait frequency, rad/s.
    period : float
        Tick period ``T``, s.
    G : ndarray, shape (N_G,)
        Gait parameters (module docstring).
    pc : ndarray
        Packed controller model (:func:`~snakepath.model.kernels.pack_robot`).
    W : ndarray, shape (N_WORK, N+2)
        Scratch.
    lim : ndarray, shape (N-1,)
        Torque limits, N m.
    tau : ndarray, shape (N-1,)
        Receives the saturated torques, N m.
    scratch : ndarray, shape (4, N+2)
        Scratch.
    """
    nq = xh.shape[0]
    n = nq - 2
    acc, xm, vm, vartheta = scratch[0], scratch[1], scratch[2], scratch[3, : n - 1]
    _gait_law(xh, vh, eta, phi0, omega, G, pc, W, vartheta, tau)
    for i in range(n - 1):
        tau[i] = min(lim[i], max(-lim[i], tau[i]))
    forward_dynamics_kernel(xh, vh, tau, pc, W, acc)
    half = 0.5 * period
    for i in range(nq):
        xm[i] = xh[i] + half * vh[i] + 0.125 * period * period * acc[i]
        vm[i] = vh[i] + half * acc[i]
    _gait_law(xm, vm, eta + half * omega, phi0, omega, G, pc, W, vartheta, tau)
    for i in range(n - 1):
        tau[i] = min(lim[i], max(-lim[i], tau[i]))


@kernel
def _clip(v, bound):
    if not abs(v) < math.inf:
        return 0.0 if v != v else math.copysign(bound, v)
    return min(bound, max(-bound, v))


@kernel
def observe(xh, vh, eta, P, hint, use_hint, BD, obs):
    """The observation of the estimate ``(xh, vh)``, clipped to the bounds ``BD``.

    Entries (docs/gym.md): ``q_1 .. q_{N-1}`` (rad), ``q_1' .. q_{N-1}'`` (rad/s), the head
    angle relative to the path tangent ``wrap(theta_N - gamma(s*))`` (rad), ``theta_N'``
    (rad/s), the cross-track error ``e`` (m), the CM velocity along and across the path
    (m/s), ``cos eta``, ``sin eta``, then the curvature at ``s* + j * ahead`` for each
    remaining entry ``j = 0, 1, ...`` (1/m). A non-finite entry becomes 0.

    Parameters
    ----------
    xh, vh : ndarray, shape (N+2,)
        Estimated state and velocities.
    eta : float
        Gait phase, rad.
    P : ndarray
        Packed path.
    hint : float
        Arc length tracked so far, m (with ``use_hint``).
    use_hint : bool
        Local projection around ``hint``.
    BD : ndarray, shape (N_BD,)
        Bounds (module docstring).
    obs : ndarray
        Receives the observation.

    Returns
    -------
    float
        The arc length ``s*`` of the estimated CM's projection, m (the next hint).
    """
    nq = xh.shape[0]
    n = nq - 2
    rate, speed = BD[B_RATE], BD[B_SPEED]
    for i in range(n - 1):
        obs[i] = _clip(xh[i], BD[B_JOINT])
        obs[n - 1 + i] = _clip(vh[i], rate)
    px, py = xh[n], xh[n + 1]
    if not (abs(px) < math.inf and abs(py) < math.inf):
        px, py = 0.0, 0.0
    proj = path_project(P, px, py, hint, use_hint)
    s_star, e, gamma = proj[0], proj[1], proj[2]
    o = 2 * (n - 1)
    c, s = math.cos(gamma), math.sin(gamma)
    vx, vy = vh[n], vh[n + 1]
    obs[o] = _clip(wrap_angle(xh[n - 1] - gamma), math.pi)
    obs[o + 1] = _clip(vh[n - 1], rate)
    obs[o + 2] = _clip(e, BD[B_CROSS])
    obs[o + 3] = _clip(c * vx + s * vy, speed)
    obs[o + 4] = _clip(-s * vx + c * vy, speed)
    obs[o + 5] = math.cos(eta)
    obs[o + 6] = math.sin(eta)
    for j in range(obs.shape[0] - o - N_OBS_FIXED):
        k = path_eval(P, s_star + j * BD[B_AHEAD])[3]
        obs[o + N_OBS_FIXED + j] = _clip(k, BD[B_CURVATURE])
    return s_star


@kernel
def _termination(y, nq, e, s_true, BD, body):
    """Why the true state ends the episode (a code of the module), or RUNNING; ``body`` is
    scratch for :func:`~snakepath.model.crossing.body_crosses_itself`."""
    n = nq - 2
    for i in range(2 * nq):
        if not abs(y[i]) < math.inf:
            return DIVERGED
    for i in range(n - 1):
        if abs(y[i]) >= BD[B_JOINT]:
            return JOINT_LIMIT
    if BD[B_CROSSING] != 0.0 and body_crosses_itself(y, n, body):
        return CROSSED
    for i in range(n):
        if abs(y[nq + i]) > BD[B_RATE]:
            return ANGULAR_RATE
    if math.hypot(y[nq + n], y[nq + n + 1]) > BD[B_SPEED]:
        return SPEED
    if abs(e) > BD[B_CROSS]:
        return LOST_PATH
    if BD[B_CLOSED] == 0.0 and s_true >= BD[B_LENGTH]:
        return PATH_END
    return RUNNING


#: fields of the per-environment float rows ``S`` (the layout ``L``; docs in :func:`step_envs`)
(Y, F, STATS, P2, WP, DP, WC, XE, VE, TE, RING, XH, VH, NQ, NH, NP, OBS, REC_X, REC_TAU, REC_E, REC_S,
 TAU, KS, GS, SS, BODY, ETA, S_TRUE, S_OBS, PROGRESS, REWARD, CROSS, TIME) = range(33)  # fmt: skip
#: fields of the shared parameters ``SH``
PP, PC, PATH, LIM, GAIT_P, RW_P, BD_P, CFG, BW, CONST = range(33, 43)
N_FIELDS = 43
#: fields 0 .. N_ENV_FIELDS - 1 are per environment, the others shared
N_ENV_FIELDS = PP
#: names of the fields, in the order of their indices
FIELDS = (
    "Y", "F", "STATS", "P2", "WP", "DP", "WC", "XE", "VE", "TE", "RING", "XH", "VH", "NQ", "NH", "NP", "OBS",
    "REC_X", "REC_TAU", "REC_E", "REC_S", "TAU", "KS", "GS", "SS", "BODY", "ETA", "S_TRUE", "S_OBS",
    "PROGRESS", "REWARD", "CROSS", "TIME", "PP", "PC", "PATH", "LIM", "G", "RW", "BD", "CFG", "BW", "CONST",
)  # fmt: skip
#: the per-environment fields that are one number (a column of ``S``)
SCALARS = (ETA, S_TRUE, S_OBS, PROGRESS, REWARD, CROSS, TIME)
#: layout of CONST: tick period (s), the integrator's rtol and atol, ticks per noise block, inf, 0
C_PERIOD, C_RTOL, C_ATOL, C_BLOCK, C_INF, C_ZERO = range(6)
N_CONST = 6
#: rows of the integers ``I`` (one column per environment)
I_TICK, I_CODE, I_TRUNC = 0, 1, 2
N_INT = 3


@kernel
def _v(S, b, L, k):
    """Field ``k`` of environment ``b`` as a 1D view of its row of ``S``."""
    o = L[3 * k]
    return S[b, o : o + L[3 * k + 1] * L[3 * k + 2]]


@kernel
def _m(S, b, L, k):
    """Field ``k`` of environment ``b`` as a 2D view (rows, columns) of its row of ``S``."""
    o = L[3 * k]
    return S[b, o : o + L[3 * k + 1] * L[3 * k + 2]].reshape((L[3 * k + 1], L[3 * k + 2]))


@kernel
def _sh(SH, L, k):
    """Shared field ``k`` as a 1D view of ``SH``."""
    o = L[3 * k]
    return SH[o : o + L[3 * k + 1] * L[3 * k + 2]]


@kernel
def _act(b, mode, actions, SH, L, S, I, tau):
    """Environment ``b``'s action as the torques to hold (into ``tau`` and the actuator block);
    advances the gait phase and records the torques."""
    lim, G = _sh(SH, L, LIM), _sh(SH, L, GAIT_P)
    period = SH[L[3 * CONST] + C_PERIOD]
    p2 = _v(S, b, L, P2)
    n = L[3 * XH + 2] - 2
    k = I[I_TICK, b]
    eta = L[3 * ETA]
    if mode == TORQUE:
        for i in range(n - 1):
            a = actions[b, i]
            a = min(1.0, max(-1.0, a)) if a == a else 0.0
            tau[i] = a * lim[i]
        omega = G[G_OMEGA0]
    else:
        a0, a1 = actions[b, 0], actions[b, 1]
        a0 = min(1.0, max(-1.0, a0)) if a0 == a0 else 0.0
        a1 = min(1.0, max(-1.0, a1)) if a1 == a1 else 0.0
        omega = G[G_OMEGA0] * math.exp(a1 * G[G_LOG_RATIO])
        gait_torque(_v(S, b, L, XH), _v(S, b, L, VH), S[b, eta], a0 * G[G_PHI0_MAX], omega, period, G,
                    _sh(SH, L, PC), _m(S, b, L, WC), lim, tau, _m(S, b, L, GS))  # fmt: skip
    S[b, eta] += omega * period
    o = L[3 * REC_TAU] + k * (n - 1)
    if k + 1 < L[3 * REC_X + 1]:  # past the episode's end (stepped on): nothing recorded
        for i in range(n - 1):
            S[b, o + i] = tau[i]
    for i in range(n - 1):
        p2[TAU0 + i] = tau[i]


@kernel
def _integrate(b, SH, L, S, I):
    """Environment ``b``'s plant over its tick under the held torques; the integrator's status."""
    c = L[3 * CONST]
    period, rtol, atol = SH[c + C_PERIOD], SH[c + C_RTOL], SH[c + C_ATOL]
    BD, pp = _sh(SH, L, BD_P), _sh(SH, L, PP)
    y, stats, p2, wp, dp = (
        _v(S, b, L, Y),
        _v(S, b, L, STATS),
        _v(S, b, L, P2),
        _m(S, b, L, WP),
        _v(S, b, L, DP),
    )
    k = I[I_TICK, b]
    t0 = k * period
    t1 = (k + 1) * period
    if int(BD[B_INTEGRATOR]) == RK4:
        return rk4_tick(t0, period, int(BD[B_SUBSTEPS]), pp, p2, wp, dp, y, stats, _m(S, b, L, KS))
    never = SH[c + C_INF : c + C_INF + 1]
    empty = SH[c + C_ZERO : c + C_ZERO + 1]
    samples = _v(S, b, L, KS)[: y.shape[0]].reshape((1, y.shape[0]))
    stats[0] = t0  # restart: the torque jumped
    stats[2] = 0.0
    stats[K_OUT] = 0.0
    code, _ = _held_step(pp, p2, empty, empty, wp, dp, y, _v(S, b, L, F), stats, t1, never, samples,
                         rtol, atol, np.inf, TICK_STEPS)  # fmt: skip
    if code == 0 and stats[0] < t1:
        code = TICK_STEPS_EXCEEDED
    return code


@kernel
def rk4_tick(t0, period, substeps, pp, p2, W, D, y, stats, K):
    """The plant over one tick under the held torques by the classical fixed-step Runge-Kutta
    method of order 4: ``substeps`` steps of ``period / substeps``.

    Parameters
    ----------
    t0 : float
        Start of the tick, s.
    period : float
        Tick period, s.
    substeps : int
        Steps per tick.
    pp, p2, W, D
        As :func:`snakepath.fast.held.held_torque_rhs`'s (packed plant, actuator block, scratch,
        diagnostics).
    y : ndarray
        The plant's state (``held_torque_rhs``'s ``y``); advanced in place.
    stats : ndarray, shape (N_STATS,)
        ``stats[T_REACHED]`` receives the time reached, ``stats[NFEV]`` counts the evaluations.
    K : ndarray, shape (5, len(y))
        Scratch (the stages).

    Returns
    -------
    int
        0, or the right-hand side's status when a state was not finite.
    """
    ny = y.shape[0]
    h = period / substeps
    for s in range(substeps):
        t = t0 + s * h
        st = held_torque_rhs(t, y, pp, p2, p2, p2, W, D, K[0])
        if st != 0:
            return st
        for i in range(ny):
            K[4, i] = y[i] + 0.5 * h * K[0, i]
        st = held_torque_rhs(t + 0.5 * h, K[4], pp, p2, p2, p2, W, D, K[1])
        if st != 0:
            return st
        for i in range(ny):
            K[4, i] = y[i] + 0.5 * h * K[1, i]
        st = held_torque_rhs(t + 0.5 * h, K[4], pp, p2, p2, p2, W, D, K[2])
        if st != 0:
            return st
        for i in range(ny):
            K[4, i] = y[i] + h * K[2, i]
        st = held_torque_rhs(t + h, K[4], pp, p2, p2, p2, W, D, K[3])
        if st != 0:
            return st
        for i in range(ny):
            y[i] += h / 6.0 * (K[0, i] + 2.0 * K[1, i] + 2.0 * K[2, i] + K[3, i])
        stats[3] += 4
    stats[0] = t0 + period
    for i in range(ny):
        if not abs(y[i]) < math.inf:
            return NOT_FINITE
    return 0


@kernel
def _finish(b, code, tau, SH, L, S, I):
    """After environment ``b``'s tick (the plant's new state in ``Y``): the sensors, the
    estimate, the observation, the reward, the termination and the records."""
    c = L[3 * CONST]
    period = SH[c + C_PERIOD]
    lim, RW, BD, cfg, P = (
        _sh(SH, L, LIM),
        _sh(SH, L, RW_P),
        _sh(SH, L, BD_P),
        _sh(SH, L, CFG),
        _sh(SH, L, PATH),
    )
    y, xh, vh = _v(S, b, L, Y), _v(S, b, L, XH), _v(S, b, L, VH)
    nq = xh.shape[0]
    n = nq - 2
    tracked = BD[B_TRACKED] != 0.0
    k = I[I_TICK, b] + 1
    t1 = k * period
    I[I_TICK, b] = k
    S[b, L[3 * TIME]] = t1
    # the sensors and the estimate at the next tick
    if cfg[CFG_PERFECT] != 0.0:
        for i in range(nq):
            xh[i] = y[i]
            vh[i] = y[nq + i]
    else:
        bandwidths, ss = _sh(SH, L, BW), _m(S, b, L, SS)
        x, qm, pm, hm = ss[0], ss[1, : n - 1], ss[2, :2], ss[2, 2:3]
        for i in range(nq):
            x[i] = y[i] if abs(y[i]) < math.inf else 0.0
        block = int(SH[c + C_BLOCK])
        noise_q, noise_h, noise_p = _m(S, b, L, NQ), _v(S, b, L, NH), _m(S, b, L, NP)
        theta, has_p, p_time = sense(k, t1, period, x, cfg, _m(S, b, L, RING), noise_q, noise_h, noise_p,
                                     k % block, qm, pm)  # fmt: skip
        hm[0] = theta
        xe, ve, te = _v(S, b, L, XE), _v(S, b, L, VE), _v(S, b, L, TE)
        te[JOINTS] = alpha_beta_update(xe, ve, 0, n - 1, qm, te[JOINTS], t1, bandwidths[0])
        te[HEAD] = alpha_beta_update(xe, ve, n - 1, n, hm, te[HEAD], t1, bandwidths[1])
        if has_p:
            te[POSITION] = alpha_beta_update(xe, ve, n, n + 2, pm, te[POSITION], p_time, bandwidths[2])
        predict_estimate(xe, ve, te, t1, xh)
        for i in range(nq):
            vh[i] = ve[i]
    s_obs, s_true = L[3 * S_OBS], L[3 * S_TRUE]
    S[b, s_obs] = observe(xh, vh, S[b, L[3 * ETA]], P, S[b, s_obs], tracked, BD, _v(S, b, L, OBS))
    # the truth: progress, cross-track error, reward, termination
    px, py = y[n], y[n + 1]
    if abs(px) < math.inf and abs(py) < math.inf:
        proj = path_project(P, px, py, S[b, s_true], tracked)
        ds = proj[0] - S[b, s_true]
        if BD[B_CLOSED] != 0.0:
            ds -= BD[B_LENGTH] * math.floor(ds / BD[B_LENGTH] + 0.5)
        e = proj[1]
        S[b, s_true] = proj[0]
    else:
        ds, e = 0.0, np.nan
    S[b, L[3 * PROGRESS]] += ds
    effort = 0.0
    for i in range(n - 1):
        effort += (tau[i] / lim[i]) ** 2
    effort /= n - 1
    r = RW[W_PROGRESS] * ds - RW[W_TORQUE] * effort * period
    if e == e:
        r -= RW[W_CROSS_TRACK] * abs(e) * period
    S[b, L[3 * REWARD]] = r
    S[b, L[3 * CROSS]] = e
    why = DIVERGED if code != 0 else _termination(y, nq, e, S[b, s_true], BD, _m(S, b, L, BODY))
    I[I_CODE, b] = why
    I[I_TRUNC, b] = 1 if why == RUNNING and k >= int(BD[B_STEPS]) else 0
    if k < L[3 * REC_X + 1]:  # the records of the tick reached; its torque is the next action's
        o = L[3 * REC_X] + k * 2 * nq
        for i in range(2 * nq):
            S[b, o + i] = y[i]
        o = L[3 * REC_TAU] + k * (n - 1)
        for i in range(n - 1):
            S[b, o + i] = np.nan
        S[b, L[3 * REC_E] + k] = e
        S[b, L[3 * REC_S] + k] = S[b, s_true]


@kernel
def _step_one(b, mode, actions, SH, L, S, I):
    """Environment ``b``'s tick (:func:`step_envs`); its own scratch, so ticks may run in parallel."""
    tau = _v(S, b, L, TAU)
    _act(b, mode, actions, SH, L, S, I, tau)
    code = _integrate(b, SH, L, S, I)
    _finish(b, code, tau, SH, L, S, I)


@kernel
def step_envs(mode, active, actions, SH, L, S, I):
    """One tick of every active environment (module docstring), every state in place.

    Parameters
    ----------
    mode : int
        ``TORQUE`` or ``GAIT``.
    active : ndarray of bool, shape (B,)
        The environments to step.
    actions : ndarray, shape (B, A)
        Actions in ``[-1, 1]`` (clipped).
    SH : ndarray
        The shared parameters (their fields: :data:`FIELDS` from ``PP``): the packed plant ``PP``
        and controller model ``PC`` (:func:`~snakepath.model.kernels.pack_robot`), the packed
        path ``PATH``, the torque limits ``LIM`` (N-1,) in N m, the gait parameters ``G``,
        reward weights ``RW`` and bounds ``BD`` (module docstring), the sensor configuration
        ``CFG`` (:mod:`snakepath.fast.sampled`), the estimator bandwidths ``BW`` (3,) in rad/s,
        and ``CONST`` (tick period in s, the integrator's ``rtol`` and ``atol``, the ticks per
        noise block, ``inf``, 0).
    L : ndarray of int64, shape (3 N_FIELDS,)
        The layout: field ``k`` at offset ``L[3k]`` with ``L[3k + 1]`` rows of ``L[3k + 2]``.
    S : ndarray, shape (B, NF)
        The per-environment floats, one row per environment (fields: :data:`FIELDS` up to
        ``CROSS``): each plant integrator's state, derivative, counters, actuator block, scratch
        and diagnostics ``Y, F, STATS, P2, WP, DP`` (:func:`snakepath.fast.held.held_torque_rhs`);
        the gait law's scratch ``WC``; the estimator ``XE, VE, TE``, the position latency line
        ``RING`` and the estimate ``XH, VH`` the next action sees; the current block of sensor
        noise ``NQ, NH, NP`` (:func:`snakepath.fast.sampled.noise_block`); the observation
        ``OBS``; the records per tick ``REC_X, REC_TAU, REC_E, REC_S`` (true ``[x, xdot]``, held
        torques, cross-track error, arc length; row ``k`` is tick ``k``); scratch ``TAU, KS, GS,
        SS`` and the body's joints ``BODY`` (:mod:`snakepath.model.crossing`); and one number
        each: the gait phase (rad), the arc length of the true and the
        estimated CM and the progress since the start (m), the reward and the true cross-track
        error (m), the time (s) ``ETA, S_TRUE, S_OBS, PROGRESS, REWARD, CROSS, TIME``.
    I : ndarray of int64, shape (N_INT, B)
        The tick count, the termination code (:data:`REASONS`) and the truncation flag.

    Returns
    -------
    int
        How many of the environments stepped ended their episode (terminated or truncated).
    """
    ended = 0
    for b in range(active.shape[0]):
        if active[b]:
            _step_one(b, mode, actions, SH, L, S, I)
            if I[I_CODE, b] != RUNNING or I[I_TRUNC, b] != 0:
                ended += 1
    return ended


@kernel(parallel=True)
def step_envs_parallel(mode, active, actions, SH, L, S, I):
    """:func:`step_envs` with the environments spread over Numba's threads (same arguments).

    Parameters
    ----------
    mode, active, actions, SH, L, S, I
        As :func:`step_envs`'s.

    Returns
    -------
    int
        As :func:`step_envs`'s.
    """
    for b in prange(active.shape[0]):
        if active[b]:
            _step_one(b, mode, actions, SH, L, S, I)
    ended = 0
    for b in range(active.shape[0]):
        if active[b] and (I[I_CODE, b] != RUNNING or I[I_TRUNC, b] != 0):
            ended += 1
    return ended
