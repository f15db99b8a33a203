"""The snake robot model of Section II: parameters, kinematics, dynamics, friction."""

import lazy_loader as _lazy

__getattr__, __dir__, _ = _lazy.attach(
    __name__,
    submod_attrs={
        "dynamics": ["PartialLinearization"],
        "friction": ["CoulombFriction", "FrictionModel", "FrictionSum", "NoFriction", "ViscousFriction"],
        "robot": ["SnakeRobot"],
    },
)

__all__ = [
    "CoulombFriction",
    "FrictionModel",
    "FrictionSum",
    "NoFriction",
    "PartialLinearization",
    "SnakeRobot",
    "ViscousFriction",
]
