"""Whether the body crosses itself: two links that share no joint intersect.

The planar model has no contact between links (they interact through the joints only, eq.
(10)-(11)), so nothing in the dynamics stops a body from folding through itself: a state in
which links ``i`` and ``j >= i + 2`` cross is outside what a real robot can do. Adjacent links
share a joint and overlap only at a joint angle of ``+-pi``, which the envelope's joint limit
already excludes.

The links are equally long (``2 l``, :class:`snakepath.model.SnakeRobot`), so whether two of them
cross depends on the shape ``q_1 .. q_{N-1}`` alone, not on ``l``, the heading or the position:
the test builds the body from unit links, tail first, with the absolute angles of eq. (1),
``theta_i = theta_N + q_i + ... + q_{N-1}``, and tests every pair of non-adjacent links for a
proper intersection (each segment's ends strictly on both sides of the other's line). Touching
without crossing (a measure-zero set of shapes) does not count. ``O(N^2)`` pairs, no
allocation.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel

__all__ = ["body_crosses_itself", "crosses_itself"]


@kernel
def _side(ax, ay, bx, by, cx, cy):
    """The cross product ``(b - a) x (c - a)``: > 0 when ``c`` is left of the line ``a -> b``."""
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@kernel
def body_crosses_itself(x, n, points):
    """True when two links of the body that share no joint cross (module docstring).

    Parameters
    ----------
    x : ndarray, shape (N+2,) or longer
        State ``[q_1 .. q_{N-1}, theta_N, ...]`` (its first ``N`` entries are read), rad.
    n : int
        Number of links ``N``.
    points : ndarray, shape (2, N+1) or larger
        Scratch; receives the joints of the unit-link body (row 0: x, row 1: y).

    Returns
    -------
    bool
    """
    theta = x[n - 1]
    points[0, n] = 0.0
    points[1, n] = 0.0
    for i in range(n - 1, -1, -1):  # link i + 1 (1-based) from its head end back to its tail end
        if i < n - 1:
            theta += x[i]
        points[0, i] = points[0, i + 1] - math.cos(theta)
        points[1, i] = points[1, i + 1] - math.sin(theta)
    for i in range(n - 2):
        ax, ay, bx, by = points[0, i], points[1, i], points[0, i + 1], points[1, i + 1]
        for j in range(i + 2, n):
            cx, cy, dx, dy = points[0, j], points[1, j], points[0, j + 1], points[1, j + 1]
            if _side(ax, ay, bx, by, cx, cy) * _side(ax, ay, bx, by, dx, dy) < 0.0:
                if _side(cx, cy, dx, dy, ax, ay) * _side(cx, cy, dx, dy, bx, by) < 0.0:
                    return True
    return False


def crosses_itself(x) -> bool:
    """Whether the state ``x`` is a body crossing itself (:func:`body_crosses_itself`).

    Parameters
    ----------
    x : array_like, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.

    Returns
    -------
    bool
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.ndim != 1 or x.shape[0] < 4:
        raise ValueError(f"x must be one state of N+2 >= 4 entries (got shape {x.shape})")
    n = x.shape[0] - 2
    return bool(body_crosses_itself(x, n, np.empty((2, n + 1))))
