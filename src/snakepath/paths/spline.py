"""A C² cubic spline through points (``scipy.interpolate.CubicSpline``), reparameterized by
arc length.

The spline ``c(u)`` is built on the chord-length parameter ``u`` (or one given by the caller);
``s(u)`` comes from 8-point Gauss-Legendre quadrature of ``|c'(u)|`` on sub-intervals of about
2 cm and is inverted by the cubic Hermite interpolant ``u(s)`` through that table
(with the exact slopes ``du/ds = 1 / |c'(u)|``). Geometry is
always evaluated on the exact spline at ``u(s)``: ``kappa = (x'y'' - y'x'') / |c'|^3`` and
``dkappa/ds = (dkappa/du) / |c'|``. The tangent angle is ``atan2(y', x')`` lifted onto the
unwrapped table, so it is continuous and gains the total turning a lap on a closed spline.

SciPy builds the spline and the table; the path is then evaluated from their coefficients by
:func:`snakepath.paths.kernels.path_eval` (no SciPy call per evaluation).
"""

from __future__ import annotations

import math

import numpy as np

from . import kernels
from .base import CompiledPath
from .finite import FinitePath, check_points

SUB_INTERVAL_M = 0.02  # target length of the quadrature sub-intervals


class CubicSplinePath(CompiledPath, FinitePath):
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

    _kind = kernels.SPLINE

    def __init__(self, points, closed=False, parameter=None, search_window=1.0):
        from scipy.interpolate import CubicHermiteSpline, CubicSpline  # ~0.2 s: only when built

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
        curve = CubicSpline(u, pts, bc_type="periodic" if closed else "not-a-knot")
        d1_curve = curve.derivative(1)

        # arc-length table s(u)
        xg, wg = np.polynomial.legendre.leggauss(8)
        chord_len = np.hypot(*np.diff(pts, axis=0).T)
        subdivisions = np.clip(np.ceil(chord_len / SUB_INTERVAL_M), 2, 512).astype(int)
        edges = np.concatenate(
            [np.linspace(u[i], u[i + 1], n, endpoint=False) for i, n in enumerate(subdivisions)] + [[u[-1]]]
        )
        a, b = edges[:-1], edges[1:]
        nodes = 0.5 * (b - a)[:, None] * xg[None, :] + 0.5 * (a + b)[:, None]
        speed = np.hypot(*d1_curve(nodes.ravel()).T).reshape(nodes.shape)
        pieces = 0.5 * (b - a) * (speed * wg[None, :]).sum(axis=1)
        s_table = np.concatenate([[0.0], np.cumsum(pieces)])
        self.length = float(s_table[-1])
        d1 = d1_curve(edges)
        u_of_s = CubicHermiteSpline(s_table, edges, 1.0 / np.hypot(d1[:, 0], d1[:, 1]))
        gamma_table = np.unwrap(np.arctan2(d1[:, 1], d1[:, 0]))
        self.turning = float(gamma_table[-1] - gamma_table[0])

        # packed: the curve's pieces and their derivatives (as scipy differentiates them),
        # the arc-length table, u(s) and the tangent-angle table (kernels module docstring)
        coefficients = [curve.derivative(k).c if k else curve.c for k in range(4)]  # (4 - k, m, 2)
        blocks = np.concatenate([c[:, :, j].T for c in coefficients for j in (0, 1)], axis=1)
        m, n = len(u) - 1, len(s_table) - 1
        head = kernels.header(
            kernels.SPLINE, self.closed, self.length, self.turning, self.search_window, True
        )
        self._set_packed(
            np.concatenate(
                [
                    head,
                    [m, n, 1.0 if closed else 0.0],
                    u,
                    blocks.ravel(),
                    s_table,
                    u_of_s.c.T.ravel(),
                    gamma_table,
                ]
            )
        )

    def __repr__(self):
        return f"CubicSplinePath(points={self.points.tolist()}, closed={self.closed})"
