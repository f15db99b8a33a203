"""An independent check against MuJoCo, and MJCF export of any snake robot.

:func:`export_mjcf`, the state maps and importing the plants need only NumPy; everything that
steps MuJoCo (:class:`MujocoPlant`, :class:`MujocoContactPlant`, :func:`passive_friction`,
:func:`run_validation`) imports ``mujoco`` on first use (``pip install -e '.[mujoco]'``). The
plants are :class:`~snakepath.sim.plant.Plant` s of the sampled loop.
"""

import lazy_loader as _lazy

__getattr__, __dir__, _ = _lazy.attach(
    __name__,
    submod_attrs={
        "export": ["export_mjcf"],
        "mapping": [
            "ctrl_to_tau",
            "mujoco_to_paper",
            "qacc_to_xddot",
            "qpos_to_x",
            "qvel_to_xdot",
            "tau_to_ctrl",
            "x_to_qpos",
            "xdot_to_qvel",
        ],
        "friction": ["LinkFriction", "passive_friction"],
        "plant": ["MujocoBody", "MujocoPlant", "ReferencePlant"],
        "contact": ["MujocoContactPlant"],
        "validate": ["ValidationRow", "format_table", "run_validation"],
    },
)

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
    "LinkFriction",
    "MujocoBody",
    "MujocoContactPlant",
    "MujocoPlant",
    "ReferencePlant",
    "ValidationRow",
    "format_table",
    "passive_friction",
    "run_validation",
]
