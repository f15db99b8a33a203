"""Every built-in path's geometry and projection, written once as compiled functions over a
packed array.

The path classes (:class:`~snakepath.paths.StraightLine`, :class:`~snakepath.paths.Circle`,
:class:`~snakepath.paths.Polyline`, :class:`~snakepath.paths.CubicSplinePath`,
:class:`~snakepath.paths.CustomPath`) are validated, frozen parameter objects; ``path.pack()``
turns one into a float64 array ``P`` and the functions here are the only place its
mathematics is written. The Python methods call them, and so may any other compiled
function (they take and return only arrays, floats, ints and tuples):

- :func:`path_eval` ``(P, s) -> (x, y, gamma, kappa, dkappa)`` for any ``s``: laps on a closed
  path (``gamma`` gains ``turning`` a lap), the end tangent past an open end (``kappa = dkappa
  = 0``), the straight line unbounded both ways;
- :func:`path_project` ``(P, px, py, s_hint, use_hint) -> (s, e, gamma, kappa, dkappa)``: the
  closest path point, with ``use_hint`` (a bool) the local search around ``s_hint`` that stays
  on the tracked branch (:mod:`snakepath.paths.finite`), else the global search;
- :func:`path_core` ``(P, s)``: one pass, ``0 <= s <= length`` (``FinitePath._core``);
- :func:`path_eval_many` ``(P, s_values) -> (n, 5)`` array, rows as :func:`path_eval`.

The Python methods reach all of these through one entry point, :func:`path_call`, so that a
fresh process loads one compiled function from the disk cache, not one per method. They, and
the compiled closed loop, call the copy for their own kind (:func:`for_kind`), so a run on a
line compiles no other kind's projection.

Numba compiles a function once per combination of argument types, and a literal (``True``,
``1``) is a type of its own. The public functions therefore only convert their arguments
(``float(s)``, ``use_hint != 0``) and call the implementation, compiled once for ``(P, float,
...)`` and shared by every caller (a compiled caller inlines the public function itself); give
them a C-contiguous float64 array ``P`` (``pack()`` returns one) so that its type is shared too.

Layout of ``P`` (indices are the module constants):

=====================  ==============================================================
``P[KIND]``            kind code: :data:`LINE` 0, :data:`CIRCLE` 1, :data:`POLYLINE` 2,
                       :data:`SPLINE` 3 (also :class:`~snakepath.paths.CustomPath`)
``P[CLOSED]``          1.0 for a closed path (loops), else 0.0
``P[LENGTH]``          length ``L``, m (``inf`` for the line)
``P[TURNING]``         ``gamma(L) - gamma(0)``, rad (0 for the line)
``P[SEARCH_WINDOW]``   half-width of the local projection search, m (``inf`` for the line)
``P[TRACKED]``         1.0 when the projection needs the hint to stay on a branch, else 0.0
``P[HEADER:]``         kind-specific data, below
=====================  ==============================================================

- line: ``x0, y0, angle`` (origin, direction in rad);
- circle: ``cx, cy, R, d, start_angle, sweep`` (``d = +1`` counter-clockwise, ``-1``
  clockwise; ``sweep`` 0 for a closed circle);
- polyline: ``n`` pieces, then five columns of ``n``: start ``s0``, start point ``x0``,
  ``y0``, start tangent angle ``gamma0``, curvature ``kappa`` (0 on a straight leg, ``+-1/r``
  on a fillet arc);
- spline: ``m`` spline intervals, ``n`` arc-length intervals, periodic flag; the ``m + 1``
  breakpoints of the curve parameter ``u``; ``m`` blocks of 20 coefficients of the
  ``scipy.interpolate.CubicSpline`` pieces (highest degree first: ``x``: 4, ``y``: 4,
  ``x'``: 3, ``y'``: 3, ``x''``: 2, ``y''``: 2, ``x'''``, ``y'''``), the ``n + 1`` arc lengths
  ``s_k`` of the table, the ``4 n`` coefficients of the Hermite interpolant ``u(s)`` and the
  ``n + 1`` unwrapped tangent angles at ``s_k`` (see :mod:`snakepath.paths.spline`).

Piecewise polynomials are evaluated as ``scipy.interpolate.PPoly`` does (interval
``u_i <= u < u_{i+1}``, the last one closed, extrapolation by the end pieces, periodic
wrap-around on a closed spline; the terms summed in the same order), the tangent-angle table
as ``numpy.interp`` does, so that a built-in path gives the numbers its SciPy description
gives, to round-off.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel, specialize

_inline = kernel(inline="always")  # the public functions: inlined into compiled callers
# -- header --------------------------------------------------------------------------------
KIND, CLOSED, LENGTH, TURNING, SEARCH_WINDOW, TRACKED = 0, 1, 2, 3, 4, 5
#: first index of the kind-specific data
HEADER = 6

# -- kind codes ----------------------------------------------------------------------------
LINE, CIRCLE, POLYLINE, SPLINE = 0, 1, 2, 3
KIND_NAMES = {LINE: "line", CIRCLE: "circle", POLYLINE: "polyline", SPLINE: "spline"}

#: operations of :func:`path_call`
OP_EVAL, OP_CORE, OP_PROJECT = 0, 1, 2

#: coefficients a spline interval holds in ``P`` (see the module docstring)
SPLINE_BLOCK = 20

# -- projection settings (:mod:`snakepath.paths.finite`) ------------------------------------
NEWTON_ITERATIONS = 30
NEWTON_TOLERANCE = 1e-12
#: samples of the search window when Newton's method does not settle inside it
FALLBACK_SAMPLES = 65
#: spacing (m) and least number of the samples of the global search without a hint
GLOBAL_SPACING = 0.02
GLOBAL_SAMPLES = 400


def header(kind, closed, length, turning, search_window, tracked):
    """The :data:`HEADER` first entries of ``P``, as a float array.

    Parameters
    ----------
    kind : int
        Kind code (:data:`LINE`, :data:`CIRCLE`, :data:`POLYLINE`, :data:`SPLINE`).
    closed : bool
        The path loops.
    length : float
        Length ``L``, m (``inf`` for the line).
    turning : float
        ``gamma(L) - gamma(0)``, rad.
    search_window : float
        Half-width of the local projection search, m.
    tracked : bool
        The projection needs the hint to stay on a branch.

    Returns
    -------
    ndarray, shape (HEADER,)
    """
    return np.array(
        [kind, 1.0 if closed else 0.0, length, turning, search_window, 1.0 if tracked else 0.0], dtype=float
    )


# -- small exact helpers ---------------------------------------------------------------------
@kernel
def wrap_angle(a):
    """``a`` wrapped to ``(-pi, pi]``.

    Parameters
    ----------
    a : float
        Angle, rad.

    Returns
    -------
    float
        rad.
    """
    return a - 2 * math.pi * math.floor((a + math.pi) / (2 * math.pi))


@kernel
def _interval(P, off, n, x):
    """``i`` in ``[0, n)`` with ``P[off + i] <= x < P[off + i + 1]`` for breakpoints
    ``P[off : off + n + 1]``; the last interval is closed, outside the ends the end interval
    (``scipy.interpolate.PPoly``'s choice)."""
    if not x >= P[off]:
        return 0
    if x >= P[off + n]:
        return n - 1
    lo, hi = 0, n - 1
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if P[off + mid] <= x:
            lo = mid
        else:
            hi = mid - 1
    return lo


@kernel
def _cubic(c0, c1, c2, c3, t):
    """``c0 t^3 + c1 t^2 + c2 t + c3``, terms added from the constant up as PPoly does."""
    t2 = t * t
    return c3 + c2 * t + c1 * t2 + c0 * (t2 * t)


@kernel
def _quadratic(c0, c1, c2, t):
    return c2 + c1 * t + c0 * (t * t)


# -- one pass of each kind: (x, y, gamma, kappa, dkappa) for 0 <= s <= L --------------------
@kernel
def _line(P, s):
    g = P[HEADER + 2]
    return P[HEADER] + s * math.cos(g), P[HEADER + 1] + s * math.sin(g), g, 0.0, 0.0


@kernel
def _circle(P, s):
    """``phi(s) = start_angle + d s / R``, ``gamma = phi + d pi/2``, ``kappa = d / R``."""
    R, d = P[HEADER + 2], P[HEADER + 3]
    phi = P[HEADER + 4] + d * s / R
    return P[HEADER] + R * math.cos(phi), P[HEADER + 1] + R * math.sin(phi), phi + d * math.pi / 2, d / R, 0.0


@kernel
def _polyline(P, s):
    """The piece with the last start ``<= s`` (``bisect_right``): a leg or a fillet arc."""
    n = int(P[HEADER])
    b = HEADER + 1
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if s < P[b + mid]:
            hi = mid
        else:
            lo = mid + 1
    i = lo - 1 if lo > 0 else 0
    d = s - P[b + i]
    x0, y0, g0, k = P[b + n + i], P[b + 2 * n + i], P[b + 3 * n + i], P[b + 4 * n + i]
    if k == 0.0:
        return x0 + d * math.cos(g0), y0 + d * math.sin(g0), g0, 0.0, 0.0
    g = g0 + k * d
    # centre = start + n0 / k; point = centre - n(g) / k
    return x0 + (-math.sin(g0) + math.sin(g)) / k, y0 + (math.cos(g0) - math.cos(g)) / k, g, k, 0.0


@kernel
def _spline(P, s):
    """The spline at ``u(s)``: ``kappa = (x'y'' - y'x'') / |c'|^3``, ``dkappa/ds = (dkappa/du)
    / |c'|``, ``gamma = atan2(y', x')`` lifted onto the unwrapped table."""
    m, n = int(P[HEADER]), int(P[HEADER + 1])
    off_u = HEADER + 3
    off_c = off_u + m + 1
    off_s = off_c + SPLINE_BLOCK * m
    off_h = off_s + n + 1
    off_g = off_h + 4 * n
    # u(s): cubic Hermite interpolant through the arc-length table
    j = _interval(P, off_s, n, s)
    h = off_h + 4 * j
    u = _cubic(P[h], P[h + 1], P[h + 2], P[h + 3], s - P[off_s + j])
    u0 = P[off_u]
    if P[HEADER + 2] != 0.0:  # periodic spline
        u = u0 + (u - u0) % (P[off_u + m] - u0)
    i = _interval(P, off_u, m, u)
    t = u - P[off_u + i]
    c = off_c + SPLINE_BLOCK * i
    x = _cubic(P[c], P[c + 1], P[c + 2], P[c + 3], t)
    y = _cubic(P[c + 4], P[c + 5], P[c + 6], P[c + 7], t)
    x1 = _quadratic(P[c + 8], P[c + 9], P[c + 10], t)
    y1 = _quadratic(P[c + 11], P[c + 12], P[c + 13], t)
    x2 = P[c + 15] + P[c + 14] * t
    y2 = P[c + 17] + P[c + 16] * t
    x3, y3 = P[c + 18], P[c + 19]
    D = x1 * x1 + y1 * y1
    N = x1 * y2 - y1 * x2
    dN = x1 * y3 - y1 * x3
    dD = 2 * (x1 * x2 + y1 * y2)
    k = N / D**1.5
    dk_du = dN / D**1.5 - 1.5 * N * dD / D**2.5
    # tangent-angle table, linear in s (numpy.interp)
    if s < P[off_s]:
        g_ref = P[off_g]
    elif s >= P[off_s + n]:
        g_ref = P[off_g + n]
    elif P[off_s + j] == s:
        g_ref = P[off_g + j]
    else:
        slope = (P[off_g + j + 1] - P[off_g + j]) / (P[off_s + j + 1] - P[off_s + j])
        g_ref = slope * (s - P[off_s + j]) + P[off_g + j]
    g = g_ref + wrap_angle(math.atan2(y1, x1) - g_ref)
    return x, y, g, k, dk_du / math.sqrt(D)


@kernel
def _core(P, s):
    kind = P[KIND]
    if kind == LINE:
        return _line(P, s)
    if kind == CIRCLE:
        return _circle(P, s)
    if kind == POLYLINE:
        return _polyline(P, s)
    return _spline(P, s)


@kernel
def _eval(P, s):
    kind = P[KIND]
    if kind == LINE:  # _core, not _line: for_kind swaps _core for the one kind's pass
        return _core(P, s)
    closed = P[CLOSED] != 0.0
    if kind == CIRCLE and closed:  # analytic for every s: no lap bookkeeping
        return _core(P, s)
    L = P[LENGTH]
    if closed:
        lap = np.floor(s / L)
        x, y, g, k, dk = _core(P, s - lap * L)
        return x, y, g + lap * P[TURNING], k, dk
    if s < 0.0:
        x, y, g, _, _ = _core(P, 0.0)
        return x + s * math.cos(g), y + s * math.sin(g), g, 0.0, 0.0
    if s > L:
        x, y, g, _, _ = _core(P, L)
        d = s - L
        return x + d * math.cos(g), y + d * math.sin(g), g, 0.0, 0.0
    return _core(P, s)


# The public functions: argument types normalized (module docstring), then the ones above.
@_inline
def path_core(P, s):
    """``(x, y, gamma, kappa, dkappa)`` of one pass, ``0 <= s <= P[LENGTH]``.

    Parameters
    ----------
    P : ndarray, shape (n,)
        Packed path (``path.pack()``, C-contiguous float64; layout in the module docstring).
    s : float
        Arc length, m.

    Returns
    -------
    x, y : float
        The point ``c(s)``, m.
    gamma : float
        Tangent angle, rad (continuous).
    kappa : float
        Signed curvature, 1/m.
    dkappa : float
        ``d kappa / ds``, 1/m^2.
    """
    return _core(P, float(s))


@_inline
def path_eval(P, s):
    """``(x, y, gamma, kappa, dkappa)`` at any arc length ``s`` (m): laps on a closed path,
    the end tangent past the ends of an open one, the whole line.

    Parameters
    ----------
    P : ndarray, shape (n,)
        Packed path (``path.pack()``, C-contiguous float64; layout in the module docstring).
    s : float
        Arc length, m.

    Returns
    -------
    x, y : float
        The point ``c(s)``, m.
    gamma : float
        Tangent angle, rad (continuous).
    kappa : float
        Signed curvature, 1/m.
    dkappa : float
        ``d kappa / ds``, 1/m^2.
    """
    return _eval(P, float(s))


@kernel
def path_eval_many(P, s_values):
    """:func:`path_eval` at each of ``s_values`` (1-D), rows ``(x, y, gamma, kappa, dkappa)``.

    Parameters
    ----------
    P : ndarray, shape (n,)
        Packed path (``path.pack()``, C-contiguous float64; layout in the module docstring).
    s_values : ndarray, shape (k,)
        Arc lengths, m (float64).

    Returns
    -------
    ndarray, shape (k, 5)
        ``x, y`` (m), ``gamma`` (rad), ``kappa`` (1/m), ``dkappa`` (1/m^2).
    """
    out = np.empty((s_values.shape[0], 5))
    for i in range(s_values.shape[0]):
        x, y, g, k, dk = _eval(P, float(s_values[i]))
        out[i, 0] = x
        out[i, 1] = y
        out[i, 2] = g
        out[i, 3] = k
        out[i, 4] = dk
    return out


# -- projection ------------------------------------------------------------------------------
@kernel
def _projection(P, px, py, s):
    x, y, g, k, dk = _eval(P, s)
    e = -math.sin(g) * (px - x) + math.cos(g) * (py - y)
    return s, e, g, k, dk


@kernel
def _dist2(P, px, py, s):
    x, y, _, _, _ = _eval(P, s)
    return (px - x) ** 2 + (py - y) ** 2


@kernel
def _nearest_sample(P, px, py, lo, hi, num):
    """The nearest of ``numpy.linspace(lo, hi, num)`` to ``(px, py)`` (first of equals)."""
    div = num - 1
    delta = hi - lo
    step = delta / div
    best, best_d = lo, math.inf
    for i in range(num):
        if i == div:
            v = hi
        elif step == 0.0:
            v = i / div * delta + lo
        else:
            v = i * step + lo
        d = _dist2(P, px, py, v)
        if d != d:  # numpy.argmin stops at the first NaN
            return v
        if d < best_d:
            best, best_d = v, d
    return best


@kernel
def _newton(P, px, py, s, lo, hi):
    """Minimize ``|p - c(s)|^2 / 2`` on ``[lo, hi]`` from ``s``; ``ok`` if it settled inside."""
    for _ in range(NEWTON_ITERATIONS):
        x, y, g, k, _ = _eval(P, s)
        dx, dy = px - x, py - y
        c, sn = math.cos(g), math.sin(g)
        along = c * dx + sn * dy  # -g'(s)
        e = -sn * dx + c * dy
        curv = 1.0 - k * e  # g''(s)
        step = along / curv if curv > 0.1 else along  # gradient step where g is not convex
        limit = 0.5 / abs(k) if k != 0.0 else math.inf  # within a fraction of the curvature radius
        step = step if step < limit else limit
        step = step if step > -limit else -limit
        s_new = s + step
        s_new = s_new if s_new > lo else lo
        s_new = s_new if s_new < hi else hi
        scale = abs(s) if abs(s) > 1.0 else 1.0
        if abs(s_new - s) <= NEWTON_TOLERANCE * scale:
            return s_new, (lo < s_new and s_new < hi) or math.isinf(lo) or math.isinf(hi)
        s = s_new
    return s, False


@kernel
def _settle(P, px, py, s0, lo, hi):
    """Newton from ``s0`` in ``[lo, hi]``, restarted from the nearest of
    :data:`FALLBACK_SAMPLES` samples of ``[lo, hi]`` if it does not settle inside."""
    s, ok = _newton(P, px, py, s0, lo, hi)
    if not ok:
        start = _nearest_sample(P, px, py, lo, hi, np.int64(FALLBACK_SAMPLES))  # int64, not a literal
        s, _ = _newton(P, px, py, start, lo, hi)
    return _projection(P, px, py, s)


@kernel
def _finite_project(P, px, py, s_hint, use_hint):
    """Newton in ``s_hint +- search_window``, or from the nearest of the samples of the whole
    path every :data:`GLOBAL_SPACING` (at least :data:`GLOBAL_SAMPLES`) without a hint."""
    if use_hint:
        return _settle(P, px, py, s_hint, s_hint - P[SEARCH_WINDOW], s_hint + P[SEARCH_WINDOW])
    L = P[LENGTH]
    n = max(GLOBAL_SAMPLES, int(L / GLOBAL_SPACING))
    s0 = _nearest_sample(P, px, py, 0.0, L, n + 1)
    step = L / n
    lo, hi = s0 - 2 * step, s0 + 2 * step
    if P[CLOSED] == 0.0:
        if s0 <= 0:
            lo = -math.inf
        if s0 >= L:
            hi = math.inf
    return _settle(P, px, py, s0, lo, hi)


@kernel
def _circle_project(P, px, py, s_hint, use_hint):
    """Closed form: the polar angle of ``p``; the lap (closed) or the arc (open) nearest the
    hint, so the tracked ``s`` never jumps by a lap (laps chosen by rounding half to even)."""
    R, d, a0 = P[HEADER + 2], P[HEADER + 3], P[HEADER + 4]
    dx, dy = px - P[HEADER], py - P[HEADER + 1]
    r = math.hypot(dx, dy)
    if r == 0.0:  # every point is closest: stay at the hint
        return _projection(P, px, py, s_hint if use_hint else 0.0)
    s0 = d * R * (math.atan2(dy, dx) - a0)
    lap = 2 * math.pi * R
    if P[CLOSED] != 0.0:
        ref = s_hint if use_hint else 0.5 * lap
        s = s0 + lap * np.rint((ref - s0) / lap)
        return s, d * (R - r), a0 + d * s / R + d * math.pi / 2, d / R, 0.0
    # open arc: the polar candidate nearest the arc, or the tangent extension past an end
    L, w = P[LENGTH], P[SEARCH_WINDOW]
    s = s0 - lap * math.floor(s0 / lap)  # in [0, lap)
    if s > L:
        s = L if (s - L) < (lap - s) else 0.0
        return _settle(P, px, py, s, s - w, s + w)  # Newton along the end extension
    if use_hint and abs(s - s_hint) > w:
        return _settle(P, px, py, s_hint, s_hint - w, s_hint + w)
    return _projection(P, px, py, s)


@kernel
def _line_project(P, px, py, s_hint, use_hint):
    """Closed form, global: the line has one branch."""
    g = P[HEADER + 2]
    dx, dy = px - P[HEADER], py - P[HEADER + 1]
    c, sn = math.cos(g), math.sin(g)
    return c * dx + sn * dy, -sn * dx + c * dy, g, 0.0, 0.0


@kernel
def _project(P, px, py, s_hint, use_hint):
    kind = P[KIND]
    if kind == LINE:
        return _line_project(P, px, py, s_hint, use_hint)
    if kind == CIRCLE:
        return _circle_project(P, px, py, s_hint, use_hint)
    return _finite_project(P, px, py, s_hint, use_hint)


@_inline
def path_project(P, px, py, s_hint, use_hint):
    """Closest point of the path to ``(px, py)``: ``(s, e, gamma, kappa, dkappa)`` with the
    signed cross-track error ``e = n(s) . (p - c(s))``; ``use_hint`` (true or false) keeps the
    search local around ``s_hint`` (ignored by the line, whose projection is global).

    Parameters
    ----------
    P : ndarray, shape (n,)
        Packed path (``path.pack()``, C-contiguous float64; layout in the module docstring).
    px, py : float
        The point, m (the robot's CM).
    s_hint : float
        Arc length of the branch tracked so far, m (read only with ``use_hint``).
    use_hint : bool
        Search ``s_hint +- P[SEARCH_WINDOW]`` only, else the whole path.

    Returns
    -------
    s : float
        Arc length ``s*`` of the closest point, m.
    e : float
        Signed cross-track error, m (positive to the left).
    gamma : float
        Tangent angle, rad (continuous).
    kappa : float
        Signed curvature, 1/m.
    dkappa : float
        ``d kappa / ds``, 1/m^2.
    """
    return _project(P, float(px), float(py), float(s_hint), use_hint != 0)


@kernel
def path_call(P, op, a, b, s_hint, use_hint):
    """The entry point of the Python methods: :func:`path_eval` at ``s = a`` (``op =``
    :data:`OP_EVAL`), :func:`path_core` at ``a`` (:data:`OP_CORE`) or :func:`path_project` of
    ``(a, b)`` (:data:`OP_PROJECT`). Call with ``int, float, float, float, bool`` so that one
    compiled version serves every path.

    Parameters
    ----------
    P : ndarray, shape (n,)
        Packed path (``path.pack()``, C-contiguous float64; layout in the module docstring).
    op : int
        :data:`OP_EVAL`, :data:`OP_CORE` or :data:`OP_PROJECT`.
    a, b : float
        Arc length ``s`` (m; ``b`` unused), or the point ``(px, py)`` to project (m).
    s_hint : float
        Arc length of the tracked branch, m (:data:`OP_PROJECT` with ``use_hint``).
    use_hint : bool
        See :func:`path_project`.

    Returns
    -------
    tuple of 5 float
        ``(x, y, gamma, kappa, dkappa)``, or ``(s, e, gamma, kappa, dkappa)`` for
        :data:`OP_PROJECT`.
    """
    if op == OP_EVAL:
        return _eval(P, a)
    if op == OP_CORE:
        return _core(P, a)
    return _project(P, a, b, s_hint, use_hint)


# -- one path kind only ----------------------------------------------------------------------
_KIND_KERNELS = {  # what replaces the dispatch on P[KIND] (for_kind)
    LINE: {"_core": _line, "_project": _line_project},
    CIRCLE: {"_core": _circle, "_project": _circle_project},
    POLYLINE: {"_core": _polyline, "_project": _finite_project},
    SPLINE: {"_core": _spline, "_project": _finite_project},
}


def for_kind(k, kind):
    """``k`` (e.g. :func:`path_call` or the fused closed loop) with the dispatch on ``P[KIND]``
    replaced by one kind's functions down its calls (:func:`snakepath._jit.specialize`): it
    compiles that kind's geometry and projection only. Give it only paths of that kind.

    Parameters
    ----------
    k : Kernel
        A kernel of this package.
    kind : int
        :data:`LINE`, :data:`CIRCLE`, :data:`POLYLINE` or :data:`SPLINE` (``P[KIND]``).

    Returns
    -------
    Kernel
        Its copy for ``kind`` (made once), or ``k`` when it calls no path function.
    """
    kind = int(kind)
    return specialize(k, _KIND_KERNELS[kind], KIND_NAMES[kind])
