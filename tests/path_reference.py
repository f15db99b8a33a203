"""The path classes exactly as they were before their geometry moved into compiled kernels
(``snakepath.paths.kernels``): the reference that ``test_path_kernels.py`` holds the kernels to.

Frozen copy, do not edit: it is the independent implementation the kernels must agree with.
"""

from __future__ import annotations

import bisect
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.interpolate import CubicHermiteSpline, CubicSpline


# -- paths/base.py (as it was) ------------------------------------------------------------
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


# -- paths/finite.py (as it was) ------------------------------------------------------------
NEWTON_ITERATIONS = 30
NEWTON_TOLERANCE = 1e-12


class FinitePath(Path):
    """Base class for paths of finite length ``length`` (see the module docstring).

    Subclasses set ``length``, ``closed``, ``turning`` (``gamma(L) - gamma(0)``),
    ``search_window`` and implement :meth:`_core`.
    """

    turning: float = 0.0
    search_window: float = 1.0

    @abstractmethod
    def _core(self, s: float) -> tuple[float, float, float, float, float]:
        """``(x, y, gamma, kappa, dkappa)`` for ``0 <= s <= length``."""

    # -- evaluation for any s ----------------------------------------------------------
    def _eval(self, s: float) -> tuple[float, float, float, float, float]:
        L = self.length
        s = float(s)
        if self.closed:
            lap = math.floor(s / L)
            x, y, g, k, dk = self._core(s - lap * L)
            return x, y, g + lap * self.turning, k, dk
        if s < 0.0:
            x, y, g, _, _ = self._core(0.0)
            return x + s * math.cos(g), y + s * math.sin(g), g, 0.0, 0.0
        if s > L:
            x, y, g, _, _ = self._core(L)
            d = s - L
            return x + d * math.cos(g), y + d * math.sin(g), g, 0.0, 0.0
        return self._core(s)

    @property
    def end(self) -> str:  # type: ignore[override]
        return "loop" if self.closed else "stop"

    def point(self, s):
        x, y, *_ = self._eval(s)
        return np.array([x, y])

    def tangent_angle(self, s):
        return self._eval(s)[2]

    def curvature(self, s):
        return self._eval(s)[3]

    def dcurvature(self, s):
        return self._eval(s)[4]

    def frame(self, s):
        x, y, g, k, dk = self._eval(s)
        return np.array([x, y]), g, k, dk

    def sample(self, n=400, s_max=None):
        top = self.length if s_max is None or not self.closed else max(self.length, s_max)
        return np.array([self.point(s) for s in np.linspace(0.0, top, n)])

    # -- projection --------------------------------------------------------------------
    def project(self, p, s_hint=None):
        p = np.asarray(p, dtype=float)
        if s_hint is None:
            s0, lo, hi = self._global_guess(p)
        else:
            s0 = float(s_hint)
            lo, hi = s0 - self.search_window, s0 + self.search_window
        s, ok = self._newton(p, s0, lo, hi)
        if not ok:
            grid = np.linspace(lo, hi, 65)
            s, _ = self._newton(p, float(grid[int(np.argmin([self._dist2(p, v) for v in grid]))]), lo, hi)
        return self._projection(p, s)

    def _dist2(self, p, s):
        x, y, *_ = self._eval(s)
        return (p[0] - x) ** 2 + (p[1] - y) ** 2

    def _global_guess(self, p):
        n = max(400, int(self.length / 0.02))
        grid = np.linspace(0.0, self.length, n + 1)
        s0 = float(grid[int(np.argmin([self._dist2(p, v) for v in grid]))])
        step = self.length / n
        lo, hi = s0 - 2 * step, s0 + 2 * step
        if not self.closed:
            lo, hi = (-math.inf if s0 <= 0 else lo), (math.inf if s0 >= self.length else hi)
        return s0, lo, hi

    def _newton(self, p, s, lo, hi):
        """Minimize ``|p - c(s)|^2 / 2`` on ``[lo, hi]`` from ``s``; ``ok`` if it settled inside."""
        for _ in range(NEWTON_ITERATIONS):
            x, y, g, k, _ = self._eval(s)
            dx, dy = p[0] - x, p[1] - y
            c, sn = math.cos(g), math.sin(g)
            along = c * dx + sn * dy  # -g'(s)
            e = -sn * dx + c * dy
            curv = 1.0 - k * e  # g''(s)
            step = along / curv if curv > 0.1 else along  # gradient step where g is not convex
            limit = 0.5 / abs(k) if k else math.inf  # stay within a fraction of the curvature radius
            step = max(-limit, min(limit, step))
            s_new = min(hi, max(lo, s + step))
            if abs(s_new - s) <= NEWTON_TOLERANCE * max(1.0, abs(s)):
                return s_new, lo < s_new < hi or math.isinf(lo) or math.isinf(hi)
            s = s_new
        return s, False

    def _projection(self, p, s):
        x, y, g, k, dk = self._eval(s)
        e = -math.sin(g) * (p[0] - x) + math.cos(g) * (p[1] - y)
        return Projection(float(s), float(e), float(g), float(k), float(dk))


def check_points(name: str, points, closed: bool) -> np.ndarray:
    """``points`` as a finite float array of shape (n, 2), n >= 3 closed or 2 open; else ValueError."""
    arr = np.asarray(points, dtype=float)
    need = 3 if closed else 2
    if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < need:
        raise ValueError(f"{name} must have shape (n, 2) with n >= {need} (got {arr.shape})")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite")
    return arr


def wrap_angle(a):
    """``a`` wrapped to ``(-pi, pi]``."""
    return a - 2 * math.pi * math.floor((a + math.pi) / (2 * math.pi))


# -- paths/circle.py (as it was) ------------------------------------------------------------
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


# -- paths/polyline.py (as it was) ------------------------------------------------------------
class Polyline(FinitePath):
    """Waypoints joined by straight legs, corners rounded with radius ``corner_radius``.

    Parameters
    ----------
    waypoints : (n, 2) m
        In the order of travel; n >= 2 (>= 3 when ``closed``). A closed course returns from
        the last waypoint to the first (do not repeat it); ``s = 0`` is then the middle of the
        first leg.
    corner_radius : float
        Fillet radius, m (> 0).
    closed : bool
        Loop over the course instead of stopping at the last waypoint.
    """

    def __init__(self, waypoints, corner_radius=1.0, closed=False, search_window=1.0):
        w = check_points("waypoints", waypoints, closed)
        r = float(corner_radius)
        if not (math.isfinite(r) and r > 0):
            raise ValueError(f"corner_radius must be finite and > 0 (got {corner_radius})")
        self.waypoints = w
        self.corner_radius = r
        self.closed = bool(closed)
        self.search_window = float(search_window)

        pts = np.vstack([w, w[:1]]) if closed else w
        legs = np.diff(pts, axis=0)
        leg_len = np.hypot(legs[:, 0], legs[:, 1])
        if not (leg_len > 0).all():
            raise ValueError("consecutive waypoints must differ")
        raw = np.arctan2(legs[:, 1], legs[:, 0])
        n_legs = len(legs)
        # corners: between leg i-1 and leg i; for closed courses also between the last and first leg
        corner_legs = [(i - 1, i) for i in range(1, n_legs)] + ([(n_legs - 1, 0)] if closed else [])
        turn = np.array([wrap_angle(raw[b] - raw[a]) for a, b in corner_legs])
        if np.any(np.abs(np.abs(turn) - math.pi) < 1e-9):
            raise ValueError("a corner turns back by 180 degrees: no fillet fits")
        radius = np.full(len(turn), r)
        cut = radius * np.tan(np.abs(turn) / 2)
        # shrink fillets that would overlap on a short leg (or run past an open end)
        for _ in range(len(turn) + 1):
            used = np.zeros(n_legs)
            for j, (a, b) in enumerate(corner_legs):
                used[a] += cut[j]
                used[b] += cut[j]
            over = used > leg_len * (1 - 1e-12)
            if not over.any():
                break
            for j, (a, b) in enumerate(corner_legs):
                scale = min(
                    leg_len[a] / used[a] if over[a] else 1.0, leg_len[b] / used[b] if over[b] else 1.0
                )
                cut[j] *= scale * (1 - 1e-9)
            radius = np.where(np.abs(turn) > 0, cut / np.maximum(np.tan(np.abs(turn) / 2), 1e-300), radius)
        self.corner_radii = radius

        # unwrapped leg headings
        heading = np.empty(n_legs)
        heading[0] = raw[0]
        for i in range(1, n_legs):
            heading[i] = heading[i - 1] + turn[i - 1]

        # pieces: ("line", s0, length, x0, y0, gamma) or ("arc", s0, length, x0, y0, gamma0, kappa)
        start_cut = np.zeros(n_legs)
        end_cut = np.zeros(n_legs)
        for j, (a, b) in enumerate(corner_legs):
            end_cut[a] = cut[j]
            start_cut[b] = cut[j]
        pieces = []
        s = 0.0
        if closed:  # s = 0 is the middle of the straight part of the first leg
            split = start_cut[0] + 0.5 * (leg_len[0] - start_cut[0] - end_cut[0])
        for i in range(n_legs):
            u = np.array([math.cos(raw[i]), math.sin(raw[i])])
            begin = split if closed and i == 0 else start_cut[i]
            a0 = pts[i] + begin * u
            length = leg_len[i] - begin - end_cut[i]
            pieces.append(("line", s, length, a0[0], a0[1], heading[i], 0.0))
            s += length
            if i < n_legs - 1 or closed:  # the corner after leg i has index i
                th, rad = turn[i], radius[i]
                if abs(th) > 0 and cut[i] > 0:
                    b0 = pts[i + 1] - end_cut[i] * u
                    k = math.copysign(1.0 / rad, th)
                    pieces.append(("arc", s, abs(th) * rad, b0[0], b0[1], heading[i], k))
                    s += abs(th) * rad
        if closed:
            u = np.array([math.cos(raw[0]), math.sin(raw[0])])
            a0 = pts[0] + start_cut[0] * u
            pieces.append(
                ("line", s, split - start_cut[0], a0[0], a0[1], heading[0] + float(turn.sum()), 0.0)
            )
            s += split - start_cut[0]
        self._pieces = pieces
        self._starts = [pc[1] for pc in pieces]
        self.length = float(s)
        self.turning = float(turn.sum()) if closed else float(heading[-1] - heading[0])

    def __repr__(self):
        return (
            f"Polyline(waypoints={self.waypoints.tolist()}, corner_radius={self.corner_radius}, "
            f"closed={self.closed})"
        )

    def _core(self, s):
        i = max(0, bisect.bisect_right(self._starts, s) - 1)
        kind, s0, _, x0, y0, g0, k = self._pieces[i]
        d = s - s0
        if kind == "line":
            return x0 + d * math.cos(g0), y0 + d * math.sin(g0), g0, 0.0, 0.0
        g = g0 + k * d
        # centre = start + n0 / k; point = centre - n(g) / k
        return (
            x0 + (-math.sin(g0) + math.sin(g)) / k,
            y0 + (math.cos(g0) - math.cos(g)) / k,
            g,
            k,
            0.0,
        )


# -- paths/spline.py (as it was) ------------------------------------------------------------
SUB_INTERVAL_M = 0.02  # target length of the quadrature sub-intervals


class CubicSplinePath(FinitePath):
    """Cubic spline through ``points`` (shape (n, 2), n >= 2), ``closed`` for a periodic loop.

    Parameters
    ----------
    points : (n, 2) m
        Points the curve passes through, in the direction of travel. A closed spline
        joins the last point back to the first (do not repeat the first point).
    closed : bool
        Periodic spline (C² everywhere, loops) instead of an open one (not-a-knot ends, stops).
    parameter : (n,) or (n+1,) for closed, optional
        Strictly increasing curve parameter at the points; chord length by default.
    search_window : float
        Half-width in ``s`` of the local projection search, m (see :mod:`.finite`).
    """

    def __init__(self, points, closed=False, parameter=None, search_window=1.0):
        pts = check_points("points", points, closed)
        if closed:
            pts = np.vstack([pts, pts[:1]])
        if parameter is None:
            chord = np.hypot(*np.diff(pts, axis=0).T)
            if not (chord > 0).all():
                raise ValueError("consecutive points must differ")
            u = np.concatenate([[0.0], np.cumsum(chord)])
        else:
            u = np.asarray(parameter, dtype=float)
            if u.shape != (len(pts),) or not (np.diff(u) > 0).all():
                raise ValueError(f"parameter must be {len(pts)} strictly increasing values")
        if not (math.isfinite(search_window) and search_window > 0):
            raise ValueError(f"search_window must be finite and > 0 (got {search_window})")
        self.points = pts[:-1] if closed else pts
        self.closed = bool(closed)
        self.search_window = float(search_window)
        self._c = CubicSpline(u, pts, bc_type="periodic" if closed else "not-a-knot")
        self._d1, self._d2, self._d3 = (self._c.derivative(k) for k in (1, 2, 3))

        # arc-length table s(u)
        xg, wg = np.polynomial.legendre.leggauss(8)
        chord_len = np.hypot(*np.diff(pts, axis=0).T)
        subdivisions = np.clip(np.ceil(chord_len / SUB_INTERVAL_M), 2, 512).astype(int)
        edges = np.concatenate(
            [np.linspace(u[i], u[i + 1], n, endpoint=False) for i, n in enumerate(subdivisions)] + [[u[-1]]]
        )
        a, b = edges[:-1], edges[1:]
        nodes = 0.5 * (b - a)[:, None] * xg[None, :] + 0.5 * (a + b)[:, None]
        speed = np.hypot(*self._d1(nodes.ravel()).T).reshape(nodes.shape)
        pieces = 0.5 * (b - a) * (speed * wg[None, :]).sum(axis=1)
        s_table = np.concatenate([[0.0], np.cumsum(pieces)])
        self.length = float(s_table[-1])
        d1 = self._d1(edges)
        self._u_of_s = CubicHermiteSpline(s_table, edges, 1.0 / np.hypot(d1[:, 0], d1[:, 1]))
        self._s_table = s_table
        self._gamma_table = np.unwrap(np.arctan2(d1[:, 1], d1[:, 0]))
        self.turning = float(self._gamma_table[-1] - self._gamma_table[0])

    def __repr__(self):
        return f"CubicSplinePath(points={self.points.tolist()}, closed={self.closed})"

    def _core(self, s):
        u = float(self._u_of_s(s))
        x, y = self._c(u)
        x1, y1 = self._d1(u)
        x2, y2 = self._d2(u)
        x3, y3 = self._d3(u)
        D = x1 * x1 + y1 * y1
        N = x1 * y2 - y1 * x2
        dN = x1 * y3 - y1 * x3
        dD = 2 * (x1 * x2 + y1 * y2)
        k = N / D**1.5
        dk_du = dN / D**1.5 - 1.5 * N * dD / D**2.5
        g_ref = float(np.interp(s, self._s_table, self._gamma_table))
        g = g_ref + wrap_angle(math.atan2(y1, x1) - g_ref)
        return float(x), float(y), g, float(k), float(dk_du / math.sqrt(D))


# -- paths/custom.py (as it was) ------------------------------------------------------------
class CustomPath(CubicSplinePath):
    """Path from ``curve(u) -> (x, y)`` for ``u`` in ``[u_start, u_end]``.

    Parameters
    ----------
    curve : callable
        Maps a float ``u`` to a point ``(x, y)``, m.
    u_start, u_end : float
        Parameter range, ``u_start < u_end``; travel is towards increasing ``u``.
    closed : bool
        ``curve(u_end) == curve(u_start)`` and the path loops.
    samples : int
        Number of samples of ``curve`` for the fit (>= 8).
    """

    def __init__(self, curve, u_start=0.0, u_end=1.0, closed=False, samples=1000, search_window=1.0):
        if not callable(curve):
            raise TypeError(f"curve must be callable (got {curve!r})")
        u_start, u_end = float(u_start), float(u_end)
        if not (math.isfinite(u_start) and math.isfinite(u_end) and u_start < u_end):
            raise ValueError(f"need finite u_start < u_end (got {u_start}, {u_end})")
        if int(samples) < 8:
            raise ValueError(f"samples must be >= 8 (got {samples})")
        u = np.linspace(u_start, u_end, int(samples) + 1)
        pts = np.array([np.asarray(curve(v), dtype=float).reshape(2) for v in u])
        if closed:
            if not np.allclose(pts[0], pts[-1], atol=1e-9 * max(1.0, np.abs(pts).max())):
                raise ValueError("closed=True needs curve(u_end) == curve(u_start)")
            super().__init__(pts[:-1], closed=True, parameter=u, search_window=search_window)
        else:
            super().__init__(pts, closed=False, parameter=u, search_window=search_window)
        self.curve = curve

    def __repr__(self):
        return f"CustomPath({self.curve!r}, closed={self.closed})"
