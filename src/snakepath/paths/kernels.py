"""TEMPORARY (replaced by the full path kernels): line and closed circle only."""

import math

import numpy as np

from .._jit import kernel

LINE, CIRCLE = 0, 1


def pack_path(path) -> np.ndarray:
    from .base import StraightLine
    from .circle import Circle

    if type(path) is StraightLine:
        return np.array([LINE, 0, math.inf, 0, 0, 0, path.origin[0], path.origin[1], path.angle])
    if type(path) is Circle and path.closed:
        return np.array(
            [CIRCLE, 1, path.length, path.turning, path.search_window, 1, path.center[0], path.center[1],
             path.radius, path.direction, path.start_angle, 0.0]
        )  # fmt: skip
    raise TypeError(f"path {type(path).__name__} cannot be packed")


@kernel
def _round_half_even(q):
    k = math.floor(q + 0.5)
    if k - q == 0.5 and k % 2.0 != 0.0:
        k -= 1.0
    return k


@kernel
def path_project(P, px, py, s_hint, use_hint):
    if P[0] == LINE:
        sg, cg = math.sin(P[8]), math.cos(P[8])
        dx, dy = px - P[6], py - P[7]
        return cg * dx + sg * dy, -sg * dx + cg * dy, P[8], 0.0, 0.0
    cx, cy, rad, d, a0 = P[6], P[7], P[8], P[9], P[10]
    dx, dy = px - cx, py - cy
    rr = math.hypot(dx, dy)
    ref = s_hint if use_hint else math.pi * rad
    if rr == 0.0:
        s_star = ref
    else:
        s0 = d * rad * (math.atan2(dy, dx) - a0)
        lap = 2 * math.pi * rad
        s_star = s0 + lap * _round_half_even((ref - s0) / lap)
    return s_star, d * (rad - rr), a0 + d * s_star / rad + d * math.pi / 2, d / rad, 0.0
