"""Head-angle guidance: line-of-sight (eq. 44) on any path, and the reference filter (eq. 62)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..paths import Path, Projection, StraightLine


class LOSReference(NamedTuple):
    """LOS angle and its time derivatives, plus the projection it came from.

    ``path_rate`` is ``s_dot = t.p_dot / (1 - kappa e)`` (the speed of the projection along the
    path, m/s); ``state_rate`` the derivatives of the guidance's own states (empty for plain LOS).
    """

    angle: float
    rate: float
    acceleration: float
    projection: Projection
    path_rate: float = 0.0
    state_rate: tuple = ()


@dataclass(frozen=True)
class LOSGuidance:
    """``Phi_N = gamma(s*) - atan(e / Delta)`` (eq. 44; the path's tangent angle added for any
    path, READING-NOTES 9).

    Parameters
    ----------
    look_ahead : float
        ``Delta`` > 0, m.
    path : Path
        The desired path; the paper's x-axis by default.
    """

    look_ahead: float = 3.0
    path: Path = StraightLine()

    #: names of the guidance's own controller states (none for plain LOS)
    state_names = ()

    def initial_state(self, p, projection: Projection) -> np.ndarray:
        """Initial values of the guidance states (see :attr:`state_names`)."""
        return np.zeros(0)

    def __post_init__(self):
        if not (math.isfinite(self.look_ahead) and self.look_ahead > 0):
            raise ValueError(f"look_ahead must be finite and > 0 (got {self.look_ahead})")

    def angle(self, p, s_hint=None) -> tuple[float, Projection]:
        proj = self.path.project(p, s_hint)
        return proj.tangent_angle - math.atan(proj.cross_track / self.look_ahead), proj

    def reference(self, p, pdot, pddot, s_hint=None, state=None) -> LOSReference:
        """LOS angle with exact first and second time derivatives.

        With ``t, n`` the path tangent and normal at ``s*``: ``s_dot = t.p_dot / (1 - kappa e)``,
        ``e_dot = n.p_dot``, ``e_ddot = n.p_ddot - kappa s_dot t.p_dot``,
        ``gamma_dot = kappa s_dot``, ``gamma_ddot = kappa' s_dot^2 + kappa s_ddot``.
        """
        D = self.look_ahead
        phi, proj = self.angle(p, s_hint)
        e = proj.cross_track
        sdot, edot, eddot, gdot, gddot = path_kinematics(proj, pdot, pddot)
        r = D * D + e * e
        rate = gdot - D * edot / r
        acc = gddot - D * eddot / r + 2 * D * e * edot**2 / r**2
        return LOSReference(phi, rate, acc, proj, sdot)


def path_kinematics(proj: Projection, pdot, pddot) -> tuple[float, float, float, float, float]:
    """``(s_dot, e_dot, e_ddot, gamma_dot, gamma_ddot)`` of the projection ``proj`` of a point
    moving with velocity ``pdot`` and acceleration ``pddot`` (formulas in
    :meth:`LOSGuidance.reference`)."""
    e, g, k, dk = proj.cross_track, proj.tangent_angle, proj.curvature, proj.dcurvature
    t = np.array([math.cos(g), math.sin(g)])
    n = np.array([-math.sin(g), math.cos(g)])
    pdot = np.asarray(pdot, dtype=float)
    pddot = np.asarray(pddot, dtype=float)
    scale = 1.0 - k * e
    tv = float(t @ pdot)
    sdot = tv / scale
    edot = float(n @ pdot)
    eddot = float(n @ pddot) - k * sdot * tv
    sddot = ((k * sdot * edot + float(t @ pddot)) * scale + tv * (dk * sdot * e + k * edot)) / scale**2
    gdot = k * sdot
    gddot = dk * sdot**2 + k * sddot
    return sdot, edot, eddot, gdot, gddot


@dataclass(frozen=True)
class ReferenceFilter:
    """Second-order low-pass filter of eq. (62) for the head-angle reference.

    ``Omega_dot = [[0, 1], [-wn^2, -2 zeta wn]] Omega + [0, wn^2] Phi_N``; the controller uses
    ``Omega_1`` as the reference and ``Omega_2, Omega_2_dot`` as its derivatives (READING-NOTES 8).
    """

    natural_frequency: float = 0.8
    damping: float = 0.8

    def __post_init__(self):
        for name in ("natural_frequency", "damping"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0 (got {v})")

    def derivative(self, omega: np.ndarray, target: float) -> np.ndarray:
        wn, z = self.natural_frequency, self.damping
        return np.array([omega[1], -(wn**2) * omega[0] - 2 * z * wn * omega[1] + wn**2 * target])
