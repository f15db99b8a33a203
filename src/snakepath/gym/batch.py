"""The per-environment state of a batch of path-following environments: ``B`` environments'
states as arrays whose first axis is the environment, stepped by
:func:`snakepath.gym.kernels.step_envs` in one compiled call. The single environment
(:class:`snakepath.gym.SnakePathEnv`) is a batch of one."""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..control.sampled import predict_estimate
from ..fast.sampled import noise_block, sense
from ..paths.kernels import path_project
from ..sim import Result
from ..sim.result import Status
from . import kernels as GK
from .task import Task

__all__ = ["Batch"]


class Batch:
    """The states of ``size`` environments of one :class:`Task` (first axis: the environment).

    Parameters
    ----------
    task : Task
        What they run.
    size : int
        Number of environments.
    parallel : bool
        Step them on Numba's threads (:func:`snakepath.gym.kernels.step_envs_parallel`).
    """

    def __init__(self, task: Task, size: int, parallel: bool = False):
        t, B = task, int(size)
        self.task, self.size = t, B
        n, nq = t.n, t.nq
        R = t.episode_steps + 1
        self.Y = np.zeros((B, t.ny))
        self.F = np.zeros((B, t.ny))
        self.STATS = np.zeros((B, t.n_stats))
        self.P2 = np.zeros((B, t.tau0 + n - 1))
        self.WP = np.zeros((B,) + t.work_shape)
        self.DP = np.zeros((B, 4))
        self.WC = np.zeros((B,) + t.work_shape)
        self.XE = np.zeros((B, nq))
        self.VE = np.zeros((B, nq))
        self.TE = np.zeros((B, 3))
        self.RING = np.zeros((B, t.ring_depth, 2))
        self.XH = np.zeros((B, nq))
        self.VH = np.zeros((B, nq))
        blk = t.block if not t.sensors.perfect else 1
        self.NQ = np.zeros((B, blk, n - 1))
        self.NH = np.zeros((B, blk))
        self.NP = np.zeros((B, blk, 2))
        self.TICK = np.zeros(B, dtype=np.int64)
        self.ETA = np.zeros(B)
        self.S_TRUE = np.zeros(B)
        self.S_OBS = np.zeros(B)
        self.PROGRESS = np.zeros(B)
        self.OBS = np.zeros((B, t.n_obs))
        self.REWARD = np.zeros(B)
        self.CODE = np.zeros(B, dtype=np.int64)
        self.TRUNC = np.zeros(B, dtype=np.bool_)
        self.CROSS = np.zeros(B)
        self.REC_X = np.full((B, R, 2 * nq), np.nan)
        self.REC_TAU = np.full((B, R, n - 1), np.nan)
        self.REC_E = np.full((B, R), np.nan)
        self.REC_S = np.full((B, R), np.nan)
        self.noise_rng = [None] * B
        self.all = np.ones(B, dtype=np.bool_)
        self.noise_seed = np.zeros(B, dtype=np.int64)
        self.state = tuple(getattr(self, name) for name in GK.STATE)
        self.parallel = bool(parallel)
        #: MuJoCo contact plants, one per environment (None: the compiled plant)
        self.external = [t.make_plant() for _ in range(B)] if t.plant_type == "mujoco-contact" else None
        self.TAU = np.zeros((B, n - 1))
        self.codes = np.zeros(B, dtype=np.int64)

    # -- reset ------------------------------------------------------------------------------------
    def reset_one(self, b: int, x0, xdot0, noise_seed: int) -> None:
        """Start environment ``b`` at ``(x0, xdot0)`` with sensor noise seeded by ``noise_seed``.

        Parameters
        ----------
        b : int
            Which environment.
        x0, xdot0 : ndarray, shape (N+2,)
            Initial state.
        noise_seed : int
            Seed of the sensor noise (unused with perfect sensors).
        """

        t, n, nq = self.task, self.task.n, self.task.nq
        x0 = np.ascontiguousarray(x0, dtype=float)
        xdot0 = np.ascontiguousarray(xdot0, dtype=float)
        self.Y[b] = 0.0
        self.Y[b, :nq], self.Y[b, nq : 2 * nq] = x0, xdot0
        self.F[b] = self.STATS[b] = self.DP[b] = 0.0
        self.P2[b] = 0.0
        self.P2[b, : t.tau0] = t.p2_header
        self.TICK[b] = 0
        self.ETA[b] = 0.0
        self.PROGRESS[b] = 0.0
        self.CODE[b] = GK.RUNNING
        self.TRUNC[b] = False
        self.noise_seed[b] = noise_seed
        if self.external is not None:
            self.external[b].set_state(x0, xdot0)
        if t.sensors.perfect:
            self.XH[b], self.VH[b] = x0, xdot0
        else:
            rng = np.random.default_rng(noise_seed)
            self.noise_rng[b] = rng
            self.NQ[b], self.NH[b], self.NP[b] = noise_block(rng, t.block, n)
            self.RING[b] = 0.0
            q, p = np.empty(n - 1), np.empty(2)
            theta, _, p_time = sense(0, 0.0, t.period, x0, t.cfg, self.RING[b], self.NQ[b], self.NH[b],
                                     self.NP[b], 0, q, p)  # fmt: skip
            self.XE[b] = np.concatenate([q, [theta], p])
            self.VE[b] = 0.0  # the sampled loop starts its estimate at rest
            self.TE[b] = [0.0, 0.0, p_time]

            predict_estimate(self.XE[b], self.VE[b], self.TE[b], 0.0, self.XH[b])
            self.VH[b] = self.VE[b]
        s_true, e = path_project(t.P, x0[n], x0[n + 1], 0.0, False)[:2]
        self.S_TRUE[b] = s_true
        self.S_OBS[b] = GK.observe(self.XH[b], self.VH[b], 0.0, t.P, 0.0, False, t.BD, self.OBS[b])
        self.REC_X[b] = np.nan
        self.REC_TAU[b] = np.nan
        self.REC_E[b] = np.nan
        self.REC_S[b] = np.nan
        self.REC_X[b, 0] = self.Y[b, : 2 * nq]
        self.REC_E[b, 0] = e
        self.REC_S[b, 0] = s_true
        self.CROSS[b] = e

    # -- step -------------------------------------------------------------------------------------
    def step(self, actions, active=None) -> None:
        """Step the ``active`` environments (default all) under ``actions`` (shape (B, A)).

        Parameters
        ----------
        actions : ndarray, shape (B, A)
            Normalised actions.
        active : ndarray of bool, shape (B,), optional
            The environments to step.
        """

        t = self.task
        active = self.all if active is None else active
        if not t.sensors.perfect:  # the next tick's noise block, drawn in the sampled loop's order
            due = active & ((self.TICK + 1) % t.block == 0)
            for b in np.flatnonzero(due):
                self.NQ[b], self.NH[b], self.NP[b] = noise_block(self.noise_rng[b], t.block, t.n)
        if self.external is None:
            step = GK.step_envs_parallel if self.parallel else GK.step_envs
            step(t.mode, active, actions, t.params, self.state)
            return
        # MuJoCo's contact plant: its own engine between the two compiled halves of the tick
        GK.act_envs(t.mode, active, actions, t.params, self.state, self.TAU)
        nq = t.nq
        for b in np.flatnonzero(active):
            plant = self.external[b]
            plant.step(self.TAU[b], t.steps_per_tick)
            x, xdot = plant.state()
            self.Y[b, :nq], self.Y[b, nq : 2 * nq] = x, xdot
            self.codes[b] = 0 if np.isfinite(x).all() and np.isfinite(xdot).all() else 1
        GK.finish_envs(active, self.codes, self.TAU, t.params, self.state)

    # -- the episode as a Result ----------------------------------------------------------------
    def result(self, b: int, controller: str = "gym-agent"):
        """Environment ``b``'s episode so far as a :class:`~snakepath.sim.Result` on the tick grid
        (the held torques of each tick, the true cross-track error and arc length).

        Parameters
        ----------
        b : int
            Which environment.
        controller : str
            Name stored as ``Result.controller``.

        Returns
        -------
        Result
        """

        t, n, nq = self.task, self.task.n, self.task.nq
        k = min(int(self.TICK[b]), t.episode_steps)
        S = self.REC_X[b, : k + 1]
        code = int(self.CODE[b])
        if code == GK.RUNNING or code == GK.PATH_END:
            status = Status.COMPLETED
            message = "reached the end of the path" if code == GK.PATH_END else "episode running or truncated"
        elif code == GK.DIVERGED:
            status, message = Status.DIVERGED, GK.REASONS[code]
        else:
            status, message = Status.LEFT_ENVELOPE, GK.REASONS[code]
        T = k + 1
        length = t.BD[GK.B_LENGTH]
        meta = {"scenario": t.scenario.to_dict(), "rate_hz": t.rate_hz, "loop": "sampled", "engine": "gym",
                "engine_reason": "snakepath.gym: one compiled tick per environment step"}  # fmt: skip
        if math.isfinite(t.actuators.joint_limit):
            meta["joint_limit_rad"] = float(t.actuators.joint_limit)
        return Result(
            t=np.arange(T) * t.period,
            x=S[:, :nq].copy(),
            xdot=S[:, nq : 2 * nq].copy(),
            z=np.zeros((T, 0)),
            tau=self.REC_TAU[b, :T].copy(),
            y=np.full((T, n), np.nan),
            ydot=np.full((T, n), np.nan),
            cross_track=self.REC_E[b, :T].copy(),
            los_angle=np.full(T, np.nan),
            path_s=self.REC_S[b, :T].copy(),
            status=status.value,
            message=message,
            controller=controller,
            metadata=meta,
            path_length=float(length) if math.isfinite(length) else None,
        )

    def metrics(self, b: int) -> dict:
        """The metrics of :meth:`Result.metrics <snakepath.sim.Result.metrics>` of env ``b``'s episode.

        Parameters
        ----------
        b : int
            Which environment.

        Returns
        -------
        dict
        """
        with warnings.catch_warnings():  # no controller outputs: their metrics are None
            warnings.simplefilter("ignore", RuntimeWarning)
            return self.result(b).metrics(path=self.task.path)
