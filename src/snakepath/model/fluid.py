"""The fluid of the underwater snake: :class:`FluidModel`, the per-link added mass, drag and current."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from dataclasses import replace as _replace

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
