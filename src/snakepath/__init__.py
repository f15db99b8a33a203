"""snakepath: planar snake robots, exact dynamics, and VHC path following.

The layers, each importing only those below it, and each folder's job: docs/architecture.md.
"""

from ._version import __version__
from .control import Controller, LOSGuidance, ReferenceFilter, Serpenoid, VHCController, VHCGains  # noqa: E402
from .model import (  # noqa: E402
    CoulombFriction,
    FrictionModel,
    FrictionSum,
    NoFriction,
    PartialLinearization,
    SnakeRobot,
    ViscousFriction,
)
from .paths import Path, StraightLine  # noqa: E402
from .runner import simulate  # noqa: E402
from .scenario import Scenario, ScenarioError  # noqa: E402
from .sim import Result, SolverOptions, simulate_system  # noqa: E402


def __getattr__(name):
    if name == "export_mjcf":  # needs the optional mujoco extra only when used
        from .mujoco.export import export_mjcf

        return export_mjcf
    raise AttributeError(f"module 'snakepath' has no attribute {name!r}")


__all__ = [
    "Controller",
    "CoulombFriction",
    "FrictionModel",
    "FrictionSum",
    "LOSGuidance",
    "NoFriction",
    "PartialLinearization",
    "Path",
    "ReferenceFilter",
    "Result",
    "Scenario",
    "ScenarioError",
    "Serpenoid",
    "SnakeRobot",
    "SolverOptions",
    "StraightLine",
    "VHCController",
    "VHCGains",
    "ViscousFriction",
    "__version__",
    "export_mjcf",
    "simulate",
    "simulate_system",
]
