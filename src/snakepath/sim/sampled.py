"""The sampled-data loop: sensors -> :class:`~snakepath.control.sampled.SampledController`
-> actuators -> plant, one tick every ``1 / rate_hz`` s.

The plant is either the snakepath robot (integrated between ticks under the held torques by
the compiled DOP853, :mod:`snakepath.fast.held`, with an optional actuator lag and joint
limits as a stiff one-sided spring-damper) or any object with the stepping protocol of
:class:`snakepath.mujoco.plant.MujocoPlant` (``set_state``, ``state``, ``step(tau, n)``,
``timestep``), e.g. MuJoCo with its own contact friction. The result is the same
:class:`~snakepath.sim.Result` as a continuous run: states on the sample grid, the controller
states, torques and outputs of the last tick before each sample (zero-order hold), and the
cross-track error of the TRUE position (what the robot really did, not what it believed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.base import ControllerError
from ..control.sampled import AlphaBeta, Measurement, SampledController
from .result import Result, Status

__all__ = ["Actuators", "SensorModel", "run_sampled"]


@dataclass(frozen=True)
class SensorModel:
    """What the robot measures and how badly (all noise Gaussian, seeded, reproducible).

    Parameters
    ----------
    perfect : bool
        True state, true velocities, every tick (the default: noise off).
    encoder_counts : int, optional
        Joint encoders' counts per revolution (quantization ``2 pi / counts``); None: exact.
    encoder_noise, encoder_bias : float
        Joint-angle noise (standard deviation) and bias, rad.
    imu_noise, imu_bias : float
        Head-angle noise and bias, rad.
    position_noise : float
        CM position noise per axis, m.
    position_rate_hz : float, optional
        Rate of the position sensor, Hz (None: every tick).
    position_latency : float
        Age of each position sample when it arrives, s.
    seed : int
        Seed of the noise.
    estimator : AlphaBeta
        Velocity-estimator bandwidths.
    """

    perfect: bool = True
    encoder_counts: int | None = None
    encoder_noise: float = 0.0
    encoder_bias: float = 0.0
    imu_noise: float = 0.0
    imu_bias: float = 0.0
    position_noise: float = 0.0
    position_rate_hz: float | None = None
    position_latency: float = 0.0
    seed: int = 0
    estimator: AlphaBeta = AlphaBeta()

    def __post_init__(self):
        for name in (
            "encoder_noise",
            "encoder_bias",
            "imu_noise",
            "imu_bias",
            "position_noise",
            "position_latency",
        ):
            v = float(getattr(self, name))
            if not math.isfinite(v) or (v < 0 and not name.endswith("bias")):
                raise ValueError(
                    f"sensors.{name} must be finite{' and >= 0' if 'bias' not in name else ''} (got {v})"
                )
        if self.encoder_counts is not None and int(self.encoder_counts) < 4:
            raise ValueError(f"sensors.encoder_counts must be >= 4 (got {self.encoder_counts})")
        if self.position_rate_hz is not None and not (
            self.position_rate_hz > 0 and math.isfinite(self.position_rate_hz)
        ):
            raise ValueError(f"sensors.position_rate_hz must be finite and > 0 (got {self.position_rate_hz})")


@dataclass(frozen=True)
class Actuators:
    """Joint actuators and joint limits.

    Parameters
    ----------
    torque_limit : float
        Saturation of every joint torque, N m (inf: none).
    lag_time : float
        First-order lag of the applied torque behind the command, s (0: none).
    joint_limit : float
        ``|q_i|`` beyond which the joint-limit spring-damper acts, rad (inf: none).
    limit_stiffness, limit_damping : float
        Its stiffness (N m / rad) and damping (N m s / rad).
    """

    torque_limit: float = math.inf
    lag_time: float = 0.0
    joint_limit: float = math.inf
    limit_stiffness: float = 50.0
    limit_damping: float = 1.0

    def __post_init__(self):
        if not self.torque_limit > 0:
            raise ValueError(f"actuators.torque_limit must be > 0 (got {self.torque_limit})")
        for name in ("lag_time", "limit_stiffness", "limit_damping"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"actuators.{name} must be finite and >= 0 (got {v})")
        if not self.joint_limit > 0:
            raise ValueError(f"actuators.joint_limit must be > 0 (got {self.joint_limit})")


class _Sensors:
    """Turns the true state into :class:`Measurement` objects tick by tick."""

    def __init__(self, model: SensorModel, n_links: int, period: float):
        self.m = model
        self.n = n_links
        self.rng = np.random.default_rng(model.seed)
        self.period = period
        every = (
            1 if model.position_rate_hz is None else max(1, round(1.0 / (model.position_rate_hz * period)))
        )
        self.position_every = every
        self.delay_ticks = int(round(model.position_latency / period))
        self.history: list[np.ndarray] = []

    def measure(self, k: int, t: float, x, xdot) -> Measurement:
        m, n = self.m, self.n
        self.history.append(np.array(x[n : n + 2]))
        if m.perfect:
            return Measurement(
                t, q=x[: n - 1].copy(), theta_N=float(x[n - 1]), p=x[n : n + 2].copy(), xdot=xdot
            )
        q = x[: n - 1] + m.encoder_bias + m.encoder_noise * self.rng.standard_normal(n - 1)
        if m.encoder_counts:
            step = 2 * math.pi / int(m.encoder_counts)
            q = np.round(q / step) * step
        theta = float(x[n - 1] + m.imu_bias + m.imu_noise * self.rng.standard_normal())
        p = p_time = None
        if k == 0:  # the start is known (the first frame is taken before the robot moves)
            p, p_time = self.history[0] + m.position_noise * self.rng.standard_normal(2), t
        elif k % self.position_every == 0 and k >= self.delay_ticks:
            p = self.history[k - self.delay_ticks] + m.position_noise * self.rng.standard_normal(2)
            p_time = t - self.delay_ticks * self.period
        return Measurement(t, q=q, theta_N=theta, p=p, p_time=p_time)


class _SnakePlant:
    """The snakepath robot between ticks: compiled DOP853 under the held torques."""

    def __init__(self, plant, actuators: Actuators, rtol, atol):
        from .. import fast
        from ..fast.held import TAU0, held_torque_rhs
        from ..fast.integrator import N_STATS

        self.n = plant.n_links
        nq = self.n + 2
        self.lag = actuators.lag_time > 0
        self.pp = fast.pack_robot(plant)
        self.p2 = np.zeros(TAU0 + self.n - 1)
        self.p2[:TAU0] = [
            actuators.lag_time,
            actuators.joint_limit,
            actuators.limit_stiffness,
            actuators.limit_damping,
        ]
        self.empty = np.zeros(1)
        self.work = fast.make_work(self.n)
        self.D = np.zeros(4)
        self.step_fn = fast.make_integrator(held_torque_rhs)
        self.y = np.zeros(2 * nq + (self.n - 1 if self.lag else 0))
        self.f = np.empty_like(self.y)
        self.stats = np.zeros(N_STATS)
        self.rtol, self.atol = max(rtol, 1e-13), atol
        self.tau0 = TAU0

    def set_state(self, x, xdot):
        nq = self.n + 2
        self.y[:nq], self.y[nq : 2 * nq] = x, xdot

    def advance(self, tau, t0, t1, t_eval, samples):
        """Integrate from ``t0`` to ``t1`` under ``tau``; fill the samples in (t0, t1]."""
        self.p2[self.tau0 :] = tau
        self.stats[0], self.stats[2] = t0, 0.0  # restart: the torque jumped
        code, k = self.step_fn(
            self.pp,
            self.p2,
            self.empty,
            self.empty,
            self.work,
            self.D,
            self.y,
            self.f,
            self.stats,
            t1,
            t_eval,
            samples,
            self.rtol,
            self.atol,
            math.inf,
            10**9,
        )
        return code, k

    def state(self):
        nq = self.n + 2
        return self.y[:nq].copy(), self.y[nq : 2 * nq].copy()


def run_sampled(
    plant,
    controller,
    x0,
    xdot0,
    t_final: float,
    rate_hz: float,
    *,
    sensors: SensorModel | None = None,
    actuators: Actuators | None = None,
    sample_dt: float = 0.05,
    rtol: float = 1e-8,
    atol: float = 1e-9,
    envelope=None,
    progress: bool = False,
    metadata: dict | None = None,
) -> Result:
    """Run ``controller`` at ``rate_hz`` on ``plant`` (see the module docstring).

    Parameters
    ----------
    plant : SnakeRobot or a plant object
        A :class:`~snakepath.model.SnakeRobot` with built-in friction (compiled between ticks)
        or an object with ``set_state(x, xdot)``, ``state()``, ``step(tau, n_steps)`` and
        ``timestep`` (e.g. :class:`snakepath.mujoco.plant.MujocoPlant`); its tick must be a whole
        number of its steps.
    controller : Controller
    x0, xdot0 : (N+2,) initial state.
    t_final, rate_hz : float
        Duration, s, and tick rate, Hz.
    sensors, actuators : SensorModel, Actuators
        Defaults: perfect sensors, ideal actuators.
    sample_dt : float
        Output grid of the result, s.
    rtol, atol : float
        Tolerances of the compiled integrator between ticks.
    envelope : snakepath.sim.Envelope, optional
        The physical envelope (default thresholds if None).
    progress : bool
        A progress bar over simulated time.
    metadata : dict, optional
        Stored in the result.

    Returns
    -------
    Result
    """
    from .. import fast
    from .envelope import Envelope, first_violation

    sensors = sensors or SensorModel()
    actuators = actuators or Actuators()
    envelope = envelope or Envelope()
    sampled = SampledController(
        controller,
        rate_hz,
        estimator=sensors.estimator,
        torque_limit=actuators.torque_limit,
        perfect=sensors.perfect,
    )
    period = sampled.period
    n = controller.model.n_links
    nq = n + 2
    x0, xdot0 = np.asarray(x0, dtype=float), np.asarray(xdot0, dtype=float)
    t_eval = fast.sample_grid(t_final, sample_dt)
    n_ticks = int(math.ceil(t_final / period - 1e-9))
    is_robot = hasattr(plant, "n_links") and hasattr(plant, "friction")
    if is_robot:
        body = _SnakePlant(plant, actuators, rtol, atol)
        body.set_state(x0, xdot0)
        samples = np.empty((len(t_eval), body.y.shape[0]))
    else:
        steps_per_tick = int(round(period / plant.timestep))
        if not math.isclose(steps_per_tick * plant.timestep, period, rel_tol=1e-9):
            raise ValueError(
                f"the tick {period:g} s is not a whole number of plant steps ({plant.timestep:g} s)"
            )
        plant.set_state(x0, xdot0)
        samples = np.empty((len(t_eval), 2 * nq))
    sens = _Sensors(sensors, n, period)
    ticks = {"t": [], "z": [], "tau": [], "y": [], "ydot": [], "los": [], "s": []}
    status, message = Status.COMPLETED, "reached t_final"
    k_out = 0
    bar = None
    if progress:
        from .simulate import progress_bar

        bar = progress_bar(t_final)
    x, xdot = x0, xdot0
    checked = 0
    try:
        for k in range(n_ticks):
            t0, t1 = k * period, min((k + 1) * period, t_final)
            m = sens.measure(k, t0, x, xdot)
            if k == 0:
                sampled.reset(t0, m, xdot0 if sensors.perfect else None)
            z = sampled.z.copy()
            try:
                tau = sampled.step(t0, m)
            except ControllerError as exc:
                status, message = Status.CONTROLLER_ERROR, f"{exc} at the tick t = {t0:.6g} s"
                break
            out = sampled.last
            for key, value in (
                ("t", t0),
                ("z", z),
                ("tau", tau),
                ("y", out.y),
                ("ydot", out.ydot),
                ("los", out.los_angle),
                ("s", out.path_s),
            ):
                ticks[key].append(value)
            if is_robot:
                code, k_out = body.advance(tau, t0, t1, t_eval, samples)
                x, xdot = body.state()
                if code != 0:
                    status, message = Status.DIVERGED, f"state is not finite near t = {t1:.6g} s"
                    break
            else:
                plant.step(tau, steps_per_tick)
                x, xdot = plant.state()
                while k_out < len(t_eval) and t_eval[k_out] <= t1 + 1e-12:
                    samples[k_out, :nq], samples[k_out, nq : 2 * nq] = x, xdot  # at the tick's end
                    k_out += 1
            if bar is not None:
                bar.update(t1 - bar.n)
            if k_out - checked >= 20 or k == n_ticks - 1:
                S = samples[checked:k_out]
                hit = first_violation(
                    t_eval[checked:k_out],
                    S[:, :nq],
                    S[:, nq : 2 * nq],
                    None,
                    plant if is_robot else controller.model,
                    envelope,
                )
                if hit is not None:
                    k_out = checked + hit.index + 1
                    status, message = Status(hit.status), hit.reason
                    break
                checked = k_out
    except KeyboardInterrupt:
        status, message = Status.INTERRUPTED, "interrupted (Ctrl-C)"
    finally:
        if bar is not None:
            bar.close()
    if k_out == 0:
        t_eval, samples, k_out = (
            t_eval[:1],
            np.concatenate([x0, xdot0, np.zeros(samples.shape[1] - 2 * nq)])[None],
            1,
        )
    t = t_eval[:k_out]
    S = samples[:k_out]
    tick_t = np.asarray(ticks["t"]) if ticks["t"] else np.zeros(1)
    idx = np.clip(np.searchsorted(tick_t, t + 1e-12, side="right") - 1, 0, max(len(ticks["t"]) - 1, 0))

    def held(key, width):
        if not ticks[key]:
            return np.full((len(t), width), np.nan)
        return np.asarray(ticks[key], dtype=float).reshape(len(ticks[key]), width)[idx]

    n_z = len(controller.state_names)
    z = held("z", n_z)
    path = controller.guidance.path
    cross, path_s = np.empty(len(t)), np.empty(len(t))
    hints = held("s", 1)[:, 0]
    for i in range(len(t)):  # the TRUE position's projection, on the branch the controller tracks
        proj = path.project(S[i, n : n + 2], hints[i] if getattr(path, "tracked", False) else None)
        cross[i], path_s[i] = proj.cross_track, proj.s
    length = getattr(path, "length", math.inf)
    meta = dict(metadata or {})
    meta.update(rate_hz=float(rate_hz), loop="sampled")
    return Result(
        t=np.asarray(t),
        x=S[:, :nq].copy(),
        xdot=S[:, nq : 2 * nq].copy(),
        z=z,
        tau=held("tau", n - 1),
        y=held("y", n),
        ydot=held("ydot", n),
        cross_track=cross,
        los_angle=held("los", 1)[:, 0],
        path_s=path_s,
        status=Status(status).value,
        message=message,
        state_names=tuple(controller.state_names),
        controller=controller.name,
        metadata=meta,
        v_ref=None,
        path_length=float(length) if math.isfinite(length) else None,
    )
