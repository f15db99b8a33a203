"""Controllers: the serpenoid gait, LOS guidance, the paper's VHC, its head-swing variant and
the baselines (classic LOS, open-loop gait)."""

from .base import Controller, ControllerError, ControlOutput, UnsupportedByKernels
from .baselines import ClassicLOSController, JointPDGains, OpenLoopGait
from .gait import Serpenoid
from .guidance import LOSGuidance, LOSReference, ReferenceFilter
from .headswing import HeadSwing, HeadSwingVHC, RobustVHC, free_gait_head_swing
from .integral_los import IntegralLOSGuidance
from .law import KernelController
from .speed import SpeedRegulator
from .vhc import VHCController, VHCGains

__all__ = [
    "ClassicLOSController",
    "ControlOutput",
    "Controller",
    "ControllerError",
    "HeadSwing",
    "HeadSwingVHC",
    "IntegralLOSGuidance",
    "JointPDGains",
    "KernelController",
    "LOSGuidance",
    "LOSReference",
    "OpenLoopGait",
    "ReferenceFilter",
    "RobustVHC",
    "Serpenoid",
    "SpeedRegulator",
    "UnsupportedByKernels",
    "VHCController",
    "VHCGains",
    "free_gait_head_swing",
]
