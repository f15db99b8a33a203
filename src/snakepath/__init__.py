"""snakepath: planar snake robots, exact dynamics, and VHC path following."""

from .model import (
    CoulombFriction,
    FrictionModel,
    FrictionSum,
    NoFriction,
    PartialLinearization,
    SnakeRobot,
    ViscousFriction,
)

__version__ = "0.1.0"

__all__ = [
    "CoulombFriction",
    "FrictionModel",
    "FrictionSum",
    "NoFriction",
    "PartialLinearization",
    "SnakeRobot",
    "ViscousFriction",
    "__version__",
]
