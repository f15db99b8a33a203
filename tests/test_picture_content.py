"""The animation and the figures show the arrays of the run they were given.

* MP4: in each decoded frame the robot's pixels (the body's colour, ``C0``, inside the
  whole-run view, the legend left out) sit where the run's body is at that frame's time, mapped
  through the view's own axes; the robot moves across the frames. A robot frozen at one sample
  (while the clock and the error text still change the frame) fails.
* The figures' lines (matplotlib ``Line2D`` data) are the arrays their labels name.
"""

import numpy as np
import pytest
from matplotlib.colors import to_rgb

from snakepath import Scenario, simulate
from snakepath.viz import animation, figures
from snakepath.viz.scene import Scene, body_points, target_points

SPEEDUP, FPS = 10.0, 1.0  # one frame per 10 simulated seconds


@pytest.fixture(scope="module")
def run():
    data = Scenario.paper().to_dict()
    data["simulation"]["t_final"] = 60.0
    return simulate(Scenario.from_dict(data))


def _body_mask(frame, colour="C0", tol=70):
    """Pixels within ``tol`` (sum of |channel differences|) of the body's colour; the CM trail
    (the same colour at alpha 0.6) is ~150 away, so it is not counted."""
    rgb = np.array(to_rgb(colour)) * 255
    return np.abs(frame.astype(float) - rgb).sum(axis=2) < tol


def _overview_box(fig):
    """Pixel box (rows, columns of the image) of the whole-run view and of its legend."""
    fig.canvas.draw()
    height = fig.bbox.height
    ov = fig.axes[0]

    def box(extent):
        x0, y0, x1, y1 = extent.x0, extent.y0, extent.x1, extent.y1
        return int(height - y1), int(height - y0), int(x0), int(x1)

    return ov, box(ov.get_window_extent()), box(ov.get_legend().get_window_extent())


def test_the_robot_in_the_mp4_is_where_the_run_puts_it(run, tmp_path):
    import imageio_ffmpeg

    out = animation.animate(run, tmp_path / "run.mp4", speedup=SPEEDUP, fps=FPS, dpi=100)
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = reader.__next__()
    w, h = meta["size"]
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(h, w, 3) for f in reader]
    times = animation.frame_times([run], SPEEDUP, FPS)
    assert len(frames) == len(times) == 7

    still = animation.frame(run, 0.0)  # the same layout: 9.6 x 5.4 in at 100 dpi
    assert (still.bbox.width, still.bbox.height) == (w, h)
    ov, (r0, r1, c0, c1), (lr0, lr1, lc0, lc1) = _overview_box(still)
    scene = Scene.of(run)
    body = body_points(run, scene.half_length)
    target = ov.transData.transform(target_points(run, scene.path, scene.look_ahead))
    measured, expected = [], []
    for frame, t in zip(frames, times, strict=True):
        mask = _body_mask(frame)
        mask[lr0 - 2 : lr1 + 2, lc0 - 2 : lc1 + 2] = False  # the legend's line sample
        k = int(np.searchsorted(run.t, t, side="right")) - 1
        tx, ty = int(round(target[k, 0])), int(round(h - target[k, 1]))
        mask[ty - 8 : ty + 9, tx - 8 : tx + 9] = False  # the LOS target's cross, same colour
        region = np.zeros_like(mask)
        region[r0:r1, c0:c1] = True
        rows, cols = np.nonzero(mask & region)
        assert len(rows) > 10, f"no robot drawn at t = {t}"
        measured.append((cols.mean(), rows.mean()))
        px = ov.transData.transform(body[k])  # display coordinates, y up
        expected.append((px[:, 0].mean(), h - px[:, 1].mean()))
    measured, expected = np.array(measured), np.array(expected)
    # the body's pixels follow the body (a few pixels: line width, the polyline's vertices)
    assert np.abs(measured - expected).max() < 4.0, np.abs(measured - expected).max()
    # and the robot moves across the view (about 3 m in 60 s at this scale)
    assert np.linalg.norm(measured[-1] - measured[0]) > 30


def test_the_animation_frame_draws_the_body_of_that_instant(run):
    fig = animation.frame(run, 25.0)
    body = body_points(run, Scene.of(run).half_length)
    k = int(np.searchsorted(run.t, 25.0, side="right")) - 1
    lines = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "body"]
    assert len(lines) == 1
    np.testing.assert_allclose(np.column_stack(lines[0].get_data()), body[k], atol=1e-12)
    head = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "head"][0]
    np.testing.assert_allclose(np.column_stack(head.get_data()), body[k, -1:], atol=1e-12)


def _lines(fig, label):
    found = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_label() == label]
    assert found, f"no line labelled {label!r}"
    return found


def _assert_line(line, x, y):
    lx, ly = (np.asarray(v, dtype=float) for v in line.get_data())
    np.testing.assert_array_equal(lx, x)
    np.testing.assert_array_equal(ly, y)


def test_the_summary_figure_plots_the_run(run):
    fig = figures.summary(run)
    n = run.n_links
    _assert_line(_lines(fig, "cross-track error $e$")[0], run.t, run.cross_track)
    _assert_line(_lines(fig, "CM")[0], run.x[:, n], run.x[:, n + 1])
    for i in range(n - 1):
        _assert_line(_lines(fig, f"joint $y_{i + 1}$")[0], run.t, run.y[:, i])
        _assert_line(_lines(fig, rf"$\tau_{i + 1}$")[0], run.t, run.tau[:, i])
    _assert_line(_lines(fig, f"head $y_{n}$")[0], run.t, run.y[:, -1])


def test_the_torque_figure_plots_power_and_its_integral(run):
    fig = figures.torque_and_power(run)
    qdot = run.xdot[:, : run.n_links - 1]
    power = np.abs(run.tau * qdot).sum(axis=1)
    (p_line,) = _lines(fig, r"power $\sum_i |\tau_i \dot q_i|$")
    np.testing.assert_allclose(p_line.get_ydata(), power, rtol=1e-12, atol=1e-15)
    (e_line,) = _lines(fig, "energy spent")
    energy = np.concatenate([[0.0], np.cumsum((power[1:] + power[:-1]) / 2 * np.diff(run.t))])
    np.testing.assert_allclose(e_line.get_ydata(), energy, rtol=1e-12, atol=1e-15)
    assert e_line.get_ydata()[-1] == pytest.approx(run.metrics()["energy_J"], rel=1e-12)
    for i in range(run.n_links - 1):
        _assert_line(_lines(fig, rf"$\tau_{i + 1}$")[0], run.t, run.tau[:, i])


def test_the_paper_figures_plot_the_run(run):
    fig = figures.fig2_compensator(run)
    _assert_line(_lines(fig, r"$\phi_0$")[0], run.t, run.state("phi_0"))
    _assert_line(_lines(fig, r"$\dot\phi_0$")[0], run.t, run.state("dphi_0"))
    fig = figures.fig4_head_angle(run)
    line = _lines(fig, r"$y_N = \theta_N - \Phi_N$")[0]
    k = np.searchsorted(run.t, line.get_xdata())
    np.testing.assert_array_equal(run.t[k], line.get_xdata())
    np.testing.assert_array_equal(run.y[k, -1], line.get_ydata())
    fig = figures.fig3_joints(run)
    for i in range(run.n_links - 1):
        q = _lines(fig, f"$q_{i + 1}$")[0]
        k = np.searchsorted(run.t, q.get_xdata())
        np.testing.assert_array_equal(run.x[k, i], q.get_ydata())
        y = _lines(fig, f"$y_{i + 1}$")[0]
        k = np.searchsorted(run.t, y.get_xdata())
        np.testing.assert_array_equal(run.y[k, i], y.get_ydata())
