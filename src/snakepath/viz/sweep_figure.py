"""``sweep.png``: each swept field against the main metrics of a sweep; a heatmap per metric
when exactly two fields are swept."""

from __future__ import annotations

import json
import math

import numpy as np
from matplotlib.figure import Figure

from .declutter import declutter
from .figures import new_figure

#: (row key, axis label) of the metrics drawn against the swept fields
SWEEP_METRICS = (
    ("first_entry_s", "first entry into the 5 cm band [s]"),
    ("cross_track_rms_after_first_entry_m", "e RMS after first entry [m]"),
    ("mean_forward_speed_mps", "speed along the path [m/s]"),
    ("peak_torque_Nm", "peak joint torque [N m]"),
)


def _number(value) -> float:
    return float(value) if isinstance(value, int | float) and math.isfinite(value) else math.nan


def _axis(values: list) -> tuple[np.ndarray, list[str] | None]:
    """Positions of a field's values: the numbers themselves, or 0, 1, ... with labels for
    anything else (lists such as ``initial.p``, strings, booleans)."""
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=float), None
    labels = list(dict.fromkeys(json.dumps(v) if not isinstance(v, str) else v for v in values))
    index = {label: k for k, label in enumerate(labels)}
    return np.array([index[json.dumps(v) if not isinstance(v, str) else v] for v in values], float), labels


def sweep_figure(rows: list[dict], fields, metrics=SWEEP_METRICS) -> Figure:
    """The sweep's figure.

    One field: a panel per metric, the metric against the field's values. Two fields: a
    heatmap per metric (the first field across, the second up; a run that never entered the
    band is a hatched cell marked "never"). More: a panel per (metric, field), every run a dot.

    Parameters
    ----------
    rows : list of dict
        Rows of ``sweep.json``: each run's swept values (keys ``fields``) and its metrics.
    fields : sequence of str
        The swept fields, in ``--set`` order.
    metrics : sequence of (str, str)
        Row key and axis label of each metric (default :data:`SWEEP_METRICS`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fields = list(fields)
    if not fields:
        raise ValueError("sweep_figure: no swept field")
    if not rows:
        raise ValueError("sweep_figure: no runs")
    if len(fields) == 2:
        return _heatmaps(rows, fields, metrics)
    n_fields, n_metrics = len(fields), len(metrics)
    fig = new_figure((3.4 * n_metrics, 2.9 * n_fields))
    axes = fig.subplots(n_fields, n_metrics, squeeze=False)
    for i, field in enumerate(fields):
        xs, labels = _axis([row.get(field) for row in rows])
        order = np.argsort(xs, kind="stable")
        for j, (key, label) in enumerate(metrics):
            ax = axes[i, j]
            ys = np.array([_number(row.get(key)) for row in rows])
            ok = np.isfinite(ys)
            line = "o-" if n_fields == 1 and labels is None else "o"
            ax.plot(xs[order][ok[order]], ys[order][ok[order]], line, color="C0", ms=4)
            if (~ok).any():  # never entered the band, or the run failed: marked along the bottom
                ax.plot(xs[~ok], np.zeros((~ok).sum()), "x", color="C3", transform=ax.get_xaxis_transform(),
                        clip_on=False, label="no value (never / failed)")  # fmt: skip
                ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.25), frameon=False)
            if labels is not None:
                ax.set_xticks(range(len(labels)), labels, rotation=30, fontsize=7)
            ax.set_xlabel(field)
            ax.set_ylabel(label, fontsize=8)
            ax.grid(alpha=0.3)
    fig.suptitle(f"sweep of {', '.join(fields)}: {len(rows)} runs", fontsize=10)
    return declutter(fig)


def _heatmaps(rows: list[dict], fields: list[str], metrics) -> Figure:
    x_all, x_labels = _axis([row.get(fields[0]) for row in rows])
    y_all, y_labels = _axis([row.get(fields[1]) for row in rows])
    xs, ys = np.unique(x_all), np.unique(y_all)
    fig = new_figure((3.9 * len(metrics), 3.4))
    axes = fig.subplots(1, len(metrics), squeeze=False)[0]
    for ax, (key, label) in zip(axes, metrics, strict=True):
        grid = np.full((len(ys), len(xs)), np.nan)
        for x, y, row in zip(x_all, y_all, rows, strict=True):
            grid[np.searchsorted(ys, y), np.searchsorted(xs, x)] = _number(row.get(key))
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        fig.colorbar(image, ax=ax, shrink=0.85).set_label(label, fontsize=8)
        for r, c in zip(*np.nonzero(~np.isfinite(grid)), strict=True):
            ax.add_patch(_never_cell(c, r))
            ax.text(c, r, "never", ha="center", va="center", fontsize=7, color="0.3")
        for r in range(len(ys)):
            for c in range(len(xs)):
                if np.isfinite(grid[r, c]):  # dark text on light cells, light on dark
                    red, green, blue, _ = image.cmap(image.norm(grid[r, c]))
                    ink = "k" if 0.299 * red + 0.587 * green + 0.114 * blue > 0.5 else "w"
                    ax.text(c, r, f"{grid[r, c]:.3g}", ha="center", va="center", fontsize=7, color=ink)
        ax.set_xticks(
            range(len(xs)), x_labels if x_labels is not None else [f"{v:g}" for v in xs], fontsize=7
        )
        ax.set_yticks(
            range(len(ys)), y_labels if y_labels is not None else [f"{v:g}" for v in ys], fontsize=7
        )
        ax.set_xlabel(fields[0])
        ax.set_ylabel(fields[1])
        ax.set_title(label, fontsize=9)
    fig.suptitle(f"sweep of {fields[0]} x {fields[1]}: {len(rows)} runs", fontsize=10)
    return fig


def _never_cell(column: int, row: int):
    from matplotlib.patches import Rectangle

    return Rectangle((column - 0.5, row - 0.5), 1, 1, facecolor="0.92", hatch="//", edgecolor="0.7", lw=0)
