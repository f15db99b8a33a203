"""A VHC that keeps the gait's own head swing: ``Phi_N = Phi_LOS + H(eta)``.

The paper's head constraint (44) holds the head on the LOS angle. The free serpenoid gait,
however, swings its head by about ±0.43 rad (paper robot and gait); holding the head still
forces the compensator (58) to swing ``phi_0`` by as much to cancel that swing, which distorts
the gait and halves its speed (docs/comparison.md). Here the head constraint carries the swing
the free gait has anyway,

    Phi_N(p, eta) = Phi_LOS(p) + H(eta),   H periodic in eta,

so on the constraint manifold the robot moves as the free gait does, only steered. The output
(47) keeps relative degree two: ``d^2 Phi_N`` gains ``omega^2 H''(eta)`` (``eta'' = 0``), which
:meth:`VHCController.evaluate` adds to the compensator (58); the errors still obey (53), (59).

The head reference (``reference_design``). ``"paper"``: the filter (62) as given (omega_n = 0.8,
psi_f = 0.8), started on the LOS angle. ``"triple-pole"`` (default): on the constraint manifold
the CM travels along the mean link angle at the free gait's speed ``U``, so near the path
``e' = U theta_bar``, ``theta_bar ~ Omega_1`` and the filter (62) closes a third-order loop
``s^3 + 2 psi_f omega_n s^2 + omega_n^2 s + omega_n^2 U / Delta``. Its fastest non-oscillating
decay is a triple pole at ``-a``, ``a = 3 U / Delta`` (three times the rate ``U / Delta`` of
ideal LOS): ``omega_n = sqrt(3) a``, ``psi_f = sqrt(3) / 2``. The filter state then *is* the
commanded heading, so it starts at the body's heading (``Omega_1 = theta_bar``, ``Omega_2 =
theta_bar'``), not on the LOS angle. Nothing is tuned: ``U`` is the computed speed of the gait
the controller runs (``swing.speed``), ``Delta`` the scenario's look-ahead. The output and (58)
are unchanged (relative degree two).

``H`` is computed, never typed in: the periodic steady state of the unsteered gait (joints
exactly on ``S(eta)``, ``phi_0 = 0``) is integrated with the controller's own model, and the head
angle minus its mean and drift over the last whole periods is fitted by Fourier harmonics of
``eta`` (:func:`free_gait_head_swing`). This works for any N, alpha, delta, omega.

The swing design (``swing_design``). ``"free-gait"``: ``H`` as fitted, so on the path the robot
runs exactly the unsteered gait. ``"max-speed"``: ``s H`` with the scale ``s`` that
maximises the steady speed of this controller's *own* gait on its constraint manifold (joints on
``S + phi_0``, head on ``s H``, ``phi_0`` from the head constraint as (58) with zero errors;
:func:`manifold_gait_speed`), a bounded 1-D search over ``0 <= s A <= pi`` (``A`` the swing's
first-harmonic amplitude; :func:`max_speed_head_swing`). A head swing larger than the free gait's
makes ``phi_0`` swing in phase with the gait, i.e. enlarges the joint wave, which is faster up to
an interior optimum. The triple-pole filter is then designed with that gait's speed ``U``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from .._jit import kernel
from ..model import SnakeRobot
from ..model.kernels import ROW_BETA, make_work, pack_robot, partial_linearization_rows, supports
from ..ode import N_STATS, make_integrator
from . import kernels as K
from .gait import Serpenoid
from .guidance import ReferenceFilter
from .speed import SpeedRegulator
from .vhc import VHCController

SAMPLES_PER_PERIOD = 128
#: integration tolerances of the two design integrations (DOP853, relative and absolute)
FREE_GAIT_TOLERANCES = (1e-10, 1e-12)
MANIFOLD_TOLERANCES = (1e-8, 1e-10)
REFERENCE_DESIGNS = ("triple-pole", "paper")
SWING_DESIGNS = ("free-gait", "max-speed")


@dataclass(frozen=True)
class HeadSwing:
    """``H(eta) = offset + sum_k (a_k cos k eta + b_k sin k eta)``, rad.

    Attributes
    ----------
    cosines, sines : (K,) Fourier coefficients ``a_k``, ``b_k`` of harmonics ``k = 1..K``, rad.
    offset : constant term, rad: the head's mean angle relative to the direction the free gait
        travels in (zero unless the head reference is aligned with the travel direction).
    travel_offset : the free gait's mean head angle minus its direction of travel, rad (measured
        always, used as ``offset`` only when asked).
    drift_rate : the free gait's mean turning rate, rad/s (removed from the swing).
    speed : the mean speed of the gait this swing belongs to, m/s: the free gait's over the
        fitted periods, or (``scale != 1``) the head-swing VHC's own gait on its manifold.
    residual_rms : RMS of the head angle the harmonics do not explain, rad.
    scale : factor applied to the free gait's harmonics (1: the free gait's swing).
    design : tuple or None
        The design this swing was derived from (:func:`design_head_swing`); None when given
        by the user.
    """

    cosines: tuple[float, ...]
    sines: tuple[float, ...]
    offset: float = 0.0
    travel_offset: float = 0.0
    drift_rate: float = 0.0
    speed: float = 0.0
    residual_rms: float = 0.0
    scale: float = 1.0
    #: the design this swing was derived from (None when given by the user): a controller
    #: re-derives a swing whose design no longer matches its own parameters
    design: tuple | None = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        if len(self.cosines) != len(self.sines):
            raise ValueError("cosines and sines must have the same length")
        for v in (self.offset, *self.cosines, *self.sines):
            if not math.isfinite(float(v)):
                raise ValueError("head-swing coefficients must be finite")

    @property
    def harmonics(self) -> int:
        return len(self.cosines)

    @property
    def amplitude(self) -> float:
        """Amplitude of the first harmonic, rad."""
        return math.hypot(self.cosines[0], self.sines[0]) if self.cosines else 0.0

    @property
    def phase(self) -> float:
        """Phase ``phi_h`` of the first harmonic written as ``A sin(eta + phi_h)``, rad."""
        return math.atan2(self.cosines[0], self.sines[0]) if self.cosines else 0.0

    def packed(self) -> np.ndarray:
        """A controller array holding only this swing (:func:`~snakepath.control.kernels.head_swing`).

        Returns
        -------
        ndarray, shape (HEADER + 2 K,)
        """
        C = np.zeros(K.HEADER)
        return np.concatenate([C, self.pack_into(C)]).astype(np.float64)

    def pack_into(self, C) -> list[float]:
        """Write ``K`` and ``c_0`` into the controller array's header ``C`` and return the
        tail ``a_1 .. a_K, b_1 .. b_K`` (layout in :mod:`snakepath.control.kernels`).

        Parameters
        ----------
        C : ndarray, shape (HEADER,)
            The header being packed.

        Returns
        -------
        list of float
        """
        C[K.N_HARM], C[K.C0] = len(self.cosines), self.offset
        return [*self.cosines, *self.sines]

    def __call__(self, eta: float) -> tuple[float, float, float]:
        """``H(eta)``, ``dH/deta``, ``d2H/deta2``."""
        return K.head_swing(self.packed(), float(eta))


@dataclass(frozen=True)
class FreeGait:
    """Samples of the unsteered gait's periodic steady state (head angle and CM), uniform in eta.

    Parameters
    ----------
    t : ndarray, shape (T,)
        Times, s.
    eta : ndarray, shape (T,)
        Gait phase ``omega t``, rad.
    theta_N : ndarray, shape (T,)
        Head angle, rad.
    p : ndarray, shape (T, 2)
        CM position, m.
    """

    t: np.ndarray
    eta: np.ndarray
    theta_N: np.ndarray
    p: np.ndarray


@kernel
def free_gait_rhs(t, s, pp, gait, unused, X, W, D, out):
    """Right-hand side of :func:`simulate_free_gait`: ``s = [theta_N, p_x, p_y]`` and rates.

    Joints prescribed on ``S(omega t)`` (43); ``theta_N'' = f_theta + beta . q''`` with ``q'' =
    -omega^2 S`` and ``p'' = (f_x, f_y)`` (28)-(30), by the O(N) partial linearization of
    :mod:`snakepath.model.kernels`. Signature of :func:`snakepath.ode.make_integrator`.

    Parameters
    ----------
    t : float
        Time, s.
    s : ndarray, shape (6,)
        ``[theta_N, p_x, p_y, theta_N', p_x', p_y']``.
    pp : ndarray
        Packed model, :func:`~snakepath.model.kernels.pack_robot`.
    gait : ndarray, shape (3,)
        ``[alpha, omega, delta]`` of (43).
    unused : ndarray
        Not read.
    X : ndarray, shape (2 (N+2),)
        Scratch: the full ``x`` and ``xdot``.
    W : ndarray, shape (N_WORK, N+2)
        Scratch, :func:`~snakepath.model.kernels.make_work`.
    D : ndarray
        Not read.
    out : ndarray, shape (6,)
        Receives ``s'``.

    Returns
    -------
    int
        0.
    """
    n = W.shape[1] - 2
    alpha, omega, delta = gait[0], gait[1], gait[2]
    eta = omega * t
    for i in range(n - 1):
        phase = eta + delta * i
        X[i] = alpha * math.sin(phase)
        X[n + 2 + i] = omega * (alpha * math.cos(phase))
    for k in range(3):
        X[n - 1 + k] = s[k]
        X[2 * n + 1 + k] = s[3 + k]
    f_theta, f_x, f_y = partial_linearization_rows(X, 0, X, n + 2, n, pp, W)
    acc = 0.0
    for i in range(n - 1):
        acc += W[ROW_BETA, i] * (-(omega**2) * X[i])
    out[0], out[1], out[2] = s[3], s[4], s[5]
    out[3], out[4], out[5] = f_theta + acc, f_x, f_y
    return 0


@kernel
def manifold_gait_rhs(t, s, pp, gait, C, X, W, D, out):
    """Right-hand side of :func:`manifold_gait_speed`: ``s = [phi_0, phi_0', p_x, p_y, p_x', p_y']``.

    Joints on ``S(eta) + phi_0``, head on ``H(eta)``, ``phi_0'' = (beta . omega^2 S + omega^2
    H'' - f_theta) / sum(beta)`` ((58) with zero errors), ``p'' = (f_x, f_y)`` (29)-(30).
    Signature of :func:`snakepath.ode.make_integrator`.

    Parameters
    ----------
    t : float
        Time, s.
    s : ndarray, shape (6,)
        ``[phi_0, phi_0', p_x, p_y, p_x', p_y']``.
    pp : ndarray
        Packed model, :func:`~snakepath.model.kernels.pack_robot`.
    gait : ndarray, shape (3,)
        ``[alpha, omega, delta]`` of (43).
    C : ndarray
        The packed head swing, :meth:`HeadSwing.packed`.
    X : ndarray, shape (2 (N+2),)
        Scratch: the full ``x`` and ``xdot``.
    W : ndarray, shape (N_WORK, N+2)
        Scratch, :func:`~snakepath.model.kernels.make_work`.
    D : ndarray
        Not read.
    out : ndarray, shape (6,)
        Receives ``s'``.

    Returns
    -------
    int
        0.
    """
    n = W.shape[1] - 2
    alpha, omega, delta = gait[0], gait[1], gait[2]
    eta = omega * t
    h, dh, ddh = K.head_swing(C, eta)
    for i in range(n - 1):
        phase = eta + delta * i
        X[i] = alpha * math.sin(phase) + s[0]
        X[n + 2 + i] = omega * (alpha * math.cos(phase)) + s[1]
    X[n - 1], X[n], X[n + 1] = h, s[2], s[3]
    X[2 * n + 1], X[2 * n + 2], X[2 * n + 3] = omega * dh, s[4], s[5]
    f_theta, f_x, f_y = partial_linearization_rows(X, 0, X, n + 2, n, pp, W)
    beta_s = 0.0
    beta_sum = 0.0
    for i in range(n - 1):
        beta_s += W[ROW_BETA, i] * (alpha * math.sin(eta + delta * i))
        beta_sum += W[ROW_BETA, i]
    out[0], out[1] = s[1], (omega**2 * (beta_s + ddh) - f_theta) / beta_sum
    out[2], out[3], out[4], out[5] = s[4], s[5], f_x, f_y
    return 0


def _compiled(model: SnakeRobot, rhs, gait: Serpenoid, C, t_eval, tolerances):
    """DOP853 of ``rhs`` from rest to ``t_eval[-1]`` on the compiled integrator (SciPy's steps to
    round-off): the samples at ``t_eval`` (shape (T, 6)), or None when it fails."""

    n = model.n_links
    step = make_integrator(rhs)
    y, f, stats = np.zeros(6), np.empty(6), np.zeros(N_STATS)
    samples = np.full((len(t_eval), 6), np.nan)
    g = np.array([gait.amplitude, gait.frequency, gait.phase_shift])
    rtol, atol = tolerances
    status, k = step(
        pack_robot(model), g, np.ascontiguousarray(C, dtype=np.float64), np.empty(2 * (n + 2)),
        make_work(n), np.zeros(1), y, f, stats, float(t_eval[-1]), np.ascontiguousarray(t_eval),
        samples, rtol, atol, math.inf, 2**62,
    )  # fmt: skip
    return samples if status == 0 and k == len(t_eval) else None


def _use_compiled(model, compiled):
    if compiled is None:
        return supports(model)
    if compiled and not supports(model):
        raise ValueError("compiled=True needs a friction law of the built-in ones (model.kernels.supports)")
    return bool(compiled)


def simulate_free_gait(
    model: SnakeRobot, gait: Serpenoid, periods: int = 4, *, compiled: bool | None = None
) -> FreeGait:
    """The unsteered gait with the joints exactly on ``S(eta)`` (``phi_0 = 0``), from rest.

    With ``q = S(omega t)`` prescribed, only the unactuated coordinates remain: eq. (28)-(30),
    ``theta_N'' = f_theta + beta . q''``, ``p'' = (f_x, f_y)``, with ``q'' = -omega^2 S``.
    Integrated with the model's own partial linearization (no plant involved), DOP853 at
    ``FREE_GAIT_TOLERANCES``.

    Parameters
    ----------
    model : SnakeRobot
        The controller's own model of the robot.
    gait : Serpenoid
        The joint gait (43); its frequency must be non-zero.
    periods : int
        Gait periods to simulate from rest (``SAMPLES_PER_PERIOD`` samples each).
    compiled : bool, optional
        True: :func:`free_gait_rhs` on the compiled DOP853 (the O(N) model kernels); False:
        SciPy's ``solve_ivp`` over the model's matrix form (:meth:`SnakeRobot.partial_linearization`),
        the reference the compiled path is tested against. Default: compiled when the model's
        friction law allows (:func:`~snakepath.model.kernels.supports`).

    Returns
    -------
    FreeGait
    """
    n = model.n_links
    omega = gait.frequency
    if omega == 0:
        raise ValueError("the gait frequency must be non-zero to have a head swing")
    period = gait.period
    t_eval = np.arange(periods * SAMPLES_PER_PERIOD + 1) * (period / SAMPLES_PER_PERIOD)
    if _use_compiled(model, compiled):
        y = _compiled(model, free_gait_rhs, gait, np.zeros(1), t_eval, FREE_GAIT_TOLERANCES)
        if y is None:
            raise RuntimeError("free-gait simulation failed: the step size underflowed")
        return FreeGait(t=t_eval, eta=omega * t_eval, theta_N=y[:, 0].copy(), p=y[:, 1:3].copy())

    def rhs(t, s):
        eta = omega * t
        x = np.concatenate([gait.value(n - 1, eta), s[:3]])
        xdot = np.concatenate([omega * gait.d_eta(n - 1, eta), s[3:]])
        f_theta, f_x, f_y, beta = model.partial_linearization(x, xdot)
        ddq = -(omega**2) * gait.value(n - 1, eta)
        return np.array([s[3], s[4], s[5], f_theta + beta @ ddq, f_x, f_y])

    rtol, atol = FREE_GAIT_TOLERANCES
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), np.zeros(6), method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"free-gait simulation failed: {sol.message}")
    return FreeGait(t=sol.t, eta=omega * sol.t, theta_N=sol.y[0], p=sol.y[1:3].T)


def fit_head_swing(free: FreeGait, harmonics: int = 1, fit_periods: int = 2) -> HeadSwing:
    """Fourier-fit the head angle of ``free`` over its last ``fit_periods`` whole periods.

    Least squares ``theta_N(t) = c_0 + r t + sum_k (a_k cos k eta + b_k sin k eta)``: ``c_0 + r t``
    is the mean heading and its drift (a free gait may turn slowly), the harmonics are ``H``.

    Parameters
    ----------
    free : FreeGait
        At least ``fit_periods`` periods of :func:`simulate_free_gait`.
    harmonics : int
        Harmonics ``K`` >= 1 of ``eta`` in ``H``.
    fit_periods : int
        Whole periods, at the end of ``free``, to fit over.

    Returns
    -------
    HeadSwing
        With ``offset = 0``; ``travel_offset``, ``drift_rate``, ``speed`` and ``residual_rms``
        measured over the fitted periods.
    """
    if harmonics < 1:
        raise ValueError(f"harmonics must be >= 1 (got {harmonics})")
    n_window = fit_periods * SAMPLES_PER_PERIOD
    if len(free.t) < n_window + 1:
        raise ValueError(f"need at least {fit_periods} simulated periods to fit")
    # whole periods only; the last sample repeats the first phase, so leave it out
    sel = slice(len(free.t) - 1 - n_window, len(free.t) - 1)
    t, eta, th = free.t[sel], free.eta[sel], free.theta_N[sel]
    t_mid = 0.5 * (t[0] + free.t[-1])
    cols = [np.ones_like(t), t - t_mid]
    for k in range(1, harmonics + 1):
        cols += [np.cos(k * eta), np.sin(k * eta)]
    A = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(A, th, rcond=None)
    residual = th - A @ coef
    mean_heading, drift = float(coef[0]), float(coef[1])
    dp = free.p[-1] - free.p[sel.start]
    duration = free.t[-1] - free.t[sel.start]
    travel = math.atan2(dp[1], dp[0])
    # the travel direction's branch nearest the mean heading
    travel += 2 * math.pi * round((mean_heading - travel) / (2 * math.pi))
    return HeadSwing(
        cosines=tuple(float(c) for c in coef[2::2]),
        sines=tuple(float(s) for s in coef[3::2]),
        travel_offset=mean_heading - travel,
        drift_rate=drift,
        speed=float(np.hypot(*dp) / duration),
        residual_rms=float(np.sqrt(np.mean(residual**2))),
    )


def triple_pole_filter(speed: float, look_ahead: float) -> ReferenceFilter:
    """Filter (62) placing the linearised LOS loop's poles at ``-3 U / Delta`` (triple).

    ``e' = U Omega_1`` with (62) driven by ``-e / Delta`` has the characteristic polynomial
    ``s^3 + 2 psi omega_n s^2 + omega_n^2 s + omega_n^2 U / Delta``; ``(s + a)^3`` needs
    ``omega_n^2 = 3 a^2``, ``2 psi omega_n = 3 a`` and ``a^3 = 3 a^2 U / Delta``.

    Parameters
    ----------
    speed : float
        The gait's speed ``U`` > 0, m/s.
    look_ahead : float
        ``Delta`` > 0 of (44), m.

    Returns
    -------
    ReferenceFilter
        ``omega_n = 3 sqrt(3) U / Delta``, ``psi_f = sqrt(3) / 2``.
    """
    if not (speed > 0 and look_ahead > 0):
        raise ValueError(f"speed and look_ahead must be > 0 (got {speed}, {look_ahead})")
    a = 3.0 * speed / look_ahead
    return ReferenceFilter(math.sqrt(3.0) * a, math.sqrt(3.0) / 2.0)


def manifold_gait_speed(
    model: SnakeRobot,
    gait: Serpenoid,
    swing: HeadSwing,
    *,
    periods: int = 6,
    average_periods: int = 2,
    compiled: bool | None = None,
) -> tuple[float, float]:
    """Steady speed (m/s) and travel offset (rad) of the head-swing VHC's gait on its manifold.

    Straight path, robot on it: joints exactly on ``S(eta) + phi_0``, head exactly on ``H(eta)``
    (the LOS reference held at 0), so ``phi_0'' = (beta . omega^2 S + omega^2 H'' - f_theta) /
    sum(beta)`` (58 with zero errors); states ``phi_0, p`` from rest, the controller's own model,
    DOP853 at ``MANIFOLD_TOLERANCES``. Speed is ``|Delta p| / Delta t`` over the last
    ``average_periods`` whole periods (the LOS loop aligns the travel direction with the path);
    the offset is the head's mean angle minus the travel direction (``-atan2(Delta p)``).
    Returns ``(0, 0)`` if the integration fails.

    Parameters
    ----------
    model : SnakeRobot
        The controller's own model of the robot.
    gait : Serpenoid
        The joint gait (43); its frequency must be non-zero.
    swing : HeadSwing
        The head swing ``H`` the head is held on.
    periods : int
        Gait periods integrated from rest.
    average_periods : int
        Last whole periods the speed is measured over.
    compiled : bool, optional
        As for :func:`simulate_free_gait` (:func:`manifold_gait_rhs` on the compiled DOP853, or
        SciPy over the matrix-form model).

    Returns
    -------
    speed : float
        m/s.
    travel_offset : float
        rad.
    """
    n = model.n_links
    omega = gait.frequency
    packed = swing.packed()
    T = gait.period
    t_eval = np.array([(periods - average_periods) * T, periods * T])
    if _use_compiled(model, compiled):
        y = _compiled(model, manifold_gait_rhs, gait, packed, t_eval, MANIFOLD_TOLERANCES)
        if y is None or not np.all(np.isfinite(y)):
            return 0.0, 0.0
        dp = y[1, 2:4] - y[0, 2:4]
        return float(np.hypot(*dp) / (average_periods * T)), float(-math.atan2(dp[1], dp[0]))

    def rhs(t, s):
        eta = omega * t
        h, dh, ddh = K.head_swing(packed, eta)
        S = gait.value(n - 1, eta)
        x = np.concatenate([S + s[0], [h], s[2:4]])
        xdot = np.concatenate([omega * gait.d_eta(n - 1, eta) + s[1], [omega * dh], s[4:6]])
        f_theta, f_x, f_y, beta = model.partial_linearization(x, xdot)
        phi0_ddot = (omega**2 * (beta @ S + ddh) - f_theta) / beta.sum()
        return np.array([s[1], phi0_ddot, s[4], s[5], f_x, f_y])

    rtol, atol = MANIFOLD_TOLERANCES
    with np.errstate(all="ignore"):
        sol = solve_ivp(
            rhs, (0.0, periods * T), np.zeros(6), method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol
        )
    if not sol.success or sol.y.shape[1] != 2 or not np.all(np.isfinite(sol.y)):
        return 0.0, 0.0
    dp = sol.y[2:4, 1] - sol.y[2:4, 0]
    return float(np.hypot(*dp) / (average_periods * T)), float(-math.atan2(dp[1], dp[0]))


def _scaled(swing: HeadSwing, scale: float) -> HeadSwing:
    return replace(
        swing,
        cosines=tuple(scale * c for c in swing.cosines),
        sines=tuple(scale * b for b in swing.sines),
        scale=scale * swing.scale,
    )


@functools.lru_cache(maxsize=64)
def _max_speed_scale(model: SnakeRobot, gait: Serpenoid, swing: HeadSwing) -> tuple[float, float, float]:
    """``(scale, speed, travel_offset)`` maximising :func:`manifold_gait_speed` over the scale."""
    base = replace(swing, offset=0.0)
    upper = math.pi / base.amplitude  # head swing of at most +-pi

    def negative_speed(scale):
        return -manifold_gait_speed(model, gait, _scaled(base, scale))[0]

    best = minimize_scalar(negative_speed, bounds=(0.0, upper), method="bounded", options={"xatol": 1e-3})
    scale = float(best.x)
    speed, offset = manifold_gait_speed(model, gait, _scaled(base, scale))
    return scale, speed, offset


def max_speed_head_swing(
    model: SnakeRobot, gait: Serpenoid, harmonics: int = 1, *, align_with_travel: bool = False
) -> HeadSwing:
    """The free gait's ``H`` scaled to maximise the head-swing VHC's own steady speed.

    The scale ``s`` maximises :func:`manifold_gait_speed` of ``s H`` (bounded 1-D search,
    ``0 <= s A <= pi``), computed from the robot model and gait only and cached per (robot, gait,
    harmonics). ``speed`` of the result is that gait's speed, ``scale`` the factor.
    ``align_with_travel`` uses the scaled gait's own head-versus-travel angle as the constant.

    Parameters
    ----------
    model : SnakeRobot
        The controller's own model of the robot.
    gait : Serpenoid
        The joint gait (43); its frequency must be non-zero.
    harmonics : int
        Harmonics of ``eta`` in ``H``.
    align_with_travel : bool
        Use the travel offset as ``H``'s constant term.

    Returns
    -------
    HeadSwing
    """
    base = free_gait_head_swing(model, gait, harmonics)
    scale, speed, offset = _max_speed_scale(model, gait, base)
    swing = replace(_scaled(base, scale), speed=speed, travel_offset=offset)
    return replace(swing, offset=offset) if align_with_travel else swing


_CACHE: dict = {}


def free_gait_head_swing(
    model: SnakeRobot,
    gait: Serpenoid,
    harmonics: int = 1,
    *,
    periods: int = 4,
    fit_periods: int = 2,
    align_with_travel: bool = False,
) -> HeadSwing:
    """``H(eta)`` of the unsteered gait for this robot and gait (cached per arguments).

    ``align_with_travel`` adds the free gait's mean head angle relative to its direction of
    travel as the constant term, so the LOS angle steers the direction of travel, not the
    head's mean angle.

    Parameters
    ----------
    model : SnakeRobot
        The controller's own model of the robot.
    gait : Serpenoid
        The joint gait (43); its frequency must be non-zero.
    harmonics : int
        Harmonics of ``eta`` in ``H``.
    periods : int
        Gait periods simulated (:func:`simulate_free_gait`).
    fit_periods : int
        Last whole periods fitted (:func:`fit_head_swing`).
    align_with_travel : bool
        Use the travel offset as ``H``'s constant term.

    Returns
    -------
    HeadSwing
    """
    key = (repr(model), repr(gait), harmonics, periods, fit_periods, align_with_travel)
    if key not in _CACHE:
        swing = fit_head_swing(simulate_free_gait(model, gait, periods), harmonics, fit_periods)
        if align_with_travel:
            swing = HeadSwing(**{**swing.__dict__, "offset": swing.travel_offset})
        _CACHE[key] = swing
    return _CACHE[key]


@dataclass(frozen=True)
class HeadSwingVHC(VHCController):
    """The paper's VHC with head constraint ``Phi_N = Phi_LOS + H(eta)`` (see module docstring).

    Parameters
    ----------
    model, gait, gains, guidance, reference_filter, head_reference, beta_tolerance, speed, path_tracking_gain
        As for :class:`VHCController` (``reference_filter`` is replaced with
        ``reference_design = "triple-pole"``).
    shape_limit : float, optional
        As for :class:`VHCController`.
    swing_harmonics : int
        Harmonics of ``eta`` in ``H``. Default 1.
    align_with_travel : bool
        Add the free gait's head-versus-travel angle to ``H`` as a constant (see
        :func:`free_gait_head_swing`).
    swing : HeadSwing, optional
        Use this ``H`` instead of computing it from the model and gait.
    swing_design : {"free-gait", "max-speed"}
        ``"free-gait"`` (default): the free gait's own ``H`` (times ``swing_scale``);
        ``"max-speed"``: the free gait's ``H`` scaled to maximise this controller's own steady
        speed (:func:`max_speed_head_swing`), at several times the torque (docs/comparison.md).
    swing_scale : float
        With ``"free-gait"``: multiply the free gait's ``H`` by this (> 0). A larger swing is a
        faster but costlier gait (speed, torque and energy per metre all grow; the table in
        docs/comparison.md); 1 keeps the gait's own head swing.
    reference_design : {"triple-pole", "paper"}
        ``"triple-pole"`` (default) replaces ``reference_filter`` by the triple-pole design of the
        module docstring and starts it at the body's heading; ``"paper"`` keeps
        ``reference_filter`` and the paper's start on the LOS angle.
    """

    swing_harmonics: int = 1
    align_with_travel: bool = False
    swing: HeadSwing | None = field(default=None)
    reference_design: str = "triple-pole"
    swing_design: str = "free-gait"
    swing_scale: float = 1.0

    name = "vhc-headswing"
    packed_fields = VHCController.packed_fields + ("swing",)
    #: design inputs: they act through ``swing`` and the designed ``reference_filter``
    not_packed = ("swing_harmonics", "align_with_travel", "reference_design", "swing_design", "swing_scale")

    def __post_init__(self):
        super().__post_init__()
        if self.reference_design not in REFERENCE_DESIGNS:
            raise ValueError(
                f"reference_design must be one of {REFERENCE_DESIGNS} (got {self.reference_design!r})"
            )
        if self.swing_design not in SWING_DESIGNS:
            raise ValueError(f"swing_design must be one of {SWING_DESIGNS} (got {self.swing_design!r})")
        if not (math.isfinite(self.swing_scale) and self.swing_scale > 0):
            raise ValueError(f"swing_scale must be finite and > 0 (got {self.swing_scale})")
        if self.swing_scale != 1.0 and self.swing_design != "free-gait":
            raise ValueError("swing_scale applies to swing_design = 'free-gait' only")
        if self.swing is not None and type(self.swing) is not HeadSwing:
            raise TypeError(f"swing must be a HeadSwing (got {type(self.swing).__name__})")
        design = (repr(self.model), repr(self.gait), self.swing_harmonics, self.align_with_travel,
                  self.swing_design, self.swing_scale)  # fmt: skip
        if self.swing is None or (self.swing.design is not None and self.swing.design != design):
            object.__setattr__(self, "swing", design_head_swing(self.model, self.gait, design))
        if self.reference_design == "triple-pole":  # re-derived from the swing and Delta every time
            object.__setattr__(
                self, "reference_filter", triple_pole_filter(self.swing.speed, self.guidance.look_ahead)
            )

    def _swing(self):
        return self.swing

    def initial_state(self, x0, xdot0):
        """As :meth:`KernelController.initial_state`; with ``reference_design = "triple-pole"`` the
        filter starts at the body's heading: ``Omega_1`` the mean link angle, ``Omega_2`` its rate.

        Parameters
        ----------
        x0 : array_like, shape (N+2,)
            Initial plant state ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot0 : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (n_states,)
        """
        z = super().initial_state(x0, xdot0)
        if self.reference_design == "triple-pole":  # the filter state is the commanded heading
            z[3] = float(self.model.link_angles(np.asarray(x0, dtype=float)).mean())
            z[4] = float(self.model.link_angles(np.asarray(xdot0, dtype=float)).mean())
        return z


@functools.lru_cache(maxsize=64)
def _design(model, gait, harmonics, align, swing_design, scale):
    fit = max_speed_head_swing if swing_design == "max-speed" else free_gait_head_swing
    swing = fit(model, gait, harmonics, align_with_travel=align)
    if scale != 1.0:  # the scaled gait has its own speed: the filter needs it
        scaled = _scaled(swing, scale)
        speed, _ = manifold_gait_speed(model, gait, scaled)
        swing = replace(scaled, speed=speed)
    return swing


def design_head_swing(model: SnakeRobot, gait: Serpenoid, design: tuple) -> HeadSwing:
    """The factory of :class:`HeadSwingVHC`'s ``H``: ``design = (repr(model), repr(gait),
    harmonics, align_with_travel, swing_design, swing_scale)``; cached, and tagged with
    ``design`` so that a controller built by ``replace()`` with another model or gait
    re-derives it.

    Parameters
    ----------
    model : SnakeRobot
        The controller's own model of the robot.
    gait : Serpenoid
        The joint gait (43); its frequency must be non-zero.
    design : tuple
        ``(repr(model), repr(gait), harmonics, align_with_travel, swing_design, swing_scale)``.

    Returns
    -------
    HeadSwing
        With ``speed`` the speed of the gait it belongs to (the triple-pole filter's ``U``).
    """
    _, _, harmonics, align, swing_design, scale = design
    return replace(_design(model, gait, harmonics, align, swing_design, scale), design=design)


@dataclass(frozen=True)
class RobustVHC(HeadSwingVHC):
    """The head-swing VHC with a disturbance observer and a speed hold: it does not need to know
    the ground.

    The partial feedback linearization (24) and the compensator (58) use the controller's own
    model, friction included; on other ground the joints and the head get accelerations the
    model does not predict, ``d_q = q'' - vartheta`` and ``d_N = theta_N'' - f_theta -
    beta . vartheta``. A nonlinear disturbance observer (Chen, "A nonlinear disturbance
    observer for robotic manipulators", IEEE T-IE 2000) estimates them from the measured
    velocities, ``d_hat = zeta + L v``, ``zeta' = -L (predicted acceleration + d_hat)``, so that
    ``d_hat' = L (d - d_hat)``; the joint law subtracts ``d_q_hat`` from ``vartheta`` and (58)
    is solved with ``d_N_hat`` and ``beta . d_q_hat``. On the model's own ground ``d = 0`` and
    ``d_hat`` stays 0: the outputs decay exactly as (53), (59).

    Other ground also gives the gait another speed (its thrust comes from the anisotropy
    ``c_n / c_t``), while the triple-pole head filter is designed for the gait's own speed
    ``U`` (``swing.speed``). Unless a speed loop is given (``speed``), the controller holds
    ``U``: the speed loop of :mod:`snakepath.control.speed` with ``v_ref = U``, feed-forward
    slope ``U / omega``, integral gain :attr:`speed_hold_integral_gain` and the gait frequency
    kept within ``frequency_range`` times the gait's ``omega``; its filters start at ``U``. On
    the model's ground the speed is ``U`` and the frequency stays near ``omega``; with less
    thrust it rises, with more it falls. docs/robust.md derives both parts and states the
    bounds.

    Controller states: those of :class:`HeadSwingVHC`, then (speed hold) ``speed_lp1,
    speed_lp2, speed_integral, omega``, then ``dob_1 .. dob_{N-1}, dob_head``.

    Parameters
    ----------
    model, gait, gains, guidance, reference_filter, head_reference, beta_tolerance, speed, path_tracking_gain
        As for :class:`VHCController`.
    shape_limit : float, optional
        As for :class:`VHCController`.
    swing_harmonics, align_with_travel, swing, reference_design, swing_design, swing_scale
        As for :class:`HeadSwingVHC`.
    disturbance_bandwidth : float
        ``L`` > 0, 1/s: how fast the estimates follow the disturbance (default 20).
    frequency_range : (float, float) or None
        ``(low, high)`` with ``0 < low <= 1 <= high``: the speed hold keeps the gait frequency
        within ``[low omega, high omega]`` (default ``(0.2, 6)``); ``None`` or ``(1, 1)``: no
        speed hold, the gait's constant ``omega``. Not used when ``speed`` is given.
    """

    disturbance_bandwidth: float = 20.0
    frequency_range: tuple[float, float] | None = (0.2, 6.0)

    name = "vhc-robust"
    packed_fields = HeadSwingVHC.packed_fields + ("disturbance_bandwidth", "frequency_range")
    #: integral gain of the speed hold, (rad/s) / m: half the speed loop's default, whose
    #: integral winds the command onto the frequency bound on high-thrust ground, where the
    #: conditional anti-windup then switches on and off (a 300 s run took 3-6 s instead of 0.2 s)
    speed_hold_integral_gain = 2.0

    def __post_init__(self):
        super().__post_init__()
        v = float(self.disturbance_bandwidth)
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"disturbance_bandwidth must be finite and > 0 (got {v})")
        if self.frequency_range is not None:
            try:
                low, high = (float(r) for r in self.frequency_range)
            except (TypeError, ValueError):
                raise ValueError(
                    f"frequency_range must be two numbers (low, high) or None (got {self.frequency_range!r})"
                ) from None
            if not (math.isfinite(low) and math.isfinite(high) and 0 < low <= 1 <= high):
                raise ValueError(f"frequency_range must satisfy 0 < low <= 1 <= high (got {low}, {high})")
            object.__setattr__(self, "frequency_range", (low, high))
            if low < high and self.speed is None:
                if not self.gait.frequency > 0:
                    raise ValueError(
                        "frequency_range: the speed hold needs gait.frequency > 0 "
                        f"(got {self.gait.frequency}); give frequency_range = None"
                    )
                if not (math.isfinite(self.swing.speed) and self.swing.speed > 0):
                    raise ValueError(
                        f"frequency_range: the speed hold needs the swing's speed U > 0 (swing.speed = "
                        f"{self.swing.speed}); give the HeadSwing its speed or frequency_range = None"
                    )

    def _observer(self):
        return self.disturbance_bandwidth

    def initial_state(self, x0, xdot0):
        """As :meth:`HeadSwingVHC.initial_state`; the speed hold's two filters start at the gait's
        own speed ``U`` (so ``omega`` starts at the gait's, and the hold acts on the speed it
        measures, not on the start from rest).

        Parameters
        ----------
        x0 : array_like, shape (N+2,)
            Initial plant state ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot0 : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (n_states,)
        """
        z = super().initial_state(x0, xdot0)
        if self.speed is None and self.speed_loop_used() is not None:
            names = self.state_names
            z[names.index("speed_lp1")] = z[names.index("speed_lp2")] = self.swing.speed
            z[names.index("omega")] = self.gait.frequency
        return z

    def speed_loop_used(self):
        """``speed`` when given, else the speed hold at the gait's own speed ``U = swing.speed``
        (None when ``frequency_range`` is None or ``(1, 1)``).

        Returns
        -------
        SpeedRegulator or None
        """
        if self.speed is not None or self.frequency_range is None:
            return self.speed
        low, high = self.frequency_range
        if low == high:
            return None
        omega, speed = self.gait.frequency, self.swing.speed
        return SpeedRegulator(
            v_ref=speed, ki=self.speed_hold_integral_gain, speed_per_omega=speed / omega,
            omega_min=low * omega, omega_max=high * omega,
        )  # fmt: skip
