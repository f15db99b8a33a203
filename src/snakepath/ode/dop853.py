"""A compiled Dormand-Prince 8(5,3) integrator (DOP853) for any compiled right-hand side.

A transcription of SciPy's :class:`scipy.integrate.DOP853` (same tableau, kept in
:mod:`.dop853_tableau`; the same combined 5th/3rd-order error norm, step-size controller,
initial step and 7th-order dense output). Steps and samples agree with SciPy's to round-off
(the sums are taken in a different order). Samples are taken on an output grid from each
step's dense output, exactly as ``solve_ivp(t_eval=...)`` does.

The right-hand side is an argument: :func:`make_integrator` compiles the stepping code for a
given compiled ``rhs(t, y, p1, p2, p3, p4, work, D, out) -> status`` (four parameter arrays,
a work array, a diagnostics array, the derivative written to ``out``; a non-zero status
stops the run). Numba caches a function that *receives* another compiled function as an
argument only in memory, so the factory binds ``rhs`` as a global of a fresh copy of the
stepping code, named after it, which the disk cache keeps per right-hand side; Numba then
compiles the right-hand side's whole call tree again into that copy (a plain call,
:class:`snakepath._jit.Direct`, not inlined in Numba's IR).
:func:`make_native_integrator` is the other way: one stepper for every right-hand side, given
the address of the compiled right-hand side as an integer argument and calling it through it
(:func:`snakepath._jit.call_native`), disk-cached like any kernel and without the right-hand
side's code in it. The steps and samples are the same bit for bit.

The integration runs in chunks of at most ``max_steps`` accepted steps with its whole state
(``y``, ``f = rhs(t, y)``, step size, counters) held by the caller between chunks, so a run
can return to Python - to honour Ctrl-C, check the physical envelope, show progress - and
continue with exactly the steps one uninterrupted call would take.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import Direct, copy_function, kernel
from . import dop853_tableau as _dop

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

#: status of a step size that underflowed (the right-hand side's own codes are below it)
STEP_TOO_SMALL = 4
#: entries of the integrator state ``stats``
N_STATS = 8
T_REACHED, H_ABS, STARTED, NFEV, N_ACCEPTED, N_REJECTED, T_FLAGGED, K_OUT = range(N_STATS)


def rhs(fn, t, y, p1, p2, p3, p4, work, D, out):  # pragma: no cover - replaced by the factories
    """Placeholder for the right-hand side as the stepping code calls it: the compiled function
    at the address ``fn`` (:func:`make_native_integrator`) or the one :func:`make_integrator`
    binds (``fn`` unused).

    Parameters
    ----------
    fn : int
        Address of the compiled right-hand side (:func:`snakepath._jit.native_address`), or 0.
    t : float
        Time, s.
    y : ndarray, shape (n,)
        State.
    p1, p2, p3, p4 : ndarray
        Parameter arrays, passed through (the closed loop's ``pp, pc, C, P``).
    work : ndarray
        Scratch array.
    D : ndarray
        Diagnostics array.
    out : ndarray, shape (n,)
        Receives ``y'``.
    """
    raise NotImplementedError("bind a right-hand side with make_integrator(rhs)")


_stages = None  # the stages of the bound right-hand side (_stepper)


@kernel
def _rms(v):
    acc = 0.0
    for i in range(v.shape[0]):
        acc += v[i] * v[i]
    return math.sqrt(acc / v.shape[0])


def _stages_template(first, stop, t, h, y, K, ytmp, p1, p2, p3, p4, work, D, stats, nfev, fn):
    """Runge-Kutta stages ``first .. stop-1`` of the tableau into ``K`` (the step's stages,
    ``rk_step``, and the extra stages of the dense output). Returns ``(status, nfev)``; a
    non-zero status records the failing time in ``stats[6]``."""
    n = y.shape[0]
    for s in range(first, stop):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _A[s, j]
            ytmp[i] = y[i] + acc * h
        st = rhs(fn, t + _C[s] * h, ytmp, p1, p2, p3, p4, work, D, K[s])
        nfev += 1
        if st != 0:
            stats[6] = t + _C[s] * h
            return st, nfev
    return 0, nfev


# One function on purpose (176 lines): make_integrator compiles a copy of it per right-hand
# side, and the step loop keeps its whole state in locals that Numba holds in registers.
def _chunk_template(p1, p2, p3, p4, work, D, y, f, stats, t_final, t_eval, samples, rtol, atol, max_step,
                    max_steps, fn=0):  # fmt: skip
    """Advance the integration held in ``(y, f, stats)`` by at most ``max_steps`` accepted
    steps (or to ``t_final``); fill ``samples[k]`` at ``t_eval[k]`` on the way.

    ``stats`` holds the integrator's state besides ``y`` and ``f = rhs(t, y)`` (indices
    ``T_REACHED .. K_OUT``), so consecutive calls take exactly the steps one long call would.
    Returns ``(status, k_out)``: the right-hand side's status or ``STEP_TOO_SMALL``, and the
    number of samples filled so far.
    """
    n = y.shape[0]
    K = np.empty((16, n))
    y_new = np.empty(n)
    ytmp = np.empty(n)
    scale = np.empty(n)
    err = np.empty(n)
    F = np.empty((7, n))
    t = stats[0]
    h_abs = stats[1]
    nfev = int(stats[3])
    n_acc = int(stats[4])
    n_rej = int(stats[5])
    k_out = int(stats[7])
    n_eval = t_eval.shape[0]
    status = 0
    if stats[2] == 0.0:  # first call: f at the start and SciPy's select_initial_step (order 7)
        stats[2] = 1.0
        status = rhs(fn, t, y, p1, p2, p3, p4, work, D, K[0])
        nfev += 1
        if status != 0:
            stats[6] = t
        else:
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
            h0 = min(h0, t_final - t)
            for i in range(n):
                ytmp[i] = y[i] + h0 * K[0, i]
            status = rhs(fn, t + h0, ytmp, p1, p2, p3, p4, work, D, K[1])
            nfev += 1
            if status != 0:
                stats[6] = t + h0
            for i in range(n):
                err[i] = (K[1, i] - K[0, i]) / scale[i]
            d2 = _rms(err) / h0
            if d1 <= 1e-15 and d2 <= 1e-15:
                h1 = max(1e-6, h0 * 1e-3)
            else:
                h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
            h_abs = min(100 * h0, h1, t_final - t, max_step)
            for i in range(n):
                f[i] = K[0, i]

    steps = 0
    while status == 0 and t < t_final and steps < max_steps:
        steps += 1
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
            status, nfev = _stages(1, _NS, t, h, y, K, ytmp, p1, p2, p3, p4, work, D, stats, nfev, fn)
            if status != 0:
                break
            for i in range(n):
                acc = 0.0
                for j in range(_NS):
                    acc += K[j, i] * _B[j]
                y_new[i] = y[i] + h * acc
            st = rhs(fn, t + h, y_new, p1, p2, p3, p4, work, D, K[_NS])
            nfev += 1
            if st != 0:
                status = st
                stats[6] = t + h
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
            status, nfev = _stages(_NS + 1, 16, t, h, y, K, ytmp, p1, p2, p3, p4, work, D, stats, nfev, fn)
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
    stats[0] = t
    stats[1] = h_abs
    stats[3] = nfev
    stats[4] = n_acc
    stats[5] = n_rej
    stats[7] = k_out
    return status, k_out


_INTEGRATORS: dict = {}


def bind_rhs(template, glob: dict, rhs, name: str):
    """A copy of ``template`` named ``name``, with the globals ``glob`` and ``rhs(fn, t, y, ...)``
    bound: ``rhs`` itself (a kernel, :class:`snakepath._jit.Direct`: ``fn`` unused) or, for
    ``rhs=None``, the compiled function at the address ``fn`` (:func:`snakepath._jit.call_native`).

    Parameters
    ----------
    template : function
        Calls ``rhs(fn, t, y, p1, p2, p3, p4, work, D, out)``.
    glob : dict
        Its globals (copied).
    rhs : Kernel or None
        The right-hand side, or None for one given by its address.
    name : str
        Name of the copy (and of its disk cache entry).

    Returns
    -------
    function
        To be compiled (:func:`snakepath._jit.kernel`).
    """
    if rhs is None:
        from .._jit import call_native

        glob = {**glob, "rhs": call_native()}
    else:
        glob = {**glob, "rhs": Direct(rhs)}
    return copy_function(template, glob, name)


def _stepper(rhs, key: str):
    """The chunk and stage templates compiled for ``rhs`` (:func:`bind_rhs`)."""
    stages = kernel(inline="always")(bind_rhs(_stages_template, globals(), rhs, f"_stages_{key}"))
    return kernel(bind_rhs(_chunk_template, {**globals(), "_stages": stages}, rhs, f"_dop853_{key}"))


def make_integrator(rhs, name: str | None = None):
    """The chunked DOP853 of this module compiled for the compiled right-hand side ``rhs``
    (see the module docstring for the signatures); one per ``rhs``, cached on disk.

    Parameters
    ----------
    rhs : numba dispatcher
        A :func:`~snakepath._jit.kernel` ``rhs(t, y, p1, p2, p3, p4, work, D, out) -> status``.
    name : str, optional
        Key and name of the compiled stepper (default: ``rhs``'s function name).

    Returns
    -------
    numba dispatcher
        ``step(p1, p2, p3, p4, work, D, y, f, stats, t_final, t_eval, samples, rtol, atol,
        max_step, max_steps) -> (status, k_out)``: at most ``max_steps`` accepted steps,
        ``y``, ``f`` and ``stats`` (shape (N_STATS,)) updated in place, ``samples[k]`` filled
        at ``t_eval[k]``.
    """
    key = name or rhs.py_func.__name__
    if key not in _INTEGRATORS:
        _INTEGRATORS[key] = _stepper(rhs, key)
    return _INTEGRATORS[key]


def make_native_integrator():
    """The chunked DOP853 of this module for a right-hand side given by its address: one
    compiled stepper for every right-hand side of the same argument types, which does not
    contain the right-hand side's code (so the right-hand side is compiled once, not again into
    the stepper; see :func:`snakepath._jit.call_native`).

    Returns
    -------
    numba dispatcher
        ``step(p1, p2, p3, p4, work, D, y, f, stats, t_final, t_eval, samples, rtol, atol,
        max_step, max_steps, fn) -> (status, k_out)``, as :func:`make_integrator`'s with ``fn``
        the address of the right-hand side compiled for ``(t, y, p1, p2, p3, p4, work, D, y)``
        (:func:`snakepath._jit.native_address`).
    """
    if None not in _INTEGRATORS:
        _INTEGRATORS[None] = _stepper(None, "native")
    return _INTEGRATORS[None]


def sample_grid(t_final: float, sample_dt: float) -> np.ndarray:
    """The uniform output grid of :func:`snakepath.sim.integrate`: ``k dt`` plus ``t_final``.

    Parameters
    ----------
    t_final : float
        End time, s.
    sample_dt : float
        Spacing, s.

    Returns
    -------
    ndarray, shape (T,)
        ``0, dt, 2 dt, ...`` up to ``t_final``, with ``t_final`` appended when it is off the grid.
    """
    n_samples = int(math.floor(t_final / sample_dt + 1e-9)) + 1
    t_grid = np.arange(n_samples) * sample_dt
    if t_grid[-1] < t_final - 1e-12:
        t_grid = np.append(t_grid, t_final)
    return t_grid
