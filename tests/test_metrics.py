"""Metrics that include the hard parts: first entry into the band, the error after it, the
largest error on each piece of the path; and runs without samples."""

import json
import math

import numpy as np
import pytest

from snakepath import Result, scenarios
from snakepath.cli import main
from snakepath.comparison.compare import TABLE_COLUMNS, format_cell, markdown_table
from snakepath.metrics import METRIC_KEYS, segment_of, segment_starts
from snakepath.paths import Circle, CubicSplinePath, Polyline, StraightLine

NEW_KEYS = (
    "first_entry_s",
    "cross_track_rms_after_first_entry_m",
    "cross_track_max_after_first_entry_m",
    "cross_track_max_per_segment_m",
)


def _result(t, e, path_s=None, metadata=None, n=4):
    """A result whose only content is a cross-track error history (and arc lengths)."""
    t = np.asarray(t, float)
    T = len(t)
    zeros = np.zeros((T, n + 2))
    return Result(
        t=t,
        x=zeros.copy(),
        xdot=zeros.copy(),
        z=np.zeros((T, 3)),
        tau=np.zeros((T, n - 1)),
        y=np.zeros((T, n)),
        ydot=np.zeros((T, n)),
        cross_track=np.asarray(e, float),
        los_angle=np.zeros(T),
        path_s=np.zeros(T) if path_s is None else np.asarray(path_s, float),
        state_names=("phi_0", "dphi_0", "eta"),
        metadata=metadata or {},
    )


def test_first_entry_counts_the_corner_that_last_entry_skips():
    # in the band at t = 2, out through a "corner" (0.3 m) at t = 4, back in from t = 6
    t = np.arange(10.0)
    e = np.array([1.0, 0.5, 0.01, 0.02, 0.3, 0.2, 0.01, -0.02, 0.01, 0.0])
    m = _result(t, e).metrics(path=StraightLine())
    assert m["converged_at_s"] == 6.0
    assert m["first_entry_s"] == 2.0
    assert m["cross_track_max_after_convergence_m"] == pytest.approx(0.02)
    assert m["cross_track_max_after_first_entry_m"] == pytest.approx(0.3)
    assert m["cross_track_rms_after_first_entry_m"] == pytest.approx(math.sqrt(np.mean(e[2:] ** 2)))
    assert m["cross_track_rms_after_convergence_m"] == pytest.approx(math.sqrt(np.mean(e[6:] ** 2)))
    assert m["cross_track_max_per_segment_m"] == [pytest.approx(0.3)]  # a line is one segment


def test_never_in_the_band_gives_none():
    m = _result(np.arange(5.0), np.full(5, 0.4)).metrics(path=StraightLine())
    for key in NEW_KEYS + ("converged_at_s",):
        assert m[key] is None


def test_square_course_segments_are_legs_and_corners():
    square = Polyline([[0, 0], [4, 0], [4, 4], [0, 4]], corner_radius=1.0, closed=True)
    starts = segment_starts(square)
    # closed: s = 0 mid first leg; 4 legs + 4 fillets, the split first leg counted once
    assert len(starts) == 8 and starts[0] == 0.0
    leg, arc = 2.0, 0.5 * math.pi  # straight part 4 - 2 r, fillet r pi / 2
    np.testing.assert_allclose(np.diff(starts), [1.0, arc, leg, arc, leg, arc, leg])
    assert square.length - starts[-1] == pytest.approx(arc + 1.0)  # the last fillet, the rest of leg 1
    # one sample in the middle of every segment, laps after the first counted modulo the length
    mids = np.append(starts, square.length) + 0.0
    mids = 0.5 * (mids[:-1] + mids[1:])
    s = np.concatenate([mids, mids + square.length])
    e = np.concatenate([np.arange(8) / 100, np.arange(8)[::-1] / 100]) + 0.001
    e[0] = 0.0  # first entry at the first sample
    np.testing.assert_array_equal(segment_of(s, square), np.tile(np.arange(8), 2))
    m = _result(np.arange(16.0), e, path_s=s).metrics(path=square)
    assert m["cross_track_max_per_segment_m"] == pytest.approx(
        [max(a, b) for a, b in zip(e[:8], e[8:], strict=True)]
    )
    assert m["cross_track_max_after_first_entry_m"] == pytest.approx(e.max())


def test_open_paths_clip_before_the_start_and_after_the_end():
    course = Polyline([[0, 0], [5, 0], [5, 5]], corner_radius=1.0)
    starts = segment_starts(course)
    assert len(starts) == 3  # leg, fillet, leg
    assert list(segment_of([-3.0, 0.5, course.length + 10.0, np.nan], course)) == [0, 0, 2, -1]
    e = [0.0, 0.01, 0.2]
    m = _result([0.0, 1.0, 2.0], e, path_s=[-1.0, 0.5, course.length + 2.0]).metrics(path=course)
    assert m["cross_track_max_per_segment_m"] == [pytest.approx(0.01), None, pytest.approx(0.2)]


def test_spline_segments_run_between_its_points_and_lines_circles_are_one():
    points = [[0, 0], [2, 1], [4, 0], [6, 1]]
    open_spline = CubicSplinePath(points)
    starts = segment_starts(open_spline)
    assert len(starts) == 3 and starts[0] == 0.0
    for p, s in zip(points[1:], starts[1:], strict=False):
        np.testing.assert_allclose(open_spline.point(s), p, atol=1e-7)
    assert len(segment_starts(CubicSplinePath(points, closed=True))) == 4
    for path in (StraightLine(), Circle((0, 0), 2.0), Circle((0, 0), 2.0, sweep=1.0)):
        assert list(segment_starts(path)) == [0.0]


def test_the_path_is_rebuilt_from_the_scenario_in_metadata():
    scenario = scenarios.load("waypoints")
    path = scenario.path.build()
    s = np.linspace(0, 2 * path.length, 200)
    e = 0.03 * np.sin(s)
    result = _result(np.arange(200.0), e, path_s=s, metadata={"scenario": scenario.to_dict()})
    from_metadata = result.metrics()["cross_track_max_per_segment_m"]
    assert from_metadata == result.metrics(path=path)["cross_track_max_per_segment_m"]
    assert len(from_metadata) == len(segment_starts(path)) == 8
    assert _result(np.arange(200.0), e, path_s=s).metrics()["cross_track_max_per_segment_m"] is None


def test_metric_keys_are_the_contract_in_order():
    m = _result(np.arange(3.0), [0.0, 0.0, 0.0]).metrics(path=StraightLine())
    assert tuple(m) == METRIC_KEYS
    for key in NEW_KEYS + ("converged_at_s",):
        assert key in METRIC_KEYS


def test_a_run_without_samples_has_metrics_and_writes_nothing(tmp_path, monkeypatch, capsys):
    empty = _result(np.zeros(0), np.zeros(0))
    empty.status, empty.message = "diverged", "state is not finite at t = 0 s"
    m = empty.metrics()
    assert tuple(m) == METRIC_KEYS and m["status"] == "diverged"
    assert all(v is None for k, v in m.items() if k != "status")
    assert empty.converged_at() is None and empty.first_entry() is None

    import snakepath.runner

    monkeypatch.setattr(snakepath.runner, "simulate", lambda scenario, **kw: empty)
    out = tmp_path / "out"
    assert main(["run", "--out", str(out), "--quiet", "--json"]) == 1
    err = capsys.readouterr().err
    assert "no samples" in err and "diverged" in err and len(err.strip().splitlines()) == 1
    assert not (out / "result.npz").exists() and not (out / "trajectory.csv").exists()


def test_run_json_compare_and_sweep_show_the_new_metrics(tmp_path, capsys):
    assert main(["run", "--t-final", "60", "--out", str(tmp_path / "run"), "--quiet", "--json"]) == 0
    metrics = json.loads(capsys.readouterr().out)
    for key in NEW_KEYS:
        assert key in metrics
    shown = [key for key, _ in TABLE_COLUMNS]
    for key in NEW_KEYS:
        assert key in shown
    row = {"controller": "vhc", "cross_track_max_per_segment_m": [0.14, None, 0.05]}
    assert "0.14 / — / 0.05" in markdown_table([row])
    assert format_cell([]) == "—"


def test_sweep_table_and_csv_show_the_new_metrics(tmp_path, capsys):
    out = tmp_path / "sweep"
    code = main(
        ["sweep", "--set", "simulation.t_final=40", "--set", "controller.look_ahead=1.0", "--out", str(out)]
        + ["--workers", "1", "--quiet"]
    )
    assert code == 0
    table = capsys.readouterr().out
    header = table.splitlines()[0]
    for key in NEW_KEYS:
        assert key in header
    text = (out / "sweep.csv").read_text()
    header = text.splitlines()[0].split(",")
    # a per-segment list is spread over cross_track_max_seg1_m ... (here never reached: one empty column)
    assert any(h.startswith("cross_track_max_") and ("seg" in h or "per_segment" in h) for h in header)
    assert "[" not in text  # no list written as a string
    assert (out / "sweep.png").stat().st_size > 0
