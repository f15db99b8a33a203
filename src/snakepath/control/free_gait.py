"""The head swing ``H(eta)`` (:class:`HeadSwing`) and the two gaits its design integrates
from rest with the controller's own model: the unsteered gait, joints exactly on ``S(eta)``
(:func:`simulate_free_gait`; :func:`~snakepath.control.headswing.fit_head_swing` fits its head
swing), and the head-swing VHC's gait on its constraint manifold (:func:`manifold_gait_speed`,
the speed the ``"max-speed"`` design maximises). Each runs on the compiled DOP853 (the O(N)
model kernels) or, as its reference, on SciPy's ``solve_ivp`` over the matrix-form model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy  # scipy.integrate loads on first use (SciPy's lazy submodules)

from .._jit import kernel
from ..model import SnakeRobot
from ..model.kernels import ROW_BETA, make_work, pack_robot, partial_linearization_rows, supports
from ..ode import N_STATS, make_integrator
from . import kernels as K
from .gait import Serpenoid

__all__ = [
    "FREE_GAIT_TOLERANCES",
    "MANIFOLD_TOLERANCES",
    "SAMPLES_PER_PERIOD",
    "FreeGait",
    "HeadSwing",
    "free_gait_rhs",
    "manifold_gait_rhs",
    "manifold_gait_speed",
    "simulate_free_gait",
]

#: samples per gait period of :func:`simulate_free_gait`
SAMPLES_PER_PERIOD = 128
#: integration tolerances of the two design integrations (DOP853, relative and absolute)
FREE_GAIT_TOLERANCES = (1e-10, 1e-12)
MANIFOLD_TOLERANCES = (1e-8, 1e-10)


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
    sol = scipy.integrate.solve_ivp(
        rhs, (0.0, t_eval[-1]), np.zeros(6), method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol
    )
    if not sol.success:
        raise RuntimeError(f"free-gait simulation failed: {sol.message}")
    return FreeGait(t=sol.t, eta=omega * sol.t, theta_N=sol.y[0], p=sol.y[1:3].T)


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
        sol = scipy.integrate.solve_ivp(
            rhs, (0.0, periods * T), np.zeros(6), method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol
        )
    if not sol.success or sol.y.shape[1] != 2 or not np.all(np.isfinite(sol.y)):
        return 0.0, 0.0
    dp = sol.y[2:4, 1] - sol.y[2:4, 0]
    return float(np.hypot(*dp) / (average_periods * T)), float(-math.atan2(dp[1], dp[0]))
