"""The underwater snake: the same N links and coordinates as the ground model, fluid forces
instead of ground friction (readable NumPy reference form).

Per link ``i``, in its own frame, on the velocity relative to a constant, uniform and
irrotational current ``V_c`` (``u_i = R_i^T (v_i - V_c) = (u_t, u_n)``; strip theory, no
interaction between links), after Kelasidi, Pettersen, Gravdahl and Liljebäck, "Modeling of
underwater snake robots", ICRA 2014, and Fossen, *Handbook of Marine Craft Hydrodynamics and
Motion Control* (2011), ch. 6:

* added mass ``A = diag(mu_t, mu_n)`` and added inertia ``lambda_1``, entering through the
  fluid's kinetic energy (Kirchhoff) ``T_f,i = 1/2 u_i^T A u_i + 1/2 lambda_1 theta_dot_i^2``;
* linear and quadratic drag ``f_i = (c_t u_t + c_t2 u_t |u_t|, c_n u_n + c_n2 u_n |u_n|)``
  (pointing along the velocity it resists, as the ground's friction vector of eq. 14-16);
* the rotational drag torque ``lambda_2 theta_dot_i + lambda_3 theta_dot_i |theta_dot_i|``.

Equations of motion (derivation in ``docs/underwater.md``): Lagrange's equations for
``L = T_body + sum_i T_f,i`` plus the drag as generalized forces give

    M_w(x) x_ddot + h_w(x, x_dot) = B tau,
    M_w = M + sum_i J_i^T R_i A R_i^T J_i + lambda_1 T^T T  (on the angles),
    h_w = C x_dot + sum_i J_i^T [R_i A R_i^T c_i + R_i (theta_dot_i (mu_t - mu_n) (u_n, u_t) + f_i)]
          + T^T [-(mu_t - mu_n) u_t u_n + lambda_2 theta_dot + lambda_3 theta_dot |theta_dot|],

with ``M``, ``C`` the ground model's (eq. 11), ``J_i`` the link Jacobians (eq. 19), ``c_i`` the
centripetal part of the link acceleration (``a_i = J_i x_ddot + c_i``) and
``-(mu_t - mu_n) u_t u_n`` the Munk moment. Unlike the ground model, ``M_w`` couples the
CM to the angles (the added mass is anisotropic), so the CM accelerations depend on the joint
accelerations too.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from dataclasses import replace as _replace

import numpy as np

from . import dynamics
from .dynamics import PartialLinearization
from .friction import NoFriction
from .kinematics import (
    angle_map,
    centre_offsets,
    link_angles,
    link_jacobians,
    link_positions,
    link_velocities,
)
from .robot import SnakeRobot

#: density of fresh water, kg/m^3
WATER_DENSITY = 1000.0


def _nonnegative(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number (got {value!r})")
    value = float(value)
    if not math.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be finite and >= 0 (got {value})")
    return value


@dataclass(frozen=True)
class FluidModel:
    """Fluid coefficients of one link and the current (SI units, per link).

    Parameters
    ----------
    added_mass_t, added_mass_n : float
        Added mass along and across the link, ``mu_t``, ``mu_n``, kg.
    added_inertia : float
        Added moment of inertia ``lambda_1``, kg m^2.
    ct, cn : float
        Linear drag along and across the link, N s/m.
    ct_quad, cn_quad : float
        Quadratic drag along and across the link, N s^2/m^2 (force ``c u |u|``).
    rot_linear, rot_quad : float
        Linear and quadratic rotational drag ``lambda_2`` (N m s), ``lambda_3`` (N m s^2).
    current : tuple of float
        Constant current ``(V_x, V_y)`` in the world frame, m/s.
    munk_moment : bool
        Keep the Munk moment ``-(mu_n - mu_t) u_t u_n`` that the fluid's kinetic energy
        implies (True, energy-consistent). False drops it, as the fluid torque
        ``-lambda_1 theta_ddot - lambda_2 theta_dot - lambda_3 theta_dot |theta_dot|`` is
        written in Kelasidi et al. (2014).
    """

    added_mass_t: float = 0.0
    added_mass_n: float = 0.0
    added_inertia: float = 0.0
    ct: float = 0.0
    cn: float = 0.0
    ct_quad: float = 0.0
    cn_quad: float = 0.0
    rot_linear: float = 0.0
    rot_quad: float = 0.0
    current: tuple[float, float] = (0.0, 0.0)
    munk_moment: bool = True

    def __post_init__(self):
        for name in ("added_mass_t", "added_mass_n", "added_inertia", "ct", "cn", "ct_quad", "cn_quad",
                     "rot_linear", "rot_quad"):  # fmt: skip
            object.__setattr__(self, name, _nonnegative(name, getattr(self, name)))
        current = tuple(float(v) for v in self.current)
        if len(current) != 2 or not all(math.isfinite(v) for v in current):
            raise ValueError(f"current must be two finite numbers (got {self.current!r})")
        object.__setattr__(self, "current", current)
        object.__setattr__(self, "munk_moment", bool(self.munk_moment))

    @classmethod
    def from_geometry(
        cls, half_length: float, a: float, b: float, *, density: float = WATER_DENSITY, c_f: float = 0.03,
        c_d: float = 2.0, c_a: float = 1.0, c_m: float = 1.0, current=(0.0, 0.0), drag: str = "quadratic",
        added_inertia_rule: str = "kelasidi", tangential_added_mass: float = 0.0, munk_moment: bool = True,
    ) -> FluidModel:  # fmt: skip
        """The coefficient rules of Kelasidi et al. (ICRA 2014, Robotics and Biomimetics 2015) for a
        link of elliptic section.

        ``c_t = 1/2 rho pi C_f (a + b)/2 2l``, ``c_n = 1/2 rho C_D 2a 2l``,
        ``mu_n = rho pi C_A a^2 2l``, ``lambda_1 = rho pi C_M (a^2 - b^2)^2 l^3 / 12``,
        ``lambda_2 = rho pi C_f (a + b) l^3 / 6``, ``lambda_3 = rho pi C_f (a + b) l^4 / 8``
        (``mu_t = 0`` there). ``a`` is the semi-axis in the plane of motion (across the link),
        ``b`` the other one.

        Parameters
        ----------
        half_length : float
            Half link length ``l``, m.
        a, b : float
            Semi-axes of the cross-section, m.
        density : float
            Fluid density ``rho``, kg/m^3.
        c_f, c_d, c_a, c_m : float
            Skin-friction, normal drag, added-mass and added-inertia coefficients.
        current : tuple of float
            ``(V_x, V_y)``, m/s.
        drag : {"quadratic", "linear", "both"}
            Where ``c_t``, ``c_n`` go: the quadratic drag (their units, N s^2/m^2), the linear
            drag (numerically the same values as N s/m, the low-speed use of the same
            coefficients), or both.
        added_inertia_rule : {"kelasidi", "strip"}
            ``lambda_1`` as published (the added inertia of the elliptic section, zero for a
            circle), or strip theory over the link's length, ``mu_n l^2 / 3``.
        tangential_added_mass : float
            ``mu_t``, kg (0 in the published rules).
        munk_moment : bool
            See :class:`FluidModel`.

        Returns
        -------
        FluidModel
        """
        if drag not in ("quadratic", "linear", "both"):
            raise ValueError(f"drag must be 'quadratic', 'linear' or 'both' (got {drag!r})")
        if added_inertia_rule not in ("kelasidi", "strip"):
            raise ValueError(f"added_inertia_rule must be 'kelasidi' or 'strip' (got {added_inertia_rule!r})")
        l, rho = float(half_length), float(density)
        ct = 0.5 * rho * math.pi * c_f * (a + b) / 2.0 * 2.0 * l
        cn = 0.5 * rho * c_d * 2.0 * a * 2.0 * l
        mu_n = rho * math.pi * c_a * a**2 * 2.0 * l
        if added_inertia_rule == "kelasidi":
            lam1 = rho * math.pi * c_m * (a**2 - b**2) ** 2 * l**3 / 12.0
        else:
            lam1 = mu_n * l**2 / 3.0
        lin = drag in ("linear", "both")
        quad = drag in ("quadratic", "both")
        return cls(
            added_mass_t=tangential_added_mass, added_mass_n=mu_n, added_inertia=lam1,
            ct=ct if lin else 0.0, cn=cn if lin else 0.0, ct_quad=ct if quad else 0.0,
            cn_quad=cn if quad else 0.0, rot_linear=rho * math.pi * c_f * (a + b) * l**3 / 6.0,
            rot_quad=rho * math.pi * c_f * (a + b) * l**4 / 8.0, current=current, munk_moment=munk_moment,
        )  # fmt: skip

    def replace(self, **changes) -> FluidModel:
        """A copy with some coefficients changed (validated again).

        Parameters
        ----------
        **changes
            New field values by name.

        Returns
        -------
        FluidModel
        """
        return _replace(self, **changes)

    @property
    def has_drag(self) -> bool:
        """True when any drag coefficient is nonzero."""
        return any(
            v > 0 for v in (self.ct, self.cn, self.ct_quad, self.cn_quad, self.rot_linear, self.rot_quad)
        )


@dataclass(frozen=True)
class UnderwaterSnake(SnakeRobot):
    """A :class:`~snakepath.model.SnakeRobot` swimming: the same links, coordinates and
    kinematics, the fluid forces of :class:`FluidModel` in place of ground friction.

    Parameters
    ----------
    n_links, mass, half_length, inertia
        As for :class:`~snakepath.model.SnakeRobot` (``mass``: the link's own mass, kg).
    friction : FrictionModel
        Must be :class:`~snakepath.model.NoFriction` (the fluid replaces the ground).
    fluid : FluidModel
        The per-link fluid coefficients and the current.
    """

    fluid: FluidModel = field(default_factory=FluidModel)

    def __post_init__(self):
        super().__post_init__()
        if type(self.friction) is not NoFriction:
            raise ValueError("an UnderwaterSnake has no ground friction: friction must be NoFriction()")
        if not isinstance(self.fluid, FluidModel):
            raise TypeError(f"fluid must be a FluidModel (got {self.fluid!r})")

    @classmethod
    def kelasidi(cls, current=(0.0, 0.0), **rules) -> UnderwaterSnake:
        """The simulated robot of Kelasidi et al. (T-RO 2017 and earlier): N = 10, m = 0.6597 kg,
        l = 0.07 m, J = m l^2 / 3, semi-axes a = 0.03 m, b = 0.05 m, C_f = 0.03, C_D = 2,
        C_A = 1, C_M = 1, rho = 1000 kg/m^3 (values as we recall them; see docs/underwater.md).

        Parameters
        ----------
        current : tuple of float
            ``(V_x, V_y)``, m/s.
        **rules
            Passed to :meth:`FluidModel.from_geometry`.

        Returns
        -------
        UnderwaterSnake
        """
        m, l = 0.6597, 0.07
        fluid = FluidModel.from_geometry(l, 0.03, 0.05, current=current, **rules)
        return cls(10, m, l, m * l * l / 3.0, NoFriction(), fluid)

    @classmethod
    def paper_sized(cls, current=(0.0, 0.0), **rules) -> UnderwaterSnake:
        """Section V's robot of the ground paper (N = 4, m = 0.5 kg, l = 0.15 m, J = 0.0016
        kg m^2) in water, a circular section of radius 0.03 m, Kelasidi's rules.

        Parameters
        ----------
        current : tuple of float
            ``(V_x, V_y)``, m/s.
        **rules
            Passed to :meth:`FluidModel.from_geometry`.

        Returns
        -------
        UnderwaterSnake
        """
        fluid = FluidModel.from_geometry(0.15, 0.03, 0.03, current=current, **rules)
        return cls(4, 0.5, 0.15, 0.0016, NoFriction(), fluid)

    # -- dynamics (overrides) ------------------------------------------------------------
    def mass_matrix(self, x) -> np.ndarray:
        """``M_w(x)``, body plus added mass (module docstring), shape (N+2, N+2).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.

        Returns
        -------
        ndarray, shape (N+2, N+2)
        """
        return mass_matrix(self.check_state(x), self)

    def bias_forces(self, x, xdot) -> np.ndarray:
        """``h_w`` with ``M_w xddot + h_w = B tau``, shape (N+2,).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (N+2,)
        """
        return bias_forces(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def friction_forces(self, x, xdot) -> np.ndarray:
        """The drag part of ``h_w`` (the fluid's dissipative generalized forces, negated), (N+2,).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (N+2,)
        """
        return drag_forces(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def friction_power(self, x, xdot) -> float:
        """Power of the drag relative to the water, W (<= 0), :func:`drag_power`.

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        float
            W.
        """
        return drag_power(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def coriolis_forces(self, x, xdot) -> np.ndarray:
        """The velocity terms of ``h_w`` without the drag, shape (N+2,).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (N+2,)
        """
        x, xdot = self.check_state(x), self.check_state(xdot, "xdot")
        return bias_forces(x, xdot, self) - drag_forces(x, xdot, self)

    def forward_dynamics(self, x, xdot, tau, generalized_force=None) -> np.ndarray:
        """``xddot = M_w^{-1} (B tau + Q - h_w)``, shape (N+2,).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        tau : array_like, shape (N-1,)
            Joint torques, N m.
        generalized_force : array_like, shape (N+2,), optional
            An external generalized force ``Q`` (e.g. a push on the CM), N m and N.

        Returns
        -------
        ndarray, shape (N+2,)
        """
        x, xdot = self.check_state(x), self.check_state(xdot, "xdot")
        n = self.n_links
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (n - 1,):
            raise ValueError(f"tau must have shape ({n - 1},) for {n} links (got {tau.shape})")
        rhs = -bias_forces(x, xdot, self)
        rhs[: n - 1] += tau
        if generalized_force is not None:
            rhs += np.asarray(generalized_force, dtype=float)
        return np.linalg.solve(mass_matrix(x, self), rhs)

    def inverse_dynamics(self, x, xdot, xddot) -> np.ndarray:
        """Generalized force ``M_w xddot + h_w``, shape (N+2,).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        xddot : array_like, shape (N+2,)
            Accelerations, rad/s^2 and m/s^2.

        Returns
        -------
        ndarray, shape (N+2,)
        """
        x, xdot = self.check_state(x), self.check_state(xdot, "xdot")
        return mass_matrix(x, self) @ self.check_state(xddot, "xddot") + bias_forces(x, xdot, self)

    def partial_linearization(self, x, xdot) -> PartialLinearization:
        """``(f_theta, f_x, f_y, beta)`` of eq. (26)-(30) on the fluid model: the drift
        ``-m22^{-1} h2`` and the first row of ``-m22^{-1} m21`` (``m22`` is a full 3 x 3 here).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        PartialLinearization
        """
        _, _, m21, m22, _, h2 = _blocks(self.check_state(x), self.check_state(xdot, "xdot"), self)
        drift = -np.linalg.solve(m22, h2)
        coupling = -np.linalg.solve(m22, m21)
        return PartialLinearization(float(drift[0]), float(drift[1]), float(drift[2]), coupling[0].copy())

    def linearizing_torque(self, x, xdot, vartheta) -> np.ndarray:
        """Joint torques of eq. (24) on the fluid model giving ``q_a_ddot = vartheta``, (N-1,).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        vartheta : array_like, shape (N-1,)
            Commanded joint accelerations, rad/s^2.

        Returns
        -------
        ndarray, shape (N-1,)
            N m.
        """
        m11, m12, m21, m22, h1, h2 = _blocks(self.check_state(x), self.check_state(xdot, "xdot"), self)
        schur = m11 - m12 @ np.linalg.solve(m22, m21)
        return schur @ np.asarray(vartheta, dtype=float) - m12 @ np.linalg.solve(m22, h2) + h1

    def kinetic_energy(self, x, xdot) -> float:
        """Body plus fluid kinetic energy, relative to the water, J (:func:`kinetic_energy`).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        float
            J.
        """
        return kinetic_energy(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def linear_momentum(self, xdot, x=None) -> np.ndarray:
        """Linear impulse of body and fluid, ``N m p_dot + sum_i R_i A R_i^T (v_i - V_c)``, (2,).

        Conserved without drag (with or without a current). Needs ``x`` when there is added mass.

        Parameters
        ----------
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        x : array_like, shape (N+2,), optional
            State; required when the fluid has added mass.

        Returns
        -------
        ndarray, shape (2,)
            kg m/s.
        """
        xdot = self.check_state(xdot, "xdot")
        if x is None:
            if self.fluid.added_mass_t or self.fluid.added_mass_n:
                raise ValueError("the linear impulse with added mass depends on x: pass x")
            x = np.zeros_like(xdot)
        return linear_impulse(self.check_state(x), xdot, self)

    def angular_momentum(self, x, xdot) -> float:
        """Angular impulse of body and fluid about the world origin, kg m^2/s (no current).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        float
            kg m^2/s.
        """
        return angular_impulse(self.check_state(x), self.check_state(xdot, "xdot"), self)


# ---------------------------------------------------------------------------------------
# The readable model (functions of (x, xdot, robot))
# ---------------------------------------------------------------------------------------
def _added_mass_world(theta: np.ndarray, fluid: FluidModel) -> np.ndarray:
    """``R_i A R_i^T`` per link, shape (N, 2, 2)."""
    c, s = np.cos(theta), np.sin(theta)
    mt, mn = fluid.added_mass_t, fluid.added_mass_n
    out = np.empty(theta.shape + (2, 2))
    out[..., 0, 0] = mt * c * c + mn * s * s
    out[..., 1, 1] = mt * s * s + mn * c * c
    out[..., 0, 1] = out[..., 1, 0] = (mt - mn) * c * s
    return out


def relative_link_velocities(x: np.ndarray, xdot: np.ndarray, robot) -> tuple[np.ndarray, np.ndarray]:
    """Link velocities relative to the current in each link's frame, ``u = R_i^T (v_i - V_c)``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        The robot (its ``fluid.current``).

    Returns
    -------
    u_t, u_n : ndarray, shape (N,)
        Along and across each link, m/s.
    """
    theta = link_angles(x)
    w = link_velocities(x, xdot, robot.half_length) - np.asarray(robot.fluid.current)
    c, s = np.cos(theta), np.sin(theta)
    return c * w[:, 0] + s * w[:, 1], -s * w[:, 0] + c * w[:, 1]


def link_drag(u_t: np.ndarray, u_n: np.ndarray, fluid: FluidModel) -> tuple[np.ndarray, np.ndarray]:
    """Drag vector of each link in its frame, pointing along the relative velocity it resists.

    Parameters
    ----------
    u_t, u_n : ndarray, shape (N,)
        Relative velocity along and across each link, m/s.
    fluid : FluidModel
        The coefficients.

    Returns
    -------
    f_t, f_n : ndarray, shape (N,)
        N; the force on the link is ``-R_i (f_t, f_n)``.
    """
    f_t = fluid.ct * u_t + fluid.ct_quad * u_t * np.abs(u_t)
    f_n = fluid.cn * u_n + fluid.cn_quad * u_n * np.abs(u_n)
    return f_t, f_n


def mass_matrix(x: np.ndarray, robot) -> np.ndarray:
    """``M_w = M + sum_i J_i^T R_i A R_i^T J_i + lambda_1 T^T T`` (angles), shape (N+2, N+2).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    ndarray, shape (N+2, N+2)
    """
    x = np.asarray(x, dtype=float)
    n = robot.n_links
    M = dynamics.mass_matrix(x, robot)
    jac = link_jacobians(x, robot.half_length)
    added = _added_mass_world(link_angles(x), robot.fluid)
    M += np.einsum("iak,iab,ibl->kl", jac, added, jac)
    T = angle_map(n)
    M[:n, :n] += robot.fluid.added_inertia * (T.T @ T)
    return M


def _centripetal(theta: np.ndarray, dtheta: np.ndarray, half_length: float) -> np.ndarray:
    """``c_i = a_i - J_i x_ddot = -l sum_j K_ij dtheta_j^2 (cos theta_j, sin theta_j)``, (N, 2)."""
    K = centre_offsets(len(theta))
    w = dtheta**2
    return -half_length * np.stack([K @ (w * np.cos(theta)), K @ (w * np.sin(theta))], axis=-1)


def _generalize(x: np.ndarray, forces: np.ndarray, torques: np.ndarray, robot) -> np.ndarray:
    """``sum_i J_i^T F_i + T^T tau_i``: world forces at the link centres and link torques."""
    n = robot.n_links
    out = np.zeros(n + 2)
    out += np.einsum("iak,ia->k", link_jacobians(x, robot.half_length), forces)
    out[:n] += angle_map(n).T @ torques
    return out


def drag_forces(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """The drag's share of ``h_w`` (minus the dissipative generalized force), shape (N+2,).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    ndarray, shape (N+2,)
    """
    x, xdot = np.asarray(x, dtype=float), np.asarray(xdot, dtype=float)
    fl = robot.fluid
    theta, dtheta = link_angles(x), link_angles(xdot)
    c, s = np.cos(theta), np.sin(theta)
    u_t, u_n = relative_link_velocities(x, xdot, robot)
    f_t, f_n = link_drag(u_t, u_n, fl)
    forces = np.stack([c * f_t - s * f_n, s * f_t + c * f_n], axis=-1)
    torques = fl.rot_linear * dtheta + fl.rot_quad * dtheta * np.abs(dtheta)
    return _generalize(x, forces, torques, robot)


def bias_forces(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """``h_w`` (module docstring) so that ``M_w x_ddot + h_w = B tau``, shape (N+2,).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    ndarray, shape (N+2,)
    """
    x, xdot = np.asarray(x, dtype=float), np.asarray(xdot, dtype=float)
    fl = robot.fluid
    theta, dtheta = link_angles(x), link_angles(xdot)
    c, s = np.cos(theta), np.sin(theta)
    u_t, u_n = relative_link_velocities(x, xdot, robot)
    dm = fl.added_mass_t - fl.added_mass_n
    # d/dt of the fluid impulse R A R^T u, less its J x_ddot part: R A R^T c_i + theta_dot R (S A - A S) u
    added = _added_mass_world(theta, fl)
    forces = np.einsum("iab,ib->ia", added, _centripetal(theta, dtheta, robot.half_length))
    g_t, g_n = dtheta * dm * u_n, dtheta * dm * u_t
    forces += np.stack([c * g_t - s * g_n, s * g_t + c * g_n], axis=-1)
    torques = -dm * u_t * u_n if fl.munk_moment else np.zeros_like(theta)
    h = dynamics.coriolis_forces(x, xdot, robot) + _generalize(x, forces, torques, robot)
    return h + drag_forces(x, xdot, robot)


def _blocks(x, xdot, robot):
    n = robot.n_links
    M = mass_matrix(x, robot)
    h = bias_forces(x, xdot, robot)
    a, u = slice(0, n - 1), slice(n - 1, n + 2)
    return M[a, a], M[a, u], M[u, a], M[u, u], h[a], h[u]


def drag_power(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """Power of the drag in the water's frame, ``-sum_i (f_i . u_i + tau_d,i theta_dot_i)``, W.

    Never positive. Without a current it equals ``-drag_forces . x_dot``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    float
        W, ``<= 0``.
    """
    fl = robot.fluid
    dtheta = link_angles(np.asarray(xdot, dtype=float))
    u_t, u_n = relative_link_velocities(x, xdot, robot)
    f_t, f_n = link_drag(u_t, u_n, fl)
    rot = fl.rot_linear * dtheta**2 + fl.rot_quad * np.abs(dtheta) ** 3
    return -float(np.sum(f_t * u_t + f_n * u_n + rot))


def kinetic_energy(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """``T_body + sum_i T_f,i``: the body's kinetic energy plus the fluid's (relative velocity), J.

    Without a current and drag it is conserved (torque-free).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    float
        J.
    """
    fl = robot.fluid
    dtheta = link_angles(np.asarray(xdot, dtype=float))
    u_t, u_n = relative_link_velocities(x, xdot, robot)
    fluid = 0.5 * float(
        np.sum(fl.added_mass_t * u_t**2 + fl.added_mass_n * u_n**2 + fl.added_inertia * dtheta**2)
    )
    return dynamics.kinetic_energy_direct(x, xdot, robot) + fluid


def jacobi_integral(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """``x_dot . dL/dx_dot - L``, J: conserved without drag even in a current.

    ``= T_body + 1/2 lambda_1 sum theta_dot^2 + 1/2 sum_i (v_i^T A_i v_i - V_c^T A_i V_c)``
    with ``A_i = R_i A R_i^T``; equal to :func:`kinetic_energy` when there is no current.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    float
        J.
    """
    fl = robot.fluid
    theta, dtheta = link_angles(x), link_angles(np.asarray(xdot, dtype=float))
    added = _added_mass_world(theta, fl)
    v = link_velocities(x, xdot, robot.half_length)
    vc = np.asarray(fl.current)
    quad = np.einsum("ia,iab,ib->", v, added, v) - np.einsum("a,iab,b->", vc, added, vc)
    body = dynamics.kinetic_energy_direct(x, xdot, robot)
    return body + 0.5 * fl.added_inertia * float(np.sum(dtheta**2)) + 0.5 * float(quad)


def linear_impulse(x: np.ndarray, xdot: np.ndarray, robot) -> np.ndarray:
    """``dL/dp_dot = N m p_dot + sum_i R_i A R_i^T (v_i - V_c)``, kg m/s, shape (2,).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    ndarray, shape (2,)
    """
    n = robot.n_links
    xdot = np.asarray(xdot, dtype=float)
    w = link_velocities(x, xdot, robot.half_length) - np.asarray(robot.fluid.current)
    added = _added_mass_world(link_angles(x), robot.fluid)
    return n * robot.mass * xdot[n : n + 2] + np.einsum("iab,ib->a", added, w)


def angular_impulse(x: np.ndarray, xdot: np.ndarray, robot) -> float:
    """Angular impulse of body and fluid about the origin, kg m^2/s (conserved without drag
    and current): ``sum_i p_i x (m v_i + R_i A R_i^T v_i) + (J + lambda_1) theta_dot_i``.

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : array_like, shape (N+2,)
        Its time derivative, rad/s and m/s.
    robot : UnderwaterSnake
        Body and fluid parameters.

    Returns
    -------
    float
    """
    p = link_positions(x, robot.half_length)
    v = link_velocities(x, xdot, robot.half_length)
    added = _added_mass_world(link_angles(x), robot.fluid)
    mom = robot.mass * v + np.einsum("iab,ib->ia", added, v)
    dtheta = link_angles(np.asarray(xdot, dtype=float))
    spin = (robot.inertia + robot.fluid.added_inertia) * dtheta.sum()
    return float(np.sum(p[:, 0] * mom[:, 1] - p[:, 1] * mom[:, 0]) + spin)


def is_underwater(robot) -> bool:
    """True when ``robot`` swims (an :class:`UnderwaterSnake`).

    Parameters
    ----------
    robot : SnakeRobot
        Any robot.

    Returns
    -------
    bool
    """
    return isinstance(robot, UnderwaterSnake)
