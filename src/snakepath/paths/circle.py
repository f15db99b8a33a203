"""Circles and circular arcs, in either direction, with a closed-form projection."""

from __future__ import annotations

import math

import numpy as np

from .base import Projection
from .finite import FinitePath


class Circle(FinitePath):
    """Circle (``sweep=None``, closed, loops) or arc of ``sweep`` rad (open, stops).

    Parameters
    ----------
    center : (2,) m
    radius : float
        ``R`` > 0, m.
    clockwise : bool
        Direction of travel; counter-clockwise (curvature ``+1/R``) by default.
    start_angle : float
        Polar angle, seen from the centre, of the point ``s = 0``, rad.
    sweep : float, optional
        Angle swept by an arc, rad, ``0 < sweep``; a full closed circle if omitted.

    ``s`` runs along the direction of travel: polar angle ``phi(s) = start_angle + d s / R``
    with ``d = +1`` (counter-clockwise) or ``-1``; tangent angle ``gamma = phi + d pi/2``;
    cross-track error ``e = d (R - |p - center|)`` (positive to the left of travel, so inside a
    counter-clockwise circle).
    """

    def __init__(self, center=(0.0, 0.0), radius=1.0, clockwise=False, start_angle=0.0, sweep=None):
        center = tuple(float(v) for v in center)
        if len(center) != 2 or not all(map(math.isfinite, center)):
            raise ValueError(f"center must be two finite numbers (got {center!r})")
        radius = float(radius)
        if not (math.isfinite(radius) and radius > 0):
            raise ValueError(f"radius must be finite and > 0 (got {radius})")
        if not math.isfinite(float(start_angle)):
            raise ValueError(f"start_angle must be finite (got {start_angle})")
        if sweep is not None and not (math.isfinite(float(sweep)) and float(sweep) > 0):
            raise ValueError(f"sweep must be finite and > 0 (got {sweep})")
        self.center = center
        self.radius = radius
        self.clockwise = bool(clockwise)
        self.start_angle = float(start_angle)
        self.sweep = None if sweep is None else float(sweep)
        self.closed = sweep is None
        self.direction = -1.0 if clockwise else 1.0
        self.length = radius * (2 * math.pi if sweep is None else self.sweep)
        self.turning = self.direction * 2 * math.pi if self.closed else self.direction * self.sweep
        self.search_window = 0.25 * math.pi * radius

    def __repr__(self):
        return (
            f"Circle(center={self.center}, radius={self.radius}, clockwise={self.clockwise}, "
            f"start_angle={self.start_angle}, sweep={self.sweep})"
        )

    def __eq__(self, other):
        return isinstance(other, Circle) and repr(self) == repr(other)

    __hash__ = None  # mutable-looking attributes; equality by value only

    def _core(self, s):
        d, R = self.direction, self.radius
        phi = self.start_angle + d * s / R
        return (
            self.center[0] + R * math.cos(phi),
            self.center[1] + R * math.sin(phi),
            phi + d * math.pi / 2,
            d / R,
            0.0,
        )

    def _eval(self, s):
        if self.closed:  # analytic for every s: no lap bookkeeping needed
            return self._core(float(s))
        return super()._eval(s)

    def project(self, p, s_hint=None):
        """Closed form: the polar angle of ``p``; the lap (closed) or the arc (open) nearest
        ``s_hint`` is chosen, so the tracked ``s`` never jumps by a lap."""
        p = np.asarray(p, dtype=float)
        d, R = self.direction, self.radius
        dx, dy = p[0] - self.center[0], p[1] - self.center[1]
        r = math.hypot(dx, dy)
        if r == 0.0:  # every point is closest: stay at the hint
            s = float(s_hint) if s_hint is not None else 0.0
            return self._projection(p, s)
        s0 = d * R * (math.atan2(dy, dx) - self.start_angle)
        lap = 2 * math.pi * R
        if self.closed:
            ref = float(s_hint) if s_hint is not None else 0.5 * lap
            s = s0 + lap * round((ref - s0) / lap)
            return Projection(
                float(s), float(d * (R - r)), self.start_angle + d * s / R + d * math.pi / 2, d / R, 0.0
            )
        # open arc: the polar candidate nearest the arc, or the tangent extension past an end
        s = s0 - lap * math.floor(s0 / lap)  # in [0, lap)
        if s > self.length:
            s = self.length if (s - self.length) < (lap - s) else 0.0
            return super().project(p, s)  # Newton along the end extension
        if s_hint is not None and abs(s - s_hint) > self.search_window:
            return super().project(p, s_hint)
        return self._projection(p, s)
