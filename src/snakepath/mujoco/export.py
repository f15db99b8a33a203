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

With ``contact_friction=True`` the ground friction is MuJoCo's own instead: gravity on, a
ground plane, a fourth base joint ``base_z`` (a vertical slide after ``base_y``, so the chain
rests on the plane with its weight; the hinges stay vertical, so it stays flat) and one
explicit ``<pair condim="3">`` per link between its capsule and the plane, with the
anisotropic friction ``friction = "mu_t mu_n ..."``. MuJoCo orients the contact frame of a
capsule-plane contact with the capsule's axis, so the first coefficient acts along the link
(``mu_t``, eq. 15) and the second across it (``mu_n``); a box or a sphere would keep the
friction world-aligned. Friction cones are elliptic (``option/@cone``). Every geom has
``contype = conaffinity = 0``: MuJoCo adds only the explicit pairs, so links never collide
with each other. Then ``qpos = [p_{x,N}, p_{y,N}, z, theta_N, q_{N-1}, ..., q_1]`` (N+3
entries; :func:`planar_indices` picks the paper's N+2).
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

__all__ = [
    "DEFAULT_CONTACT_SOLREF",
    "DEFAULT_MU_N",
    "DEFAULT_MU_T",
    "DEFAULT_SKID_FRACTION",
    "base_body_name",
    "export_mjcf",
    "joint_name",
    "link_body_name",
    "planar_indices",
]

#: Coulomb coefficients of the contact plant when the robot has no Coulomb friction: the paper's
#: anisotropy ``c_n / c_t = 10`` (Section V) carried over to ``mu_n / mu_t``, ``mu_n`` a dry
#: contact on a hard floor, ``mu_t`` a module rolling on passive wheels (docs/robot-loop.md).
DEFAULT_MU_T = 0.05
DEFAULT_MU_N = 0.5
#: Half-length of a link's contact capsule over ``l``: the ground touches each link near its
#: centre, where eq. (13)-(17) apply the friction (a module on a wheel pair or skid).
DEFAULT_SKID_FRACTION = 0.02
#: ``solref = (timeconst, dampratio)`` of the ground pairs, s and 1. MuJoCo's soft friction
#: resists slip like a damper ``~ 2 m v / timeconst`` until it reaches ``mu m g``, i.e. below
#: ``v* ~ mu g timeconst / 2`` (5 mm/s for ``mu = 0.5``); 0.002 s is the stiffest MuJoCo accepts
#: at a 1 ms step (``timeconst >= 2 timestep``), against MuJoCo's default 0.02 s (5 cm/s).
DEFAULT_CONTACT_SOLREF = (0.002, 1.0)


def _check_contact_friction(mu_t, mu_n, solref, timestep) -> tuple[float, float]:
    for name, mu in (("mu_t", mu_t), ("mu_n", mu_n)):
        if not (math.isfinite(mu) and 0 < mu <= 10):
            raise ValueError(f"{name} must be in (0, 10] (got {mu})")
    try:
        timeconst, dampratio = (float(v) for v in solref)
    except (TypeError, ValueError):
        raise ValueError(f"solref must be two numbers (timeconst, dampratio) (got {solref!r})") from None
    if not (math.isfinite(dampratio) and dampratio > 0):
        raise ValueError(f"solref dampratio must be > 0 (got {dampratio})")
    if not (math.isfinite(timeconst) and timeconst >= 2 * timestep * (1 - 1e-12)):
        # MuJoCo would silently raise it to 2 timestep (its "refsafe" flag)
        raise ValueError(
            f"solref timeconst must be >= 2 timestep = {2 * timestep:g} s (got {timeconst}); "
            "lower the timestep or raise timeconst"
        )
    return timeconst, dampratio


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


def planar_indices(n_links: int, contact_friction: bool) -> list[int]:
    """Indices of ``qpos``/``qvel`` that hold the planar chain ``[p_{x,N}, p_{y,N}, theta_N, q_{N-1}..q_1]``.

    Parameters
    ----------
    n_links : int
        Number of links ``N``.
    contact_friction : bool
        Whether the model was exported with ``contact_friction=True`` (then index 2 is ``base_z``).

    Returns
    -------
    list of int
        ``N + 2`` indices.
    """
    n = int(n_links)
    if not contact_friction:
        return list(range(n + 2))
    return [0, 1, *range(3, n + 3)]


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
    contact_friction: bool = False,
    mu_t: float = DEFAULT_MU_T,
    mu_n: float = DEFAULT_MU_N,
    solref: tuple[float, float] = DEFAULT_CONTACT_SOLREF,
    g: float = 9.81,
    contact_half_length: float | None = None,
    joint_limit: float | None = None,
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
    contact_friction : bool
        MuJoCo's own anisotropic Coulomb ground friction (see the module docstring): gravity,
        a plane, ``base_z`` and one ``<pair condim="3">`` per link; implies ``contact``.
    mu_t, mu_n : float
        Coulomb coefficients along and across each link (eq. 15), in (0, 10].
    solref : (float, float)
        ``(timeconst, dampratio)`` of the ground pairs; ``timeconst >= 2 timestep``.
    g : float
        Gravitational acceleration, m/s^2 (with ``gravity`` or ``contact_friction``).
    contact_half_length : float, optional
        Half-length of each link's contact capsule ``skid{i}``, m, centred on the link;
        ``DEFAULT_SKID_FRACTION * l`` by default, ``l`` for contact along the whole link.
    joint_limit : float, optional
        Joint limits ``|q_i| <= joint_limit`` (rad, in (0, pi]) on every hinge ``q{i}``
        (``limited="true"``, MuJoCo's own soft limit constraint with its default
        ``solreflimit``); None: unlimited joints.

    Returns
    -------
    str
        The MJCF text; load it with ``mujoco.MjModel.from_xml_string``. The model has
        ``nq = nv = N + 2`` (``N + 3`` with ``contact_friction``) and ``nu = N - 1`` (see the
        module docstring for the layout).
    """
    n = int(robot.n_links)
    m, l, J = float(robot.mass), float(robot.half_length), float(robot.inertia)
    if not (math.isfinite(timestep) and timestep > 0):
        raise ValueError(f"timestep must be finite and > 0 (got {timestep})")
    if not (math.isfinite(g) and g > 0):
        raise ValueError(f"g must be finite and > 0 (got {g})")
    if contact_friction:
        solref = _check_contact_friction(mu_t, mu_n, solref, timestep)
        if contact_half_length is not None and not (
            math.isfinite(contact_half_length) and 0 < contact_half_length <= l
        ):
            raise ValueError(f"contact_half_length must be in (0, l = {l:g}] m (got {contact_half_length})")
        gravity = True
    if joint_limit is not None and not (math.isfinite(joint_limit) and 0 < joint_limit <= math.pi):
        raise ValueError(f"joint_limit must be in (0, pi] rad (got {joint_limit})")
    limits = ""
    if joint_limit is not None:
        limits = f' limited="true" range="{_num(-joint_limit)} {_num(joint_limit)}"'
    radius = 0.2 * l
    z0 = radius if contact or contact_friction else 0.0
    name = model_name if model_name is not None else f"snake{n}"
    gravity_vector = f"0 0 {_num(-g)}" if gravity else "0 0 0"
    # With explicit pairs MuJoCo needs no contype/conaffinity: zero keeps links from colliding.
    collide = int(contact and not contact_friction)
    cone = ' cone="elliptic"' if contact_friction else ""

    lines = [
        f"<mujoco model={quoteattr(name)}>",
        "  <!-- snakepath export: head-rooted planar chain; qpos = [p_xN, p_yN, "
        f"{'z, ' if contact_friction else ''}theta_N, q_{{N-1}}..q_1],",
        f"       N={n}, m={_num(m)} kg, l={_num(l)} m, J={_num(J)} kg m^2 -->",
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        f'  <option timestep="{_num(timestep)}" integrator="{integrator}" gravity="{gravity_vector}"{cone}>',
        f'    <flag contact="{"enable" if contact or contact_friction else "disable"}" energy="enable"/>',
        "  </option>",
        "  <default>",
        '    <joint damping="0" armature="0" frictionloss="0" stiffness="0" limited="false"/>',
        f'    <geom type="capsule" size="{_num(radius)}" density="0" contype="{collide}"'
        f' conaffinity="{collide}"/>',
        '    <motor gear="1" ctrllimited="false"/>',
        "  </default>",
        "  <worldbody>",
    ]
    if contact or contact_friction:
        lines.append(
            f'    <geom name="ground" type="plane" size="0 0 1" contype="{collide}" conaffinity="{collide}"/>'
        )

    half = contact_half_length if contact_half_length is not None else DEFAULT_SKID_FRACTION * l
    lines += _chain(n, m, l, J, z0, half if contact_friction else None, limits)
    if contact_friction:
        lines += _ground_pairs(n, mu_t, mu_n, solref)
    lines.append("  <actuator>")
    for i in range(1, n):
        lines.append(f'    <motor name="tau{i}" joint="{joint_name(i)}"/>')
    lines += ["  </actuator>", "</mujoco>", ""]
    return "\n".join(lines)


def _chain(n, m, l, J, z0, skid_half_length, limits) -> list[str]:
    """The ``<worldbody>`` lines from the head body to ``</worldbody>``: the head as the planar
    floating base, links N-1 .. 1 nested behind it; a ``skid{i}`` capsule per link when
    ``skid_half_length`` is given (MuJoCo's own contact friction)."""
    inertial = f'<inertial pos="0 0 0" mass="{_num(m)}" diaginertia="{_num(J / 2)} {_num(J)} {_num(J)}"/>'
    geom = f'fromto="{_num(-l)} 0 0 {_num(l)} 0 0"'
    if skid_half_length is not None:
        h = _num(skid_half_length)
        skid = f'/>\n{{pad}}  <geom name="skid{{i}}" fromto="-{h} 0 0 {h} 0 0" group="1"/>'
    else:
        skid = "/>"
    indent = "    "
    # Head: the planar floating base, body frame at the head's centre.
    lines = [
        f'{indent}<body name="{link_body_name(n)}" pos="0 0 {_num(z0)}">',
        f'{indent}  <joint name="base_x" type="slide" axis="1 0 0"/>',
        f'{indent}  <joint name="base_y" type="slide" axis="0 1 0"/>',
        *(
            [f'{indent}  <joint name="base_z" type="slide" axis="0 0 1"/>']
            if skid_half_length is not None
            else []
        ),
        f'{indent}  <joint name="base_yaw" type="hinge" axis="0 0 1"/>',
        f"{indent}  {inertial}",
        f'{indent}  <geom name="geom{n}" {geom}' + skid.format(pad=indent, i=n),
    ]
    # Links N-1 .. 1, each 2l behind its parent, hinged at its own front end.
    for depth, i in enumerate(range(n - 1, 0, -1), start=1):
        pad = indent + "  " * depth
        lines += [
            f'{pad}<body name="{link_body_name(i)}" pos="{_num(-2 * l)} 0 0">',
            f'{pad}  <joint name="{joint_name(i)}" type="hinge" axis="0 0 1" pos="{_num(l)} 0 0"{limits}/>',
            f"{pad}  {inertial}",
            f'{pad}  <geom name="geom{i}" {geom}' + skid.format(pad=pad, i=i),
        ]
    for depth in range(n - 1, -1, -1):
        lines.append(f"{indent}{'  ' * depth}</body>")
    lines.append("  </worldbody>")
    return lines


def _ground_pairs(n, mu_t, mu_n, solref) -> list[str]:
    """The ``<contact>`` block: one ``condim="3"`` pair of each link's skid with the ground."""
    timeconst, dampratio = solref
    # friction = along the capsule axis, across it, then torsion and rolling (unused at condim 3)
    friction = f"{_num(mu_t)} {_num(mu_n)} 0.001 0.0001 0.0001"
    lines = ["  <contact>"]
    for i in range(1, n + 1):
        lines.append(
            f'    <pair name="ground{i}" geom1="skid{i}" geom2="ground" condim="3" '
            f'friction="{friction}" solref="{_num(timeconst)} {_num(dampratio)}"/>'
        )
    lines.append("  </contact>")
    return lines
