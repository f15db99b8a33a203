"""``[controller]``: one spec class per controller type, a pydantic union discriminated on
``type``. :data:`CONTROLLER_SPECS` is the one list of the types; the schema, the CLI,
robustness and tuning read it. A field the chosen type does not have is refused, naming the
type (docs/controller.md lists each type's fields)."""

from __future__ import annotations

import math
from typing import Annotated, ClassVar, Literal, Union

from pydantic import Discriminator, Field, Tag, model_validator

from .. import control as _control
from .fields import Gain, Pair, Plausible, Section
from .robot import ModelOverrideSpec

__all__ = [
    "CONTROLLER_FIELDS",
    "CONTROLLER_SPECS",
    "CONTROLLER_TYPES",
    "ClassicLOSSpec",
    "ControllerBase",
    "ControllerSpec",
    "HeadSwingSpec",
    "OpenLoopSpec",
    "RobustVHCSpec",
    "VHCSpec",
    "retype_controller",
]


class ControllerBase(Section):
    """The fields every controller has: the joint gains, the LOS look-ahead, its own model of
    the robot and the bound on its commanded joint angles."""

    #: the class's name in :mod:`snakepath.control`, looked up when a controller is built (a
    #: scenario is validated without importing the compiled kernels)
    _controller: ClassVar[str]
    type: str
    kp: Gain = 5.0
    kd: Gain = 4.0
    look_ahead: Plausible(1e-4, 1e4, "m") = 3.0
    model: ModelOverrideSpec | None = None
    # bound on the commanded joint angles S_i + phi_0 (docs/robot-loop.md); default: 0.9 x the
    # smaller of simulation.joint_limit and actuators.joint_limit
    shape_limit: Plausible(0.0, math.pi, "rad", open_low=True) | None = None

    def build(self, **common) -> _control.Controller:
        """The controller of this spec.

        Parameters
        ----------
        **common
            ``model``, ``gait``, ``guidance``, ``speed`` and ``shape_limit``, as every
            controller takes them (built by :meth:`snakepath.scenario.Scenario.build_controller`).

        Returns
        -------
        Controller
        """
        return getattr(_control, self._controller)(**self._arguments(common))

    def _arguments(self, common: dict) -> dict:
        """The constructor's keyword arguments: ``common`` and this type's own."""
        return dict(gains=_control.JointPDGains(self.kp, self.kd), **common)


class OpenLoopSpec(ControllerBase):
    """``"open-loop"``: the gait, no steering; ``kp``, ``kd`` drive its joints."""

    _controller = "OpenLoopGait"
    type: Literal["open-loop"] = "open-loop"


class ClassicLOSSpec(ControllerBase):
    """``"classic-los"``: LOS on the mean link angle, ``phi_0 = heading_gain (theta_bar - theta_ref)``."""

    _controller = "ClassicLOSController"
    type: Literal["classic-los"] = "classic-los"
    heading_gain: Plausible(-100.0, 100.0) = 0.2

    def _arguments(self, common: dict) -> dict:
        return {**super()._arguments(common), "heading_gain": self.heading_gain}


class VHCSpec(ControllerBase):
    """``"vhc"`` (the default): the paper's virtual-holonomic-constraint controller, eqs. (24)-(42)."""

    _controller = "VHCController"
    type: Literal["vhc"] = "vhc"
    kp_head: Gain = 5.0
    kd_head: Gain = 5.0
    head_reference: Literal["filtered", "exact"] = "filtered"
    filter_natural_frequency: Plausible(0.0, 100.0, "rad/s", open_low=True) = 0.8
    filter_damping: Plausible(0.0, 10.0, open_low=True) = 0.8

    def _arguments(self, common: dict) -> dict:
        return dict(
            gains=_control.VHCGains(self.kp, self.kd, self.kp_head, self.kd_head),
            reference_filter=_control.ReferenceFilter(self.filter_natural_frequency, self.filter_damping),
            head_reference=self.head_reference,
            **common,
        )


class HeadSwingSpec(VHCSpec):
    """``"vhc-headswing"``: the head constraint plus the free gait's head swing H (docs/comparison.md)."""

    _controller = "HeadSwingVHC"
    type: Literal["vhc-headswing"] = "vhc-headswing"
    swing_harmonics: Annotated[int, Field(ge=1, le=20)] = 1  # harmonics of H(eta)
    swing_align_with_travel: bool = False  # constant term of H (docs/comparison.md)
    # head-reference filter; "triple-pole" ignores filter_natural_frequency/damping
    swing_reference: Literal["triple-pole", "paper"] = "triple-pole"
    # H scaled for the fastest own gait, or the free gait's H (docs/comparison.md)
    swing_design: Literal["free-gait", "max-speed"] = "free-gait"
    swing_scale: Plausible(0.0, 10.0, open_low=True) = 1.0  # free-gait design: multiplies the gait's own H

    @model_validator(mode="after")
    def _scale_of_free_gait(self):
        if self.swing_scale != 1.0 and self.swing_design != "free-gait":
            raise ValueError(
                "controller.swing_scale: applies to swing_design = 'free-gait' only "
                f"(got {self.swing_design!r})"
            )
        return self

    def _arguments(self, common: dict) -> dict:
        return dict(
            super()._arguments(common),
            swing_harmonics=self.swing_harmonics,
            align_with_travel=self.swing_align_with_travel,
            reference_design=self.swing_reference,
            swing_design=self.swing_design,
            swing_scale=self.swing_scale,
        )


class RobustVHCSpec(HeadSwingSpec):
    """``"vhc-robust"``: the head-swing VHC plus a disturbance observer, so that the ground's
    friction need not be known (docs/robust.md)."""

    _controller = "RobustVHC"
    type: Literal["vhc-robust"] = "vhc-robust"
    disturbance_bandwidth: Plausible(1e-3, 1e4, "1/s") = 20.0  # of the observer, 1/s
    # without [speed]: it holds the gait's own speed with the gait frequency between these
    # multiples of gait.frequency, 0 < low <= 1 <= high; [1, 1] keeps the frequency constant
    frequency_range: Pair = [0.2, 6.0]

    @model_validator(mode="after")
    def _range_around_one(self):
        low, high = self.frequency_range
        if not 0 < low <= 1 <= high:
            raise ValueError(
                f"controller.frequency_range: needs 0 < low <= 1 <= high (got [{low:g}, {high:g}]); "
                "[1, 1] keeps the gait frequency constant"
            )
        return self

    def _arguments(self, common: dict) -> dict:
        robust = {
            "disturbance_bandwidth": self.disturbance_bandwidth,
            "frequency_range": tuple(self.frequency_range),
        }
        return {**robust, **super()._arguments(common)}


#: every controller type and its spec: the one list of the types
CONTROLLER_SPECS: dict[str, type[ControllerBase]] = {
    spec.model_fields["type"].default: spec
    for spec in (VHCSpec, HeadSwingSpec, RobustVHCSpec, ClassicLOSSpec, OpenLoopSpec)
}
CONTROLLER_TYPES = tuple(CONTROLLER_SPECS)
#: the fields of each controller type, ``type`` first
CONTROLLER_FIELDS = {name: tuple(spec.model_fields) for name, spec in CONTROLLER_SPECS.items()}
#: every field of any type: older versions saved one flat table with all of them
_ALL_FIELDS = frozenset(f for fields in CONTROLLER_FIELDS.values() for f in fields)


def _type_of(value) -> str | None:
    """The discriminator: ``type`` of a table ("vhc" when left out) or of a built spec."""
    kind = value.get("type", "vhc") if isinstance(value, dict) else getattr(value, "type", None)
    return kind if isinstance(kind, str) else None


#: ``[controller]``: one of the specs, chosen by ``type``
ControllerSpec = Annotated[
    Union[tuple(Annotated[spec, Tag(name)] for name, spec in CONTROLLER_SPECS.items())],  # noqa: UP007
    Discriminator(_type_of),
]


def retype_controller(table: dict | None, kind) -> dict:
    """A ``[controller]`` table switched to controller type ``kind``: the fields ``kind`` has
    are kept, the others dropped (``--set controller.type=...``, robustness, tuning).

    Parameters
    ----------
    table : dict or None
        The table as ``Scenario.to_dict()["controller"]`` gives it.
    kind : object
        The new ``type``; an unknown one is set as is, for validation to name.

    Returns
    -------
    dict
    """
    table = dict(table or {})
    fields = CONTROLLER_FIELDS.get(kind) if isinstance(kind, str) else None
    if fields is not None:
        table = {k: v for k, v in table.items() if k in fields}
    return {**table, "type": kind}


def saved_table(table):
    """A table saved by an older snakepath (one flat table of every type's fields) reduced to
    the fields of its type, so that old results still load.

    Parameters
    ----------
    table : object
        The ``[controller]`` value being validated.

    Returns
    -------
    object
        ``table`` itself unless it holds every field of every type.
    """
    if isinstance(table, dict) and _ALL_FIELDS <= set(table):
        return retype_controller(table, table["type"])
    return table
