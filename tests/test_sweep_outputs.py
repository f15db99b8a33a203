"""A sweep's per-segment values as columns of their own, and its figure."""

import math

import numpy as np
import pytest

from snakepath.sweep import flat_columns
from snakepath.viz.sweep_figure import SWEEP_METRICS, sweep_figure


def test_per_segment_lists_become_columns():
    row = {"run_id": 0, "controller.look_ahead": 1.0, "cross_track_max_per_segment_m": [0.05, 0.12, None],
           "initial.p": [0.0, 0.5], "status": "completed"}  # fmt: skip
    flat = flat_columns(row)
    segments = [f"cross_track_max_seg{k}_m" for k in (1, 2, 3)]
    assert list(flat) == [
        "run_id",
        "controller.look_ahead",
        *segments,
        "initial.p",
        "status",
    ]
    assert flat["initial.p"] == "[0.0, 0.5]"  # a swept vector stays one cell
    assert flat["cross_track_max_seg2_m"] == 0.12 and flat["cross_track_max_seg3_m"] is None
    assert flat_columns({"cross_track_max_per_segment_m": None}) == {"cross_track_max_per_segment_m": None}


def _rows(fields):
    rows = []
    grid = np.meshgrid(*[np.array([0.5, 1.0, 2.0])] * len(fields), indexing="ij")
    for k, values in enumerate(zip(*(g.ravel() for g in grid), strict=True)):
        row = dict(zip(fields, map(float, values), strict=True))
        row.update(first_entry_s=None if k == 0 else 10.0 + k, cross_track_rms_after_first_entry_m=0.01 * k,
                   mean_forward_speed_mps=0.05, peak_torque_Nm=0.1 + 0.01 * k)  # fmt: skip
        rows.append(row)
    return rows


@pytest.mark.parametrize("fields", [["controller.look_ahead"], ["gait.amplitude", "controller.look_ahead"],
                                    ["a", "b", "c"]])  # fmt: skip
def test_sweep_figure_draws_every_field_against_every_metric(fields):
    fig = sweep_figure(_rows(fields), fields)
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    expected = len(SWEEP_METRICS) * (1 if len(fields) == 2 else len(fields))
    assert len(axes) == expected
    if len(fields) == 2:  # heatmaps: one cell per run, the run that never entered marked
        assert all(len(ax.images) == 1 for ax in axes)
        assert "never" in [t.get_text() for t in axes[0].texts]
    else:
        assert {ax.get_xlabel() for ax in axes} == set(fields)
    fig.canvas.draw()


def test_sweep_figure_with_list_values_uses_labels():
    rows = [{"initial.p": [0, p], "first_entry_s": 10 * p, "cross_track_rms_after_first_entry_m": 0.01,
             "mean_forward_speed_mps": 0.05, "peak_torque_Nm": math.nan} for p in (0.5, 1.0)]  # fmt: skip
    fig = sweep_figure(rows, ["initial.p"])
    labels = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert labels == ["[0, 0.5]", "[0, 1.0]"]
