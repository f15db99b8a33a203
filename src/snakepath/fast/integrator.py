"""A compiled Dormand-Prince 8(5,3) integrator (DOP853) for the fused closed loop.

A transcription of SciPy's :class:`scipy.integrate.DOP853` (same tableau, the same
combined 5th/3rd-order error norm, step-size controller, initial step and 7th-order dense
output), compiled together with :func:`~snakepath.fast.closed_loop.closed_loop_rhs` so that
no Python runs per step. Samples are taken on an output grid from each step's dense output,
exactly as ``solve_ivp(t_eval=...)`` and :func:`snakepath.sim.integrate` do. Steps and
samples agree with SciPy's to round-off (the sums are taken in a different order).

Numba's on-disk cache keys a kernel on its own file only, and :func:`_dop853_closed_loop`
inlines :func:`~snakepath.fast.closed_loop.closed_loop_rhs`; the package therefore keeps its
cache in a folder named after a digest of all its sources (``snakepath.fast.CACHE_DIR``), so a
change to ``closed_loop.py`` or ``plant.py`` recompiles this kernel too.

A run stops, keeping the samples up to the last accepted step, when the right-hand side
reports a state that is not finite or too large, or ``sum(beta)`` vanishing (eq. 58), or
when the step size underflows.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.integrate._ivp import dop853_coefficients as _dop

from .closed_loop import (
    _DIAG,
    BETA_VANISHED,
    NOT_FINITE,
    TOO_LARGE,
    FastClosedLoop,
    closed_loop_rhs,
    guide_block,
    outputs_kernel,
    supports_controller,
)
from .plant import N_WORK, supports

_NS = _dop.N_STAGES  # 12
_A = np.ascontiguousarray(_dop.A, dtype=np.float64)  # (16, 16), rows 13..15 for dense output
_B = np.ascontiguousarray(_dop.B, dtype=np.float64)
_C = np.ascontiguousarray(_dop.C, dtype=np.float64)
_E3 = np.ascontiguousarray(_dop.E3, dtype=np.float64)
_E5 = np.ascontiguousarray(_dop.E5, dtype=np.float64)
_D = np.ascontiguousarray(_dop.D, dtype=np.float64)  # (4, 16)

_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_ERR_EXP = -1.0 / 8.0  # error estimator order 7
_EPS = np.finfo(float).eps

COMPLETED, STEP_TOO_SMALL = 0, 4

_STATUS_NAMES = {
    COMPLETED: "completed",
    NOT_FINITE: "diverged",
    TOO_LARGE: "diverged",
    BETA_VANISHED: "controller_error",
    STEP_TOO_SMALL: "solver_failed",
}


@njit(cache=True)
def _rms(v):
    acc = 0.0
    for i in range(v.shape[0]):
        acc += v[i] * v[i]
    return math.sqrt(acc / v.shape[0])


@njit(cache=True, inline="always")
def _stages(first, stop, t, h, y, K, ytmp, pp, pc, cp, work, stats, nfev):
    """Runge-Kutta stages ``first .. stop-1`` of the tableau into ``K`` (the step's stages,
    ``rk_step``, and the extra stages of the dense output). Returns ``(status, nfev)``; a
    non-zero status records the failing time in ``stats[4]``."""
    n = y.shape[0]
    for s in range(first, stop):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _A[s, j]
            ytmp[i] = y[i] + acc * h
        st = closed_loop_rhs(t + _C[s] * h, ytmp, pp, pc, cp, work, K[s])
        nfev += 1
        if st != 0:
            stats[4] = t + _C[s] * h
            return st, nfev
    return 0, nfev


@njit(cache=True)
def _dop853_closed_loop(pp, pc, cp, s0, t_final, t_eval, rtol, atol, max_step, samples, stats):
    """Integrate :func:`closed_loop_rhs` from t = 0; fill ``samples[k]`` at ``t_eval[k]``.

    Returns ``(status, n_samples)``. ``stats = [nfev, n_accepted, n_rejected, t_reached,
    t_flagged, beta_sum]`` on return.
    """
    n = s0.shape[0]
    n_links = (n - 9 - guide_block(cp)[1]) // 2
    work = np.empty((N_WORK, n_links + 2))
    K = np.empty((16, n))
    y = s0.copy()
    y_new = np.empty(n)
    ytmp = np.empty(n)
    scale = np.empty(n)
    err = np.empty(n)
    F = np.empty((7, n))
    nfev = 0
    n_acc = 0
    n_rej = 0
    t = 0.0
    k_out = 0
    n_eval = t_eval.shape[0]
    stats[4] = 0.0
    stats[5] = 0.0

    st = closed_loop_rhs(t, y, pp, pc, cp, work, K[0])
    nfev += 1
    status = st
    if st == 0:
        # Initial step, SciPy's select_initial_step with order 7.
        for i in range(n):
            scale[i] = atol + abs(y[i]) * rtol
            err[i] = y[i] / scale[i]
        d0 = _rms(err)
        for i in range(n):
            err[i] = K[0, i] / scale[i]
        d1 = _rms(err)
        if d0 < 1e-5 or d1 < 1e-5:
            h0 = 1e-6
        else:
            h0 = 0.01 * d0 / d1
        h0 = min(h0, t_final)
        for i in range(n):
            ytmp[i] = y[i] + h0 * K[0, i]
        st = closed_loop_rhs(t + h0, ytmp, pp, pc, cp, work, K[1])
        nfev += 1
        status = st
        if st != 0:
            stats[4] = t + h0
        for i in range(n):
            err[i] = (K[1, i] - K[0, i]) / scale[i]
        d2 = _rms(err) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        h_abs = min(100 * h0, h1, t_final, max_step)
    else:
        h_abs = 0.0
    f = K[0].copy()

    while status == 0 and t < t_final:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        h = 0.0
        t_new = t
        while not accepted:
            if h_abs < min_step:
                status = STEP_TOO_SMALL
                break
            t_new = t + h_abs
            if t_new - t_final > 0:
                t_new = t_final
            h = t_new - t
            h_abs = abs(h)
            # Stages (rk_step).
            for i in range(n):
                K[0, i] = f[i]
            status, nfev = _stages(1, _NS, t, h, y, K, ytmp, pp, pc, cp, work, stats, nfev)
            if status != 0:
                break
            for i in range(n):
                acc = 0.0
                for j in range(_NS):
                    acc += K[j, i] * _B[j]
                y_new[i] = y[i] + h * acc
            st = closed_loop_rhs(t + h, y_new, pp, pc, cp, work, K[_NS])
            nfev += 1
            if st != 0:
                status = st
                stats[4] = t + h
                break
            # Error norm (DOP853._estimate_error_norm).
            e5 = 0.0
            e3 = 0.0
            for i in range(n):
                sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                a5 = 0.0
                a3 = 0.0
                for j in range(_NS + 1):
                    a5 += K[j, i] * _E5[j]
                    a3 += K[j, i] * _E3[j]
                a5 /= sc
                a3 /= sc
                e5 += a5 * a5
                e3 += a3 * a3
            if e5 == 0.0 and e3 == 0.0:
                error_norm = 0.0
            else:
                error_norm = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if error_norm < 1.0:
                if error_norm == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * error_norm**_ERR_EXP)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                fac = _SAFETY * error_norm**_ERR_EXP
                h_abs *= fac if fac > _MIN_FACTOR else _MIN_FACTOR  # max(), nan -> MIN_FACTOR
                rejected = True
                n_rej += 1
        if not accepted:
            break
        n_acc += 1
        # Samples in (t, t_new] (and t = 0 on the first step) from the dense output.
        j_new = k_out
        while j_new < n_eval and t_eval[j_new] <= t_new:
            j_new += 1
        if j_new > k_out:
            status, nfev = _stages(_NS + 1, 16, t, h, y, K, ytmp, pp, pc, cp, work, stats, nfev)
            if status != 0:
                break
            for i in range(n):
                dy = y_new[i] - y[i]
                F[0, i] = dy
                F[1, i] = h * K[0, i] - dy
                F[2, i] = 2.0 * dy - h * (K[_NS, i] + K[0, i])
                for r in range(4):
                    acc = 0.0
                    for j in range(16):
                        acc += _D[r, j] * K[j, i]
                    F[3 + r, i] = h * acc
            hd = t_new - t
            for kk in range(k_out, j_new):
                xx = (t_eval[kk] - t) / hd
                for i in range(n):
                    v = 0.0
                    for r in range(6, -1, -1):
                        v += F[r, i]
                        if (6 - r) % 2 == 0:
                            v *= xx
                        else:
                            v *= 1.0 - xx
                    samples[kk, i] = v + y[i]
            k_out = j_new
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            f[i] = K[_NS, i]
    stats[0] = nfev
    stats[1] = n_acc
    stats[2] = n_rej
    stats[3] = t
    stats[5] = work[_DIAG, 0]
    return status, k_out


def sample_grid(t_final: float, sample_dt: float) -> np.ndarray:
    """The uniform output grid of :func:`snakepath.sim.integrate`: ``k dt`` plus ``t_final``."""
    n_samples = int(math.floor(t_final / sample_dt + 1e-9)) + 1
    t_grid = np.arange(n_samples) * sample_dt
    if t_grid[-1] < t_final - 1e-12:
        t_grid = np.append(t_grid, t_final)
    return t_grid


def _message(code: int, stats: np.ndarray, max_state: float) -> str:
    if code == COMPLETED:
        return "reached t_final"
    if code == NOT_FINITE:
        return f"state is not finite at t = {stats[4]:.6g} s"
    if code == TOO_LARGE:
        return f"state exceeded {max_state:g} at t = {stats[4]:.6g} s"
    if code == BETA_VANISHED:
        return f"sum of beta vanished ({stats[5]:.3e}): eq. (58) is undefined near t = {stats[3]:.6g} s"
    return f"solver failed at t = {stats[3]:.6g} s: step size too small"


def integrate_closed_loop(
    pp, pc, cp, s0, t_final, sample_dt=0.05, rtol=1e-8, atol=1e-9, max_step=math.inf, *, t_eval=None,
    info=None,
):  # fmt: skip
    """Integrate plant + VHC controller with the compiled DOP853 from ``t = 0``.

    Parameters
    ----------
    pp, pc : ndarray
        Packed plant and controller-model parameters (:func:`~snakepath.fast.pack_robot`).
    cp : ndarray
        Packed controller settings (:func:`~snakepath.fast.closed_loop.pack_controller`).
    s0 : ndarray, shape (2N+9,)
        ``[x, xdot, z]`` at ``t = 0`` (plus ``path_s`` / ``los_integral`` after the five
        controller states when ``cp`` has a path / guidance block).
    t_final, sample_dt : float
        End time and output spacing, s (grid of :func:`sample_grid`), unless ``t_eval``.
    rtol, atol, max_step : float
        As for :class:`scipy.integrate.DOP853`.
    info : dict, optional
        Filled with ``nfev``, ``n_steps``, ``n_rejected``.

    Returns
    -------
    t : ndarray (T,)
    S : ndarray (T, 2N+9)
        Samples up to the end or to the last accepted step before a failure.
    status : str
        ``"completed"``, ``"diverged"``, ``"controller_error"`` or ``"solver_failed"``
        (the values of :class:`snakepath.sim.Status`).
    message : str
    """
    s0 = np.ascontiguousarray(s0, dtype=np.float64)
    t_final = float(t_final)
    if not (math.isfinite(t_final) and t_final > 0):
        raise ValueError(f"t_final must be finite and > 0 (got {t_final})")
    cp = np.ascontiguousarray(cp, dtype=np.float64)
    n_extra = guide_block(cp)[1]
    n_links = (s0.shape[0] - 9 - n_extra) // 2
    if s0.shape != (2 * n_links + 9 + n_extra,) or n_links < 2 or pp.shape[0] < 6 or pc.shape[0] < 6:
        raise ValueError(
            f"s0 must have 2N+9 entries (+{n_extra} path / guidance states) with N >= 2 "
            f"(got shape {s0.shape})"
        )
    t_grid = sample_grid(t_final, sample_dt) if t_eval is None else np.ascontiguousarray(t_eval, float)
    rtol = max(float(rtol), 100 * _EPS)
    samples = np.empty((len(t_grid), s0.shape[0]))
    stats = np.zeros(6)
    code, k = _dop853_closed_loop(
        pp, pc, cp, s0, t_final, t_grid, rtol, float(atol), float(max_step), samples, stats
    )
    if info is not None:
        info.update(nfev=int(stats[0]), n_steps=int(stats[1]), n_rejected=int(stats[2]))
    return t_grid[:k], samples[:k], _STATUS_NAMES[int(code)], _message(int(code), stats, float(cp[15]))


def run_closed_loop(plant, controller, s0, t_final, options=None, *, info=None):
    """:func:`snakepath.sim.integrate` for ``closed_loop_rhs(plant, controller)``, compiled.

    Parameters
    ----------
    plant : SnakeRobot
        Must satisfy :func:`~snakepath.fast.supports`.
    controller : VHCController or HeadSwingVHC
        Must satisfy :func:`~snakepath.fast.supports_controller`.
    s0 : ndarray
        ``[x0, xdot0, z0]``.
    t_final : float
    options : snakepath.sim.SolverOptions, optional
        ``method`` must be ``"DOP853"``.

    Returns
    -------
    t, S, status, message
        As :func:`snakepath.sim.integrate`; ``status`` is a :class:`snakepath.sim.Status`.
    """
    from ..sim.result import Status
    from ..sim.simulate import SolverOptions

    options = options or SolverOptions()
    if options.method != "DOP853":
        raise ValueError(f"the fast path integrates with DOP853 only (got method {options.method!r})")
    loop = FastClosedLoop(plant, controller, options.max_state)
    t, S, status, message = integrate_closed_loop(
        loop.pp, loop.pc, loop.cp, s0, t_final, options.sample_dt, options.rtol, options.atol,
        options.max_step, info=info,
    )  # fmt: skip
    return t, S, Status(status), message


def simulate_system(plant, controller, x0, xdot0, t_final, options=None, *, progress=False, metadata=None):
    """Compiled :func:`snakepath.sim.simulate_system`: same arguments, same :class:`~snakepath.sim.Result`.

    The run and the per-sample controller outputs (``tau``, ``y``, ``ydot``, cross-track
    error, LOS angle, arc length) are both compiled. ``progress`` is accepted and ignored.
    Requires :func:`~snakepath.fast.supports` (plant) and
    :func:`~snakepath.fast.supports_controller`; raises ``TypeError`` otherwise.
    """
    from ..sim.result import Result, Status

    if not supports(plant):
        raise TypeError(f"plant friction {plant.friction!r} cannot be compiled (snakepath.fast.supports)")
    if not supports_controller(controller):
        name = type(controller).__name__
        raise TypeError(f"{name} cannot be compiled (snakepath.fast.supports_controller)")
    if not (math.isfinite(t_final) and t_final > 0):
        raise ValueError(f"t_final must be finite and > 0 (got {t_final})")
    x0 = plant.check_state(x0, "x0")
    xdot0 = plant.check_state(xdot0, "xdot0")
    s0 = np.concatenate([x0, xdot0, controller.initial_state(x0, xdot0)])
    loop = FastClosedLoop(plant, controller, getattr(options, "max_state", 1e6))
    t, S, status, message = run_closed_loop(plant, controller, s0, t_final, options)
    n, T = plant.n_links, len(t)
    tau, y, ydot = np.empty((T, n - 1)), np.empty((T, n)), np.empty((T, n))
    e, los, path_s = np.empty(T), np.empty(T), np.empty(T)
    outputs_kernel(np.ascontiguousarray(t), np.ascontiguousarray(S), loop.pp, loop.pc, loop.cp,
                   tau, y, ydot, e, los, path_s)  # fmt: skip
    nq = n + 2
    path = controller.guidance.path
    length = getattr(path, "length", math.inf)
    if getattr(path, "closed", False) and math.isfinite(length) and np.isfinite(path_s).all():
        path_s = np.unwrap(path_s, period=length)  # as Result.from_samples (a no-op with a tracked s)
    return Result(
        t=np.asarray(t), x=S[:, :nq], xdot=S[:, nq : 2 * nq], z=S[:, 2 * nq :], tau=tau, y=y, ydot=ydot,
        cross_track=e, los_angle=los, path_s=path_s, status=Status(status).value, message=message,
        state_names=tuple(controller.state_names), controller=controller.name, metadata=dict(metadata or {}),
        v_ref=None, path_length=float(length) if math.isfinite(length) else None,
    )  # fmt: skip


__all__ = ["integrate_closed_loop", "run_closed_loop", "sample_grid", "simulate_system"]
