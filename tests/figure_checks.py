"""What a reader would stumble on in a figure: a legend or an inset drawn over data.

:func:`hidden_data` lists, for one Matplotlib figure, every legend that covers a line of its
axes (data, a band edge or a limit; of the axes or of a twin sharing them) or an inset, and
every inset that covers a line of its parent axes *after* the inset's own time range (an inset
of the first seconds may sit over those seconds: it shows them larger). Lines are taken every
0.5 % of the axes along their length, so a sparse straight line counts as well as a dense curve.
"""

from __future__ import annotations

import numpy as np

from snakepath.viz.declutter import line_points


def _twins(fig, ax) -> list:
    pos = ax.get_position().bounds
    return [
        a
        for a in fig.axes
        if a is ax or (a not in ax.child_axes and np.allclose(a.get_position().bounds, pos))
    ]


def _inside(box, pts: np.ndarray) -> int:
    if not len(pts):
        return 0
    return int(
        ((pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0) & (pts[:, 1] < box.y1)).sum()
    )


def hidden_data(fig, name: str = "figure") -> list[str]:
    """Every legend or inset of ``fig`` that hides a line (module docstring); empty when none."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    problems = []
    insets = {id(c) for a in fig.axes for c in a.child_axes}
    for ax in fig.axes:
        if id(ax) in insets or not ax.get_visible():
            continue
        title = ax.get_title() or ax.get_ylabel() or "axes"
        shared = _twins(fig, ax)
        pts = [a.transAxes.transform(line_points(a)) for a in shared]
        pts = np.concatenate([p for p in pts if len(p)]) if any(len(p) for p in pts) else np.zeros((0, 2))
        boxes = []
        for inset in ax.child_axes:
            box = inset.get_tightbbox(renderer)
            boxes.append(box)
            t_end = inset.get_xlim()[1]
            hit = _inside(box, ax.transAxes.transform(line_points(ax, after=t_end)))
            if hit:
                problems.append(
                    f"{name} / {title}: the inset covers {hit} points of the curves after {t_end:g}"
                )
        for a in shared:
            legend = a.get_legend()
            if legend is None or not legend.get_visible():
                continue
            box = legend.get_window_extent(renderer)
            hit = _inside(box, pts)
            if hit:
                problems.append(f"{name} / {title}: the legend covers {hit} points of the curves")
            if any(box.overlaps(b) for b in boxes):
                problems.append(f"{name} / {title}: the legend covers the inset")
    return problems
