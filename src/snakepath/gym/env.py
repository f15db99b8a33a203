"""``SnakePathEnv``: path following for a learning agent, one control tick per step (docs/gym.md)."""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from . import kernels as GK
from .batch import Batch
from .task import DEFAULT_SCENARIO, EnvConfigError, Task

__all__ = ["SnakePathEnv"]

#: the keyword arguments of :class:`SnakePathEnv` besides ``scenario``, ``action`` and ``render_mode``
TASK_ARGUMENTS = (
    "reward_weights", "episode_steps", "rate_hz", "torque_limit", "random_start", "start_offset",
    "start_heading", "start_joints", "max_cross_track", "curvature_ahead", "ahead_spacing", "max_curvature",
    "gait_offset_limit", "frequency_ratio", "integrator", "substeps", "body_crossing",
)  # fmt: skip


def check_arguments(cls_name: str, kwargs: dict) -> None:
    """One clear error for an argument the environment does not take.

    Parameters
    ----------
    cls_name : str
        The environment's name, for the message.
    kwargs : dict
        The extra keyword arguments.

    Raises
    ------
    EnvConfigError
        Naming the first unknown argument and listing the known ones.
    """
    unknown = sorted(set(kwargs) - set(TASK_ARGUMENTS))
    if unknown:
        known = ", ".join(("scenario", "action", "render_mode") + TASK_ARGUMENTS)
        raise EnvConfigError(f"{cls_name}: unknown argument {unknown[0]!r} (known: {known})")


class SnakePathEnv(gymnasium.Env):
    """A planar snake robot that must follow a path (docs/gym.md has every entry and weight).

    One step is one tick of the sampled loop (:mod:`snakepath.sim.sampled`): the action's torques
    are held over ``1 / rate_hz`` s while snakepath's plant is integrated by the compiled DOP853,
    with the scenario's sensors, estimator, torque limit, actuator lag and joint limits.

    Parameters
    ----------
    scenario : str, os.PathLike, dict or Scenario
        A shipped scenario's name, a TOML file, a scenario table or a
        :class:`~snakepath.scenario.Scenario` (default ``"path_following"``).
    action : {"torque", "gait"}
        ``"torque"``: the joint torques normalised by the torque limit, in ``[-1, 1]^(N-1)``.
        ``"gait"``: ``[phi_0, log-frequency]`` in ``[-1, 1]^2``: the joint offset ``phi_0 =
        a_0 gait_offset_limit`` and the frequency ``omega = omega_0 frequency_ratio^a_1`` of
        the serpenoid (43), tracked by the VHC's joint law (52).
    render_mode : {None, "rgb_array"}
        ``"rgb_array"``: :meth:`render` returns a frame like ``snakepath animate``'s.
    **task
        The task's settings (:class:`snakepath.gym.task.Task`): ``reward_weights``,
        ``episode_steps``, ``rate_hz``, ``torque_limit``, ``random_start``, ``start_offset``,
        ``start_heading``, ``start_joints``, ``max_cross_track``, ``curvature_ahead``,
        ``ahead_spacing``, ``max_curvature``, ``gait_offset_limit``, ``frequency_ratio``,
        ``integrator`` (``"dop853"``, the sampled loop's, or the cheaper fixed-step ``"rk4"``),
        ``substeps`` and ``body_crossing`` (``"terminate"``: a body folded through itself ends the
        episode).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, scenario=DEFAULT_SCENARIO, action="torque", render_mode=None, **task):
        check_arguments(type(self).__name__, task)
        if render_mode not in (None, "rgb_array"):
            raise EnvConfigError(
                f"SnakePathEnv: render_mode must be None or 'rgb_array' (got {render_mode!r})"
            )
        self.task = Task(scenario, action, **task)
        self.batch = Batch(self.task, 1)
        self.render_mode = render_mode
        self.metadata = dict(self.metadata, render_fps=int(round(self.task.rate_hz)))
        high = self.task.observation_bounds()
        self.observation_space = spaces.Box(-high, high, dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.task.n_act,), dtype=np.float64)
        self._actions = np.zeros((1, self.task.n_act))
        self._started = False
        self.episode = 0  # episodes started (a policy tells a new episode by it)

    # -- the Gymnasium API ----------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode.

        Parameters
        ----------
        seed : int, optional
            Seeds the environment's generator (random start and sensor noise).
        options : dict, optional
            ``{"random_start": False}``: the scenario's own start and sensor seed (as
            ``snakepath run`` starts), whatever the environment's ``random_start``.

        Returns
        -------
        observation : ndarray, shape (n_obs,)
        info : dict
            ``cross_track`` (m), ``progress`` (m), ``path_s`` (m), ``t`` (s).
        """
        super().reset(seed=seed)
        options = options or {}
        unknown = sorted(set(options) - {"random_start"})
        if unknown:
            raise EnvConfigError(f"SnakePathEnv.reset: unknown option {unknown[0]!r} (known: random_start)")
        t = self.task
        random_start = bool(options.get("random_start", t.random_start))
        if random_start:
            x0, xdot0 = t.draw_start(self.np_random)
            noise_seed = int(self.np_random.integers(2**63 - 1))
        else:
            x0, xdot0 = t.x0, t.xdot0
            noise_seed = t.sensors.seed
        self.batch.reset_one(0, x0, xdot0, noise_seed)
        self._started = True
        self.episode += 1
        return self.batch.OBS[0].copy(), self._info()

    def step(self, action):
        """Hold the action's torques for one tick.

        Parameters
        ----------
        action : array_like, shape (n_act,)
            In ``[-1, 1]`` (clipped).

        Returns
        -------
        observation : ndarray
        reward : float
        terminated : bool
            The robot left the physical envelope or ``max_cross_track``, the state diverged, or
            it reached the end of an open path (``info["termination"]`` says which).
        truncated : bool
            ``episode_steps`` steps done.
        info : dict
            As :meth:`reset`'s, plus ``termination`` and, at the episode's end, ``metrics``
            (those of :meth:`Result.metrics <snakepath.sim.Result.metrics>`).
        """
        if not self._started:
            raise RuntimeError("SnakePathEnv: call reset() before step()")
        b = self.batch
        if b.CODE[0] != GK.RUNNING or b.TRUNC[0]:
            raise RuntimeError("SnakePathEnv: the episode has ended; call reset()")
        self._actions[0] = action
        b.step(self._actions)
        terminated = bool(b.CODE[0] != GK.RUNNING)
        truncated = bool(b.TRUNC[0])
        info = self._info()
        if terminated or truncated:
            info["termination"] = GK.REASONS.get(int(b.CODE[0]), "truncated: episode_steps reached")
            info["metrics"] = b.metrics(0)
        return b.OBS[0].copy(), float(b.REWARD[0]), terminated, truncated, info

    def _info(self) -> dict:
        b = self.batch
        return {
            "cross_track": float(b.CROSS[0]),
            "progress": float(b.PROGRESS[0]),
            "path_s": float(b.S_TRUE[0]),
            "t": float(b.TICK[0]) * self.task.period,
        }

    def render(self):
        """The current instant as an RGB frame (``render_mode="rgb_array"``), else None.

        Returns
        -------
        ndarray of uint8, shape (H, W, 3), or None
        """
        if self.render_mode != "rgb_array":
            return None
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        from ..viz.animation import frame
        from ..viz.scene import Scene

        if not self._started:
            self.reset()
        sc = self.task.scenario
        result = self.batch.result(0)
        scene = Scene(self.task.path, sc.robot.half_length, sc.controller.look_ahead)
        fig = frame(result, float(result.t[-1]), scene=scene, speedup=1.0)
        fig.canvas.draw()
        image = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
        plt.close(fig)
        return image

    def close(self):
        """Release nothing (no window, no process); for the API."""
        super().close()

    # -- for policies and users ---------------------------------------------------------------
    def estimate(self) -> tuple[float, np.ndarray, np.ndarray]:
        """What the robot's sensors and estimator tell about its state at the current tick.

        Returns
        -------
        t : float
            Time, s.
        x : ndarray, shape (N+2,)
            Estimated ``[q, theta_N, p]`` (the true state with perfect sensors), rad and m.
        xdot : ndarray, shape (N+2,)
            Estimated velocities, rad/s and m/s.
        """
        b = self.batch
        return float(b.TICK[0]) * self.task.period, b.XH[0].copy(), b.VH[0].copy()

    def episode_result(self):
        """The episode so far as a :class:`~snakepath.sim.Result` on the tick grid.

        Returns
        -------
        Result
        """
        return self.batch.result(0)

    @property
    def period(self) -> float:
        """Tick period ``1 / rate_hz``, s."""
        return self.task.period

    @property
    def torque_limit(self) -> float:
        """The torque at action ``+-1`` (the actuators' saturation), N m."""
        return self.task.torque_limit
