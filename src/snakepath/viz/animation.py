"""Animations of runs: the body (links as segments, head marked), the desired path, the LOS
target point, the CM trail, a clock and the speed-up factor.

:func:`animate` writes an MP4 (H.264 through the ``ffmpeg`` binary that the ``imageio-ffmpeg``
package ships; no system ffmpeg is needed) or a GIF (Pillow). Each frame is Matplotlib's Agg
canvas with the static parts rendered once and the moving artists blitted onto them (the
technique of ``matplotlib.animation``'s blitting, about 10x faster than redrawing the
figure per frame, which ``FuncAnimation.save`` does); :func:`frame` draws one instant
as a Matplotlib ``Figure``. Several results are drawn racing in one view, one colour each.
Figures are built with :class:`matplotlib.figure.Figure` and the Agg canvas: the global
backend is never switched.
"""

from __future__ import annotations

import math
from pathlib import Path as FilePath

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .scene import Scene, body_points, path_points, runs_and_labels, target_points

#: suffix -> default frames per second
FORMATS = {".mp4": 20, ".gif": 10}
#: width of the close-up view that follows the robot, m
CLOSE_UP_M = 3.0


class _Race:
    """The figure and its artists; :meth:`draw` moves every artist to time ``t``.

    The close-up view keeps fixed axes and moves the world instead (the data are drawn
    relative to the followed point), so that nothing but the moving artists changes from one
    frame to the next and :meth:`frames` can blit them onto one rendered background.
    """

    def __init__(self, results, labels, scene: Scene, speedup: float, size=(9.6, 5.4), dpi=100):
        self.results = results
        self.scene = scene
        self.speedup = speedup
        self.bodies = [body_points(r, scene.half_length) for r in results]
        self.targets = [target_points(r, scene.path, scene.look_ahead) for r in results]
        n = results[0].n_links
        self.cms = [r.x[:, n : n + 2] for r in results]
        self.fig = Figure(figsize=size, dpi=dpi)
        FigureCanvasAgg(self.fig)
        self.path_xy = path_points(results, scene.path)
        everything = np.concatenate([self.path_xy] + [b.reshape(-1, 2) for b in self.bodies])
        everything = everything[np.isfinite(everything).all(axis=1)]
        lo, hi = everything.min(axis=0), everything.max(axis=0)
        wide = (hi[0] - lo[0]) > 2.2 * (hi[1] - lo[1])
        if wide:  # a long straight run: the whole run as a strip on top, the close-up below
            grid = self.fig.add_gridspec(
                2, 1, height_ratios=(1.0, 1.3), left=0.07, right=0.98, top=0.88, bottom=0.09, hspace=0.35
            )
        else:
            grid = self.fig.add_gridspec(
                1, 2, width_ratios=(1.4, 1.0), left=0.07, right=0.98, top=0.88, bottom=0.1, wspace=0.2
            )
        self.overview = self.fig.add_subplot(grid[0])
        self.close = self.fig.add_subplot(grid[1])
        ov = self.overview
        ov.plot(self.path_xy[:, 0], self.path_xy[:, 1], "--", color="0.35", lw=1, label="desired path")
        ov.plot([lo[0], hi[0]], [lo[1], hi[1]], alpha=0)  # autoscale to the whole run
        ov.set_aspect("equal", adjustable="datalim")
        ov.set_title("whole run", fontsize=10)
        ov.set_xlabel("x [m]")
        ov.set_ylabel("y [m]")
        cl = self.close
        half = CLOSE_UP_M / 2
        width, height = (4.0 / 3.0 * 2 * half, 0.9 * half) if wide else (2 * half, 2 * half)
        cl.set_xlim(-width / 2, width / 2)
        cl.set_ylim(-height / 2, height / 2)
        cl.set_aspect("equal", adjustable="box")
        cl.set_title("close-up, following the robot", fontsize=10)
        cl.set_xlabel("x relative to the followed point [m]")
        (self.close_path,) = cl.plot([], [], "--", color="0.35", lw=1)
        for ax in (ov, cl):
            ax.grid(alpha=0.3)
        self.artists = []
        many = len(labels) > 1
        for k, label in enumerate(labels):
            colour = f"C{k}"
            per = {}
            for p, ax in (("o", ov), ("c", cl)):
                big = p == "c"
                (per[p + "trail"],) = ax.plot(
                    [], [], color=colour, lw=1, alpha=0.6, label=None if many else "CM trail"
                )
                (per[p + "body"],) = ax.plot(
                    [],
                    [],
                    "-",
                    color=colour,
                    lw=3.5 if big else 2,
                    solid_capstyle="round",
                    label=label if many else "body",
                )
                (per[p + "head"],) = ax.plot(
                    [], [], "o", color="k", ms=6 if big else 3, label="head" if k == 0 else None
                )
                (per[p + "target"],) = ax.plot(
                    [],
                    [],
                    "x",
                    color=colour,
                    ms=8 if big else 5,
                    mew=2,
                    label="LOS target" if k == 0 else None,
                )
            self.artists.append(per)
        ov.legend(loc="upper right", fontsize=7, ncol=3 if wide else 1, framealpha=0.8)
        # only the numbers change from frame to frame: the rest is drawn once (text is the
        # costliest artist to redraw)
        self.clock = self.fig.text(0.07, 0.94, "", fontsize=11, family="monospace")
        self.fig.text(0.24, 0.94, f"({speedup:g}x real time)", fontsize=11)
        if len(results) == 1:
            self.fig.text(0.42, 0.94, "cross-track error", fontsize=11)
            self.error = self.fig.text(0.56, 0.94, "", fontsize=11, family="monospace")
        else:
            self.error = None
        self.labels = labels
        self.moving = [self.close_path, *(a for per in self.artists for a in per.values()), self.clock]
        if self.error is not None:
            self.moving.append(self.error)
        for a in self.moving:
            a.set_animated(True)

    def index(self, r, t: float) -> int:
        k = int(np.searchsorted(r.t, t, side="right")) - 1
        return min(max(k, 0), len(r.t) - 1)

    def draw(self, t: float):
        """Move the artists to time ``t``; returns them."""
        ks = [self.index(r, t) for r in self.results]
        centre = [cm[k] for cm, k in zip(self.cms, ks, strict=True) if np.isfinite(cm[k]).all()]
        c = np.mean(centre, axis=0) if centre else np.zeros(2)
        for k, body, target, cm, per in zip(
            ks, self.bodies, self.targets, self.cms, self.artists, strict=True
        ):
            for p, shift in (("o", np.zeros(2)), ("c", c)):
                per[p + "trail"].set_data(cm[: k + 1, 0] - shift[0], cm[: k + 1, 1] - shift[1])
                per[p + "body"].set_data(body[k, :, 0] - shift[0], body[k, :, 1] - shift[1])
                per[p + "head"].set_data(body[k, -1:, 0] - shift[0], body[k, -1:, 1] - shift[1])
                per[p + "target"].set_data(target[k : k + 1, 0] - shift[0], target[k : k + 1, 1] - shift[1])
        self.close_path.set_data(self.path_xy[:, 0] - c[0], self.path_xy[:, 1] - c[1])
        self.clock.set_text(f"t = {t:6.1f} s")
        if self.error is not None:
            e = self.results[0].cross_track[ks[0]]
            self.error.set_text(f"{e:+.3f} m" if math.isfinite(e) else "")
        return self.moving

    def render(self, t: float) -> Figure:
        """The whole figure at time ``t``, the moving artists included (for a still)."""
        self.draw(t)
        for a in self.moving:
            a.set_animated(False)
        return self.fig

    def frames(self, times):
        """RGBA arrays, one per time: the static background drawn once, the moving artists
        blitted onto it."""
        canvas = self.fig.canvas
        canvas.draw()
        background = canvas.copy_from_bbox(self.fig.bbox)
        for t in times:
            canvas.restore_region(background)
            for a in self.draw(float(t)):
                a.axes.draw_artist(a) if a.axes is not None else self.fig.draw_artist(a)
            yield np.asarray(canvas.buffer_rgba())


def frame(results, t: float, *, labels=None, scene: Scene | None = None, speedup: float = 10.0) -> Figure:
    """One instant of the animation as a Figure (e.g. for a still in a document).

    Parameters
    ----------
    results : Result or sequence of Result
        The run, or several runs on the same path drawn together.
    t : float
        Time to draw, s (clamped to the run).
    labels : sequence of str, optional
        One per result (default: the controller names).
    scene : Scene, optional
        Path, link half-length and look-ahead (default: from the first result's scenario).
    speedup : float
        The speed-up factor printed beside the clock.

    Returns
    -------
    matplotlib.figure.Figure
    """
    results, labels = runs_and_labels(results, labels, "animate")
    return _Race(results, labels, scene or Scene.of(results[0]), speedup).render(float(t))


def frame_times(results, speedup: float, fps: float) -> np.ndarray:
    """The simulated instants shown by the frames: ``speedup / fps`` seconds apart, covering
    the longest run.

    Parameters
    ----------
    results : sequence of Result
        The runs.
    speedup : float
        Simulated seconds per second of video.
    fps : float
        Frames per second of video.

    Returns
    -------
    ndarray
        Times, s.
    """
    t0 = min(float(r.t[0]) for r in results)
    t1 = max(float(r.t[-1]) for r in results)
    count = int(math.floor((t1 - t0) * fps / speedup + 1e-9)) + 1
    return t0 + np.arange(count) * (speedup / fps)


def animate(
    results,
    out,
    *,
    labels=None,
    scene: Scene | None = None,
    speedup: float = 10.0,
    fps: float | None = None,
    dpi: float = 100,
    progress: bool = False,
) -> FilePath:
    """Write the animation of one run (or several racing on the same path) to ``out``.

    Parameters
    ----------
    results : Result or sequence of Result
        The run, or several runs on the same path drawn together (one colour each).
    out : str or pathlib.Path
        ``.mp4`` (H.264 through the ``ffmpeg`` that ``imageio-ffmpeg`` ships) or ``.gif``.
    labels : sequence of str, optional
        One per result (default: the controller names).
    scene : Scene, optional
        Path, link half-length and look-ahead (default: from the first result's scenario).
    speedup : float
        Simulated seconds per second of video (10: a 300 s run plays in 30 s).
    fps : float, optional
        Frames per second (default: 20 for MP4, 10 for GIF).
    dpi : float
        Resolution; the figure is 9.6 x 5.4 inches (960 x 540 pixels at 100 dpi).
    progress : bool
        A progress bar over frames (on stderr).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    out = FilePath(out)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise ValueError(f"out: the animation must end in .mp4 or .gif (got {out.name!r})")
    if not (math.isfinite(speedup) and speedup > 0):
        raise ValueError(f"speedup must be > 0 (got {speedup})")
    fps = FORMATS[suffix] if fps is None else float(fps)
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be > 0 (got {fps})")
    results, labels = runs_and_labels(results, labels, "animate")
    race = _Race(results, labels, scene or Scene.of(results[0]), speedup, dpi=dpi)
    times = frame_times(results, speedup, fps)
    frames = race.frames(times)
    if progress:
        from tqdm.auto import tqdm

        frames = tqdm(frames, total=len(times), unit="frame")
    width, height = race.fig.canvas.get_width_height()
    if suffix == ".mp4":
        _write_mp4(out, frames, (width, height), fps)
    else:
        _write_gif(out, frames, fps)
    return out


def _write_mp4(out: FilePath, frames, size, fps):
    import imageio_ffmpeg

    # yuv420p needs even sizes; H.264 at CRF 23: a 30 s video of the paper run is well below 1 MB
    even = (size[0] - size[0] % 2, size[1] - size[1] % 2)
    writer = imageio_ffmpeg.write_frames(
        str(out),
        even,
        fps=fps,
        codec="libx264",
        pix_fmt_in="rgba",
        pix_fmt_out="yuv420p",
        macro_block_size=1,
        output_params=["-crf", "23", "-preset", "veryfast"],
    )
    writer.send(None)
    try:
        for rgba in frames:
            writer.send(np.ascontiguousarray(rgba[: even[1], : even[0]]))
    finally:
        writer.close()


def _write_gif(out: FilePath, frames, fps):
    from PIL import Image

    # 64-colour frames, 1 byte per pixel: a 300 s run stays a few hundred MB at most in memory
    images = [Image.fromarray(rgba[..., :3]).quantize(colors=64) for rgba in frames]
    images[0].save(
        out, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0, optimize=False
    )
