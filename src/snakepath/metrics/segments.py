"""The pieces of a path that ``cross_track_max_per_segment_m`` reports on (docs/metrics.md).

* A waypoint course (:class:`~snakepath.paths.Polyline`): its pieces in the order of travel,
  each straight leg and each corner fillet a segment of its own. On a closed course the first
  leg, which ``s = 0`` splits in two, is one segment (the first).
* A cubic spline (:class:`~snakepath.paths.CubicSplinePath`, not its :class:`CustomPath`
  subclass): the stretches between consecutive points it passes through.
* Any other path (a line, a circle or arc, a custom curve): one segment, the whole path.

A sample belongs to the segment that holds the arc length ``s*`` of the centre of mass's
projection, taken modulo the length on a closed path (so every lap adds to the same
segments) and clipped to ``[0, L]`` on an open one (before the start: the first segment,
past the end: the last).
"""

from __future__ import annotations

import numpy as np

from ..paths import CubicSplinePath, Polyline
from ..paths.custom import CustomPath


def segment_starts(path) -> np.ndarray:
    """Arc length at which each segment begins, m, shape (n_segments,); ``[0.0]`` for a path
    that is one segment.

    Parameters
    ----------
    path : Path
        The path the run followed.

    Returns
    -------
    ndarray, shape (n_segments,)
        Increasing, m.
    """
    if isinstance(path, Polyline):
        # the polyline's own pieces ("line" or "arc", s0, length, ...); a closed course ends
        # with the second half of its first leg, which joins the first segment
        starts = [s0 for _, s0, _ in path.pieces]
        if path.closed and len(starts) > 1 and path.pieces[-1][0] == "line":
            starts = starts[:-1]
        return np.asarray(starts)
    if isinstance(path, CubicSplinePath) and not isinstance(path, CustomPath):
        inner = path.points[1:] if path.closed else path.points[1:-1]  # an open end starts nothing
        return np.unique([0.0] + [float(path.project(np.asarray(p)).s) for p in inner])
    return np.zeros(1)


def segment_of(path_s, path) -> np.ndarray:
    """Segment index of each arc length ``path_s`` (NaN gives -1), shape like ``path_s``.

    Parameters
    ----------
    path_s : array_like
        Arc lengths of the CM's projection, m.
    path : Path
        The path the run followed.

    Returns
    -------
    ndarray of int
        Shape like ``path_s``.
    """
    s = np.asarray(path_s, dtype=float)
    starts = segment_starts(path)
    out = np.full(s.shape, -1, dtype=int)
    ok = np.isfinite(s)
    if len(starts) == 1:
        out[ok] = 0
        return out
    length = float(path.length)
    local = np.mod(s[ok], length) if getattr(path, "closed", False) else np.clip(s[ok], 0.0, length)
    out[ok] = np.clip(np.searchsorted(starts, local, side="right") - 1, 0, len(starts) - 1)
    return out


__all__ = ["segment_of", "segment_starts"]
