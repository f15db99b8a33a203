"""The robustness map of one controller (``heatmap-CONTROLLER.png``): the grid's plants
coloured by outcome and convergence time, the random draws beside them."""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle

from .cases import SAMPLE_MASS_RANGE
from .judging import BOUND_RAD
from .report import cell_text, per_plant

#: legend text of each outcome
OUTCOME_LABELS = {
    "converged": "converged (colour: time)",
    "bounded": "bounded, not converged",
    "diverged": f"diverged (|q_i| ≥ {BOUND_RAD:g} rad)",
    "failed": "failed (controller or solver error)",
}
#: colour of each outcome but "converged" (coloured by its time)
OUTCOME_COLOURS = {"bounded": "#f4a259", "diverged": "#c0392b", "failed": "#4d4d4d"}


def _edges(values: list[float]) -> np.ndarray:
    """Cell edges on a log axis: geometric midpoints, the outer cells as wide as their neighbour."""
    v = np.log(np.asarray(sorted(values), dtype=float))
    if len(v) == 1:
        return np.exp([v[0] - 0.3, v[0] + 0.3])
    mid = (v[1:] + v[:-1]) / 2
    return np.exp(np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]]))


def heatmap(rows: list[dict], controller: str, t_final: float, title: str = ""):
    """One controller's robustness map.

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`row` (other controllers' rows are ignored).
    controller : str
        Whose map.
    t_final : float
        End of the runs, s: the top of the colour scale of convergence times.
    title : str
        Title (default: the controller's name).

    Returns
    -------
    matplotlib.figure.Figure
        A panel per mass scale (c_t scale across, c_n scale up, both logarithmic), a cell per
        grid plant coloured by its outcome (converged: by the time), a panel of the random
        draws; the Coulomb and friction-step outcomes in the title. With several sensor
        seeds, each plant shows its worst run.
    """
    mine = per_plant([r for r in rows if r["controller"] == controller])
    grid = [r for r in mine if r["case"] == "grid"]
    draws = [r for r in mine if r["case"] == "sample"]
    masses = sorted({r["mass_scale"] for r in grid})
    panels = max(len(masses) + (1 if draws else 0), 1)
    n_scales = max(len({r["ct_scale"] for r in grid}), len({r["cn_scale"] for r in grid}), 1)
    side = 3.4 if n_scales <= 6 else 0.45 * n_scales  # a cell wide enough for its label
    width = max(side * panels + 1.2, 7.5)
    height = max(4.0, side + 1.6)
    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)  # drawn off screen, with no pyplot state
    axes = fig.subplots(1, panels, squeeze=False)
    cell_font = 7 if n_scales <= 6 else 5.5
    axes = axes[0]
    cmap = colormaps["viridis"]
    norm = Normalize(0.0, t_final)

    def colour(r):
        if r["outcome"] == "converged":
            return cmap(norm(r["converged_at_s"]))
        return OUTCOME_COLOURS[r["outcome"]]

    all_scales = sorted({r["ct_scale"] for r in grid} | {r["cn_scale"] for r in grid}) or [0.3, 3.0]
    for ax, m in zip(axes, masses, strict=False):
        cells = [r for r in grid if r["mass_scale"] == m]
        ct_edges = _edges(sorted({r["ct_scale"] for r in cells}))
        cn_edges = _edges(sorted({r["cn_scale"] for r in cells}))
        cts, cns = sorted({r["ct_scale"] for r in cells}), sorted({r["cn_scale"] for r in cells})
        for r in cells:
            i, j = cts.index(r["ct_scale"]), cns.index(r["cn_scale"])
            x0, x1, y0, y1 = ct_edges[i], ct_edges[i + 1], cn_edges[j], cn_edges[j + 1]
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=colour(r), edgecolor="white", lw=1))
            text = {"bounded": "B", "diverged": "×", "failed": "!"}.get(r["outcome"])
            if text is None:
                text = f"{r['converged_at_s']:.0f}"
            ax.text(
                r["ct_scale"], r["cn_scale"], text, ha="center", va="center", fontsize=cell_font,
                color="white" if r["outcome"] != "bounded" else "black",
            )  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(ct_edges[0], ct_edges[-1])
        ax.set_ylim(cn_edges[0], cn_edges[-1])
        ax.set_xticks(cts, [f"{c:g}" for c in cts], fontsize=8, rotation=90 if len(cts) > 6 else 0)
        ax.set_yticks(cns, [f"{c:g}" for c in cns], fontsize=8)
        ax.minorticks_off()
        ax.set_xlabel("plant c_t / model c_t")
        ax.set_title(f"mass x{m:g}", fontsize=10)
    if draws:
        ax = axes[len(masses)]
        ax.scatter(
            [r["ct_scale"] for r in draws], [r["cn_scale"] for r in draws], c=[colour(r) for r in draws],
            s=40, edgecolors="black", linewidths=0.4,
        )  # fmt: skip
        lo = min([*all_scales, *(r["ct_scale"] for r in draws), *(r["cn_scale"] for r in draws)]) / 1.2
        hi = max([*all_scales, *(r["ct_scale"] for r in draws), *(r["cn_scale"] for r in draws)]) * 1.2
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ticks = [s for s in all_scales if lo <= s <= hi]
        ax.set_xticks(ticks, [f"{c:g}" for c in ticks])
        ax.set_yticks(ticks, [f"{c:g}" for c in ticks])
        ax.minorticks_off()
        ax.set_xlabel("plant c_t / model c_t")
        plural = "s" if len(draws) > 1 else ""
        masses_text = f"mass x{SAMPLE_MASS_RANGE[0]:g}–{SAMPLE_MASS_RANGE[1]:g}"
        ax.set_title(f"{len(draws)} random draw{plural} ({masses_text})", fontsize=10)
    axes[0].set_ylabel("plant c_n / model c_n")
    left, right = 0.9 / width, 1 - 1.3 / width  # inches: room for the labels and the colour bar
    bottom, top = 1.0 / height, 1 - 0.65 / height
    fig.subplots_adjust(bottom=bottom, top=top, left=left, right=right, wspace=0.35)
    bar_axes = fig.add_axes((right + 0.25 / width, bottom, 0.12 / width, top - bottom))
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=bar_axes, label="converged at [s]")
    handles = [
        Patch(color=OUTCOME_COLOURS[o], label=OUTCOME_LABELS[o]) for o in ("bounded", "diverged", "failed")
    ]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False)
    caption = []
    for r in mine:
        if r["case"] == "coulomb":
            caption.append(f"Coulomb plant: {cell_text(r)}")
        if r["case"] == "step":
            rec = r["recovery_time_s"]
            caption.append(
                f"friction x{r['step_factor']:g} at {r['step_time_s']:g} s: "
                + (f"back in band after {rec:.0f} s" if rec is not None else cell_text(r))
            )
    fig.suptitle(f"{title or controller}" + (f"  —  {'; '.join(caption)}" if caption else ""), fontsize=10)
    return fig
