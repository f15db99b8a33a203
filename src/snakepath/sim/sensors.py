"""What the robot of the sampled loop measures (:class:`SensorModel`, turned into measurements
tick by tick by :class:`Sensors`) and how its joints are driven (:class:`Actuators`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.sampled import AlphaBeta, Measurement
from ..fast import sampled as fs

__all__ = ["Actuators", "SensorModel", "Sensors", "sensor_config"]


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


def sensor_config(model: SensorModel, period: float) -> np.ndarray:
    """The sensors as the array ``cfg`` of :mod:`snakepath.fast.sampled` for a tick ``period``.

    Parameters
    ----------
    model : SensorModel
        What the robot measures.
    period : float
        Tick period, s.

    Returns
    -------
    ndarray, shape (N_CFG,)
    """
    cfg = np.zeros(fs.N_CFG)
    cfg[fs.CFG_PERFECT] = 1.0 if model.perfect else 0.0
    cfg[fs.CFG_ENC_BIAS], cfg[fs.CFG_ENC_NOISE] = model.encoder_bias, model.encoder_noise
    cfg[fs.CFG_ENC_STEP] = 2 * math.pi / int(model.encoder_counts) if model.encoder_counts else 0.0
    cfg[fs.CFG_IMU_BIAS], cfg[fs.CFG_IMU_NOISE] = model.imu_bias, model.imu_noise
    cfg[fs.CFG_POS_NOISE] = model.position_noise
    rate = model.position_rate_hz
    cfg[fs.CFG_POS_EVERY] = 1 if rate is None else max(1, round(1.0 / (rate * period)))
    cfg[fs.CFG_POS_DELAY] = int(round(model.position_latency / period))
    return cfg


class Sensors:
    """Turns the true state into :class:`Measurement` objects tick by tick (through
    :func:`snakepath.fast.sampled.sense`, the function the compiled loop runs), with the noise
    drawn block by block in the order :func:`snakepath.fast.sampled.noise_block` fixes.

    Parameters
    ----------
    model : SensorModel
        What the robot measures.
    n_links : int
        N.
    period : float
        Tick period, s.
    """

    def __init__(self, model: SensorModel, n_links: int, period: float):
        self.m = model
        self.n = n_links
        self.rng = np.random.default_rng(model.seed)
        self.period = period
        self.cfg = sensor_config(model, period)
        self.block = fs.noise_block_ticks(period)
        self.ring = np.zeros((int(self.cfg[fs.CFG_POS_DELAY]) + 1, 2))
        self.noise = None
        self.noise_start = -self.block

    def noise_for(self, k: int):
        """The block of draws holding tick ``k`` (blocks are drawn in order, each once).

        Parameters
        ----------
        k : int
            Tick index.

        Returns
        -------
        tuple of ndarray
            The block's joint, head and position draws (:func:`snakepath.fast.sampled.noise_block`).
        """
        while k >= self.noise_start + self.block:
            self.noise_start += self.block
            self.noise = fs.noise_block(self.rng, self.block, self.n)
        return self.noise

    def measure(self, k: int, t: float, x, xdot) -> Measurement:
        """What the sensors report at tick ``k`` of the true state ``(x, xdot)``.

        Parameters
        ----------
        k : int
            Tick index.
        t : float
            Its time, s.
        x, xdot : ndarray, shape (N+2,)
            The true state.

        Returns
        -------
        Measurement
        """
        n = self.n
        if self.m.perfect:
            return Measurement(
                t, q=x[: n - 1].copy(), theta_N=float(x[n - 1]), p=x[n : n + 2].copy(), xdot=xdot
            )
        noise = self.noise_for(k)
        q, p = np.empty(n - 1), np.empty(2)
        x = np.ascontiguousarray(x, dtype=float)
        theta, has_p, p_time = fs.sense(k, float(t), self.period, x, self.cfg, self.ring, *noise,
                                     k - self.noise_start, q, p)  # fmt: skip
        if not has_p:
            return Measurement(t, q=q, theta_N=float(theta))
        return Measurement(t, q=q, theta_N=float(theta), p=p, p_time=float(p_time))
