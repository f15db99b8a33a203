"""Planar paths parameterized by arc length, and projection of the robot's CM onto them.

- :class:`StraightLine` - the paper's x-axis, or any line (unbounded, global projection);
- :class:`Circle` - circle or arc, either direction (closed form);
- :class:`Polyline` - waypoints with fillet-arc corners;
- :class:`CubicSplinePath` - C² cubic spline through points;
- :class:`CustomPath` - any curve ``u -> (x, y)`` the user supplies.

All but the straight line project locally around ``s_hint`` (see :mod:`.finite`). The
built-in paths are frozen parameter objects; their geometry is written once, as compiled
functions over ``path.pack()`` (:mod:`.kernels`). :func:`packable` tells a built-in path from
one written in Python. :func:`build_path` makes a path from its ``[path]`` table.
"""

import lazy_loader as _lazy

__getattr__, __dir__, _ = _lazy.attach(
    __name__,
    submod_attrs={
        "base": ["Path", "Projection", "StraightLine", "packable"],
        "circle": ["Circle"],
        "custom": ["CustomPath"],
        "finite": ["FinitePath"],
        "polyline": ["Polyline"],
        "spec": ["PATH_FIELDS", "build_path"],
        "spline": ["CubicSplinePath"],
    },
)

__all__ = [
    "PATH_FIELDS",
    "Circle",
    "CubicSplinePath",
    "CustomPath",
    "FinitePath",
    "Path",
    "Polyline",
    "Projection",
    "StraightLine",
    "build_path",
    "packable",
]
