"""Controllers: the serpenoid gait, LOS guidance, the paper's VHC, its head-swing variant and
the baselines (classic LOS, open-loop gait)."""

from .base import Controller, ControllerError, ControlOutput
from .baselines import ClassicLOSController, JointPDGains, OpenLoopGait
from .gait import Serpenoid
from .guidance import LOSGuidance, LOSReference, ReferenceFilter
from .headswing import HeadSwing, HeadSwingVHC, free_gait_head_swing
from .vhc import VHCController, VHCGains

__all__ = [
    "ClassicLOSController",
    "ControlOutput",
    "Controller",
    "ControllerError",
    "HeadSwing",
    "HeadSwingVHC",
    "JointPDGains",
    "LOSGuidance",
    "LOSReference",
    "OpenLoopGait",
    "ReferenceFilter",
    "Serpenoid",
    "VHCController",
    "VHCGains",
    "free_gait_head_swing",
]
