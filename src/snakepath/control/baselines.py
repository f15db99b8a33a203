"""Baselines for the paper's VHC on the same plant interface.

* :class:`OpenLoopGait` — the serpenoid gait (43) with ``phi_0 = 0`` and no steering: the floor
  every path-following controller must beat.
* :class:`ClassicLOSController` — line-of-sight steering of the *mean link angle* through a
  joint offset, after Liljebäck, Haugstuen and Pettersen, "Path following control of planar
  snake robots using a cascaded approach", IEEE TCST 20 (2012): ``phi_0 = k_theta (theta_bar
  - theta_ref)`` with ``theta_bar = (1/N) sum_i theta_i`` and ``theta_ref`` the LOS angle (44).

Both track their joint references ``q_ref = S(eta) + phi_0`` by computed-torque PD through the
partial feedback linearization (24) of the controller's *own* model, ``vartheta = q_ref'' -
k_p (q - q_ref) - k_d (q' - q_ref')``, so the joint errors obey ``y'' + k_d y' + k_p y = 0``
exactly when the model is the plant, just as in (53).

Sign convention (checked by ``tests/test_comparison.py::test_positive_offset_turns_clockwise``):
with ``q_i = theta_i - theta_{i+1}`` (link N the head) a positive joint offset bends the body
so that the head points clockwise of the tail, and the gait then turns the robot *clockwise*
(``theta_bar`` decreases). To turn a robot whose mean heading is too far counter-clockwise
(``theta_bar > theta_ref``) back, ``phi_0`` must be positive: ``k_theta > 0`` steers towards
the path in ``phi_0 = k_theta (theta_bar - theta_ref)``.

Both take the same guidance objects as the VHC (LOS or integral LOS with curvature lead, the
tracked arc length on curved paths) and the same speed loop; their law is the baseline branch
of :func:`snakepath.control.kernels.control_law`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import SnakeRobot
from . import kernels as K
from .base import check_packed, positive_floats
from .gait import Serpenoid
from .guidance import LOSGuidance
from .law import KernelController, check_shape_limit, pack_parts
from .speed import SpeedRegulator


@dataclass(frozen=True)
class JointPDGains:
    """Computed-torque PD gains ``k_p``, ``k_d`` of the joint tracking (as (52)).

    Parameters
    ----------
    kp : float
        ``k_p`` > 0, 1/s^2.
    kd : float
        ``k_d`` > 0, 1/s.
    """

    kp: float = 5.0
    kd: float = 4.0

    def __post_init__(self):
        positive_floats(self, ("kp", "kd"))


@dataclass(frozen=True)
class OpenLoopGait(KernelController):
    """The serpenoid gait with no steering (``phi_0 = 0``), joints by computed-torque PD.

    Parameters
    ----------
    model : SnakeRobot
        The controller's copy of the robot, used for the linearizing torque (24).
    gait : Serpenoid
        Joint references (43).
    gains : JointPDGains
        Joint tracking gains.
    guidance : LOSGuidance
        Only for diagnostics here: cross-track error and the LOS angle that ``y_N`` is
        measured from.
    speed : SpeedRegulator, optional
        Speed loop on the gait frequency, as for the VHC.
    path_tracking_gain : float
        ``k_s`` of the arc-length state on paths that need tracking, 1/s.
    shape_limit : float, optional
        Bound ``q_max`` (rad) on the commanded joint angles ``S_i + phi_0``; the classic
        baseline's offset is saturated smoothly inside it
        (:func:`snakepath.control.kernels.offset_saturation`). None: no bound.

    Notes
    -----
    Controller state ``z = [eta]`` (plus ``path_s``, ``los_integral``, speed states when used).
    """

    model: SnakeRobot
    gait: Serpenoid = field(default_factory=Serpenoid)
    gains: JointPDGains = field(default_factory=JointPDGains)
    guidance: LOSGuidance = field(default_factory=LOSGuidance)
    speed: SpeedRegulator | None = None
    path_tracking_gain: float = 1.0
    shape_limit: float | None = None

    base_state_names = ("eta",)
    name = "open-loop"
    kind = K.OPEN_LOOP
    packed_fields = ("model", "gait", "gains", "guidance", "speed", "path_tracking_gain", "shape_limit")
    not_packed = ()

    def __post_init__(self):
        if not isinstance(self.model, SnakeRobot):
            raise TypeError(f"model must be a SnakeRobot (got {self.model!r})")
        if not isinstance(self.guidance, LOSGuidance):
            raise TypeError(f"guidance must be an LOSGuidance (got {self.guidance!r})")
        if self.speed is not None and not isinstance(self.speed, SpeedRegulator):
            raise TypeError(f"speed must be a SpeedRegulator or None (got {self.speed!r})")
        v = float(self.path_tracking_gain)
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"path_tracking_gain must be finite and >= 0 (got {v})")
        object.__setattr__(self, "shape_limit", check_shape_limit(self.shape_limit, self.gait))

    def pack(self) -> np.ndarray:
        check_packed(self, self.packed_fields, self.not_packed)
        check_packed(self.gains, ("kp", "kd"))
        return pack_parts(
            self.kind, self.gait, self.gains.kp, self.gains.kd, self.guidance, self.speed,
            self.path_tracking_gain, heading_gain=getattr(self, "heading_gain", 0.0),
            shape_limit=self.shape_limit,
        )  # fmt: skip


@dataclass(frozen=True)
class ClassicLOSController(OpenLoopGait):
    """LOS steering of the mean link angle by a joint offset (Liljebäck et al. 2012).

    ``phi_0 = k_theta (theta_bar - theta_ref)``, ``theta_bar = mean(theta_i)``, ``theta_ref`` the
    LOS angle (44) on the controller's path (on the branch nearest ``theta_bar``), joints
    ``q_ref = S(eta) + phi_0`` by computed-torque PD.

    The reference's derivatives are exact, not filtered: ``phi_0' = k_theta (theta_bar' -
    theta_ref')`` from the measured velocities and the exact LOS rate, and ``phi_0''`` solves the
    linear equation ``phi_0'' = k_theta (theta_bar'' - theta_ref'')`` in which ``theta_bar'' =
    c . vartheta + f_theta`` (eq. 27-28 with eq. 1: ``c_j = j/N + beta_j``) and ``vartheta =
    base + phi_0''``. Hence the joint errors decay exactly as ``y'' + k_d y' + k_p y = 0``.

    Parameters
    ----------
    model, gait, gains, guidance, speed, path_tracking_gain, shape_limit
        As for :class:`OpenLoopGait`.
    heading_gain : float
        ``k_theta`` (dimensionless, rad of offset per rad of heading error); positive steers
        towards the path (see the module docstring). Default 0.2.
    """

    heading_gain: float = 0.2

    name = "classic-los"
    kind = K.CLASSIC_LOS
    packed_fields = OpenLoopGait.packed_fields + ("heading_gain",)

    def __post_init__(self):
        super().__post_init__()
        if not math.isfinite(self.heading_gain):
            raise ValueError(f"heading_gain must be finite (got {self.heading_gain})")
