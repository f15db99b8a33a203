"""Scenarios: robot, gait, controller, path, initial state and solver settings in one
validated object, loadable from TOML (the shipped ``paper`` scenario,
:mod:`snakepath.scenarios`, is Section V of the paper).

Every field is checked when the scenario is built; a bad file raises :class:`ScenarioError`
naming the field, e.g. ``robot.n_links: must be >= 2 (got 1)``. Physical parameters must lie
in documented plausible ranges (a robot from millimetres to metres and from grams to tonnes;
the table is in docs/envelope.md), and the samples of the run must fit
``simulation.max_memory_gb`` (:func:`snakepath.sim.budget.check_budget`).
"""

from __future__ import annotations

import math
import reprlib
import tomllib
from pathlib import Path as FilePath
from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, model_validator

from .control import (
    ClassicLOSController,
    Controller,
    HeadSwingVHC,
    JointPDGains,
    LOSGuidance,
    OpenLoopGait,
    ReferenceFilter,
    RobustVHC,
    Serpenoid,
    VHCController,
    VHCGains,
)
from .control.integral_los import IntegralLOSGuidance
from .control.speed import SpeedRegulator
from .environment import EnvironmentSpec, water_problem
from .model import CoulombFriction, FrictionModel, NoFriction, SnakeRobot, ViscousFriction
from .paths import Circle, CubicSplinePath, Path, Polyline, StraightLine
from .sim import Envelope, SolverOptions
from .sim.budget import DEFAULT_MAX_MEMORY_GB, BudgetError, check_budget


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message names the field and what is wrong."""


Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


def Plausible(low: float, high: float, unit: str = "", *, open_low: bool = False):
    """A float field limited to its plausible range ``[low, high]`` (``(low, high]`` with
    ``open_low``); outside it the scenario is refused, naming the field and the range.

    Parameters
    ----------
    low, high : float
        The range's ends, in the field's unit.
    unit : str
        The unit shown in the error message.
    open_low : bool
        Exclude ``low`` itself.

    Returns
    -------
    typing.Annotated
        ``Annotated[float, AfterValidator(...)]``, a pydantic field type.
    """
    shown = f"{'(' if open_low else '['}{low:g}, {high:g}]" + (f" {unit}" if unit else "")

    def check(v: float) -> float:
        if not ((low < v) if open_low else (low <= v)) or not v <= high:
            raise ValueError(f"outside the plausible range {shown} (docs/envelope.md)")
        return v

    return Annotated[float, AfterValidator(check)]


#: plausible ranges of the physical parameters (docs/envelope.md has the table and the reasons)
LINK_MASS_KG = (1e-4, 1e4)  # 0.1 g to 10 t per link
HALF_LENGTH_M = (1e-4, 10.0)  # links of 0.2 mm to 20 m
INERTIA_RATIO = (1e-4, 10.0)  # J / (m l^2): a thin rod has 1/3, mass at both ends 1
FRICTION_RATE_PER_S = 1e3  # viscous c / m: a velocity decaying within 1 ms is not a snake on the ground
COORDINATE_M = 1e9  # |positions| (map coordinates allowed)
Coordinate = Plausible(-COORDINATE_M, COORDINATE_M, "m")
Point = Annotated[list[Coordinate], Field(min_length=2, max_length=2)]
Pair = Annotated[list[float], Field(min_length=2, max_length=2)]
Gain = Plausible(0.0, 1e3, open_low=True)  # 1/s^2 or 1/s: faster than 1e3 only makes the ODE stiff


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class ViscousSpec(_Section):
    ct: Plausible(0.0, 1e6, "N s/m")
    cn: Plausible(0.0, 1e6, "N s/m")


class CoulombSpec(_Section):
    mu_t: Plausible(0.0, 10.0)
    mu_n: Plausible(0.0, 10.0)
    smoothing: Plausible(0.0, 10.0, "m/s") = 0.0
    g: Plausible(0.1, 100.0, "m/s^2") = 9.81


class FrictionSpec(_Section):
    """Friction laws present in ``[robot.friction]``; a law left out is absent. Without a
    ``[robot.friction]`` section at all, the robot has the paper's viscous friction."""

    viscous: ViscousSpec | None = None
    coulomb: CoulombSpec | None = None

    def build(self) -> FrictionModel:
        """The friction law: the laws present summed, :class:`NoFriction` when none is.

        Returns
        -------
        FrictionModel
        """
        parts: list[FrictionModel] = []
        if self.viscous is not None:
            parts.append(ViscousFriction(self.viscous.ct, self.viscous.cn))
        if self.coulomb is not None:
            c = self.coulomb
            parts.append(CoulombFriction(c.mu_t, c.mu_n, c.smoothing, c.g))
        if not parts:
            return NoFriction()
        total = parts[0]
        for p in parts[1:]:
            total = total + p
        return total

    def viscous_rate(self, mass: float) -> float:
        """The fastest viscous velocity decay ``max(c_t, c_n) / m``, 1/s (0 without viscous friction).

        Parameters
        ----------
        mass : float
            Mass of one link, kg.

        Returns
        -------
        float
            1/s.
        """
        return 0.0 if self.viscous is None else max(self.viscous.ct, self.viscous.cn) / mass


def _body_problems(where: str, mass: float, half_length: float, inertia: float, friction) -> list[str]:
    """Cross-field plausibility of one link: ``J / (m l^2)`` and the viscous decay rate."""
    out = []
    ratio = inertia / (mass * half_length**2)
    low, high = INERTIA_RATIO
    if not low <= ratio <= high:
        out.append(
            f"{where}.inertia: J / (m l^2) = {ratio:.3g} is outside the plausible range [{low:g}, {high:g}] "
            "(a thin rod has 1/3; docs/envelope.md)"
        )
    if friction is not None and friction.viscous_rate(mass) > FRICTION_RATE_PER_S:
        out.append(
            f"{where}.friction.viscous: max(ct, cn) / mass = {friction.viscous_rate(mass):.4g} 1/s is past "
            f"the plausible {FRICTION_RATE_PER_S:g} 1/s (docs/envelope.md)"
        )
    return out


class RobotSpec(_Section):
    n_links: Annotated[int, Field(ge=2, le=1000)] = 4
    mass: Plausible(*LINK_MASS_KG, "kg") = 0.5
    half_length: Plausible(*HALF_LENGTH_M, "m") = 0.15
    inertia: Plausible(1e-16, 1e7, "kg m^2", open_low=True) = 0.0016
    friction: FrictionSpec = FrictionSpec(viscous=ViscousSpec(ct=1.0, cn=10.0))

    def build(self) -> SnakeRobot:
        """The plant of this section.

        Returns
        -------
        SnakeRobot
        """
        return SnakeRobot(self.n_links, self.mass, self.half_length, self.inertia, self.friction.build())


class ModelOverrideSpec(_Section):
    """The controller's own model: any field left out is copied from the plant."""

    mass: Plausible(*LINK_MASS_KG, "kg") | None = None
    half_length: Plausible(*HALF_LENGTH_M, "m") | None = None
    inertia: Plausible(1e-16, 1e7, "kg m^2", open_low=True) | None = None
    friction: FrictionSpec | None = None


class GaitSpec(_Section):
    amplitude: Plausible(-math.pi / 2, math.pi / 2, "rad") = math.pi / 6
    frequency: Plausible(-100.0, 100.0, "rad/s") = 80 * math.pi / 180
    phase_shift: Plausible(-2 * math.pi, 2 * math.pi, "rad") = math.pi / 2

    def build(self) -> Serpenoid:
        """The gait of eq. (43).

        Returns
        -------
        Serpenoid
        """
        return Serpenoid(self.amplitude, self.frequency, self.phase_shift)


CONTROLLER_TYPES = ("vhc", "vhc-headswing", "vhc-robust", "classic-los", "open-loop")


class ControllerSpec(_Section):
    """``type`` picks the controller: ``"vhc"`` (the paper's, default), ``"vhc-headswing"``
    (head constraint plus the free gait's head swing), ``"vhc-robust"`` (the head-swing VHC with
    a disturbance observer: ground friction need not be known), ``"classic-los"`` (LOS on the mean link
    angle, gain ``heading_gain``) or ``"open-loop"`` (the gait, no steering). The baselines use
    ``kp``, ``kd`` for their joints and ``look_ahead`` for their LOS angle."""

    type: Literal["vhc", "vhc-headswing", "vhc-robust", "classic-los", "open-loop"] = "vhc"
    kp: Gain = 5.0
    kd: Gain = 4.0
    kp_head: Gain = 5.0
    kd_head: Gain = 5.0
    look_ahead: Plausible(1e-4, 1e4, "m") = 3.0
    head_reference: Literal["filtered", "exact"] = "filtered"
    filter_natural_frequency: Plausible(0.0, 100.0, "rad/s", open_low=True) = 0.8
    filter_damping: Plausible(0.0, 10.0, open_low=True) = 0.8
    model: ModelOverrideSpec | None = None
    heading_gain: Plausible(-100.0, 100.0) = 0.2  # classic-los: phi_0 = heading_gain (theta_bar - theta_ref)
    swing_harmonics: Annotated[int, Field(ge=1, le=20)] = 1  # vhc-headswing: harmonics of H(eta)
    swing_align_with_travel: bool = False  # vhc-headswing: constant term of H (docs/comparison.md)
    # vhc-headswing: head-reference filter; "triple-pole" ignores filter_natural_frequency/damping
    swing_reference: Literal["triple-pole", "paper"] = "triple-pole"
    # vhc-headswing: H scaled for the fastest own gait, or the free gait's H (docs/comparison.md)
    swing_design: Literal["free-gait", "max-speed"] = "free-gait"
    # vhc-headswing, free-gait design: multiplies the gait's own H
    swing_scale: Plausible(0.0, 10.0, open_low=True) = 1.0
    # vhc-robust (the head-swing VHC plus a disturbance observer, docs/robust.md): its bandwidth, 1/s
    disturbance_bandwidth: Plausible(1e-3, 1e4, "1/s") = 20.0
    # vhc-robust without [speed]: it holds the gait's own speed with the gait frequency between these
    # multiples of gait.frequency, 0 < low <= 1 <= high; [1, 1] keeps the frequency constant
    frequency_range: Pair = [0.2, 6.0]
    # bound on the commanded joint angles S_i + phi_0 (docs/robot-loop.md); default: 0.9 x the
    # smaller of simulation.joint_limit and actuators.joint_limit
    shape_limit: Plausible(0.0, math.pi, "rad", open_low=True) | None = None


#: the commanded joint angles are kept inside this fraction of the joint limit by default
SHAPE_MARGIN = 0.9

PATH_FIELDS = {  # fields each path type accepts (besides ``type``); docs/paths-and-speed.md
    "line": ("origin", "angle"),
    "circle": ("center", "radius", "clockwise", "start_angle", "sweep"),
    "waypoints": ("points", "corner_radius", "closed", "search_window"),
    "spline": ("points", "closed", "search_window"),
}


class PathSpec(_Section):
    """``type = "line"`` (``origin``, ``angle``), ``"circle"`` (``center``, ``radius``,
    ``clockwise``, ``start_angle``, ``sweep`` for an arc), ``"waypoints"`` (``points``,
    ``corner_radius``, ``closed``) or ``"spline"`` (``points``, ``closed``)."""

    type: Literal["line", "circle", "waypoints", "spline"] = "line"
    origin: Point = [0.0, 0.0]
    angle: Plausible(-1e3, 1e3, "rad") = 0.0
    center: Point | None = None
    radius: Plausible(1e-4, 1e6, "m") | None = None
    clockwise: bool | None = None
    start_angle: Plausible(-1e3, 1e3, "rad") | None = None
    sweep: Plausible(0.0, 1e3, "rad", open_low=True) | None = None
    points: list[Point] | None = None
    corner_radius: Plausible(1e-4, 1e6, "m") | None = None
    closed: bool | None = None
    search_window: Plausible(0.0, 1e6, "m", open_low=True) | None = None

    def problems(self) -> list[str]:
        """What is wrong with the type-specific fields, each message naming ``path.<field>``.

        Returns
        -------
        list of str
            One line per problem; empty when the fields fit ``type``.
        """
        out = []
        allowed = PATH_FIELDS[self.type]
        for name in ("center", "radius", "clockwise", "start_angle", "sweep", "points", "corner_radius"):
            if getattr(self, name) is not None and name not in allowed:
                out.append(f"path.{name}: not used by path.type = {self.type!r} (uses {', '.join(allowed)})")
        for name in ("closed", "search_window"):
            if getattr(self, name) is not None and name not in allowed:
                out.append(f"path.{name}: not used by path.type = {self.type!r}")
        if self.type == "circle" and self.radius is None:
            out.append("path.radius: required for path.type = 'circle'")
        if self.type in ("waypoints", "spline"):
            need = 3 if self.closed else 2
            if self.points is None or len(self.points) < need:
                got = "none" if self.points is None else len(self.points)
                out.append(f"path.points: needs >= {need} points for path.type = {self.type!r} (got {got})")
        return out

    def build(self) -> Path:
        """The path of this section (fields left out take their documented defaults).

        Returns
        -------
        Path
            :class:`StraightLine`, :class:`Circle`, :class:`Polyline` or :class:`CubicSplinePath`.
        """
        if self.type == "circle":
            return Circle(
                tuple(self.center or (0.0, 0.0)),
                self.radius,
                clockwise=bool(self.clockwise),
                start_angle=self.start_angle or 0.0,
                sweep=self.sweep,
            )
        if self.type == "waypoints":
            return Polyline(
                self.points,
                corner_radius=self.corner_radius or 1.0,
                closed=bool(self.closed),
                search_window=self.search_window or 1.0,
            )
        if self.type == "spline":
            return CubicSplinePath(
                self.points, closed=bool(self.closed), search_window=self.search_window or 1.0
            )
        return StraightLine(tuple(self.origin), self.angle)


class GuidanceSpec(_Section):
    """``type = "los"`` (the paper's eq. 44) or ``"integral_los"`` (removes the steady offset on
    curved paths; ``integral_gain`` sigma, 1/s, and curvature feed-forward ``curvature_lead``, m)."""

    type: Literal["los", "integral_los"] = "los"
    integral_gain: Plausible(0.0, 100.0, "1/s") = 0.3
    curvature_lead: Plausible(0.0, 1e4, "m") = 0.0  # m: Phi_N += curvature_lead * kappa(s*) (integral_los)


class SpeedSpec(_Section):
    """Commanded mean speed along the path (``[speed]``; without it the gait frequency is the
    paper's constant). ``v_ref`` (m/s) or ``steps = [[t, v_ref], ...]``; the other fields are
    the PI loop on the gait frequency (:class:`~snakepath.control.speed.SpeedRegulator`)."""

    v_ref: Plausible(0.0, 1e3, "m/s", open_low=True) | None = None
    steps: list[Pair] | None = None
    kp: Plausible(0.0, 1e4) = SpeedRegulator.kp
    ki: Plausible(0.0, 1e4) = SpeedRegulator.ki
    omega_min: Plausible(0.0, 100.0, "rad/s", open_low=True) = SpeedRegulator.omega_min
    omega_max: Plausible(0.0, 100.0, "rad/s", open_low=True) = SpeedRegulator.omega_max
    speed_per_omega: Plausible(0.0, 1e3, "m/rad", open_low=True) = SpeedRegulator.speed_per_omega
    filter_time: Plausible(0.0, 1e6, "s", open_low=True) = SpeedRegulator.filter_time
    omega_time: Plausible(0.0, 1e6, "s", open_low=True) = SpeedRegulator.omega_time

    def problems(self) -> list[str]:
        """What is wrong across the fields (``v_ref`` or ``steps``, the frequency bounds).

        Returns
        -------
        list of str
            The first problem, naming ``speed.<field>``; empty when there is none.
        """
        if (self.v_ref is None) == (self.steps is None):
            return ["speed.v_ref: give exactly one of speed.v_ref and speed.steps"]
        if self.steps is not None:
            if not self.steps:
                return ["speed.steps: needs at least one [t, v_ref] pair"]
            times = [t for t, _ in self.steps]
            if times[0] != 0:
                return [f"speed.steps: the first step must be at t = 0 (got {times[0]})"]
            if any(b <= a for a, b in zip(times, times[1:], strict=False)):
                return [f"speed.steps: times must increase (got {times})"]
            if any(not 0 < v <= 1e3 for _, v in self.steps):
                got = [v for _, v in self.steps]
                return [f"speed.steps: every v_ref must be in (0, 1000] m/s (got {got})"]
        if not self.omega_min < self.omega_max:
            return [f"speed.omega_min: must be < speed.omega_max ({self.omega_min} >= {self.omega_max})"]
        return []

    def build(self) -> SpeedRegulator:
        """The speed loop of this section.

        Returns
        -------
        SpeedRegulator
        """
        v_ref = self.v_ref if self.v_ref is not None else tuple(tuple(p) for p in self.steps)
        return SpeedRegulator(
            v_ref=v_ref,
            kp=self.kp,
            ki=self.ki,
            omega_min=self.omega_min,
            omega_max=self.omega_max,
            speed_per_omega=self.speed_per_omega,
            filter_time=self.filter_time,
            omega_time=self.omega_time,
        )


class InitialSpec(_Section):
    """Initial state. ``q``/``dq`` default to zeros; the controller starts with
    ``phi_0 = dphi_0 = eta = 0`` and its filter at rest at the initial LOS angle."""

    q: list[Plausible(-math.pi, math.pi, "rad")] | None = None
    theta_N: Plausible(-1e3, 1e3, "rad") = 0.0
    p: Point = [0.0, 1.0]
    dq: list[Plausible(-1e3, 1e3, "rad/s")] | None = None
    dtheta_N: Plausible(-1e3, 1e3, "rad/s") = 0.0
    dp: Annotated[list[Plausible(-1e3, 1e3, "m/s")], Field(min_length=2, max_length=2)] = [0.0, 0.0]


class SimulationSpec(_Section):
    """Solver, sampling, engine, the physical envelope and the memory limit of a run.

    ``joint_limit``, ``max_angular_rate``, ``max_speed``, ``max_torque`` and
    ``max_kinetic_energy`` are the thresholds of :class:`snakepath.sim.Envelope` (left out:
    its defaults, scaled to the robot); ``max_memory_gb`` caps the samples' memory, GiB
    (docs/envelope.md).
    """

    t_final: Annotated[float, Field(gt=0, le=1e6)] = 300.0
    method: Literal["RK45", "DOP853", "Radau", "BDF", "LSODA"] = "DOP853"
    rtol: Plausible(1e-13, 0.1) = 1e-8
    atol: Plausible(1e-15, 1.0) = 1e-9
    sample_dt: Plausible(1e-6, 1e4, "s") = 0.05
    #: "auto": the compiled engine when it covers the run (vhc or vhc-headswing on a straight
    #: line or a closed circle, LOS or integral LOS, no speed loop, built-in friction, DOP853),
    #: else the readable reference; "fast" insists (an error
    #: when it does not cover the run); "reference" forces the NumPy model with SciPy.
    engine: Literal["auto", "fast", "reference"] = "auto"
    joint_limit: Plausible(0.0, math.pi, "rad", open_low=True) = math.pi
    max_angular_rate: Plausible(0.0, 1e6, "rad/s", open_low=True) = Envelope.max_angular_rate
    max_speed: Positive | None = None
    max_torque: Positive | None = None
    max_kinetic_energy: Positive | None = None
    max_memory_gb: Plausible(0.0, 1024.0, "GiB", open_low=True) = DEFAULT_MAX_MEMORY_GB

    def envelope(self) -> Envelope:
        """The run's :class:`snakepath.sim.Envelope`.

        Returns
        -------
        Envelope
        """
        return Envelope(
            joint_limit=self.joint_limit,
            max_angular_rate=self.max_angular_rate,
            max_speed=self.max_speed,
            max_torque=self.max_torque,
            max_kinetic_energy=self.max_kinetic_energy,
        )

    def solver_options(self) -> SolverOptions:
        """The :class:`snakepath.sim.SolverOptions` of this section (envelope and memory limit included).

        Returns
        -------
        SolverOptions
        """
        return SolverOptions(
            method=self.method,
            rtol=self.rtol,
            atol=self.atol,
            sample_dt=self.sample_dt,
            envelope=self.envelope(),
            max_memory_gb=self.max_memory_gb,
        )


class ControlSpec(_Section):
    """``[control]``: the loop as it runs on a robot. ``rate_hz`` absent: the continuous loop
    (the default). Set: the controller ticks at ``rate_hz`` on the measurements of
    ``[sensors]`` with torques held between ticks through ``[actuators]`` (docs/robot-loop.md)."""

    rate_hz: Plausible(0.1, 1e5, "Hz") | None = None


class SensorsSpec(_Section):
    """``[sensors]`` of the sampled loop (docs/robot-loop.md); angles in degrees here."""

    perfect: bool = False
    encoder_counts: Annotated[int, Field(ge=4, le=2**32)] | None = None
    encoder_noise_deg: Plausible(0.0, 90.0) = 0.0
    encoder_bias_deg: Plausible(-90.0, 90.0) = 0.0
    imu_noise_deg: Plausible(0.0, 90.0) = 0.0
    imu_bias_deg: Plausible(-90.0, 90.0) = 0.0
    position_noise_m: Plausible(0.0, 100.0, "m") = 0.0
    position_rate_hz: Plausible(0.01, 1e5, "Hz") | None = None
    position_latency_s: Plausible(0.0, 100.0, "s") = 0.0
    seed: Annotated[int, Field(ge=0)] = 0
    joints_bandwidth: Plausible(1e-3, 1e5, "rad/s") = 30.0
    head_bandwidth: Plausible(1e-3, 1e5, "rad/s") = 30.0
    position_bandwidth: Plausible(1e-3, 1e5, "rad/s") = 5.0

    def build(self):
        """The sensor model of this section, angles converted from degrees to radians.

        Returns
        -------
        SensorModel
            :class:`~snakepath.sim.sampled.SensorModel` with the bandwidths in its
            :class:`~snakepath.control.sampled.AlphaBeta` estimator.
        """
        from .control.sampled import AlphaBeta
        from .sim.sampled import SensorModel

        d = math.pi / 180
        return SensorModel(
            perfect=self.perfect, encoder_counts=self.encoder_counts,
            encoder_noise=self.encoder_noise_deg * d, encoder_bias=self.encoder_bias_deg * d,
            imu_noise=self.imu_noise_deg * d, imu_bias=self.imu_bias_deg * d,
            position_noise=self.position_noise_m, position_rate_hz=self.position_rate_hz,
            position_latency=self.position_latency_s, seed=self.seed,
            estimator=AlphaBeta(self.joints_bandwidth, self.head_bandwidth, self.position_bandwidth),
        )  # fmt: skip


class ActuatorsSpec(_Section):
    """``[actuators]`` of the sampled loop: saturation, lag, joint limits (docs/robot-loop.md)."""

    torque_limit: Plausible(0.0, 1e6, "N m", open_low=True) | None = None
    lag_time: Plausible(0.0, 100.0, "s") = 0.0
    joint_limit: Plausible(0.0, math.pi, "rad", open_low=True) | None = None
    limit_stiffness: Plausible(0.0, 1e6) = 50.0
    limit_damping: Plausible(0.0, 1e6) = 1.0

    def build(self):
        """The actuators of this section (a limit left out: none).

        Returns
        -------
        Actuators
            :class:`~snakepath.sim.sampled.Actuators`; ``torque_limit`` and ``joint_limit``
            are ``inf`` when left out.
        """
        from .sim.sampled import Actuators

        return Actuators(
            torque_limit=self.torque_limit if self.torque_limit is not None else math.inf,
            lag_time=self.lag_time,
            joint_limit=self.joint_limit if self.joint_limit is not None else math.inf,
            limit_stiffness=self.limit_stiffness, limit_damping=self.limit_damping,
        )  # fmt: skip


class PlantSpec(_Section):
    """``[plant]``: what the controller drives. ``type = "snakepath"`` (default): the model of
    eq. (11). ``"mujoco-contact"``: the robot's links as capsules on a plane in MuJoCo, the
    Coulomb part of its friction from MuJoCo's contact solver (``mu_t``, ``mu_n``: the robot's
    Coulomb coefficients, else 0.05 and 0.5, unless given here), its other friction applied
    as a force; ``timestep`` is MuJoCo's step, s (docs/robot-loop.md)."""

    type: Literal["snakepath", "mujoco-contact", "mujoco-fluid"] = "snakepath"  # fluid: docs/underwater.md
    mu_t: Plausible(0.0, 10.0, open_low=True) | None = None
    mu_n: Plausible(0.0, 10.0, open_low=True) | None = None
    timestep: Plausible(1e-5, 0.01, "s") = 1e-3


class TerrainSpec(_Section):
    """``[terrain]``: the ground changes during the run. ``friction_steps = [[t, scale], ...]``:
    from time ``t`` (s) on, every friction coefficient of the PLANT (``[robot.friction]``) is
    ``scale`` times its value; the controller's own model is unchanged (docs/robust.md)."""

    friction_steps: list[Annotated[list[float], Field(min_length=2, max_length=2)]] = []

    @model_validator(mode="after")
    def _increasing(self):
        for t, scale in self.friction_steps:
            if not (math.isfinite(t) and t > 0 and math.isfinite(scale) and 0 < scale <= 1e6):
                raise ValueError(
                    f"terrain.friction_steps: each step is [t > 0, 0 < scale <= 1e6] (got {[t, scale]})"
                )
        times = [t for t, _ in self.friction_steps]
        if any(b <= a for a, b in zip(times, times[1:], strict=False)):
            raise ValueError(f"terrain.friction_steps: times must increase (got {times})")
        return self


class Scenario(_Section):
    """A complete, validated run description. ``Scenario.paper()`` is Section V."""

    name: str = "paper"
    description: str = ""
    robot: RobotSpec = RobotSpec()
    gait: GaitSpec = GaitSpec()
    controller: ControllerSpec = ControllerSpec()
    path: PathSpec = PathSpec()
    guidance: GuidanceSpec = GuidanceSpec()
    speed: SpeedSpec | None = None
    initial: InitialSpec = InitialSpec()
    simulation: SimulationSpec = SimulationSpec()
    control: ControlSpec = ControlSpec()
    sensors: SensorsSpec | None = None
    actuators: ActuatorsSpec = ActuatorsSpec()
    terrain: TerrainSpec = TerrainSpec()
    plant: PlantSpec = PlantSpec()
    environment: EnvironmentSpec | None = None  # None: the ground (docs/underwater.md)

    @model_validator(mode="after")
    def _cross_checks(self):
        n = self.robot.n_links
        problem = self._plant_problem() or water_problem(self)
        if problem:
            raise ValueError(problem)
        for name in ("q", "dq"):
            v = getattr(self.initial, name)
            if v is not None and len(v) != n - 1:
                raise ValueError(
                    f"initial.{name}: needs {n - 1} entries for robot.n_links = {n} (got {len(v)})"
                )
        sim = self.simulation
        if sim.sample_dt > sim.t_final:
            raise ValueError(
                f"simulation.sample_dt: must not exceed simulation.t_final ({sim.sample_dt} > {sim.t_final})"
            )
        for k, q in enumerate(self.initial.q or []):
            if not abs(q) < sim.joint_limit:
                raise ValueError(
                    f"initial.q: entry {k + 1} = {q} is outside (-simulation.joint_limit, "
                    f"simulation.joint_limit) = (-{sim.joint_limit:.6g}, {sim.joint_limit:.6g}) rad"
                )
        r = self.robot
        problems = _body_problems("robot", r.mass, r.half_length, r.inertia, r.friction)
        override = self.controller.model
        if override is not None:
            problems += _body_problems(
                "controller.model",
                override.mass if override.mass is not None else r.mass,
                override.half_length if override.half_length is not None else r.half_length,
                override.inertia if override.inertia is not None else r.inertia,
                override.friction if override.friction is not None else r.friction,
            )
        if problems:
            raise ValueError(problems[0])
        try:
            check_budget(sim.t_final, sim.sample_dt, n, max_memory_gb=sim.max_memory_gb, prefix="simulation.")
        except BudgetError as exc:
            raise ValueError(str(exc)) from None
        c = self.controller
        if c.swing_scale != 1.0 and c.swing_design != "free-gait":
            raise ValueError(
                f"controller.swing_scale: applies to swing_design = 'free-gait' only (got {c.swing_design!r})"
            )
        low, high = c.frequency_range
        if not 0 < low <= 1 <= high:
            raise ValueError(
                f"controller.frequency_range: needs 0 < low <= 1 <= high (got [{low:g}, {high:g}]); "
                "[1, 1] keeps the gait frequency constant"
            )
        problems = self.path.problems() + (self.speed.problems() if self.speed is not None else [])
        if problems:
            raise ValueError(problems[0])
        alpha = abs(self.gait.amplitude)
        if not self.shape_limit() > alpha:
            where = (
                "controller.shape_limit"
                if c.shape_limit is not None
                else f"the joint limit (x {SHAPE_MARGIN} = controller.shape_limit by default)"
            )
            raise ValueError(
                f"{where}: {self.shape_limit():.6g} rad leaves no room for the gait amplitude |alpha| = "
                f"{alpha:.6g} rad; raise the limit or lower gait.amplitude"
            )
        return self

    @model_validator(mode="after")
    def _buildable(self):
        """Checks the objects themselves make when built (path geometry, head swing)."""
        problem = buildable_problem(self)
        if problem:
            raise ValueError(problem)
        return self

    def _plant_problem(self) -> str | None:
        p = self.plant
        if p.type == "snakepath":
            for name in ("mu_t", "mu_n"):
                if getattr(p, name) is not None:
                    return f"plant.{name}: used by plant.type = 'mujoco-contact' only"
            return None
        if self.terrain.friction_steps:
            return "terrain.friction_steps: not modelled on plant.type = 'mujoco-contact'"
        a = self.actuators
        if a.lag_time > 0:
            return "actuators.lag_time: not modelled on plant.type = 'mujoco-contact' (torque_limit is)"
        for name in ("limit_stiffness", "limit_damping"):
            if getattr(a, name) != ActuatorsSpec.model_fields[name].default:
                return (
                    f"actuators.{name}: snakepath's plant only; plant.type = 'mujoco-contact' stops a joint "
                    "at actuators.joint_limit with MuJoCo's own limit constraint"
                )
        if self.control.rate_hz is not None:
            steps = 1.0 / (self.control.rate_hz * p.timestep)
            if abs(steps - round(steps)) > 1e-6 * steps or round(steps) < 1:
                return (
                    f"control.rate_hz: a tick of 1/{self.control.rate_hz:g} s must be a whole number of "
                    f"plant.timestep = {p.timestep:g} s"
                )
        return None

    # -- construction -------------------------------------------------------------------
    @classmethod
    def paper(cls) -> Scenario:
        """Section V of the paper with the canonical initial state (1 m off the x-axis).

        Returns
        -------
        Scenario
        """
        return cls(description="Section V of Rezapour et al.; start 1 m off the x-axis, heading along it")

    @classmethod
    def from_dict(cls, data: dict, source: str = "scenario") -> Scenario:
        """Validate a scenario table (as :meth:`to_dict` or a TOML file gives it).

        Parameters
        ----------
        data : dict
            Sections by name; a section left out takes its defaults.
        source : str
            Where ``data`` came from, the start of every error message.

        Returns
        -------
        Scenario

        Raises
        ------
        ScenarioError
            One line naming ``source`` and the first wrong field.
        """
        if not isinstance(data, dict):
            raise ScenarioError(f"{source}: a scenario is a table of sections (got {type(data).__name__})")
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise ScenarioError(_describe(exc, source)) from None
        except RecursionError:
            raise ScenarioError(f"{source}: values nested too deeply to be a scenario") from None

    @classmethod
    def from_toml(cls, path) -> Scenario:
        """Load and validate a scenario file; every problem is a one-line :class:`ScenarioError`
        naming the file (and the field): see :func:`read_scenario_file`.

        Parameters
        ----------
        path : str or os.PathLike
            A UTF-8 TOML file.

        Returns
        -------
        Scenario
        """
        return cls.from_dict(read_scenario_file(path), source=str(path))

    def to_dict(self) -> dict:
        """Every field as plain JSON types (``from_dict(to_dict())`` is the same scenario).

        Returns
        -------
        dict
        """
        return self.model_dump(mode="json")

    def to_toml(self) -> str:
        """The scenario as a TOML document (fields that are None left out).

        Returns
        -------
        str
        """
        import tomli_w

        return tomli_w.dumps(self.model_dump(mode="json", exclude_none=True))

    # -- building the objects -----------------------------------------------------------
    def build_plant(self) -> SnakeRobot:
        """The simulated robot, ``[robot]``.

        Returns
        -------
        SnakeRobot
            An :class:`~snakepath.model.water.UnderwaterSnake` with ``[environment] type = "water"``.
        """
        if self.environment is not None:
            return self.environment.build_plant(self.robot.build())
        return self.robot.build()

    def build_terrain(self) -> list[tuple[float, SnakeRobot]]:
        """``[(t, plant), ...]``: the plant from each ``[terrain]`` friction step on.

        Returns
        -------
        list of (float, SnakeRobot)
        """
        steps = []
        for t, scale in self.terrain.friction_steps:
            f = self.robot.friction
            viscous = coulomb = None
            if f.viscous is not None:
                viscous = ViscousSpec(ct=f.viscous.ct * scale, cn=f.viscous.cn * scale)
            if f.coulomb is not None:
                mu = {"mu_t": f.coulomb.mu_t * scale, "mu_n": f.coulomb.mu_n * scale}
                coulomb = f.coulomb.model_copy(update=mu)
            scaled = FrictionSpec(viscous=viscous, coulomb=coulomb)
            steps.append((float(t), self.robot.model_copy(update={"friction": scaled}).build()))
        return steps

    def build_controller_model(self, plant: SnakeRobot) -> SnakeRobot:
        """The controller's own model: ``plant`` with the fields of ``[controller.model]`` replaced.

        Parameters
        ----------
        plant : SnakeRobot
            The simulated robot.

        Returns
        -------
        SnakeRobot
            ``plant`` itself without a ``[controller.model]`` section.
        """
        override = self.controller.model
        if override is None:
            return plant
        changes = {
            k: v
            for k, v in (
                ("mass", override.mass),
                ("half_length", override.half_length),
                ("inertia", override.inertia),
            )
            if v is not None
        }
        if override.friction is not None:
            changes["friction"] = override.friction.build()
        return plant.replace(**changes)

    def build_controller(self, plant: SnakeRobot | None = None) -> Controller:
        """The controller named by ``controller.type`` (the paper's VHC by default).

        Parameters
        ----------
        plant : SnakeRobot, optional
            The simulated robot (default: :meth:`build_plant`); the controller's model is
            :meth:`build_controller_model` of it.

        Returns
        -------
        Controller
        """
        plant = plant or self.build_plant()
        c = self.controller
        model = self.build_controller_model(plant)
        guidance = self.build_guidance()
        speed = self.speed.build() if self.speed is not None else None
        shape = dict(shape_limit=self.shape_limit())
        if c.type in ("classic-los", "open-loop"):  # the same guidance and speed loop as the VHC
            joints = JointPDGains(c.kp, c.kd)
            common = dict(model=model, gait=self.gait.build(), gains=joints, guidance=guidance, speed=speed,
                          **shape)  # fmt: skip
            if c.type == "open-loop":
                return OpenLoopGait(**common)
            return ClassicLOSController(**common, heading_gain=c.heading_gain)
        common = dict(
            model=model,
            gait=self.gait.build(),
            gains=VHCGains(c.kp, c.kd, c.kp_head, c.kd_head),
            guidance=guidance,
            reference_filter=ReferenceFilter(c.filter_natural_frequency, c.filter_damping),
            head_reference=c.head_reference,
            speed=speed,
            **shape,
        )
        if c.type in ("vhc-headswing", "vhc-robust"):
            robust = (
                {
                    "disturbance_bandwidth": c.disturbance_bandwidth,
                    "frequency_range": tuple(c.frequency_range),
                }
                if c.type == "vhc-robust"
                else {}
            )
            return (RobustVHC if robust else HeadSwingVHC)(
                **robust,
                **common,
                swing_harmonics=c.swing_harmonics,
                align_with_travel=c.swing_align_with_travel,
                reference_design=c.swing_reference,
                swing_design=c.swing_design,
                swing_scale=c.swing_scale,
            )
        return VHCController(**common)

    def shape_limit(self) -> float:
        """Bound on the controller's commanded joint angles: ``controller.shape_limit``, or 0.9 x
        the smaller of ``simulation.joint_limit`` and ``actuators.joint_limit``.

        Returns
        -------
        float
            rad.
        """
        if self.controller.shape_limit is not None:
            return self.controller.shape_limit
        limit = self.simulation.joint_limit
        if self.actuators.joint_limit is not None:
            limit = min(limit, self.actuators.joint_limit)
        return SHAPE_MARGIN * limit

    def build_guidance(self) -> LOSGuidance:
        """LOS (44) or integral LOS on the scenario's path, look-ahead ``controller.look_ahead``.

        Returns
        -------
        LOSGuidance
            :class:`LOSGuidance` or :class:`IntegralLOSGuidance`.
        """
        path = self.path.build()
        if self.guidance.type == "integral_los":
            g = self.guidance
            return IntegralLOSGuidance(self.controller.look_ahead, path, g.integral_gain, g.curvature_lead)
        return LOSGuidance(self.controller.look_ahead, path)

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The plant's initial state from ``[initial]`` (joint angles and rates zero unless given).

        Returns
        -------
        x0 : ndarray, shape (N+2,)
            ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot0 : ndarray, shape (N+2,)
            Its time derivative, rad/s and m/s.
        """
        n = self.robot.n_links
        i = self.initial
        x0 = np.concatenate([i.q if i.q is not None else np.zeros(n - 1), [i.theta_N], i.p])
        xdot0 = np.concatenate([i.dq if i.dq is not None else np.zeros(n - 1), [i.dtheta_N], i.dp])
        return x0, xdot0


# -- loader-level checks (decoding, nesting, empty files, what only building can tell) -------


def read_scenario_file(path) -> dict:
    """The TOML table of a scenario file, or a one-line :class:`ScenarioError` naming the file:
    unreadable, not UTF-8 (a binary, Latin-1 or UTF-16 file), not TOML, nested too deeply
    for the parser, or empty (no settings at all, e.g. only comments or ``/dev/null``:
    an error, not a silent run of the defaults; omit the file to run the paper's scenario).

    Parameters
    ----------
    path : str or os.PathLike
        The scenario file.

    Returns
    -------
    dict
        The parsed, non-empty TOML table.
    """
    path = FilePath(path)
    try:
        raw = path.read_bytes()
    except IsADirectoryError:
        raise ScenarioError(f"{path}: is a folder, not a scenario file") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read scenario file ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"{path}: not a UTF-8 text file (byte 0x{raw[exc.start]:02x} at offset {exc.start}); "
            "save the scenario as UTF-8 TOML"
        ) from None
    text = text.removeprefix("\ufeff")  # a byte-order mark some editors write
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML ({exc})") from None
    except RecursionError:
        raise ScenarioError(f"{path}: values nested too deeply; not a scenario file") from None
    if not data:
        raise ScenarioError(
            f"{path}: the scenario file sets nothing (empty or only comments); "
            "add sections such as [robot], or omit the file to run the paper's scenario"
        )
    return data


def buildable_problem(scenario: Scenario) -> str | None:
    """What building the scenario's path (and head swing) would reject, naming the field;
    None when it builds. Runs at validation so that a bad file fails when it is loaded.

    Parameters
    ----------
    scenario : Scenario
        A scenario whose fields passed their own checks.

    Returns
    -------
    str or None
        One line naming the field and what to change.
    """
    p = scenario.path
    if p.problems():  # reported by the field checks first
        return None
    try:
        path = p.build()
    except (ValueError, TypeError) as exc:
        message = str(exc)
        field = next(
            (f for f in PATH_FIELDS[p.type] if message.startswith(f) or f" {f} " in f" {message} "),
            "points" if p.type in ("waypoints", "spline") else PATH_FIELDS[p.type][0],
        )
        return f"path.{field}: {message} (path.type = {p.type!r}); fix the path geometry"
    start = path.project(np.asarray(scenario.initial.p, dtype=float))
    scale = 1.0 - start.curvature * start.cross_track  # ds/dt = (t . p') / (1 - kappa e)
    if not (all(math.isfinite(v) for v in start) and abs(scale) > 1e-9):
        return (
            f"initial.p: the start {scenario.initial.p} lies at the path's centre of curvature "
            f"(1 - kappa e = {scale:.3g}), where the closest path point is undefined; "
            f"move initial.p or change {', '.join(f'path.{f}' for f in PATH_FIELDS[p.type][:3])}"
        )
    g = scenario.gait
    kind = scenario.controller.type
    if kind in ("vhc-headswing", "vhc-robust"):
        if g.frequency == 0:
            return f"gait.frequency: must be non-zero for controller.type = '{kind}' (the head swing is fitted to the moving gait)"  # noqa: E501
        if g.amplitude == 0:
            return f"gait.amplitude: must be non-zero for controller.type = '{kind}' (a gait that does not move has no head swing)"  # noqa: E501
        low, high = scenario.controller.frequency_range
        if kind == "vhc-robust" and scenario.speed is None and low < high and g.frequency < 0:
            return (
                f"gait.frequency: must be > 0 for the speed hold of controller.type = '{kind}' (got {g.frequency:g}); "  # noqa: E501
                "set controller.frequency_range = [1, 1] to keep the frequency constant"
            )
    return None


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxstring, _REPR.maxother = 3, 6, 60, 60


def _shown(value) -> str:
    """A short, one-line ``repr`` of an offending value (deep or long inputs abbreviated)."""
    if isinstance(value, float | int | bool) or value is None:
        return repr(value)
    return " ".join(_REPR.repr(value).split())


def _describe(exc: ValidationError, source: str) -> str:
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"])
        msg = err["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, ") :]
        if msg.split(":")[0].count(".") and not loc:  # model-level check already names its field
            lines.append(msg)
            continue
        got = err.get("input")
        shown = "" if isinstance(got, dict) else f" (got {_shown(got)})"
        lines.append(f"{loc}: {msg}{shown}" if loc else f"{msg}{shown}")
    head = lines[0]
    more = f" (+{len(lines) - 1} more)" if len(lines) > 1 else ""
    return f"{source}: {head}{more}"
