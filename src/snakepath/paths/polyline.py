"""A polyline through waypoints with every corner rounded by a circular fillet arc.

Why fillets rather than a spline through the waypoints: the path keeps the straight legs
exactly (a spline overshoots and wiggles between waypoints), the corner curvature is known
and bounded (``1 / corner_radius``), and each piece has a closed form. The price is that the
curvature is only piecewise constant (G¹ path: it jumps between 0 and ``+-1/r`` at the ends of
each arc, and ``dkappa`` is zero between the jumps); the paper's filtered head reference (62)
smooths those steps.

At a corner turning by ``theta`` the fillet is tangent to both legs at distance
``r tan(|theta| / 2)`` from the waypoint. If two fillets would overlap on a short leg, the
radius of both is reduced so that they meet exactly (never silently enlarged).
"""

from __future__ import annotations

import math

import numpy as np

from . import kernels
from .base import CompiledPath
from .finite import FinitePath, check_points, wrap_angle


class Polyline(CompiledPath, FinitePath):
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
    search_window : float
        Half-width in ``s`` of the local projection search, m (see :mod:`.finite`).

    Notes
    -----
    The course is a table of pieces, each a straight leg or a fillet arc (start ``s0``, start
    point, start tangent angle, curvature); :func:`snakepath.paths.kernels.path_eval` reads it.
    """

    _kind = kernels.POLYLINE

    def __init__(self, waypoints, corner_radius=1.0, closed=False, search_window=1.0):
        w = check_points("waypoints", waypoints, closed)
        r = float(corner_radius)
        if not (math.isfinite(r) and r > 0):
            raise ValueError(f"corner_radius must be finite and > 0 (got {corner_radius})")
        self.waypoints = w
        self.corner_radius = r
        self.closed = bool(closed)
        if not (math.isfinite(float(search_window)) and float(search_window) > 0):
            raise ValueError(f"search_window must be finite and > 0 (got {search_window})")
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
        self.length = float(s)
        self.turning = float(turn.sum()) if closed else float(heading[-1] - heading[0])
        #: the course's pieces in order, ``(kind, s0, length)`` with kind "line" or "arc"
        self.pieces = tuple((str(pc[0]), float(pc[1]), float(pc[2])) for pc in pieces)
        table = np.array([pc[1:] for pc in pieces], dtype=float)  # s0, length, x0, y0, gamma0, kappa
        head = kernels.header(
            kernels.POLYLINE, self.closed, self.length, self.turning, self.search_window, True
        )
        self._set_packed(np.concatenate([head, [len(pieces)], table[:, [0, 2, 3, 4, 5]].T.ravel()]))

    def __repr__(self):
        return (
            f"Polyline(waypoints={self.waypoints.tolist()}, corner_radius={self.corner_radius}, "
            f"closed={self.closed})"
        )
