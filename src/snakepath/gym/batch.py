"""The per-environment state of a batch of path-following environments: ``B`` environments'
states as arrays whose first axis is the environment, stepped by
:func:`snakepath.gym.kernels.step_envs` in one compiled call. The single environment
(:class:`snakepath.gym.SnakePathEnv`) is a batch of one."""

from __future__ import annotations

import math
import warnings

import numpy as np

from .._jit import kernel
from ..control.sampled import HEAD, JOINTS, POSITION, predict_estimate
from ..fast.sampled import CFG_PERFECT, noise_block, sense
from ..paths.kernels import path_project
from ..sim import Result
from ..sim.result import Status
from . import kernels as GK
from .task import Task

__all__ = ["Batch", "start_env", "act_envs", "finish_envs"]


#: the per-environment fields that are a matrix per environment (a 3D view (B, rows, columns))
MATRICES = (GK.WP, GK.WC, GK.RING, GK.NQ, GK.NP, GK.REC_X, GK.REC_TAU, GK.KS, GK.GS, GK.SS, GK.BODY)


def _layout(task: Task, size: int):
    """``(SH, L, S)`` of ``size`` environments of ``task`` (:mod:`snakepath.gym.kernels`): the
    shared parameters filled, the layout table, the per-environment floats zero."""
    t, n, nq, ny = task, task.n, task.nq, task.ny
    blk = t.block if not t.sensors.perfect else 1
    R = t.episode_steps + 1
    shapes = {
        GK.Y: (1, ny), GK.F: (1, ny), GK.STATS: (1, t.n_stats), GK.P2: (1, t.tau0 + n - 1),
        GK.WP: t.work_shape, GK.DP: (1, 4), GK.WC: t.work_shape, GK.XE: (1, nq), GK.VE: (1, nq),
        GK.TE: (1, 3), GK.RING: (t.ring_depth, 2), GK.XH: (1, nq), GK.VH: (1, nq), GK.NQ: (blk, n - 1),
        GK.NH: (1, blk), GK.NP: (blk, 2), GK.OBS: (1, t.n_obs), GK.REC_X: (R, 2 * nq),
        GK.REC_TAU: (R, n - 1), GK.REC_E: (1, R), GK.REC_S: (1, R), GK.TAU: (1, n - 1), GK.KS: (5, ny),
        GK.GS: (4, nq), GK.SS: (3, nq), GK.BODY: (2, n + 1),
    }  # fmt: skip
    shapes.update({k: (1, 1) for k in GK.SCALARS})
    const = np.zeros(GK.N_CONST)
    const[[GK.C_PERIOD, GK.C_RTOL, GK.C_ATOL, GK.C_BLOCK, GK.C_INF]] = [
        t.period,
        t.rtol,
        t.atol,
        t.block,
        np.inf,
    ]
    shared = {GK.PP: t.pp, GK.PC: t.pc, GK.PATH: t.P, GK.LIM: t.lim, GK.GAIT_P: t.G, GK.RW_P: t.RW,
              GK.BD_P: t.BD, GK.CFG: t.cfg, GK.BW: t.bandwidths, GK.CONST: const}  # fmt: skip
    L = np.zeros(3 * GK.N_FIELDS, dtype=np.int64)
    offset = 0
    for k in range(GK.N_ENV_FIELDS):
        rows, cols = shapes[k]
        L[3 * k : 3 * k + 3] = offset, rows, cols
        offset += rows * cols
    S = np.zeros((int(size), offset))
    offset, parts = 0, []
    for k in range(GK.PP, GK.N_FIELDS):
        a = np.ascontiguousarray(shared[k], dtype=np.float64).ravel()
        L[3 * k : 3 * k + 3] = offset, 1, a.size
        offset += a.size
        parts.append(a)
    return np.concatenate(parts), L, S


@kernel
def start_env(b, x0, xdot0, header, SH, L, S, I):
    """Start environment ``b``'s episode at ``(x0, xdot0)``: the plant, the integrator, the
    estimate (the sensors' first reading with the noise block already in ``NQ, NH, NP``; the
    sampled loop starts its estimate at rest), the observation and the records' first row.

    Parameters
    ----------
    b : int
        Which environment.
    x0, xdot0 : ndarray, shape (N+2,)
        Initial state, rad and m, rad/s and m/s.
    header : ndarray, shape (TAU0,)
        The actuator block's header (:func:`snakepath.fast.held.held_torque_rhs`).
    SH, L, S, I
        As :func:`~snakepath.gym.kernels.step_envs`'s.
    """
    c = L[3 * GK.CONST]
    BD, cfg, P = GK._sh(SH, L, GK.BD_P), GK._sh(SH, L, GK.CFG), GK._sh(SH, L, GK.PATH)
    nq = x0.shape[0]
    n = nq - 2
    y, p2 = GK._v(S, b, L, GK.Y), GK._v(S, b, L, GK.P2)
    xh, vh = GK._v(S, b, L, GK.XH), GK._v(S, b, L, GK.VH)
    y[:] = 0.0
    GK._v(S, b, L, GK.F)[:] = 0.0
    GK._v(S, b, L, GK.STATS)[:] = 0.0
    GK._v(S, b, L, GK.DP)[:] = 0.0
    p2[:] = 0.0
    p2[: header.shape[0]] = header
    for i in range(nq):
        y[i] = x0[i]
        y[nq + i] = xdot0[i]
    I[GK.I_TICK, b] = 0
    I[GK.I_CODE, b] = GK.RUNNING
    I[GK.I_TRUNC, b] = 0
    S[b, L[3 * GK.ETA]] = 0.0
    S[b, L[3 * GK.PROGRESS]] = 0.0
    S[b, L[3 * GK.TIME]] = 0.0
    if cfg[CFG_PERFECT] != 0.0:
        xh[:] = x0
        vh[:] = xdot0
    else:
        ring, ss = GK._m(S, b, L, GK.RING), GK._m(S, b, L, GK.SS)
        ring[:] = 0.0
        q, p = ss[1, : n - 1], ss[2, :2]
        noise_q, noise_h, noise_p = GK._m(S, b, L, GK.NQ), GK._v(S, b, L, GK.NH), GK._m(S, b, L, GK.NP)
        theta, _, p_time = sense(
            0, 0.0, SH[c + GK.C_PERIOD], x0, cfg, ring, noise_q, noise_h, noise_p, 0, q, p
        )
        xe, ve, te = GK._v(S, b, L, GK.XE), GK._v(S, b, L, GK.VE), GK._v(S, b, L, GK.TE)
        xe[: n - 1] = q
        xe[n - 1] = theta
        xe[n:] = p
        ve[:] = 0.0
        te[JOINTS], te[HEAD], te[POSITION] = 0.0, 0.0, p_time
        predict_estimate(xe, ve, te, 0.0, xh)
        vh[:] = ve
    proj = path_project(P, x0[n], x0[n + 1], 0.0, False)
    s_true, e = proj[0], proj[1]
    S[b, L[3 * GK.S_TRUE]] = s_true
    S[b, L[3 * GK.S_OBS]] = GK.observe(xh, vh, 0.0, P, 0.0, False, BD, GK._v(S, b, L, GK.OBS))
    o = L[3 * GK.REC_X]
    for i in range(2 * nq):  # row k of the records is written at tick k (:func:`_finish`)
        S[b, o + i] = y[i]
    o = L[3 * GK.REC_TAU]
    for i in range(n - 1):
        S[b, o + i] = np.nan
    S[b, L[3 * GK.REC_E]] = e
    S[b, L[3 * GK.REC_S]] = s_true
    S[b, L[3 * GK.CROSS]] = e


@kernel
def act_envs(mode, active, actions, SH, L, S, I):
    """The first half of :func:`~snakepath.gym.kernels.step_envs` for a plant stepped outside:
    the torques to hold (each active environment's into its field ``TAU``, N m).

    Parameters
    ----------
    mode, active, actions, SH, L, S, I
        As :func:`~snakepath.gym.kernels.step_envs`'s.
    """
    for b in range(active.shape[0]):
        if active[b]:
            GK._act(b, mode, actions, SH, L, S, I, GK._v(S, b, L, GK.TAU))


@kernel
def finish_envs(active, codes, SH, L, S, I):
    """The second half of :func:`~snakepath.gym.kernels.step_envs` once the caller wrote each
    plant's new ``[x, xdot]`` into the first ``2 (N+2)`` entries of ``Y``: sensors, estimate,
    observation, reward, termination, records.

    Parameters
    ----------
    active : ndarray of bool, shape (B,)
        The environments stepped.
    codes : ndarray of int, shape (B,)
        0, or a nonzero status when the plant failed (the episode then ends as diverged).
    SH, L, S, I
        As :func:`~snakepath.gym.kernels.step_envs`'s.
    """
    for b in range(active.shape[0]):
        if active[b]:
            GK._finish(b, codes[b], GK._v(S, b, L, GK.TAU), SH, L, S, I)


class Batch:
    """The states of ``size`` environments of one :class:`Task` (first axis: the environment).

    The arrays of :mod:`snakepath.gym.kernels` (``SH``, ``L``, ``S``, ``I``) and, under each
    field's name (``Y``, ``OBS``, ``TICK``, ...), a NumPy view of it with the environment as
    first axis.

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
        self.SH, self.L, self.S = _layout(t, B)
        self.I = np.zeros((GK.N_INT, B), dtype=np.int64)
        L = self.L
        for k in range(GK.N_ENV_FIELDS):
            o, rows, cols = (int(v) for v in L[3 * k : 3 * k + 3])
            if k in GK.SCALARS:
                view = self.S[:, o]
            elif k in MATRICES:
                view = self.S[:, o : o + rows * cols].reshape(B, rows, cols)
            else:
                view = self.S[:, o : o + rows * cols]
            setattr(self, GK.FIELDS[k], view)
        self.TICK, self.CODE, self.TRUNC = self.I[GK.I_TICK], self.I[GK.I_CODE], self.I[GK.I_TRUNC]
        self.noise_rng = [None] * B
        self.all = np.ones(B, dtype=np.bool_)
        self.noise_seed = np.zeros(B, dtype=np.int64)
        self.parallel = bool(parallel)
        self._step = GK.step_envs_parallel if self.parallel else GK.step_envs
        #: MuJoCo contact plants, one per environment (None: the compiled plant)
        self.external = [t.make_plant() for _ in range(B)] if t.plant_type == "mujoco-contact" else None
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

        t = self.task
        x0 = np.ascontiguousarray(x0, dtype=np.float64)
        xdot0 = np.ascontiguousarray(xdot0, dtype=np.float64)
        self.noise_seed[b] = noise_seed
        if self.external is not None:
            self.external[b].set_state(x0, xdot0)
        if not t.sensors.perfect:
            rng = np.random.default_rng(noise_seed)
            self.noise_rng[b] = rng
            self.NQ[b], self.NH[b], self.NP[b] = noise_block(rng, t.block, t.n)
        start_env(b, x0, xdot0, t.p2_header, self.SH, self.L, self.S, self.I)

    # -- step -------------------------------------------------------------------------------------
    def step(self, actions, active=None) -> int:
        """Step the ``active`` environments (default all) under ``actions`` (shape (B, A)).

        Parameters
        ----------
        actions : ndarray, shape (B, A)
            Normalised actions.
        active : ndarray of bool, shape (B,), optional
            The environments to step.

        Returns
        -------
        int
            How many of them ended their episode (terminated or truncated).
        """

        t = self.task
        active = self.all if active is None else active
        if not t.sensors.perfect:  # the next tick's noise block, drawn in the sampled loop's order
            due = active & ((self.TICK + 1) % t.block == 0)
            for b in np.flatnonzero(due):
                self.NQ[b], self.NH[b], self.NP[b] = noise_block(self.noise_rng[b], t.block, t.n)
        if self.external is None:
            return self._step(t.mode, active, actions, self.SH, self.L, self.S, self.I)
        # MuJoCo's contact plant: its own engine between the two compiled halves of the tick
        act_envs(t.mode, active, actions, self.SH, self.L, self.S, self.I)
        nq = t.nq
        for b in np.flatnonzero(active):
            plant = self.external[b]
            plant.step(self.TAU[b], t.steps_per_tick)
            x, xdot = plant.state()
            self.Y[b, :nq], self.Y[b, nq : 2 * nq] = x, xdot
            self.codes[b] = 0 if np.isfinite(x).all() and np.isfinite(xdot).all() else 1
        finish_envs(active, self.codes, self.SH, self.L, self.S, self.I)
        ended = (self.CODE != GK.RUNNING) | (self.TRUNC != 0)
        return int((ended & active).sum())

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
