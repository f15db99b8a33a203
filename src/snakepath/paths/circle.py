"""Circles and circular arcs, in either direction, with a closed-form projection
(:func:`snakepath.paths.kernels.path_project`)."""

from __future__ import annotations

import math

import numpy as np

from . import kernels
from .base import CompiledPath
from .finite import FinitePath


class Circle(CompiledPath, FinitePath):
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

    Notes
    -----
    ``s`` runs along the direction of travel: polar angle ``phi(s) = start_angle + d s / R``
    with ``d = +1`` (counter-clockwise) or ``-1``; tangent angle ``gamma = phi + d pi/2``;
    cross-track error ``e = d (R - |p - center|)`` (positive to the left of travel, so inside a
    counter-clockwise circle).

    The projection is closed form: the polar angle of ``p``, on the lap (closed) or the arc
    (open) nearest ``s_hint``, so the tracked ``s`` never jumps by a lap; past the ends of an
    arc, Newton's method along the end tangent.
    """

    _kind = kernels.CIRCLE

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
        data = [*center, radius, self.direction, self.start_angle, 0.0 if self.closed else self.sweep]
        head = kernels.header(
            kernels.CIRCLE, self.closed, self.length, self.turning, self.search_window, True
        )
        self._set_packed(np.concatenate([head, data]))

    def __repr__(self):
        return (
            f"Circle(center={self.center}, radius={self.radius}, clockwise={self.clockwise}, "
            f"start_angle={self.start_angle}, sweep={self.sweep})"
        )

    def __eq__(self, other):
        return isinstance(other, Circle) and repr(self) == repr(other)

    def __hash__(self):  # frozen: equal circles hash alike
        return hash(repr(self))
