"""Scenarios: robot, gait, controller, path, initial state and solver settings in one
validated object, loadable from TOML (``scenarios/paper.toml`` is Section V of the paper).

Every field is checked when the scenario is built; a bad file raises :class:`ScenarioError`
naming the field, e.g. ``robot.n_links: must be >= 2 (got 1)``.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path as FilePath
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .control import (
    ClassicLOSController,
    Controller,
    HeadSwingVHC,
    JointPDGains,
    LOSGuidance,
    OpenLoopGait,
    ReferenceFilter,
    Serpenoid,
    VHCController,
    VHCGains,
)
from .model import CoulombFriction, FrictionModel, NoFriction, SnakeRobot, ViscousFriction
from .paths import Path, StraightLine


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message names the field and what is wrong."""


Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]
Point = Annotated[list[float], Field(min_length=2, max_length=2)]


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class ViscousSpec(_Section):
    ct: NonNegative
    cn: NonNegative


class CoulombSpec(_Section):
    mu_t: NonNegative
    mu_n: NonNegative
    smoothing: NonNegative = 0.0
    g: Positive = 9.81


class FrictionSpec(_Section):
    """Friction laws present in ``[robot.friction]``; a law left out is absent. Without a
    ``[robot.friction]`` section at all, the robot has the paper's viscous friction."""

    viscous: ViscousSpec | None = None
    coulomb: CoulombSpec | None = None

    def build(self) -> FrictionModel:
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


class RobotSpec(_Section):
    n_links: Annotated[int, Field(ge=2, le=1000)] = 4
    mass: Positive = 0.5
    half_length: Positive = 0.15
    inertia: Positive = 0.0016
    friction: FrictionSpec = FrictionSpec(viscous=ViscousSpec(ct=1.0, cn=10.0))

    def build(self) -> SnakeRobot:
        return SnakeRobot(self.n_links, self.mass, self.half_length, self.inertia, self.friction.build())


class ModelOverrideSpec(_Section):
    """The controller's own model: any field left out is copied from the plant."""

    mass: Positive | None = None
    half_length: Positive | None = None
    inertia: Positive | None = None
    friction: FrictionSpec | None = None


class GaitSpec(_Section):
    amplitude: float = math.pi / 6
    frequency: float = 80 * math.pi / 180
    phase_shift: float = math.pi / 2

    def build(self) -> Serpenoid:
        return Serpenoid(self.amplitude, self.frequency, self.phase_shift)


CONTROLLER_TYPES = ("vhc", "vhc-headswing", "classic-los", "open-loop")


class ControllerSpec(_Section):
    """``type`` picks the controller: ``"vhc"`` (the paper's, default), ``"vhc-headswing"``
    (head constraint plus the free gait's head swing), ``"classic-los"`` (LOS on the mean link
    angle, gain ``heading_gain``) or ``"open-loop"`` (the gait, no steering). The baselines use
    ``kp``, ``kd`` for their joints and ``look_ahead`` for their LOS angle."""

    type: Literal["vhc", "vhc-headswing", "classic-los", "open-loop"] = "vhc"
    kp: Positive = 5.0
    kd: Positive = 4.0
    kp_head: Positive = 5.0
    kd_head: Positive = 5.0
    look_ahead: Positive = 3.0
    head_reference: Literal["filtered", "exact"] = "filtered"
    filter_natural_frequency: Positive = 0.8
    filter_damping: Positive = 0.8
    model: ModelOverrideSpec | None = None
    heading_gain: float = 0.2  # classic-los: phi_0 = heading_gain (theta_bar - theta_ref)
    swing_harmonics: Annotated[int, Field(ge=1, le=20)] = 1  # vhc-headswing: harmonics of H(eta)
    swing_align_with_travel: bool = False  # vhc-headswing: constant term of H (docs/comparison.md)


class PathSpec(_Section):
    type: Literal["line"] = "line"
    origin: Point = [0.0, 0.0]
    angle: float = 0.0

    def build(self) -> Path:
        return StraightLine(tuple(self.origin), self.angle)


class InitialSpec(_Section):
    """Initial state. ``q``/``dq`` default to zeros; the controller starts with
    ``phi_0 = dphi_0 = eta = 0`` and its filter at rest at the initial LOS angle."""

    q: list[float] | None = None
    theta_N: float = 0.0
    p: Point = [0.0, 1.0]
    dq: list[float] | None = None
    dtheta_N: float = 0.0
    dp: Point = [0.0, 0.0]


class SimulationSpec(_Section):
    t_final: Annotated[float, Field(gt=0, le=1e6)] = 300.0
    method: Literal["RK45", "DOP853", "Radau", "BDF", "LSODA"] = "DOP853"
    rtol: Annotated[float, Field(gt=0, lt=1)] = 1e-8
    atol: Positive = 1e-9
    sample_dt: Positive = 0.05


class Scenario(_Section):
    """A complete, validated run description. ``Scenario.paper()`` is Section V."""

    name: str = "paper"
    description: str = ""
    robot: RobotSpec = RobotSpec()
    gait: GaitSpec = GaitSpec()
    controller: ControllerSpec = ControllerSpec()
    path: PathSpec = PathSpec()
    initial: InitialSpec = InitialSpec()
    simulation: SimulationSpec = SimulationSpec()

    @model_validator(mode="after")
    def _cross_checks(self):
        n = self.robot.n_links
        for name in ("q", "dq"):
            v = getattr(self.initial, name)
            if v is not None and len(v) != n - 1:
                raise ValueError(
                    f"initial.{name}: needs {n - 1} entries for robot.n_links = {n} (got {len(v)})"
                )
        if self.simulation.sample_dt > self.simulation.t_final:
            raise ValueError(
                f"simulation.sample_dt: must not exceed simulation.t_final "
                f"({self.simulation.sample_dt} > {self.simulation.t_final})"
            )
        return self

    # -- construction -------------------------------------------------------------------
    @classmethod
    def paper(cls) -> Scenario:
        """Section V of the paper with the canonical initial state (issue 3)."""
        return cls(description="Section V of Rezapour et al.; start 1 m off the x-axis, heading along it")

    @classmethod
    def from_dict(cls, data: dict, source: str = "scenario") -> Scenario:
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise ScenarioError(_describe(exc, source)) from None

    @classmethod
    def from_toml(cls, path) -> Scenario:
        path = FilePath(path)
        try:
            text = path.read_text()
        except OSError as exc:
            raise ScenarioError(f"{path}: cannot read scenario file ({exc.strerror})") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ScenarioError(f"{path}: not valid TOML ({exc})") from None
        return cls.from_dict(data, source=str(path))

    def to_dict(self) -> dict:
        return self.model_dump(mode="json")

    def to_toml(self) -> str:
        import tomli_w

        return tomli_w.dumps(self.model_dump(mode="json", exclude_none=True))

    # -- building the objects -----------------------------------------------------------
    def build_plant(self) -> SnakeRobot:
        return self.robot.build()

    def build_controller_model(self, plant: SnakeRobot) -> SnakeRobot:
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
        """The controller named by ``controller.type`` (the paper's VHC by default)."""
        plant = plant or self.build_plant()
        c = self.controller
        model = self.build_controller_model(plant)
        guidance = LOSGuidance(c.look_ahead, self.path.build())
        if c.type in ("classic-los", "open-loop"):
            joints = JointPDGains(c.kp, c.kd)
            if c.type == "open-loop":
                return OpenLoopGait(model=model, gait=self.gait.build(), gains=joints, guidance=guidance)
            return ClassicLOSController(
                model=model,
                gait=self.gait.build(),
                gains=joints,
                guidance=guidance,
                heading_gain=c.heading_gain,
            )
        common = dict(
            model=model,
            gait=self.gait.build(),
            gains=VHCGains(c.kp, c.kd, c.kp_head, c.kd_head),
            guidance=guidance,
            reference_filter=ReferenceFilter(c.filter_natural_frequency, c.filter_damping),
            head_reference=c.head_reference,
        )
        if c.type == "vhc-headswing":
            return HeadSwingVHC(
                **common, swing_harmonics=c.swing_harmonics, align_with_travel=c.swing_align_with_travel
            )
        return VHCController(**common)

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.robot.n_links
        i = self.initial
        x0 = np.concatenate([i.q if i.q is not None else np.zeros(n - 1), [i.theta_N], i.p])
        xdot0 = np.concatenate([i.dq if i.dq is not None else np.zeros(n - 1), [i.dtheta_N], i.dp])
        return x0, xdot0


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
        shown = "" if isinstance(got, dict) else f" (got {got!r})"
        lines.append(f"{loc}: {msg}{shown}" if loc else f"{msg}{shown}")
    head = lines[0]
    more = f" (+{len(lines) - 1} more)" if len(lines) > 1 else ""
    return f"{source}: {head}{more}"
