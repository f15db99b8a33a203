"""Figures of a run: the paper's Figures 2-5, a phase portrait, torque and power, and a
one-page summary.

Each function takes a :class:`~snakepath.sim.Result` and returns a
:class:`matplotlib.figure.Figure` built on the Agg canvas: importing this module or drawing
a figure never switches Matplotlib's global backend (inline plots in Jupyter keep working,
and ``fig`` displays there as usual). Nothing is shown or saved unless asked;
:func:`save_paper_figures` writes PNG, PDF or SVG. :func:`plot` draws any of them for a
result alone, reading the path and robot from its stored scenario.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path as FilePath

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..metrics import CONVERGENCE_BAND_M, actuator_power
from ..model import kinematics
from ..paths import StraightLine
from ..scenario import Scenario
from ..scenario.loop import applied_limits as _applied_limits
from .declutter import declutter
from .formats import FORMATS

#: a legend with more entries than this is not drawn (it cannot be read, and drawing a
#: 1000-entry legend takes most of a large robot's figure time); the axes say why instead
MAX_LEGEND_ENTRIES = 24


def _legend(ax, entries: int, **kwargs) -> None:
    """``ax.legend(**kwargs)`` when ``entries`` can be read, else a note in the corner."""
    if entries <= MAX_LEGEND_ENTRIES:
        ax.legend(**kwargs)
        return
    ax.text(0.01, 0.02, f"{entries} curves: no legend (over {MAX_LEGEND_ENTRIES} cannot be read)",
            transform=ax.transAxes, fontsize=7, alpha=0.7)  # fmt: skip


def new_figure(figsize) -> Figure:
    """An empty constrained-layout Figure on its own Agg canvas (no pyplot, no global state).

    Parameters
    ----------
    figsize : tuple of float
        Width and height, inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def applied_limits(result) -> tuple[float | None, float | None]:
    """``(torque_limit, joint_limit)`` of the run's ``[actuators]`` where its loop applies them
    (:func:`snakepath.scenario.loop.applied_limits`), else None each.

    Parameters
    ----------
    result : Result
        A run whose metadata holds its scenario.

    Returns
    -------
    tuple
        N m and rad, or None.
    """
    return _applied_limits(result.metadata.get("scenario") or {})


def _limit_lines(ax, limit, unit: str, what: str) -> None:
    """A limit drawn as dashed lines at +-``limit`` (nothing when None)."""
    if limit is None:
        return
    ax.axhline(limit, color="C3", lw=0.8, ls="--", label=f"{what} ±{limit:g} {unit}")
    ax.axhline(-limit, color="C3", lw=0.8, ls="--")


def desired_path_points(path, result, n: int = 400) -> np.ndarray:
    """Points of the desired path over the part the run covers; a closed path once around
    (sampled past its end it would draw over itself, and its dashes would look solid).

    Parameters
    ----------
    path : Path
        The desired path.
    result : Result
        The run (its ``path_s`` range).
    n : int
        Number of points.

    Returns
    -------
    ndarray, shape (n, 2)
    """
    finite = np.isfinite(result.path_s)
    s_min = float(np.nanmin(result.path_s)) if finite.any() else 0.0
    s_max = float(np.nanmax(result.path_s)) if finite.any() else 1.0
    length = getattr(path, "length", None)
    if getattr(path, "closed", False) and length is not None and np.isfinite(length):
        return np.array([path.point(v) for v in np.linspace(0.0, length, n)])
    if isinstance(path, StraightLine):
        return path.sample(n, s_max=s_max + 0.5, s_min=min(s_min, 0.0) - 0.5)
    return path.sample(n, s_max=s_max + 0.5)


def _serpenoid_reference(result):
    """Joint references Phi_i(eta, phi_0) = q_i - y_i, as recorded by the controller."""
    n = result.n_links
    return result.x[:, : n - 1] - result.y[:, : n - 1]


def _first_seconds_inset(ax, t, series, seconds, labels=None, loc=(0.55, 0.55, 0.42, 0.4)):
    """An inset of the first ``seconds`` of ``series`` (fast transients vanish on long axes)."""
    if len(t) < 2 or t[-1] - t[0] <= 2 * seconds:
        return None
    sel = t <= t[0] + seconds
    inset = ax.inset_axes(loc)
    for k, y in enumerate(series):
        inset.plot(t[sel], y[sel], lw=0.8, color=f"C{k}" if labels is None or len(series) > 1 else "C0")
    inset.set_title(f"first {seconds:g} s", fontsize=7, pad=2)
    inset.tick_params(labelsize=6)
    inset.grid(alpha=0.3)
    return inset


def _snapshots(ax, result, robot, count, colour="C3", points=True):
    """The body at ``count`` instants, each labelled with its time at the head end."""
    for j, k in enumerate(np.linspace(0, len(result.t) - 1, count).astype(int)):
        body = kinematics.joint_positions(result.x[k], robot.half_length)
        ax.plot(
            body[:, 0],
            body[:, 1],
            "-o" if points else "-",
            color=colour,
            ms=2,
            lw=1.5,
            alpha=0.75,
            label="robot at the labelled times" if j == 0 else None,
        )
        ax.plot(body[-1, 0], body[-1, 1], "o", color="k", ms=3, label="head" if j == 0 else None)
        ax.annotate(f"{result.t[k]:.0f} s", body[-1], fontsize=7, xytext=(3, 4), textcoords="offset points")


def fig2_compensator(result) -> Figure:
    """Fig. 2: the dynamic compensator states (eq. 58) remain bounded.

    Parameters
    ----------
    result : Result
        A run of a controller with the states ``phi_0`` and ``dphi_0``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = new_figure((7, 4.5))
    axes = fig.subplots(2, 1, sharex=True)
    phi, dphi = result.state("phi_0"), result.state("dphi_0")
    axes[0].plot(result.t, phi, label=r"$\phi_0$")
    axes[0].set_ylabel(r"$\phi_0$ [rad]")
    axes[1].plot(result.t, dphi, color="C1", label=r"$\dot\phi_0$")
    axes[1].set_ylabel(r"$\dot\phi_0$ [rad/s]")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title("Fig. 2: states of the dynamic compensator (58)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    _first_seconds_inset(axes[1], result.t, [dphi], 10.0, loc=(0.6, 0.08, 0.37, 0.42))
    return declutter(fig)


def fig3_joints(result, window=(0.0, 20.0)) -> Figure:
    """Fig. 3: joints track the serpenoid references (above); joint errors decay (below).

    Parameters
    ----------
    result : Result
        A run.
    window : tuple of float
        Time window shown, s.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = result.n_links
    ref = _serpenoid_reference(result)
    fig = new_figure((7, 6))
    axes = fig.subplots(2, 1)
    sel = (result.t >= window[0]) & (result.t <= window[1])
    for i in range(n - 1):
        (line,) = axes[0].plot(result.t[sel], result.x[sel, i], label=f"$q_{i + 1}$")
        axes[0].plot(
            result.t[sel],
            ref[sel, i],
            "--",
            color=line.get_color(),
            lw=1,
            label=rf"$\Phi_{i + 1}$ (reference)",
        )
        axes[1].plot(result.t[sel], result.y[sel, i], label=f"$y_{i + 1}$")
    _limit_lines(axes[0], applied_limits(result)[1], "rad", "joint limit")
    axes[0].set_ylabel("joint angle [rad]")
    axes[0].set_title(f"Fig. 3: joints (solid) and serpenoid references (dashed), first {window[1]:g} s")
    _legend(axes[0], 2 * (n - 1), ncol=min(n - 1, 6), fontsize=7)
    axes[1].set_ylabel(r"joint error $y_i$ [rad]")
    axes[1].set_xlabel("time [s]")
    _legend(axes[1], n - 1, ncol=min(n - 1, 6), fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    return declutter(fig)


def fig4_head_angle(result, window=(0.0, 20.0)) -> Figure:
    """Fig. 4: the head-angle tracking error ``y_N`` (eq. 47) converges exponentially to zero.

    Parameters
    ----------
    result : Result
        A run.
    window : tuple of float
        Time window shown, s.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = new_figure((7, 3.5))
    ax = fig.subplots()
    sel = (result.t >= window[0]) & (result.t <= window[1])
    ax.plot(result.t[sel], result.y[sel, -1], label=r"$y_N = \theta_N - \Phi_N$")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"head-angle error $y_N$ [rad]")
    ax.set_title("Fig. 4: head-angle tracking error")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return declutter(fig)


def fig5_path(result, path=None, robot=None, snapshots=6) -> Figure:
    """Fig. 5: the CM converges to and follows the desired path (above, equal aspect, the robot
    drawn at labelled times); the cross-track error along the way (below, magnified).

    Parameters
    ----------
    result : Result
        A run.
    path : Path, optional
        The desired path (default: the x-axis).
    robot : SnakeRobot, optional
        Draws the body at ``snapshots`` instants when given.
    snapshots : int
        Number of body snapshots.

    Returns
    -------
    matplotlib.figure.Figure
    """
    path = path or StraightLine()
    n = result.n_links
    fig = new_figure((8, 6))
    ax, err = fig.subplots(2, 1, height_ratios=(1.4, 1.0))
    px, py = result.x[:, n], result.x[:, n + 1]
    pts = desired_path_points(path, result, 200 if isinstance(path, StraightLine) else 400)
    ax.plot(pts[:, 0], pts[:, 1], "k--", lw=1, label="desired path")
    ax.plot(px, py, color="C0", label="CM of the robot")
    if robot is not None and snapshots:
        _snapshots(ax, result, robot, snapshots)
    ax.set_xlabel("$p_x$ [m]")
    ax.set_ylabel("$p_y$ [m]")
    ax.set_aspect("equal", adjustable="datalim")
    paper = isinstance(path, StraightLine)  # the paper's Fig. 5 is the x-axis
    ax.set_title(("Fig. 5: " if paper else "") + "CM path and the desired path")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    along = result.path_s
    err.plot(along, result.cross_track, color="C0", lw=1, label="cross-track error $e$")
    err.axhspan(
        -CONVERGENCE_BAND_M, CONVERGENCE_BAND_M, color="0.9", label=f"±{CONVERGENCE_BAND_M * 100:g} cm band"
    )
    err.set_xlabel("arc length along the path $s$ [m]")
    err.set_ylabel("$e$ [m]")
    err.legend(fontsize=7)
    err.grid(alpha=0.3)
    return declutter(fig)


def phase_portrait(result) -> Figure:
    """Phase portraits: cross-track error ``e`` against ``de/dt`` (left), ``phi_0`` against
    ``dphi_0`` (right, eq. 58) with the start and end marked.

    Parameters
    ----------
    result : Result
        A run (the right panel needs the states ``phi_0`` and ``dphi_0``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = new_figure((10, 4.2))
    left, right = fig.subplots(1, 2)
    e = result.cross_track
    ok = np.isfinite(e)
    edot = np.full_like(e, np.nan)
    if ok.sum() > 2:
        edot[ok] = np.gradient(e[ok], result.t[ok])
    panels = [(left, e, edot, "$e$ [m]", r"$\dot e$ [m/s]", "cross-track error")]
    if "phi_0" in result.state_names and "dphi_0" in result.state_names:
        panels.append(
            (
                right,
                result.state("phi_0"),
                result.state("dphi_0"),
                r"$\phi_0$ [rad]",
                r"$\dot\phi_0$ [rad/s]",
                "dynamic compensator (58)",
            )
        )
    else:
        right.set_axis_off()
    for ax, a, b, xl, yl, title in panels:
        ax.plot(a, b, lw=0.6, color="C0", label="trajectory")
        ax.plot(a[:1], b[:1], "o", color="C2", label=f"start, t = {result.t[0]:g} s")
        ax.plot(a[-1:], b[-1:], "s", color="C3", label=f"end, t = {result.t[-1]:g} s")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(f"phase portrait: {title}")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    return declutter(fig)


def torque_and_power(result) -> Figure:
    """Joint torques ``tau_i`` (above, the first seconds inset), actuator power and the energy
    spent (below).

    Parameters
    ----------
    result : Result
        A run.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = new_figure((8, 6))
    top, bottom = fig.subplots(2, 1, sharex=True)
    for i in range(result.tau.shape[1]):
        top.plot(result.t, result.tau[:, i], lw=0.7, label=rf"$\tau_{i + 1}$")
    _limit_lines(top, applied_limits(result)[0], "N m", "torque limit")
    top.set_ylabel("joint torque [N m]")
    top.set_title("joint torques and actuator power")
    _legend(top, result.tau.shape[1], fontsize=7, ncol=min(result.tau.shape[1], 4), loc="lower left")
    _first_seconds_inset(top, result.t, list(result.tau.T), 5.0, labels=True)
    power = actuator_power(result.tau, result.xdot)
    bottom.plot(result.t, power, lw=0.6, color="C0", label=r"power $\sum_i |\tau_i \dot q_i|$")
    bottom.set_ylabel("power [W]")
    bottom.set_xlabel("time [s]")
    energy = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(result.t))])
    twin = bottom.twinx()
    twin.plot(result.t, energy, color="C3", lw=1.2, label="energy spent")
    twin.set_ylabel("energy [J]")
    lines = bottom.get_lines() + twin.get_lines()
    bottom.legend(lines, [ln.get_label() for ln in lines], fontsize=7, loc="upper left")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    return declutter(fig)


def summary(result, path=None, robot=None) -> Figure:
    """One page: path with timed snapshots, cross-track error, outputs ``y_i``, torques.

    Parameters
    ----------
    result : Result
        A run.
    path : Path, optional
        The desired path (default: the x-axis).
    robot : SnakeRobot, optional
        Draws the body at five labelled instants when given.

    Returns
    -------
    matplotlib.figure.Figure
    """
    path = path or StraightLine()
    n = result.n_links
    fig = new_figure((11, 7.5))
    axes = fig.subplots(2, 2)
    ax = axes[0, 0]
    pts = desired_path_points(path, result, 300)
    ax.plot(pts[:, 0], pts[:, 1], "k--", lw=1, label="desired path")
    ax.plot(result.x[:, n], result.x[:, n + 1], label="CM")
    if robot is not None:
        _snapshots(ax, result, robot, 5, points=False)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=7)
    ax.set_title(f"{result.controller}: {result.status}")
    ax = axes[0, 1]
    ax.plot(result.t, result.cross_track, label="cross-track error $e$")
    band = f"±{CONVERGENCE_BAND_M * 100:g} cm (convergence band)"
    ax.axhline(CONVERGENCE_BAND_M, color="k", lw=0.6, ls=":", label=band)
    ax.axhline(-CONVERGENCE_BAND_M, color="k", lw=0.6, ls=":")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("cross-track error [m]")
    ax.legend(fontsize=7, loc="lower left")
    _first_seconds_inset(ax, result.t, [result.cross_track], 20.0)
    ax = axes[1, 0]
    for i in range(n - 1):
        ax.plot(result.t, result.y[:, i], lw=0.8, label=f"joint $y_{i + 1}$")
    ax.plot(result.t, result.y[:, -1], "k", lw=1.2, label=f"head $y_{n}$")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("outputs y [rad] (eq. 47)")
    _legend(ax, n, fontsize=7, ncol=2, loc="lower right")
    _first_seconds_inset(ax, result.t, list(result.y.T), 5.0, labels=True)
    ax = axes[1, 1]
    for i in range(n - 1):
        ax.plot(result.t, result.tau[:, i], lw=0.8, label=rf"$\tau_{i + 1}$")
    _limit_lines(ax, applied_limits(result)[0], "N m", "torque limit")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint torque [N m]")
    _legend(ax, n - 1, fontsize=7, ncol=min(n - 1, 4), loc="lower left")
    _first_seconds_inset(ax, result.t, list(result.tau.T), 5.0, labels=True)
    for a in axes.flat:
        a.grid(alpha=0.3)
    return declutter(fig)


#: zlib level of PNG files: the default's pixels in half the time, files ~20 % larger
PNG_COMPRESS_LEVEL = 1

PAPER_FIGURES = {
    "fig2_compensator": fig2_compensator,
    "fig3_joints": fig3_joints,
    "fig4_head_angle": fig4_head_angle,
    "fig5_path": fig5_path,
    "phase_portrait": phase_portrait,
    "torque_power": torque_and_power,
}


def save_figure(fig: Figure, out, dpi: float = 130) -> FilePath:
    """Write ``fig`` to ``out`` (the format follows the suffix: .png, .pdf or .svg).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    out : str or pathlib.Path
        File name.
    dpi : float
        Resolution of raster output (and of raster parts of PDF/SVG).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    out = FilePath(out)
    kind = out.suffix.lstrip(".").lower()
    if kind not in FORMATS:
        raise ValueError(f"figure format must be one of {FORMATS} (got {out.suffix!r})")
    fig.savefig(
        out, dpi=dpi, **({"pil_kwargs": {"compress_level": PNG_COMPRESS_LEVEL}} if kind == "png" else {})
    )
    return out


def write_figure(make, out, dpi: float = 130) -> FilePath:
    """Make a figure and write it: ``save_figure(make(), out, dpi)``, the figure made at the
    resolution it is written at, so that the layout :func:`~snakepath.viz.declutter.declutter`
    computed and checked is the one written; a PNG then is not laid out a second time.

    Parameters
    ----------
    make : callable
        No arguments; returns a figure of this module (it ends in ``declutter``).
    out : str or pathlib.Path
        File name (.png, .pdf or .svg).
    dpi : float
        Resolution.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    import matplotlib

    with matplotlib.rc_context({"figure.dpi": dpi}):
        fig = make()
    if FilePath(out).suffix.lower() == ".png" and fig.dpi == dpi:
        # the positions stay as the constrained layout left them; no engine at all (not "none",
        # whose placeholder has savefig draw the figure once more before drawing it to the file)
        with matplotlib.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
            fig.set_layout_engine(None)
    return save_figure(fig, out, dpi=dpi)


def save_paper_figures(result, out_dir, path=None, robot=None, dpi=130, fmt="png") -> list[FilePath]:
    """Write the paper's Figures 2-5, the phase portrait and torque/power into ``out_dir``.

    Parameters
    ----------
    result : Result
        A run.
    out_dir : str or pathlib.Path
        Folder (created if missing).
    path : Path, optional
        The desired path (default: the x-axis).
    robot : SnakeRobot, optional
        Draws body snapshots in Fig. 5.
    dpi : float
        Resolution.
    fmt : {"png", "pdf", "svg"}
        File format.

    Returns
    -------
    list of pathlib.Path
        The files written (``fig2_compensator.png`` ... ``torque_power.png``).
    """
    if fmt not in FORMATS:
        raise ValueError(f"fmt must be one of {FORMATS} (got {fmt!r})")
    out_dir = FilePath(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [
        write(name, result, out_dir / f"{name}.{fmt}", path=path, robot=robot, dpi=dpi)
        for name in PAPER_FIGURES
    ]


def write(kind: str, result, out, path=None, robot=None, dpi: float = 130) -> FilePath:
    """Draw the figure ``kind`` of ``result`` and write it to ``out`` (:func:`write_figure`).

    Parameters
    ----------
    kind : str
        ``"summary"`` or a key of :data:`PAPER_FIGURES`.
    result : Result
        A run.
    out : str or pathlib.Path
        The file; its suffix (.png, .pdf, .svg) gives the format.
    path : Path, optional
        The desired path, for the figures that draw it (default: the x-axis).
    robot : SnakeRobot, optional
        Draws body snapshots in the figures that draw the robot.
    dpi : float
        Dots per inch.

    Returns
    -------
    pathlib.Path
        ``out``, written.
    """
    make = {"summary": summary, **PAPER_FIGURES}[kind]
    args = {"path": path, "robot": robot} if make in (summary, fig5_path) else {}
    return write_figure(partial(make, result, **args), out, dpi=dpi)


def plot(result, kind: str = "summary", **kwargs) -> Figure:
    """The figure ``kind`` of ``result``, with the path and robot of its stored scenario (the
    paper's without one): ``snakepath.viz.plot(result)`` is the one-page summary.

    Parameters
    ----------
    result : Result
        A run.
    kind : str
        ``"summary"`` or a key of :data:`PAPER_FIGURES`.
    **kwargs
        Passed to the figure function.

    Returns
    -------
    matplotlib.figure.Figure
    """
    makers = {"summary": summary, **PAPER_FIGURES}
    if kind not in makers:
        raise ValueError(f"kind must be one of {sorted(makers)} (got {kind!r})")
    make = makers[kind]
    if make in (summary, fig5_path):
        stored = result.metadata.get("scenario")
        scenario = Scenario.from_dict(stored) if stored else Scenario.paper()
        kwargs.setdefault("path", scenario.path.build())
        kwargs.setdefault("robot", scenario.build_plant())
    return make(result, **kwargs)
