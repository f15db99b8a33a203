"""Shared machinery for paths of finite length: laps, end extension and local projection.

A subclass describes one pass over ``0 <= s <= length`` with :meth:`FinitePath._core`;
this class turns it into a path defined for every ``s``:

- closed paths (``end = "loop"``): ``c(s + L) = c(s)`` and ``gamma(s + L) = gamma(s) + turning``,
  so the tangent angle is continuous over any number of laps (``+2 pi`` a lap for a simple
  counter-clockwise loop);
- open paths (``end = "stop"``): past ``s = 0`` or ``s = L`` the path continues along its end
  tangent (curvature zero), so the projection and the LOS angle stay defined after the end.

Projection with a hint is local: Newton's method on ``g(s) = |p - c(s)|^2 / 2`` started at
``s_hint`` and kept inside ``s_hint +- search_window``; if Newton does not settle there, the
window is sampled and Newton restarted from the nearest sample. It therefore never jumps to a
piece of the path farther than ``search_window`` along the path, which is what keeps the
tracked branch on a nearly self-touching path. Without a hint the whole path is sampled.

The built-in paths run this algorithm compiled (:func:`snakepath.paths.kernels.path_eval`
and :func:`~snakepath.paths.kernels.path_project`); the Python methods of this class are
the same algorithm for a path written in Python, a subclass that implements :meth:`_core`.
A subclass of a built-in path that overrides ``_core`` (or ``_eval``) is evaluated by them
too, so its own code is what runs.
"""

from __future__ import annotations

import math
from abc import abstractmethod

import numpy as np

from . import kernels
from .base import GEOMETRY_METHODS, CompiledPath, Path, Projection

NEWTON_ITERATIONS = kernels.NEWTON_ITERATIONS
NEWTON_TOLERANCE = kernels.NEWTON_TOLERANCE


class FinitePath(Path):
    """Base class for paths of finite length ``length`` (see the module docstring).

    Subclasses set ``length``, ``closed``, ``turning`` (``gamma(L) - gamma(0)``),
    ``search_window`` and implement :meth:`_core`.
    """

    turning: float = 0.0
    search_window: float = 1.0

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if issubclass(cls, CompiledPath) and not cls._packable:
            # a built-in path with Python geometry: the Python methods below, not the kernels
            own = [
                b
                for b in cls.__mro__
                if issubclass(b, CompiledPath) and b is not CompiledPath and "_kind" not in b.__dict__
            ]
            for name in GEOMETRY_METHODS:
                if name != "_core" and not any(name in b.__dict__ for b in own):
                    setattr(cls, name, getattr(FinitePath, name))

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
        """``n`` points along the path for plotting, shape (n, 2).

        Parameters
        ----------
        n : int
            Number of points, evenly spaced in arc length from ``s = 0``.
        s_max : float, optional
            Last arc length of a closed path, m, to draw more than one lap; an open path is
            sampled to its ``length`` whatever ``s_max``.

        Returns
        -------
        ndarray, shape (n, 2)
            m.
        """
        top = self.length if s_max is None or not self.closed else max(self.length, s_max)
        return self._points(np.linspace(0.0, top, n))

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
            grid = np.linspace(lo, hi, kernels.FALLBACK_SAMPLES)
            s, _ = self._newton(p, float(grid[int(np.argmin([self._dist2(p, v) for v in grid]))]), lo, hi)
        return self._projection(p, s)

    def _dist2(self, p, s):
        x, y, *_ = self._eval(s)
        return (p[0] - x) ** 2 + (p[1] - y) ** 2

    def _global_guess(self, p):
        n = max(kernels.GLOBAL_SAMPLES, int(self.length / kernels.GLOBAL_SPACING))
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
    """``points`` as a finite float array of shape (n, 2), n >= 3 closed or 2 open; else ValueError.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    points : array_like, shape (n, 2)
        Points, m.
    closed : bool
        Whether the path through them loops (needs 3 points, not 2).

    Returns
    -------
    ndarray, shape (n, 2)
    """
    arr = np.asarray(points, dtype=float)
    need = 3 if closed else 2
    if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < need:
        raise ValueError(f"{name} must have shape (n, 2) with n >= {need} (got {arr.shape})")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite")
    return arr


#: ``a`` wrapped to ``(-pi, pi]`` (the compiled function's Python source, for scalars)
wrap_angle = kernels.wrap_angle.py_func
