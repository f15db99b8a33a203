"""The reference controllers as policies acting through the environment's action space.

Each policy runs one of snakepath's controllers (``vhc-headswing``, ``vhc-robust``,
``classic-los``, or any ``controller.type``) as the sampled loop runs it: at every step it
reads the robot's estimate (:meth:`SnakePathEnv.estimate <snakepath.gym.SnakePathEnv.estimate>`:
what the sensors and the estimator tell, the true state with perfect sensors) and evaluates
the compiled tick of :func:`snakepath.fast.sampled.tick` (the law at the tick's midpoint, the
controller states advanced by the midpoint rule, the torques saturated). Through the torque
action it returns those torques over the torque limit, so an episode is the run
``snakepath run`` makes of the same scenario with that controller (``tests/test_gym.py``);
through the gait action it returns the controller's offset ``phi_0`` and gait frequency
``omega`` of that tick, the environment's joint law doing the tracking.

    env = gymnasium.make("snakepath/PathFollowing-v0")
    policy = ReferencePolicy(env, "vhc-headswing")
    obs, info = env.reset(seed=0)
    action, _ = policy.predict(obs)

The observation argument is accepted for the ``predict(obs)`` convention of stable-baselines3;
a model-based controller needs the full estimate, which the policy reads from the environment.
"""

from __future__ import annotations

import math

import numpy as np

from . import kernels as GK
from .task import EnvConfigError

__all__ = ["REFERENCE_CONTROLLERS", "ReferencePolicy", "episode_return"]

#: the controllers of the reference policies (any ``controller.type`` of a scenario works)
REFERENCE_CONTROLLERS = ("vhc-headswing", "vhc-robust", "classic-los")


class ReferencePolicy:
    """A snakepath controller as a policy of ``env`` (module docstring).

    Parameters
    ----------
    env : gymnasium.Env
        A :class:`~snakepath.gym.SnakePathEnv`, possibly wrapped.
    controller : str, optional
        A ``controller.type`` (default: the scenario's own controller); the rest of the
        scenario's ``[controller]`` section (gains, look-ahead, ...) applies.
    """

    def __init__(self, env, controller: str | None = None):
        from .. import fast
        from ..fast.loop import D_MAX_STATE, N_D
        from ..scenario import CONTROLLER_TYPES, ScenarioError

        self.env = env.unwrapped
        task = self.env.task
        self.task = task
        sc = task.scenario
        if controller is not None:
            if controller not in CONTROLLER_TYPES:
                raise EnvConfigError(
                    f"ReferencePolicy: controller must be one of {CONTROLLER_TYPES} (got {controller!r})"
                )
            try:
                sc = sc.with_controller(controller)
            except ScenarioError as exc:
                raise EnvConfigError(f"ReferencePolicy: {exc}") from None
        self.name = sc.controller.type
        self.controller = sc.build_controller(task.plant)
        if fast.why_not(task.plant, self.controller) is not None:
            raise EnvConfigError(f"ReferencePolicy: {fast.why_not(task.plant, self.controller)}")
        n, nq = task.n, task.nq
        self.pc = fast.pack_robot(self.controller.model)
        self.C = np.array(self.controller.packed)
        self.P = np.ascontiguousarray(self.controller.guidance.path.pack(), dtype=np.float64)
        self.W = fast.make_work(n)
        self.D = np.zeros(N_D)
        self.D[D_MAX_STATE] = np.inf
        n_z = len(self.controller.state_names)
        self.s = np.empty(2 * nq + n_z)
        self.out = np.empty_like(self.s)
        self.tau = np.empty(n - 1)
        self.z = None
        self._episode = None

    def reset(self) -> None:
        """Start the controller on the environment's current estimate (called by :meth:`predict`
        at the first step of every episode)."""
        _, x, xdot = self.env.estimate()
        self.z = np.asarray(self.controller.initial_state(x, xdot), dtype=float)
        self._episode = self.env.episode

    def torques(self) -> np.ndarray:
        """The controller's saturated torques for the current tick (advances its states).

        Returns
        -------
        ndarray, shape (N-1,)
            N m.
        """
        from ..control import kernels as K
        from ..control.base import ControllerError
        from ..control.law import STATUS_MESSAGES
        from ..fast.sampled import tick

        if self._episode != self.env.episode or self.z is None:
            self.reset()
        t, x, xdot = self.env.estimate()
        st = tick(t, self.task.period, x, xdot, self.z, self.pc, self.C, self.P, self.W, self.D,
                  self.task.lim, self.s, self.out, self.tau)  # fmt: skip
        if st != 0:
            value = self.D[K.D_BETA_SUM] if st == K.BETA_VANISHED else self.D[K.D_DENOM]
            message = STATUS_MESSAGES[st].format(value) if st in STATUS_MESSAGES else f"status {st}"
            raise ControllerError(f"{self.name}: {message} at the tick t = {t:.6g} s")
        return self.tau.copy()

    def predict(self, observation=None, state=None, episode_start=None, deterministic=True):
        """The action for the current tick (the stable-baselines3 signature).

        Parameters
        ----------
        observation : ndarray, optional
            The environment's observation (not needed: module docstring).
        state, episode_start, deterministic
            Accepted for the convention; unused.

        Returns
        -------
        action : ndarray, shape (n_act,)
            In ``[-1, 1]``.
        state : None
        """
        from ..control.kernels import D_OMEGA, D_PHI0

        tau = self.torques()
        task = self.task
        if task.mode == GK.TORQUE:
            return tau / task.lim, None
        phi0 = self.D[D_PHI0]
        omega = self.D[D_OMEGA]
        a0 = np.clip(phi0 / task.gait_offset_limit, -1.0, 1.0)
        a1 = np.clip(
            math.log(max(omega, 1e-12) / task.G[GK.G_OMEGA0]) / math.log(task.frequency_ratio), -1.0, 1.0
        )
        return np.array([a0, a1]), None

    def __call__(self, observation=None):
        return self.predict(observation)[0]


def episode_return(env, policy, seed=None, options=None) -> tuple[float, dict]:
    """Run one episode of ``policy`` on ``env`` and return its return and last info.

    Parameters
    ----------
    env : gymnasium.Env
        The environment.
    policy : callable
        ``policy(observation) -> action``.
    seed : int, optional
        Passed to ``reset``.
    options : dict, optional
        Passed to ``reset``.

    Returns
    -------
    total : float
        Sum of the rewards.
    info : dict
        The last step's info (``metrics`` included).
    """
    obs, info = env.reset(seed=seed, options=options)
    total = 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        if terminated or truncated:
            return total, info
