"""Path interface and the straight line of the paper (Section III, READING-NOTES 9).

A path is a curve ``c(s)`` parameterized by arc length ``s``. Its tangent angle ``gamma(s)``
is continuous (never wrapped to (-pi, pi]), so a closed path gains ``2 pi`` a lap and the
LOS reference built on it never jumps. The signed cross-track error is positive to the left
of the direction of travel: ``e = n(s*) . (p - c(s*))`` with ``n = (-sin gamma, cos gamma)``;
on the paper's x-axis this is ``p_y``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


class Projection(NamedTuple):
    """The closest path point to ``p``: arc length ``s``, signed cross-track error ``e`` (m),
    tangent angle ``gamma`` (rad), curvature ``kappa`` (1/m) and its derivative ``dkappa`` (1/m^2)."""

    s: float
    cross_track: float
    tangent_angle: float
    curvature: float
    dcurvature: float


class Path(ABC):
    """Extension point: implement :meth:`point`, :meth:`tangent_angle`, :meth:`curvature`
    and :meth:`project`; :attr:`length` is ``inf`` for unbounded paths."""

    length: float = math.inf
    closed: bool = False
    #: what happens at ``s = length``: ``"loop"`` (closed paths: ``s`` keeps growing, the
    #: tangent angle gains the total turning a lap) or ``"stop"`` (open paths: past an end
    #: the path continues along its end tangent, so the projection stays defined)
    end: str = "stop"
    #: True when the closest point is not unique over the whole plane, so that ``project``
    #: needs ``s_hint`` to stay on one branch (every path but the straight line)
    tracked: bool = True

    @abstractmethod
    def point(self, s: float) -> np.ndarray:
        """Point ``c(s)``, m, shape (2,)."""

    @abstractmethod
    def tangent_angle(self, s: float) -> float:
        """Continuous tangent angle ``gamma(s)``, rad."""

    @abstractmethod
    def curvature(self, s: float) -> float:
        """Signed curvature ``kappa(s) = d gamma / ds`` (positive turning left), 1/m."""

    def dcurvature(self, s: float) -> float:
        """``d kappa / ds``, 1/m^2 (zero unless overridden)."""
        return 0.0

    @abstractmethod
    def project(self, p: np.ndarray, s_hint: float | None = None) -> Projection:
        """Closest point to ``p``; ``s_hint`` keeps the search on the branch tracked so far."""

    def frame(self, s: float) -> tuple[np.ndarray, float, float, float]:
        """``(point, tangent_angle, curvature, dcurvature)`` at ``s`` in one call."""
        return self.point(s), self.tangent_angle(s), self.curvature(s), self.dcurvature(s)

    def sample(self, n: int = 400, s_max: float | None = None) -> np.ndarray:
        """``n`` points along the path for plotting, shape (n, 2)."""
        top = self.length if math.isfinite(self.length) else (s_max if s_max is not None else 10.0)
        return np.array([self.point(s) for s in np.linspace(0.0, top, n)])


@dataclass(frozen=True)
class StraightLine(Path):
    """The line through ``origin`` with direction ``angle`` (rad); the paper's x-axis by default.

    ``s`` is measured from ``origin`` and may be negative (the line is unbounded both ways).
    """

    origin: tuple[float, float] = (0.0, 0.0)
    angle: float = 0.0

    end = "extend"
    tracked = False

    def __post_init__(self):
        origin = tuple(float(v) for v in self.origin)
        if len(origin) != 2 or not all(map(math.isfinite, origin)):
            raise ValueError(f"origin must be two finite numbers (got {self.origin!r})")
        if not math.isfinite(float(self.angle)):
            raise ValueError(f"angle must be finite (got {self.angle!r})")
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "angle", float(self.angle))

    @property
    def _t(self):
        return np.array([math.cos(self.angle), math.sin(self.angle)])

    def point(self, s):
        return np.asarray(self.origin) + s * self._t

    def tangent_angle(self, s):
        return self.angle

    def curvature(self, s):
        return 0.0

    def project(self, p, s_hint=None):
        d = np.asarray(p, dtype=float) - np.asarray(self.origin)
        c, s_ = math.cos(self.angle), math.sin(self.angle)
        return Projection(float(c * d[0] + s_ * d[1]), float(-s_ * d[0] + c * d[1]), self.angle, 0.0, 0.0)

    def sample(self, n=400, s_max=None, s_min=0.0):
        top = s_max if s_max is not None else 10.0
        return np.array([self.point(s) for s in np.linspace(s_min, top, n)])
