"""Anisotropic ground friction, eq. (12)-(17) of the paper.

A friction model maps each link's velocity in its own frame ``(v_t, v_n)`` (eq. 13) to the
friction vector ``f^{link,i}`` of eq. (14)-(16). Following the paper,
that vector points *along* the velocity it resists; the force acting on link ``i`` is
``-R_i f^{link,i}``, which is why ``tau_f`` is subtracted in eq. (10)-(11).

To write a new law, subclass :class:`FrictionModel` and implement :meth:`link_forces`;
nothing in the dynamics needs to change. Models add: ``ViscousFriction(...) +
CoulombFriction(...)`` is a :class:`FrictionSum`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

STANDARD_GRAVITY = 9.81  # m/s^2


def _check_coefficient(name: str, value: float, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name} must be a real number (got {value!r})")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite (got {value})")
    if positive and value <= 0:
        raise ValueError(f"{name} must be > 0 (got {value})")
    if value < 0:
        raise ValueError(f"{name} must be >= 0 (got {value})")
    return value


class FrictionModel(ABC):
    """Extension point: the friction vector of every link in its own frame.

    Subclasses must be immutable and return friction that never injects energy, i.e.
    ``f_t * v_t + f_n * v_n >= 0`` for every link (the tests check this property for the
    built-in models).
    """

    @abstractmethod
    def link_forces(
        self, v_tangential: np.ndarray, v_normal: np.ndarray, link_mass: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Friction vector ``(f_t, f_n)`` of each link, eq. (14)-(16).

        Parameters
        ----------
        v_tangential, v_normal : ndarray, shape (..., N)
            Link centre velocity along and across each link, m/s (eq. 13).
        link_mass : float
            Mass ``m`` of one link, kg, for laws that need the normal load ``m g`` (Coulomb).

        Returns
        -------
        f_t, f_n : ndarray, shape (..., N)
            Friction components in N, pointing along the velocity they oppose.
        """

    def __add__(self, other: FrictionModel) -> FrictionSum:
        if not isinstance(other, FrictionModel):
            return NotImplemented
        left = self.models if isinstance(self, FrictionSum) else (self,)
        right = other.models if isinstance(other, FrictionSum) else (other,)
        return FrictionSum(left + right)

    @property
    def is_smooth(self) -> bool:
        """True when the law is continuous in the velocities (safe for adaptive ODE solvers)."""
        return True


@dataclass(frozen=True)
class NoFriction(FrictionModel):
    """No ground contact forces: the frictionless snake of the conservation tests."""

    def link_forces(self, v_tangential, v_normal, link_mass):
        return np.zeros_like(v_tangential), np.zeros_like(v_normal)


@dataclass(frozen=True)
class ViscousFriction(FrictionModel):
    """Anisotropic viscous friction, eq. (16): ``f = [c_t v_t, c_n v_n]``.

    Parameters
    ----------
    ct, cn : float
        Tangential and normal viscous coefficients, N s/m (>= 0).
    """

    ct: float
    cn: float

    def __post_init__(self):
        object.__setattr__(self, "ct", _check_coefficient("ct", self.ct))
        object.__setattr__(self, "cn", _check_coefficient("cn", self.cn))

    def link_forces(self, v_tangential, v_normal, link_mass):
        return self.ct * v_tangential, self.cn * v_normal


@dataclass(frozen=True)
class CoulombFriction(FrictionModel):
    """Anisotropic Coulomb friction, eq. (15): ``f = m g [mu_t sgn(v_t), mu_n sgn(v_n)]``.

    ``smoothing = 0`` is the exact sign law (``sgn(0) = 0``), discontinuous at zero velocity:
    adaptive ODE solvers crawl through it. ``smoothing = eps > 0`` replaces ``sgn(v)`` by
    ``tanh(v / eps)``, which differs from the sign by less than 2 % once ``|v| > 2.3 eps``,
    is odd and monotone (so it still dissipates), and is smooth.

    Parameters
    ----------
    mu_t, mu_n : float
        Tangential and normal Coulomb coefficients (>= 0, dimensionless).
    smoothing : float
        Velocity scale ``eps`` of the regularization, m/s (>= 0; 0 = exact sign).
    g : float
        Gravitational acceleration giving the normal load ``m g`` of a link, m/s^2.
    """

    mu_t: float
    mu_n: float
    smoothing: float = 0.0
    g: float = STANDARD_GRAVITY

    def __post_init__(self):
        object.__setattr__(self, "mu_t", _check_coefficient("mu_t", self.mu_t))
        object.__setattr__(self, "mu_n", _check_coefficient("mu_n", self.mu_n))
        object.__setattr__(self, "smoothing", _check_coefficient("smoothing", self.smoothing))
        object.__setattr__(self, "g", _check_coefficient("g", self.g, positive=True))

    def _sign(self, v):
        if self.smoothing == 0.0:
            return np.sign(v)
        return np.tanh(v / self.smoothing)

    def link_forces(self, v_tangential, v_normal, link_mass):
        weight = link_mass * self.g
        return (
            weight * self.mu_t * self._sign(v_tangential),
            weight * self.mu_n * self._sign(v_normal),
        )

    @property
    def is_smooth(self) -> bool:
        return self.smoothing > 0.0 or (self.mu_t == 0.0 and self.mu_n == 0.0)


@dataclass(frozen=True)
class FrictionSum(FrictionModel):
    """The sum of several friction laws, eq. (14) (``f = f_c + f_v``).

    Parameters
    ----------
    models : tuple of FrictionModel
        The laws added up (normally built with ``+``).
    """

    models: tuple[FrictionModel, ...]

    def __post_init__(self):
        models = tuple(self.models)
        for model in models:
            if not isinstance(model, FrictionModel):
                raise TypeError(f"FrictionSum takes FrictionModel instances (got {model!r})")
        object.__setattr__(self, "models", models)

    def link_forces(self, v_tangential, v_normal, link_mass):
        f_t = np.zeros_like(v_tangential)
        f_n = np.zeros_like(v_normal)
        for model in self.models:
            dt, dn = model.link_forces(v_tangential, v_normal, link_mass)
            f_t = f_t + dt
            f_n = f_n + dn
        return f_t, f_n

    @property
    def is_smooth(self) -> bool:
        return all(model.is_smooth for model in self.models)
