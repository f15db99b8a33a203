"""The path-following task: what a scenario and the environment's arguments make of it (the
per-environment states are in :mod:`snakepath.gym.batch`).

:class:`Task` is everything that is the same for every environment of a batch (plant,
controller model, path, sensors, actuators, bounds, reward weights, spaces).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import fast
from .._extras import needs_extra
from ..fast import sampled as fs
from ..fast.held import TAU0
from ..model.kernels import make_work
from ..ode.dop853 import N_STATS
from ..paths import packable
from ..sim.sensors import SensorModel, sensor_config
from . import kernels as GK

__all__ = ["EnvConfigError", "Task", "DEFAULT_SCENARIO", "DEFAULT_REWARD_WEIGHTS"]

#: the default task: a shipped scenario (``snakepath run path_following`` runs its VHC)
DEFAULT_SCENARIO = "path_following"
#: reward weights: per metre of progress along the path, per metre-second of cross-track
#: error, per second of mean squared normalised torque
DEFAULT_REWARD_WEIGHTS = {"progress": 10.0, "cross_track": 1.0, "torque": 0.1}
#: tick rate when the scenario has no ``[control] rate_hz``, Hz
DEFAULT_RATE_HZ = 20.0
#: torque limit when the scenario's actuators have none, N m (the torque action needs a scale)
DEFAULT_TORQUE_LIMIT = 0.25
ACTIONS = ("torque", "gait")
INTEGRATORS = ("dop853", "rk4")
#: what a body crossing itself does to the episode (``body_crossing``)
BODY_CROSSING = ("terminate", "allow")
#: RK4 steps per tick by default: at 20 Hz the default task's episode under vhc-headswing is
#: within about 1e-4 (m, rad) of a DOP853 at rtol 1e-11 over 150 s (docs/gym.md)
RK4_SUBSTEPS = 2
#: the largest ``h |lambda|`` the RK4 option accepts (its real stability limit is 2.785)
RK4_STABLE = 2.0


class EnvConfigError(ValueError):
    """A wrong argument of the environment: one line naming the argument and what it takes."""


@dataclass(frozen=True)
class StartDistribution:
    """Random starts around the scenario's start (uniform draws from ``reset(seed=...)``).

    Parameters
    ----------
    offset : float
        Cross-track offset of the CM from the path point nearest the scenario's start, in
        ``[-offset, offset]``, m.
    heading : float
        Mean link angle minus the path's tangent angle, in ``[-heading, heading]``, rad.
    joints : float
        Each joint angle in ``[-joints, joints]``, rad.
    """

    offset: float = 1.0
    heading: float = math.pi / 6
    joints: float | None = None


def _positive(name, value, *, allow_zero=False, allow_none=False):
    if value is None and allow_none:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise EnvConfigError(f"SnakePathEnv: {name} must be a number (got {value!r})") from None
    if isinstance(value, bool) or not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise EnvConfigError(
            f"SnakePathEnv: {name} must be finite and {'>=' if allow_zero else '>'} 0 (got {value!r})"
        )
    return v


def resolve_scenario(scenario):
    """A :class:`~snakepath.scenario.Scenario` from a shipped name, a TOML file, a table or a Scenario.

    Parameters
    ----------
    scenario : str, os.PathLike, dict or Scenario
        What the environment runs.

    Returns
    -------
    Scenario

    Raises
    ------
    EnvConfigError
        One line saying what is wrong (the scenario loader's message for a bad file).
    """
    from .. import scenarios
    from ..scenario import Scenario, ScenarioError

    try:
        if isinstance(scenario, Scenario):
            return scenario
        if isinstance(scenario, dict):
            return Scenario.from_dict(scenario)
        if isinstance(scenario, str) or hasattr(scenario, "__fspath__"):
            return scenarios.resolve(scenario)
    except ScenarioError as exc:
        raise EnvConfigError(f"SnakePathEnv: scenario: {exc}") from None
    raise EnvConfigError(
        f"SnakePathEnv: scenario must be a shipped name, a TOML file, a table or a Scenario "
        f"(got {type(scenario).__name__})"
    )


class Task:
    """Everything a batch of environments shares (see the module docstring).

    Parameters
    ----------
    scenario : str, os.PathLike, dict or Scenario
        The plant, path, gait, sensors, actuators, envelope and tolerances.
    action : {"torque", "gait"}
        The action space (docs/gym.md).
    reward_weights : dict, optional
        ``progress``, ``cross_track``, ``torque`` (missing keys: :data:`DEFAULT_REWARD_WEIGHTS`).
    episode_steps : int, optional
        Steps before truncation (default ``simulation.t_final * rate``).
    rate_hz : float, optional
        Ticks per second (default ``[control] rate_hz``, else 20 Hz).
    torque_limit : float, optional
        Torque limit when the scenario's actuators have none, N m.
    random_start : bool
        Random starts (else the scenario's start and sensor seed, every episode).
    start_offset, start_heading, start_joints : float
        The random start's ranges (:class:`StartDistribution`; ``start_joints`` default the
        gait amplitude).
    max_cross_track : float
        Cross-track error that ends an episode, m (also the observation's bound).
    curvature_ahead : int
        Number of curvature samples ahead of the projection in the observation.
    ahead_spacing : float, optional
        Their spacing, m (default one body length ``2 N l``).
    max_curvature : float
        Bound of the curvature entries, 1/m.
    gait_offset_limit : float
        ``phi_0`` at action ``+-1`` of the gait action, rad.
    frequency_ratio : float
        The gait action's frequency range ``omega_0 * ratio^[-1, 1]``, > 1.
    integrator : {"dop853", "rk4"}
        How the plant is integrated over a tick. ``"dop853"``: the sampled loop's adaptive DOP853
        at the scenario's ``rtol``/``atol``, restarted at every tick (an episode equals
        ``snakepath run`` of the scenario). ``"rk4"``: the classical Runge-Kutta method of order 4
        with ``substeps`` fixed steps per tick, cheaper (4 evaluations of the dynamics per step
        against DOP853's 12 and its error control) and checked against a tight DOP853 in
        ``tests/test_gym.py`` (docs/gym.md gives the deviations); refused with joint limits (a
        stiff one-sided spring) and where a step is unstable (:meth:`fastest_rate`).
    substeps : int, optional
        RK4 steps per tick (default :data:`RK4_SUBSTEPS`); ``"rk4"`` only.
    body_crossing : {"terminate", "allow"}
        ``"terminate"``: the episode ends when two links that share no joint cross
        (:mod:`snakepath.model.crossing`: the plant has no contact between links, so a body
        folded through itself is outside what a robot can do); ``"allow"``: it goes on.
    """

    def __init__(self, scenario=DEFAULT_SCENARIO, action="torque", *, reward_weights=None, episode_steps=None,
                 rate_hz=None, torque_limit=None, random_start=True, start_offset=1.0,
                 start_heading=math.pi / 6, start_joints=None, max_cross_track=5.0, curvature_ahead=3,
                 ahead_spacing=None, max_curvature=10.0, gait_offset_limit=math.pi / 4,
                 frequency_ratio=3.0, integrator="dop853", substeps=None,
                 body_crossing="terminate"):  # fmt: skip
        if action not in ACTIONS:
            raise EnvConfigError(f"SnakePathEnv: action must be one of {ACTIONS} (got {action!r})")
        self.scenario = sc = resolve_scenario(scenario)
        self.action = action
        self.mode = GK.TORQUE if action == "torque" else GK.GAIT
        self._plant_and_sensors(sc, rate_hz, torque_limit)
        self._path(sc)
        self._bounds(sc, max_cross_track, curvature_ahead, ahead_spacing, max_curvature, episode_steps)
        self._reward(reward_weights)
        start = (random_start, start_offset, start_heading, start_joints)
        self._gait_and_start(sc, gait_offset_limit, frequency_ratio, start)
        self._sizes(sc)
        self._integrator(integrator, substeps)
        if body_crossing not in BODY_CROSSING:
            raise EnvConfigError(
                f"SnakePathEnv: body_crossing must be one of {BODY_CROSSING} (got {body_crossing!r})"
            )
        self.body_crossing = body_crossing
        self.BD[GK.B_CROSSING] = 1.0 if body_crossing == "terminate" else 0.0
        self._start_point = self._weights = None

    def _integrator(self, integrator, substeps):
        if integrator not in INTEGRATORS:
            raise EnvConfigError(
                f"SnakePathEnv: integrator must be one of {INTEGRATORS} (got {integrator!r})"
            )
        self.integrator = integrator
        if integrator == "dop853":
            if substeps is not None:
                raise EnvConfigError(
                    "SnakePathEnv: substeps is for integrator='rk4' (DOP853 adapts its steps)"
                )
            self.substeps = 0
        else:
            substeps = RK4_SUBSTEPS if substeps is None else substeps
            if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
                raise EnvConfigError(f"SnakePathEnv: substeps must be an integer >= 1 (got {substeps!r})")
            self.substeps = int(substeps)
            step = self.period / self.substeps
            if self.plant_type != "snakepath":
                raise EnvConfigError(
                    f"SnakePathEnv: integrator='rk4' integrates snakepath's plant; plant.type = "
                    f"{self.plant_type!r} steps in its own engine"
                )
            if math.isfinite(self.actuators.joint_limit):
                raise EnvConfigError(
                    "SnakePathEnv: integrator='rk4' with actuators.joint_limit: the stiff one-sided "
                    "spring needs the adaptive integrator (integrator='dop853')"
                )
            rate = self.fastest_rate()
            if step * rate > RK4_STABLE:
                need = math.ceil(self.period * rate / RK4_STABLE)
                raise EnvConfigError(
                    f"SnakePathEnv: integrator='rk4': a step of {step:g} s is unstable for this plant "
                    f"(its fastest mode decays or turns at {rate:.3g} 1/s); use substeps >= {need}"
                )
        self.BD[GK.B_INTEGRATOR] = GK.DOP853 if integrator == "dop853" else GK.RK4
        self.BD[GK.B_SUBSTEPS] = self.substeps

    def fastest_rate(self) -> float:
        """The largest ``|lambda|`` of the plant's Jacobian ``d y' / d y`` (held torque 0) at the
        scenario's start and at the straight body at rest, 1/s: RK4 is stable for
        ``h |lambda| < 2.78`` on the real axis (the bound :data:`RK4_STABLE` keeps a margin).

        Returns
        -------
        float
        """
        from ..fast.held import held_torque_rhs

        n, nq = self.n, self.nq
        p2 = np.concatenate([self.p2_header, np.zeros(n - 1)])
        W, D, e = make_work(n), np.zeros(4), np.zeros(1)
        ny = 2 * nq + (n - 1 if self.actuators.lag_time > 0 else 0)
        straight = np.zeros(nq)
        straight[n - 1 :] = self.x0[n - 1 :]
        worst = 0.0
        for x in (self.x0, straight):
            y = np.zeros(ny)
            y[:nq] = x
            f0, f1 = np.zeros(ny), np.zeros(ny)
            held_torque_rhs(0.0, y, self.pp, p2, e, e, W, D, f0)
            J = np.empty((ny, ny))
            for j in range(ny):
                dy = 1e-7 * max(1.0, abs(y[j]))
                y[j] += dy
                held_torque_rhs(0.0, y, self.pp, p2, e, e, W, D, f1)
                y[j] -= dy
                J[:, j] = (f1 - f0) / dy
            worst = max(worst, float(np.abs(np.linalg.eigvals(J)).max()))
        return worst

    def _plant_and_sensors(self, sc, rate_hz, torque_limit):
        #: "snakepath": the compiled plant; "mujoco-contact": MuJoCo's contact friction (:meth:`make_plant`)
        self.plant_type = sc.plant.type
        if sc.terrain.friction_steps:
            raise EnvConfigError("SnakePathEnv: scenario terrain.friction_steps is not supported")
        self.plant = sc.build_plant()
        if not fast.supports(self.plant):
            raise EnvConfigError("SnakePathEnv: the plant needs built-in friction laws (compiled)")
        self.controller_model = sc.build_controller_model(self.plant)
        self.n = n = self.plant.n_links
        self.nq = n + 2
        rate = rate_hz if rate_hz is not None else (sc.control.rate_hz or DEFAULT_RATE_HZ)
        self.rate_hz = _positive("rate_hz", rate)
        self.period = 1.0 / self.rate_hz
        self.actuators = sc.actuators.build()
        limit = self.actuators.torque_limit
        if not math.isfinite(limit):
            limit = _positive(
                "torque_limit", torque_limit if torque_limit is not None else DEFAULT_TORQUE_LIMIT
            )
        elif torque_limit is not None:
            raise EnvConfigError(
                f"SnakePathEnv: torque_limit: the scenario sets actuators.torque_limit = {limit:g} N m"
            )
        self.torque_limit = limit
        self.lim = np.full(n - 1, limit)
        self.sensors = sc.sensors.build() if sc.sensors is not None else SensorModel(perfect=True)
        self.cfg = sensor_config(self.sensors, self.period)
        e = self.sensors.estimator
        self.bandwidths = np.array([e.joints, e.head, e.position], dtype=float)
        self.block = fs.noise_block_ticks(self.period)
        self.ring_depth = int(self.cfg[fs.CFG_POS_DELAY]) + 1

    def _path(self, sc):
        self.path = sc.path.build()
        if not packable(self.path):
            raise EnvConfigError("SnakePathEnv: the path must be a built-in one")
        self.P = np.ascontiguousarray(self.path.pack(), dtype=np.float64)
        self.tracked = bool(getattr(self.path, "tracked", False))
        self.closed = bool(getattr(self.path, "closed", False))
        self.path_length = float(getattr(self.path, "length", math.inf))
        self.pp = fast.pack_robot(self.plant)
        self.pc = fast.pack_robot(self.controller_model)

    def _bounds(self, sc, max_cross_track, curvature_ahead, ahead_spacing, max_curvature, episode_steps):
        sim = sc.simulation
        self.rtol, self.atol = max(sim.rtol, 1e-13), sim.atol
        self.env_limits = env_limits = sim.envelope().limits(self.plant)
        self.max_cross_track = _positive("max_cross_track", max_cross_track)
        if (
            isinstance(curvature_ahead, bool)
            or not isinstance(curvature_ahead, (int, np.integer))
            or curvature_ahead < 0
        ):
            raise EnvConfigError(
                f"SnakePathEnv: curvature_ahead must be an integer >= 0 (got {curvature_ahead!r})"
            )
        self.curvature_ahead = int(curvature_ahead)
        self.ahead_spacing = (
            _positive("ahead_spacing", ahead_spacing, allow_none=True) or self.plant.body_length
        )
        self.max_curvature = _positive("max_curvature", max_curvature)
        if episode_steps is None:
            episode_steps = int(round(sim.t_final * self.rate_hz))
        if (
            isinstance(episode_steps, bool)
            or not isinstance(episode_steps, (int, np.integer))
            or episode_steps < 1
        ):
            raise EnvConfigError(
                f"SnakePathEnv: episode_steps must be an integer >= 1 (got {episode_steps!r})"
            )
        self.episode_steps = int(episode_steps)
        self.BD = np.zeros(GK.N_BD)
        self.BD[GK.B_JOINT] = env_limits.joint
        self.BD[GK.B_RATE] = env_limits.angular_rate
        self.BD[GK.B_SPEED] = env_limits.speed
        self.BD[GK.B_CROSS] = self.max_cross_track
        self.BD[GK.B_CURVATURE] = self.max_curvature
        self.BD[GK.B_AHEAD] = self.ahead_spacing
        self.BD[GK.B_LENGTH] = self.path_length
        self.BD[GK.B_CLOSED] = 1.0 if self.closed else 0.0
        self.BD[GK.B_TRACKED] = 1.0 if self.tracked else 0.0
        self.BD[GK.B_STEPS] = self.episode_steps

    def _reward(self, reward_weights):
        weights = dict(DEFAULT_REWARD_WEIGHTS)
        if reward_weights is not None:
            if not isinstance(reward_weights, dict):
                raise EnvConfigError(f"SnakePathEnv: reward_weights must be a dict (got {reward_weights!r})")
            unknown = sorted(set(reward_weights) - set(weights))
            if unknown:
                raise EnvConfigError(
                    f"SnakePathEnv: reward_weights: unknown key {unknown[0]!r} (known: {', '.join(weights)})"
                )
            for k, v in reward_weights.items():
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise EnvConfigError(
                        f"SnakePathEnv: reward_weights[{k!r}] must be a finite number (got {v!r})"
                    )
                weights[k] = float(v)
        self.reward_weights = weights
        self.RW = np.array([weights["progress"], weights["cross_track"], weights["torque"]])

    def _gait_and_start(self, sc, gait_offset_limit, frequency_ratio, start):
        random_start, start_offset, start_heading, start_joints = start
        env_limits = self.env_limits
        gait = sc.gait
        if gait.type != "lateral_undulation":
            raise EnvConfigError(
                f"SnakePathEnv: gait.type = {gait.type!r} is not supported by the environment's gait "
                "action and reference policies (they use the lateral undulation of eq. 43); "
                "use gait.type = 'lateral_undulation'"
            )
        self.gait_offset_limit = _positive("gait_offset_limit", gait_offset_limit)
        ratio = _positive("frequency_ratio", frequency_ratio)
        if not ratio > 1:
            raise EnvConfigError(f"SnakePathEnv: frequency_ratio must be > 1 (got {frequency_ratio!r})")
        self.frequency_ratio = ratio
        gains = (sc.controller.kp, sc.controller.kd)
        self.G = np.array([gait.amplitude, gait.phase_shift, gait.frequency, *gains, self.gait_offset_limit,
                           math.log(ratio)])  # fmt: skip
        if not isinstance(random_start, bool):
            raise EnvConfigError(f"SnakePathEnv: random_start must be True or False (got {random_start!r})")
        self.random_start = random_start
        joints = (
            abs(gait.amplitude)
            if start_joints is None
            else _positive("start_joints", start_joints, allow_zero=True)
        )
        self.start = StartDistribution(
            _positive("start_offset", start_offset, allow_zero=True),
            _positive("start_heading", start_heading, allow_zero=True),
            joints,
        )
        if not joints < env_limits.joint:
            raise EnvConfigError(
                f"SnakePathEnv: start_joints must be < the joint limit {env_limits.joint:g} rad"
            )

    def _sizes(self, sc):
        n = self.n
        self.x0, self.xdot0 = sc.initial_state()
        self.n_obs = 2 * (n - 1) + GK.N_OBS_FIXED + self.curvature_ahead
        self.n_act = n - 1 if self.mode == GK.TORQUE else 2
        lag = self.actuators.lag_time > 0
        self.ny = 2 * self.nq + (n - 1 if lag else 0)
        self.p2_header = np.array([
            self.actuators.lag_time, self.actuators.joint_limit, self.actuators.limit_stiffness,
            self.actuators.limit_damping,
        ])  # fmt: skip
        self.tau0 = TAU0
        self.n_stats = N_STATS
        self.work_shape = make_work(n).shape
        self.steps_per_tick = 0
        if self.plant_type == "mujoco-contact":
            steps = self.period / sc.plant.timestep
            if abs(steps - round(steps)) > 1e-6 * steps or round(steps) < 1:
                raise EnvConfigError(
                    f"SnakePathEnv: a tick of 1/{self.rate_hz:g} s must be a whole number of "
                    f"plant.timestep = {sc.plant.timestep:g} s"
                )
            self.steps_per_tick = int(round(steps))
            self.make_plant()  # MuJoCo installed and the model builds: fail here, not at reset

    def make_plant(self):
        """A MuJoCo contact plant of the scenario (``[plant] type = "mujoco-contact"``), as
        ``snakepath run`` builds it.

        Returns
        -------
        MujocoContactPlant
        """
        try:
            import mujoco  # noqa: F401
        except ImportError:
            raise EnvConfigError(
                needs_extra("SnakePathEnv with plant.type = 'mujoco-contact'", "mujoco", "MuJoCo")
            ) from None
        from ..mujoco.contact import MujocoContactPlant

        spec = self.scenario.plant
        return MujocoContactPlant(
            self.plant, mu_t=spec.mu_t, mu_n=spec.mu_n, timestep=spec.timestep,
            joint_limit=self.scenario.actuators.joint_limit,
        )  # fmt: skip

    # -- spaces -------------------------------------------------------------------------------
    def observation_bounds(self) -> np.ndarray:
        """Upper bounds of the observation (the lower ones are their negatives).

        Returns
        -------
        ndarray, shape (n_obs,)
        """
        n, bd = self.n, self.BD
        high = np.concatenate([
            np.full(n - 1, bd[GK.B_JOINT]), np.full(n - 1, bd[GK.B_RATE]),
            [math.pi, bd[GK.B_RATE], bd[GK.B_CROSS], bd[GK.B_SPEED], bd[GK.B_SPEED], 1.0, 1.0],
            np.full(self.curvature_ahead, bd[GK.B_CURVATURE]),
        ])  # fmt: skip
        return high

    def observation_names(self) -> list[str]:
        """Names of the observation's entries, with their units.

        Returns
        -------
        list of str
        """
        n = self.n
        names = [f"q_{i + 1} (rad)" for i in range(n - 1)] + [f"dq_{i + 1} (rad/s)" for i in range(n - 1)]
        names += ["head_angle_to_tangent (rad)", "dtheta_N (rad/s)", "cross_track (m)"]
        names += [
            "velocity_along_path (m/s)",
            "velocity_across_path (m/s)",
            "cos_gait_phase",
            "sin_gait_phase",
        ]
        names += [f"curvature_{j * self.ahead_spacing:g}m_ahead (1/m)" for j in range(self.curvature_ahead)]
        return names

    # -- starts -----------------------------------------------------------------------------------
    def draw_start(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """A random start (:class:`StartDistribution`) drawn from ``rng``: the CM offset across
        the path from the path point nearest the scenario's start, the mean link angle turned
        from the tangent, the joints bent; at rest.

        Parameters
        ----------
        rng : numpy.random.Generator
            The environment's generator.

        Returns
        -------
        x0, xdot0 : ndarray, shape (N+2,)
        """
        from ..paths.kernels import path_eval

        n = self.n
        if self._start_point is None:  # the path point nearest the scenario's start, once
            proj = self.path.project(self.x0[n : n + 2])
            self._start_point = tuple(float(v) for v in path_eval(self.P, proj.s)[:3])
        cx, cy, gamma = self._start_point
        if self._weights is None:
            self._weights = np.arange(1, n, dtype=np.float64)
        offset = rng.uniform(-self.start.offset, self.start.offset)
        heading = gamma + rng.uniform(-self.start.heading, self.start.heading)
        q = rng.uniform(-self.start.joints, self.start.joints, n - 1)
        # mean link angle theta_bar = theta_N + sum_j j q_j / N (theta_i = theta_N + sum_{j >= i} q_j)
        x0 = np.empty(n + 2)
        x0[: n - 1] = q
        x0[n - 1] = heading - float(np.dot(self._weights, q)) / n
        x0[n] = cx - offset * math.sin(gamma)
        x0[n + 1] = cy + offset * math.cos(gamma)
        return x0, np.zeros(n + 2)
