"""Controllers: the serpenoid gait, LOS guidance, the paper's VHC controller."""

from .base import Controller, ControllerError, ControlOutput
from .gait import Serpenoid
from .guidance import LOSGuidance, LOSReference, ReferenceFilter
from .vhc import VHCController, VHCGains

__all__ = [
    "ControlOutput",
    "Controller",
    "ControllerError",
    "LOSGuidance",
    "LOSReference",
    "ReferenceFilter",
    "Serpenoid",
    "VHCController",
    "VHCGains",
]
