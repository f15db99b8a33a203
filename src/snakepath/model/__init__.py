"""The snake robot model of Section II: parameters, kinematics, dynamics, friction."""

from .dynamics import PartialLinearization
from .friction import CoulombFriction, FrictionModel, FrictionSum, NoFriction, ViscousFriction
from .robot import SnakeRobot

__all__ = [
    "CoulombFriction",
    "FrictionModel",
    "FrictionSum",
    "NoFriction",
    "PartialLinearization",
    "SnakeRobot",
    "ViscousFriction",
]
