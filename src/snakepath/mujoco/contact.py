"""MuJoCo's own contact friction as the plant: capsule links sliding on a plane.

:class:`MujocoContactPlant` steps the MJCF of :func:`~snakepath.mujoco.export_mjcf` with
``contact_friction=True``: the chain rests on a ground plane under gravity, and the Coulomb
part of the ground friction (eq. 15) is not snakepath's formula but MuJoCo's contact solver,
one ``<pair condim="3">`` per link with ``mu_t`` along the capsule and ``mu_n`` across it,
elliptic cones. A viscous (or any other non-Coulomb) part of the robot's friction (eq. 16)
stays an applied force, through the same passive callback as
:class:`~snakepath.mujoco.plant.MujocoPlant` (:mod:`snakepath.mujoco.friction`).

What differs from eq. (15), by construction and on purpose (an engine nobody here wrote):

* MuJoCo's friction is soft: below a slip speed ``v* ~ mu g timeconst / 2`` it resists like
  a stiff damper (about ``2 m v / timeconst``), above it it is Coulomb's ``mu m g``.
  ``benchmarks/mujoco_contact.py`` measures the ratio to ``mu m g`` at 0.005-0.1 m/s.
* The friction set is an ellipse, ``(f_t / mu_t)^2 + (f_n / mu_n)^2 <= f_N^2``; eq. (15)
  saturates each component on its own (a box). Oblique slip therefore meets less friction.
* A capsule touches the plane at its two segment ends. The ground pairs therefore use a
  short capsule ``skid{i}`` at each link's centre, where eq. (17) applies the friction; with
  contact along the whole link the two ends of a turning link slip in opposite directions,
  their Coulomb forces cancel, and the gait runs at half the speed (docs/robot-loop.md).
* The normal load of each link is the contact solver's (0.94-1.06 ``m g`` at rest); while
  sliding fast the soft elliptic cone makes the chain chatter by micrometres, carrying the
  weight on average.

The state is read in the paper's coordinates: MuJoCo's ``qpos = [p_{x,N}, p_{y,N}, z,
theta_N, q_{N-1} .. q_1]`` minus the vertical slide ``z`` is the chart of
:mod:`snakepath.mujoco.mapping`, which turns the head's centre into the CM ``(p_x, p_y)`` of
eq. (6) and the angles into ``[q_1 .. q_{N-1}, theta_N]``.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.friction import CoulombFriction, FrictionModel, FrictionSum, NoFriction
from .export import DEFAULT_MU_N, DEFAULT_MU_T, export_mjcf, planar_indices
from .plant import MujocoBody

__all__ = ["MujocoContactPlant", "split_coulomb"]


def split_coulomb(friction: FrictionModel) -> tuple[CoulombFriction | None, FrictionModel]:
    """The Coulomb part of a friction law and the rest (e.g. its viscous part).

    Parameters
    ----------
    friction : FrictionModel
        A law, possibly a :class:`FrictionSum`.

    Returns
    -------
    coulomb : CoulombFriction or None
        The Coulomb terms summed (``mu_t``, ``mu_n`` add; they must share ``g``), or None.
    rest : FrictionModel
        Every other term, :class:`NoFriction` when there is none.
    """
    parts = friction.models if isinstance(friction, FrictionSum) else (friction,)
    coulombs = [p for p in parts if isinstance(p, CoulombFriction)]
    others = [p for p in parts if not isinstance(p, (CoulombFriction, NoFriction))]
    coulomb = None
    if coulombs:
        if len({c.g for c in coulombs}) > 1:
            raise ValueError("the Coulomb terms of the friction must share one g")
        coulomb = CoulombFriction(
            sum(c.mu_t for c in coulombs), sum(c.mu_n for c in coulombs), 0.0, coulombs[0].g
        )
    if not others:
        rest: FrictionModel = NoFriction()
    elif len(others) == 1:
        rest = others[0]
    else:
        rest = FrictionSum(tuple(others))
    return coulomb, rest


class MujocoContactPlant(MujocoBody):
    """``robot`` on MuJoCo's contact friction, stepped in the paper's coordinates.

    Parameters
    ----------
    robot : SnakeRobot
        Parameters and friction. Its :class:`~snakepath.model.CoulombFriction` (if any) gives
        ``mu_t``, ``mu_n`` and ``g`` (its ``smoothing`` is not used: MuJoCo regularizes on its
        own); every other friction term is applied as a force.
    mu_t, mu_n : float, optional
        Override the robot's Coulomb coefficients. Without them and without Coulomb friction
        on the robot, ``DEFAULT_MU_T = 0.05`` and ``DEFAULT_MU_N = 0.5`` (the paper's anisotropy
        ``c_n / c_t = 10``; docs/robot-loop.md).
    timestep : float
        MuJoCo timestep, s.
    solref : (float, float), optional
        ``(timeconst, dampratio)`` of the ground pairs; default ``(2 timestep, 1)``, the
        stiffest MuJoCo accepts (the most Coulomb-like).
    integrator : str
        MuJoCo integrator; ``"implicitfast"`` by default (the usual choice with contacts).
    contact_half_length : float, optional
        Half-length of each link's contact capsule, m (see :func:`export_mjcf`); by default a
        short skid at the link centre, where eq. (17) applies the friction.
    joint_limit : float, optional
        ``|q_i| <= joint_limit`` (rad) as MuJoCo's own joint-limit constraint on each hinge;
        None: unlimited.

    Notes
    -----
    A :class:`~snakepath.sim.plant.Plant` (through :class:`~snakepath.mujoco.plant.MujocoBody`,
    which it shares with :class:`~snakepath.mujoco.plant.MujocoPlant`); ``with plant:`` keeps the
    viscous callback installed.
    """

    def __init__(
        self,
        robot,
        *,
        mu_t: float | None = None,
        mu_n: float | None = None,
        timestep: float = 1e-3,
        solref: tuple[float, float] | None = None,
        integrator: str = "implicitfast",
        contact_half_length: float | None = None,
        joint_limit: float | None = None,
    ):
        timestep = float(timestep)
        if not (math.isfinite(timestep) and timestep > 0):
            raise ValueError(f"timestep must be finite and > 0 (got {timestep})")
        coulomb, rest = split_coulomb(robot.friction)
        self.mu_t = float(mu_t if mu_t is not None else coulomb.mu_t if coulomb else DEFAULT_MU_T)
        self.mu_n = float(mu_n if mu_n is not None else coulomb.mu_n if coulomb else DEFAULT_MU_N)
        self.g = coulomb.g if coulomb else 9.81
        self.solref = tuple(float(v) for v in solref) if solref is not None else (2 * timestep, 1.0)
        #: the friction applied as a force (the robot's friction without its Coulomb part)
        self.applied_friction = rest
        xml = export_mjcf(
            robot,
            timestep=timestep,
            integrator=integrator,
            contact_friction=True,
            mu_t=self.mu_t,
            mu_n=self.mu_n,
            solref=self.solref,
            g=self.g,
            contact_half_length=contact_half_length,
            joint_limit=joint_limit,
        )
        self.xml = xml
        self._load(robot, timestep, xml)
        mujoco = self._mj
        self._planar = np.asarray(planar_indices(robot.n_links, True))
        self._geom_link = {
            mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, f"skid{i}"): i - 1
            for i in range(1, robot.n_links + 1)
        }
        # the viscous part as MuJoCo's passive callback, while inside ``with plant:``
        self._init_scope(None if isinstance(rest, NoFriction) else robot.replace(friction=rest))
        self._z_rest = self._resting_height()

    def _resting_height(self) -> float:
        """``base_z`` of the straight chain resting (sunk into the soft contact by its weight)."""
        d = self.data
        d.qpos[:] = 0.0  # the base body starts one capsule radius above the plane
        d.qvel[:] = 0.0
        for _ in range(max(1, int(round(0.2 / self.timestep)))):
            self._mj.mj_step(self.model, d)
        z = float(d.qpos[2])
        self._mj.mj_resetData(self.model, d)
        return z

    def _place_extra(self, data) -> None:
        """The chain resting on the plane: the vertical slide at rest, no warm start."""
        data.qpos[2], data.qvel[2] = self._z_rest, 0.0
        data.qacc_warmstart[:] = 0.0

    # -- observations -----------------------------------------------------------------------
    def link_contact_forces(self) -> np.ndarray:
        """Ground force on each link from MuJoCo's contacts, in the link frame, N, shape (N, 3).

        Columns: along the link (the ``-f_t`` of eq. 17), across it (``-f_n``), and the normal
        load. Belongs to the last constraint solve (after :meth:`set_state` or :meth:`step`).

        Returns
        -------
        ndarray, shape (N, 3)
            N.
        """
        mj, m, d = self._mj, self.model, self.data
        out = np.zeros((self.robot.n_links, 3))
        local = np.zeros(6)
        axes = d.xmat[self.body_ids].reshape(-1, 3, 3)
        for k in range(d.ncon):
            con = d.contact[k]
            link = self._geom_link.get(int(con.geom1), self._geom_link.get(int(con.geom2)))
            if link is None:
                continue
            mj.mj_contactForce(m, d, k, local)
            frame = np.asarray(con.frame).reshape(3, 3)  # rows: normal, tangent 1, tangent 2
            world = frame.T @ local[:3]  # the force on geom2 (the normal points from geom1 to geom2)
            if int(con.geom1) in self._geom_link:
                world = -world
            out[link] += [axes[link][:, 0] @ world, axes[link][:, 1] @ world, world[2]]
        return out
