"""Figures of a run: the paper's Figures 2-5 and a one-page summary.

Each function takes a :class:`~snakepath.sim.Result` and returns a Matplotlib ``Figure``;
nothing is shown or saved unless asked (``save_paper_figures`` writes PNGs).
"""

from __future__ import annotations

from pathlib import Path as FilePath

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..model import kinematics  # noqa: E402


def _serpenoid_reference(result):
    """Joint references Phi_i(eta, phi_0) = q_i - y_i, as recorded by the controller."""
    n = result.n_links
    return result.x[:, : n - 1] - result.y[:, : n - 1]


def fig2_compensator(result):
    """Fig. 2: the dynamic compensator states (phi_0, dphi_0) remain bounded."""
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 4.5), constrained_layout=True)
    axes[0].plot(result.t, result.state("phi_0"))
    axes[0].set_ylabel(r"$\phi_0$ [rad]")
    axes[1].plot(result.t, result.state("dphi_0"), color="C1")
    axes[1].set_ylabel(r"$\dot\phi_0$ [rad/s]")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title("Fig. 2: states of the dynamic compensator (58)")
    for ax in axes:
        ax.grid(alpha=0.3)
    return fig


def fig3_joints(result, window=(0.0, 20.0)):
    """Fig. 3: joints track the serpenoid references (above); joint errors decay (below)."""
    n = result.n_links
    ref = _serpenoid_reference(result)
    fig, axes = plt.subplots(2, 1, sharex=False, figsize=(7, 6), constrained_layout=True)
    sel = (result.t >= window[0]) & (result.t <= window[1])
    for i in range(n - 1):
        (line,) = axes[0].plot(result.t[sel], result.x[sel, i], label=f"$q_{i + 1}$")
        axes[0].plot(result.t[sel], ref[sel, i], "--", color=line.get_color(), lw=1)
        axes[1].plot(result.t[sel], result.y[sel, i], label=f"$y_{i + 1}$")
    axes[0].set_ylabel("joint angle [rad]")
    axes[0].set_title(f"Fig. 3: joints (solid) and serpenoid references (dashed), first {window[1]:g} s")
    axes[0].legend(ncol=min(n - 1, 6), fontsize=8)
    axes[1].set_ylabel(r"joint error $y_i$ [rad]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(ncol=min(n - 1, 6), fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    return fig


def fig4_head_angle(result, window=(0.0, 20.0)):
    """Fig. 4: the head-angle tracking error y_N converges exponentially to zero."""
    fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    sel = (result.t >= window[0]) & (result.t <= window[1])
    ax.plot(result.t[sel], result.y[sel, -1])
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"head-angle error $y_N$ [rad]")
    ax.set_title("Fig. 4: head-angle tracking error")
    ax.grid(alpha=0.3)
    return fig


def fig5_path(result, path=None, robot=None, snapshots=6):
    """Fig. 5: the CM (blue) converges to and follows the desired path."""
    from ..paths import StraightLine

    path = path or StraightLine()
    n = result.n_links
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    px, py = result.x[:, n], result.x[:, n + 1]
    s_min = float(np.nanmin(result.path_s)) if np.isfinite(result.path_s).any() else 0.0
    s_max = float(np.nanmax(result.path_s)) if np.isfinite(result.path_s).any() else 1.0
    if isinstance(path, StraightLine):
        pts = path.sample(200, s_max=s_max + 0.5, s_min=min(s_min, 0.0) - 0.5)
    else:
        pts = path.sample(400, s_max=s_max + 0.5)
    ax.plot(pts[:, 0], pts[:, 1], "k--", lw=1, label="desired path")
    ax.plot(px, py, color="C0", label="CM of the robot")
    if robot is not None and snapshots:
        for k in np.linspace(0, len(result.t) - 1, snapshots).astype(int):
            body = kinematics.joint_positions(result.x[k], robot.half_length)
            ax.plot(body[:, 0], body[:, 1], "-o", color="C3", ms=2, lw=1.5, alpha=0.7)
    ax.set_xlabel("$p_x$ [m]")
    ax.set_ylabel("$p_y$ [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Fig. 5: CM path (blue) and the desired path")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def summary(result, path=None, robot=None):
    """One page: path, cross-track error, outputs, torques."""
    from ..paths import StraightLine

    path = path or StraightLine()
    n = result.n_links
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), constrained_layout=True)
    ax = axes[0, 0]
    s_max = float(np.nanmax(result.path_s)) if np.isfinite(result.path_s).any() else 1.0
    pts = path.sample(300, s_max=s_max + 0.5)
    ax.plot(pts[:, 0], pts[:, 1], "k--", lw=1, label="path")
    ax.plot(result.x[:, n], result.x[:, n + 1], label="CM")
    if robot is not None:
        for k in np.linspace(0, len(result.t) - 1, 5).astype(int):
            body = kinematics.joint_positions(result.x[k], robot.half_length)
            ax.plot(body[:, 0], body[:, 1], "-", color="C3", lw=1.5, alpha=0.7)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=8)
    ax.set_title(f"{result.controller}: {result.status}")
    ax = axes[0, 1]
    ax.plot(result.t, result.cross_track)
    ax.axhline(0.05, color="k", lw=0.5, ls=":")
    ax.axhline(-0.05, color="k", lw=0.5, ls=":")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("cross-track error [m]")
    ax = axes[1, 0]
    ax.plot(result.t, result.y[:, :-1], lw=0.8)
    ax.plot(result.t, result.y[:, -1], "k", lw=1.2, label="head $y_N$")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("outputs y [rad]")
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    ax.plot(result.t, result.tau, lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint torque [N m]")
    for a in axes.flat:
        a.grid(alpha=0.3)
    return fig


PAPER_FIGURES = {
    "fig2_compensator.png": fig2_compensator,
    "fig3_joints.png": fig3_joints,
    "fig4_head_angle.png": fig4_head_angle,
    "fig5_path.png": fig5_path,
}


def save_paper_figures(result, out_dir, path=None, robot=None, dpi=130) -> list[FilePath]:
    """Write the four figures of the paper as PNG into ``out_dir``."""
    out_dir = FilePath(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, make in PAPER_FIGURES.items():
        fig = make(result, path=path, robot=robot) if make is fig5_path else make(result)
        fig.savefig(out_dir / name, dpi=dpi)
        plt.close(fig)
        written.append(out_dir / name)
    return written
