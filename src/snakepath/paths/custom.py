"""A curve the user supplies as a callable ``u -> (x, y)``.

The callable is sampled at ``samples`` parameter values and a C² cubic spline is fitted
through the samples on the user's own parameter (so uneven speed along ``u`` is kept out of
the fit); everything else - arc length, tangent, curvature, laps, projection - is that of
:class:`~snakepath.paths.spline.CubicSplinePath`. With ``samples`` points the geometric
error is ``O(h^4)`` in the sample spacing ``h``.
"""

from __future__ import annotations

import math

import numpy as np

from .spline import CubicSplinePath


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
    search_window : float
        Half-width in ``s`` of the local projection search, m (see :mod:`.finite`).
    """

    def __init__(self, curve, u_start=0.0, u_end=1.0, closed=False, samples=1000, search_window=1.0):
        if not callable(curve):
            raise TypeError(f"curve must be callable (got {curve!r})")
        u_start, u_end = float(u_start), float(u_end)
        if not (math.isfinite(u_start) and math.isfinite(u_end) and u_start < u_end):
            raise ValueError(f"need finite u_start < u_end (got {u_start}, {u_end})")
        if int(samples) < 8:
            raise ValueError(f"samples must be >= 8 (got {samples})")
        self.curve = curve
        u = np.linspace(u_start, u_end, int(samples) + 1)
        pts = np.array([np.asarray(curve(v), dtype=float).reshape(2) for v in u])
        if closed:
            if not np.allclose(pts[0], pts[-1], atol=1e-9 * max(1.0, np.abs(pts).max())):
                raise ValueError("closed=True needs curve(u_end) == curve(u_start)")
            super().__init__(pts[:-1], closed=True, parameter=u, search_window=search_window)
        else:
            super().__init__(pts, closed=False, parameter=u, search_window=search_window)

    def __repr__(self):
        return f"CustomPath({self.curve!r}, closed={self.closed})"
