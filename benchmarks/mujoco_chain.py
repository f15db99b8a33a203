"""A plain MJCF planar chain of N links, for timing MuJoCo against the snake model.

Same masses, inertias and link lengths as a :class:`~snakepath.SnakeRobot`; a planar
floating base (slide x, slide y, hinge z) on the first link, N-1 hinges with motors, viscous
joint damping standing in for ground friction (no contacts, no gravity), RK4.
"""

from __future__ import annotations


def chain_xml(n_links: int, mass: float, half_length: float, inertia: float, timestep: float = 1e-3) -> str:
    """MJCF text of the chain."""
    l = half_length
    inertial = f'<inertial pos="0 0 0" mass="{mass}" diaginertia="{inertia / 2} {inertia} {inertia}"/>'
    geom = f'<geom type="capsule" fromto="{-l} 0 0 {l} 0 0" size="{l / 10}" density="0"/>'
    body = (
        '<body name="link0" pos="0 0 0">'
        '<joint name="x" type="slide" axis="1 0 0"/><joint name="y" type="slide" axis="0 1 0"/>'
        f'<joint name="yaw" type="hinge" axis="0 0 1"/>{inertial}{geom}'
    )
    for i in range(1, n_links):
        body += (
            f'<body name="link{i}" pos="{-2 * l} 0 0">'
            f'<joint name="q{i}" type="hinge" axis="0 0 1" pos="{l} 0 0" damping="0.01"/>{inertial}{geom}'
        )
    body += "</body>" * n_links
    motors = "".join(f'<motor joint="q{i}" gear="1"/>' for i in range(1, n_links))
    return (
        f'<mujoco model="chain{n_links}"><option timestep="{timestep}" integrator="RK4" gravity="0 0 0">'
        '<flag contact="disable"/></option>'
        f"<worldbody>{body}</worldbody><actuator>{motors}</actuator></mujoco>"
    )


def make_chain(n_links: int, mass=0.5, half_length=0.15, inertia=0.0016):
    """``(model, data)`` with a bent, moving initial state and nonzero torques."""
    import mujoco
    import numpy as np

    model = mujoco.MjModel.from_xml_string(chain_xml(n_links, mass, half_length, inertia))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    data.qpos[3:] = rng.uniform(-0.5, 0.5, n_links - 1)
    data.qvel[:] = rng.normal(size=model.nv) * 0.1
    data.ctrl[:] = rng.normal(size=model.nu) * 0.01
    return model, data
