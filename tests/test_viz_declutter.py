"""The legend candidates of ``snakepath.viz.declutter`` are where Matplotlib puts the legend:
each named position and grid point is the legend's one measured box moved, and the first free
one is found as the per-candidate test would find it."""

import numpy as np
from matplotlib.transforms import Bbox

from snakepath.viz import declutter as dc
from snakepath.viz.figures import new_figure


def _legend_figure():
    fig = new_figure((5, 3.5))
    ax = fig.subplots()
    t = np.linspace(0.0, 10.0, 500)
    ax.plot(t, np.sin(t), label="a sine")
    ax.plot(t, np.cos(t), label="a cosine")
    return fig, ax, ax.legend(fontsize=7, loc="lower left")


def test_named_positions_are_the_measured_box_moved():
    fig, ax, legend = _legend_figure()
    renderer = dc._layout(fig)
    legend.set_loc(dc.LEGEND_LOCATIONS[0])
    first = legend.get_window_extent(renderer)
    corners = dc._named_corners(legend, first, renderer)
    for loc, corner in zip(dc.LEGEND_LOCATIONS, corners, strict=True):
        legend.set_loc(loc)
        assert np.allclose(legend.get_window_extent(renderer).p0, corner, atol=1e-6), loc


def test_first_free_matches_the_box_by_box_test():
    rng = np.random.default_rng(3)
    pts = rng.uniform(0.0, 100.0, size=(400, 2))
    corners = rng.uniform(0.0, 90.0, size=(200, 2))
    obstacle = [Bbox.from_bounds(40.0, 40.0, 5.0, 5.0)]
    size = (6.0, 4.0)
    expected = next(
        (k for k, (x, y) in enumerate(corners)
         if not dc._covers(Bbox.from_bounds(x, y, *size), pts, obstacle)),
        None,
    )  # fmt: skip
    assert dc._first_free(corners, size, pts, obstacle) == expected
    assert dc._first_free(corners, size, np.zeros((0, 2)), []) == 0


def test_a_png_is_drawn_once(tmp_path, monkeypatch):
    """``write_figure`` leaves no layout engine, not even the "none" placeholder, for which
    savefig draws the whole figure once more before drawing it into the file."""
    from matplotlib.figure import Figure

    from snakepath.viz.figures import write_figure

    draws = []
    draw = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: draws.append(1) or draw(self, renderer))
    write_figure(lambda: dc.declutter(_legend_figure()[0]), tmp_path / "f.png", dpi=60)
    assert len(draws) == 1 and (tmp_path / "f.png").stat().st_size > 0
