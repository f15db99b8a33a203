"""MJCF export of any :class:`~snakepath.SnakeRobot`: the same planar chain, for MuJoCo.

The chain is rooted at the **head** (link N) and runs head -> tail, so that each MuJoCo
hinge measures the paper's joint angle with the paper's sign:

* body ``link{N}`` (the head) carries the planar floating base: slide joints ``base_x``,
  ``base_y`` (world axes) and hinge ``base_yaw`` about z, in that order. Its frame origin is
  the head's centre and its x-axis points along the head, so
  ``qpos[0:2]`` = head centre ``(p_{x,N}, p_{y,N})`` (eq. 2-3) and ``qpos[2] = theta_N``;
* body ``link{i}`` (i = N-1 ... 1) is a child of ``link{i+1}``; its frame origin is its own
  centre, its x-axis points along the link towards the head, and its hinge ``q{i}`` sits at
  its front end (the joint with link i+1). The hinge angle is
  ``theta_i - theta_{i+1} = q_i`` (eq. 1), and a motor force on it is the generalized force on
  ``q_i``: ``ctrl = tau`` with no sign change (B = [e_1 .. e_{N-1}], eq. 10).

So ``qpos = [p_{x,N}, p_{y,N}, theta_N, q_{N-1}, ..., q_1]`` (N+2 entries; the mapping to
the paper's ``x`` is in :mod:`snakepath.mujoco.mapping`). The motors ``tau1 .. tau{N-1}`` are
listed tail first (motor ``k``, 0-based, drives ``q_{k+1}`` with gear 1), so
``data.ctrl[:] = tau`` with the paper's ``tau`` directly.

Masses and inertias are given by explicit ``inertial`` elements (mass ``m`` at the link
centre, ``diaginertia = (J/2, J, J)`` so the z-axis inertia about the centre is exactly
``J``; only ``Izz`` matters in the plane). The capsule geoms are visual only (zero density,
and no contacts unless asked). No gravity, contact, joint damping, armature, limits or
springs, matching eq. (9)-(11) with ``tau_f = 0``; ground friction is added separately
(:mod:`snakepath.mujoco.friction`).
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

__all__ = ["base_body_name", "export_mjcf", "joint_name", "link_body_name"]


def link_body_name(i: int) -> str:
    """Name of the body of link ``i`` (1 = tail, N = head).

    Parameters
    ----------
    i : int
        Link number, 1 (tail) .. N (head).

    Returns
    -------
    str
    """
    return f"link{i}"


def joint_name(i: int) -> str:
    """Name of the hinge measuring ``q_i`` (between links ``i`` and ``i+1``).

    Parameters
    ----------
    i : int
        Joint number, 1 .. N-1.

    Returns
    -------
    str
    """
    return f"q{i}"


def base_body_name(n_links: int) -> str:
    """The root body carrying the planar floating base: the head, link N.

    Parameters
    ----------
    n_links : int
        Number of links ``N``.

    Returns
    -------
    str
    """
    return link_body_name(n_links)


def _num(value: float) -> str:
    """A float written so that it parses back to the same double."""
    return repr(float(value))


def export_mjcf(
    robot,
    *,
    gravity: bool = False,
    contact: bool = False,
    timestep: float = 1e-3,
    integrator: str = "RK4",
    model_name: str | None = None,
) -> str:
    """An MJCF document (XML string) of a planar chain identical to ``robot``.

    Parameters
    ----------
    robot : SnakeRobot
        Anything with ``n_links, mass, half_length, inertia``.
    gravity : bool
        Standard gravity along -z (it does no work in the plane; only matters with contact).
    contact : bool
        Enable MuJoCo contacts and add a ground plane under the links. Off by default: the
        paper's ground friction (eq. 12-17) is not MuJoCo contact friction.
    timestep : float
        ``option/timestep``, s.
    integrator : str
        MuJoCo integrator name (``"RK4"``, ``"Euler"``, ``"implicitfast"`` ...).
    model_name : str, optional
        ``mujoco/@model``; ``"snake{N}"`` by default.

    Returns
    -------
    str
        The MJCF text; load it with ``mujoco.MjModel.from_xml_string``. The model has
        ``nq = nv = N + 2`` and ``nu = N - 1`` (see the module docstring for the layout).
    """
    n = int(robot.n_links)
    m, l, J = float(robot.mass), float(robot.half_length), float(robot.inertia)
    if not (math.isfinite(timestep) and timestep > 0):
        raise ValueError(f"timestep must be finite and > 0 (got {timestep})")
    radius = 0.2 * l
    z0 = radius if contact else 0.0
    name = model_name if model_name is not None else f"snake{n}"
    g = "0 0 -9.81" if gravity else "0 0 0"

    lines = [
        f"<mujoco model={quoteattr(name)}>",
        "  <!-- snakepath export: head-rooted planar chain; qpos = [p_xN, p_yN, theta_N, q_{N-1}..q_1],",
        f"       N={n}, m={_num(m)} kg, l={_num(l)} m, J={_num(J)} kg m^2 -->",
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        f'  <option timestep="{_num(timestep)}" integrator="{integrator}" gravity="{g}">',
        f'    <flag contact="{"enable" if contact else "disable"}" energy="enable"/>',
        "  </option>",
        "  <default>",
        '    <joint damping="0" armature="0" frictionloss="0" stiffness="0" limited="false"/>',
        f'    <geom type="capsule" size="{_num(radius)}" density="0" contype="{int(contact)}"'
        f' conaffinity="{int(contact)}"/>',
        '    <motor gear="1" ctrllimited="false"/>',
        "  </default>",
        "  <worldbody>",
    ]
    if contact:
        lines.append('    <geom name="ground" type="plane" size="0 0 1" contype="1" conaffinity="1"/>')

    inertial = f'<inertial pos="0 0 0" mass="{_num(m)}" diaginertia="{_num(J / 2)} {_num(J)} {_num(J)}"/>'
    geom = f'fromto="{_num(-l)} 0 0 {_num(l)} 0 0"'
    indent = "    "
    # Head: the planar floating base, body frame at the head's centre.
    lines += [
        f'{indent}<body name="{link_body_name(n)}" pos="0 0 {_num(z0)}">',
        f'{indent}  <joint name="base_x" type="slide" axis="1 0 0"/>',
        f'{indent}  <joint name="base_y" type="slide" axis="0 1 0"/>',
        f'{indent}  <joint name="base_yaw" type="hinge" axis="0 0 1"/>',
        f"{indent}  {inertial}",
        f'{indent}  <geom name="geom{n}" {geom}/>',
    ]
    # Links N-1 .. 1, each 2l behind its parent, hinged at its own front end.
    for depth, i in enumerate(range(n - 1, 0, -1), start=1):
        pad = indent + "  " * depth
        lines += [
            f'{pad}<body name="{link_body_name(i)}" pos="{_num(-2 * l)} 0 0">',
            f'{pad}  <joint name="{joint_name(i)}" type="hinge" axis="0 0 1" pos="{_num(l)} 0 0"/>',
            f"{pad}  {inertial}",
            f'{pad}  <geom name="geom{i}" {geom}/>',
        ]
    for depth in range(n - 1, -1, -1):
        lines.append(f"{indent}{'  ' * depth}</body>")
    lines.append("  </worldbody>")
    lines.append("  <actuator>")
    for i in range(1, n):
        lines.append(f'    <motor name="tau{i}" joint="{joint_name(i)}"/>')
    lines += ["  </actuator>", "</mujoco>", ""]
    return "\n".join(lines)
