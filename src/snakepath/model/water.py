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

from dataclasses import dataclass, field

import numpy as np

from .dynamics import PartialLinearization
from .fluid import WATER_DENSITY, FluidModel
from .fluid import _nonnegative as _nonnegative
from .friction import NoFriction
from .robot import SnakeRobot
from .water_dynamics import (
    _added_mass_world as _added_mass_world,
)
from .water_dynamics import (
    _blocks,
    angular_impulse,
    bias_forces,
    drag_forces,
    drag_power,
    jacobi_integral,
    kinetic_energy,
    linear_impulse,
    link_drag,
    mass_matrix,
    relative_link_velocities,
)
from .water_dynamics import _centripetal as _centripetal
from .water_dynamics import _generalize as _generalize

__all__ = [
    "FluidModel",
    "UnderwaterSnake",
    "WATER_DENSITY",
    "angular_impulse",
    "bias_forces",
    "drag_forces",
    "drag_power",
    "is_underwater",
    "jacobi_integral",
    "kinetic_energy",
    "linear_impulse",
    "link_drag",
    "mass_matrix",
    "relative_link_velocities",
]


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
