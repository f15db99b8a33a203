"""A path from its plain description, the ``[path]`` table of a scenario (docs/paths-and-speed.md).

The scenario schema validates the table and hands it here; a stored run's metadata holds
the same table, so a loaded result rebuilds its path without the scenario layer.
"""

from __future__ import annotations

from collections.abc import Mapping

from .base import Path, StraightLine
from .circle import Circle
from .polyline import Polyline
from .spline import CubicSplinePath

#: fields each path type accepts (besides ``type``), in the order error messages name them
PATH_FIELDS = {
    "line": ("origin", "angle"),
    "circle": ("center", "radius", "clockwise", "start_angle", "sweep"),
    "waypoints": ("points", "corner_radius", "closed", "search_window"),
    "spline": ("points", "closed", "search_window"),
}
_KNOWN = {"type"}.union(*PATH_FIELDS.values())


def build_path(spec: Mapping) -> Path:
    """The path a ``[path]`` table describes; fields left out or None take their defaults.

    Parameters
    ----------
    spec : mapping
        ``type`` (``"line"``, ``"circle"``, ``"waypoints"`` or ``"spline"``, default
        ``"line"``) and the fields of :data:`PATH_FIELDS`.

    Returns
    -------
    Path
        :class:`StraightLine`, :class:`Circle`, :class:`Polyline` or :class:`CubicSplinePath`.

    Raises
    ------
    ValueError
        An unknown type or field, or values the path refuses.
    """
    kind = spec.get("type", "line")
    if kind not in PATH_FIELDS:
        raise ValueError(f"path.type: unknown path type {kind!r} (one of {', '.join(PATH_FIELDS)})")
    unknown = sorted(set(spec) - _KNOWN)
    if unknown:
        raise ValueError(f"path: unknown field(s) {', '.join(unknown)}")
    get = spec.get
    if kind == "circle":
        return Circle(
            tuple(get("center") or (0.0, 0.0)),
            get("radius"),
            clockwise=bool(get("clockwise")),
            start_angle=get("start_angle") or 0.0,
            sweep=get("sweep"),
        )
    if kind == "waypoints":
        return Polyline(
            get("points"),
            corner_radius=get("corner_radius") or 1.0,
            closed=bool(get("closed")),
            search_window=get("search_window") or 1.0,
        )
    if kind == "spline":
        return CubicSplinePath(
            get("points"), closed=bool(get("closed")), search_window=get("search_window") or 1.0
        )
    origin = get("origin")
    angle = get("angle")
    return StraightLine(
        tuple(origin if origin is not None else (0.0, 0.0)), angle if angle is not None else 0.0
    )


__all__ = ["PATH_FIELDS", "build_path"]
