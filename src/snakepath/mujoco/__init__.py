"""An independent check against MuJoCo, and MJCF export of any snake robot.

:func:`export_mjcf`, the state maps and importing the plants need only NumPy; everything that
steps MuJoCo (:class:`MujocoPlant`, :class:`MujocoContactPlant`, :func:`passive_friction`,
:func:`run_validation`) imports ``mujoco`` on first use (``pip install -e '.[mujoco]'``). The
plants are :class:`~snakepath.sim.plant.Plant` s of the sampled loop.
"""

from __future__ import annotations

from importlib import import_module

from .export import export_mjcf
from .mapping import (
    ctrl_to_tau,
    mujoco_to_paper,
    qacc_to_xddot,
    qpos_to_x,
    qvel_to_xdot,
    tau_to_ctrl,
    x_to_qpos,
    xdot_to_qvel,
)

_LAZY = {
    "LinkFriction": "friction",
    "passive_friction": "friction",
    "MujocoBody": "plant",
    "MujocoContactPlant": "contact",
    "MujocoPlant": "plant",
    "ReferencePlant": "plant",
    "ValidationRow": "validate",
    "format_table": "validate",
    "run_validation": "validate",
}

__all__ = [
    "ctrl_to_tau",
    "export_mjcf",
    "mujoco_to_paper",
    "qacc_to_xddot",
    "qpos_to_x",
    "qvel_to_xdot",
    "tau_to_ctrl",
    "x_to_qpos",
    "xdot_to_qvel",
    *sorted(_LAZY),
]


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
