"""The robot: frozen, validated parameters, and the model methods of the public API."""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from . import dynamics, kinematics
from .friction import FrictionModel, NoFriction, ViscousFriction


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number (got {value!r})")
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be finite and > 0 (got {value})")
    return value


@dataclass(frozen=True)
class SnakeRobot:
    """A wheel-less planar snake of ``n_links`` identical links (Section II of the paper).

    Parameters
    ----------
    n_links : int
        Number of links N (>= 2). Link N is the head, link 1 the tail.
    mass : float
        Mass m of one link, kg.
    half_length : float
        Half link length l, m (links are 2l long).
    inertia : float
        Moment of inertia J of one link about its own centre, kg m^2.
    friction : FrictionModel
        Ground friction law (eq. 12-17); :class:`NoFriction` by default.

    Notes
    -----
    States use the paper's layout ``x = [q_1 .. q_{N-1}, theta_N, p_x, p_y]`` with
    ``(p_x, p_y)`` the centre of mass; ``xdot`` is its time derivative.
    """

    n_links: int
    mass: float
    half_length: float
    inertia: float
    friction: FrictionModel = field(default_factory=NoFriction)

    def __post_init__(self):
        n = self.n_links
        if isinstance(n, bool) or not isinstance(n, numbers.Integral):
            raise TypeError(f"n_links must be an integer (got {n!r})")
        if n < 2:
            raise ValueError(f"n_links must be >= 2 (got {n})")
        object.__setattr__(self, "n_links", int(n))
        object.__setattr__(self, "mass", _positive("mass", self.mass))
        object.__setattr__(self, "half_length", _positive("half_length", self.half_length))
        object.__setattr__(self, "inertia", _positive("inertia", self.inertia))
        if not isinstance(self.friction, FrictionModel):
            raise TypeError(f"friction must be a FrictionModel (got {self.friction!r})")

    @classmethod
    def paper(cls) -> SnakeRobot:
        """Section V's robot: N=4, m=0.5 kg, l=0.15 m, J=0.0016 kg m^2, c_t=1, c_n=10.

        Returns
        -------
        SnakeRobot
            The robot of Section V.
        """
        return cls(4, 0.5, 0.15, 0.0016, ViscousFriction(ct=1.0, cn=10.0))

    def replace(self, **changes) -> SnakeRobot:
        """A copy with some parameters changed (validated again).

        Parameters
        ----------
        **changes
            New values of ``n_links``, ``mass``, ``half_length``, ``inertia`` or ``friction``.

        Returns
        -------
        SnakeRobot
        """
        return dataclasses.replace(self, **changes)

    # -- shapes -------------------------------------------------------------------------
    @property
    def n_coordinates(self) -> int:
        """N + 2, the length of ``x``."""
        return self.n_links + 2

    @property
    def total_mass(self) -> float:
        return self.n_links * self.mass

    @property
    def body_length(self) -> float:
        return 2.0 * self.half_length * self.n_links

    def check_state(self, x, name: str = "x") -> np.ndarray:
        """``x`` as a float array of shape (..., N+2), or a ValueError naming it.

        Parameters
        ----------
        x : array_like
            A state or a batch of states.
        name : str
            Name used in the error message.

        Returns
        -------
        ndarray, shape (..., N+2)
        """
        arr = np.asarray(x, dtype=float)
        if arr.shape[-1:] != (self.n_coordinates,):
            raise ValueError(
                f"{name} must have {self.n_coordinates} entries for {self.n_links} links "
                f"(got shape {arr.shape})"
            )
        return arr

    def straight_state(self, heading: float = 0.0, position=(0.0, 0.0)) -> np.ndarray:
        """A straight body (all q_i = 0) with head angle ``heading`` and CM at ``position``.

        Parameters
        ----------
        heading : float
            Head angle ``theta_N``, rad.
        position : tuple of float
            CM position ``(p_x, p_y)``, m.

        Returns
        -------
        ndarray, shape (N+2,)
            The state ``x``.
        """
        x = np.zeros(self.n_coordinates)
        x[self.n_links - 1] = heading
        x[self.n_links :] = position
        return x

    # -- kinematics ---------------------------------------------------------------------
    def link_angles(self, x) -> np.ndarray:
        """Absolute link angles (eq. 1), shape (..., N).

        Parameters
        ----------
        x : array_like, shape (N+2,) or (..., N+2)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.

        Returns
        -------
        ndarray, shape (..., N)
            rad.
        """
        return kinematics.link_angles(self.check_state(x))

    def link_positions(self, x) -> np.ndarray:
        """Link centres (eq. 2-8), shape (..., N, 2).

        Parameters
        ----------
        x : array_like, shape (N+2,) or (..., N+2)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.

        Returns
        -------
        ndarray, shape (..., N, 2)
            m.
        """
        return kinematics.link_positions(self.check_state(x), self.half_length)

    def link_velocities(self, x, xdot) -> np.ndarray:
        """Link centre velocities (eq. 4-5), shape (..., N, 2).

        Parameters
        ----------
        x : array_like, shape (N+2,) or (..., N+2)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.
        xdot : array_like, same shape as ``x``
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (..., N, 2)
            m/s.
        """
        return kinematics.link_velocities(
            self.check_state(x), self.check_state(xdot, "xdot"), self.half_length
        )

    def joint_positions(self, x) -> np.ndarray:
        """Tail tip, the N-1 joints and the head tip, shape (..., N+1, 2).

        Parameters
        ----------
        x : array_like, shape (N+2,) or (..., N+2)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.

        Returns
        -------
        ndarray, shape (..., N+1, 2)
            m.
        """
        return kinematics.joint_positions(self.check_state(x), self.half_length)

    def head_position(self, x) -> np.ndarray:
        """Head tip, the front end of link N.

        Parameters
        ----------
        x : array_like, shape (N+2,) or (..., N+2)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.

        Returns
        -------
        ndarray, shape (..., 2)
            m.
        """
        return kinematics.head_position(self.check_state(x), self.half_length)

    def tail_position(self, x) -> np.ndarray:
        """Tail tip, the rear end of link 1 (eq. 7-8).

        Parameters
        ----------
        x : array_like, shape (N+2,) or (..., N+2)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m, or a batch of them.

        Returns
        -------
        ndarray, shape (..., 2)
            m.
        """
        return kinematics.tail_position(self.check_state(x), self.half_length)

    def link_jacobians(self, x) -> np.ndarray:
        """Link-centre Jacobians (eq. 19), shape (N, 2, N+2).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.

        Returns
        -------
        ndarray, shape (N, 2, N+2)
        """
        return kinematics.link_jacobians(self.check_state(x), self.half_length)

    # -- dynamics -----------------------------------------------------------------------
    def mass_matrix(self, x) -> np.ndarray:
        """``M(q_a)`` (eq. 11), shape (N+2, N+2).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.

        Returns
        -------
        ndarray, shape (N+2, N+2)
        """
        return dynamics.mass_matrix(self.check_state(x), self)

    def coriolis_forces(self, x, xdot) -> np.ndarray:
        """``C(x, xdot) xdot`` (eq. 11), shape (N+2,).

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
        return dynamics.coriolis_forces(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def friction_forces(self, x, xdot) -> np.ndarray:
        """``tau_f`` (eq. 18), shape (N+2,).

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
        return dynamics.friction_forces(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def friction_power(self, x, xdot) -> float:
        """Power of the ground friction, W (<= 0).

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
        return dynamics.friction_power(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def bias_forces(self, x, xdot) -> np.ndarray:
        """``h`` with ``M(x) xddot + h = B tau``, shape (N+2,).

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
        return dynamics.bias_forces(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def forward_dynamics(self, x, xdot, tau) -> np.ndarray:
        """``xddot`` for joint torques ``tau`` (N-1,), shape (N+2,).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        tau : array_like, shape (N-1,)
            Joint torques, N m.

        Returns
        -------
        ndarray, shape (N+2,)
            ``xddot``.
        """
        return dynamics.forward_dynamics(self.check_state(x), self.check_state(xdot, "xdot"), tau, self)

    def inverse_dynamics(self, x, xdot, xddot) -> np.ndarray:
        """Generalized force ``M xddot + h``, shape (N+2,).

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
        return dynamics.inverse_dynamics(
            self.check_state(x), self.check_state(xdot, "xdot"), self.check_state(xddot, "xddot"), self
        )

    def partial_linearization(self, x, xdot) -> dynamics.PartialLinearization:
        """``(f_theta, f_x, f_y, beta)`` of eq. (26)-(30).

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
        return dynamics.partial_linearization(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def linearizing_torque(self, x, xdot, vartheta) -> np.ndarray:
        """Joint torques of eq. (24) giving ``q_a_ddot = vartheta``, shape (N-1,).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        vartheta : array_like, shape (N-1,)
            Commanded joint accelerations ``q_a_ddot`` (eq. 25), rad/s^2.

        Returns
        -------
        ndarray, shape (N-1,)
            N m.
        """
        return dynamics.linearizing_torque(
            self.check_state(x), self.check_state(xdot, "xdot"), vartheta, self
        )

    def kinetic_energy(self, x, xdot) -> float:
        """Kinetic energy (9), J.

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
        return dynamics.kinetic_energy(self.check_state(x), self.check_state(xdot, "xdot"), self)

    def linear_momentum(self, xdot) -> np.ndarray:
        """Total linear momentum ``N m p_dot``.

        Parameters
        ----------
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (2,)
            kg m/s.
        """
        return dynamics.linear_momentum(self.check_state(xdot, "xdot"), self)

    def angular_momentum(self, x, xdot) -> float:
        """Angular momentum about the world origin, kg m^2/s.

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
        return dynamics.angular_momentum(self.check_state(x), self.check_state(xdot, "xdot"), self)
