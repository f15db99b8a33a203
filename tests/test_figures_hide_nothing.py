"""Every figure the CLI writes, for the shipped scenarios and an 8-link robot on a closed
spline: no legend or inset over the curves (``figure_checks.hidden_data``), the band on every
cross-track plot, the limits drawn where the loop applies them, a closed path drawn once."""

import matplotlib.lines
import pytest

from figure_checks import hidden_data
from snakepath import Scenario, simulate
from snakepath.comparison import figure as compare_figure
from snakepath.comparison import run_comparison
from snakepath.scenarios import load, names
from snakepath.viz import figures, path_figures

FIGURE_OF_EIGHT = [[0, 0], [2, 1.2], [4, 0], [2, -1.2], [0, 0.0001], [-2, 1.2], [-4, 0], [-2, -1.2]]


def _eight_links_on_a_figure_of_eight(t_final=400.0) -> Scenario:
    data = Scenario.paper().to_dict()
    data["name"] = "eight-links-figure-of-eight"
    data["robot"].update(n_links=8, mass=0.3, half_length=0.1, inertia=0.001)
    data["path"] = {"type": "spline", "closed": True, "points": FIGURE_OF_EIGHT}
    data["controller"]["look_ahead"] = 1.0
    data["initial"] = {"theta_N": 0.54, "p": [0.0, 0.2]}
    data["simulation"]["t_final"] = t_final
    return Scenario.from_dict(data)


def _cli_figures(scenario: Scenario):
    """The figures ``run`` and ``reproduce`` write for ``scenario`` (by name)."""
    result = simulate(scenario)
    path, robot = scenario.path.build(), scenario.build_plant()
    out = {"summary": figures.summary(result, path=path, robot=robot)}
    for name, make in figures.PAPER_FIGURES.items():
        out[name] = make(result, path=path, robot=robot) if make is figures.fig5_path else make(result)
    if scenario.path.type != "line" or scenario.speed is not None:
        out["path_trajectory"] = path_figures.trajectory(result, path, robot)
        out["cross_track_speed"] = path_figures.cross_track_and_speed(result)
    return out


@pytest.mark.parametrize("name", [*names(), "eight-links"])
def test_no_legend_or_inset_hides_data(name):
    scenario = _eight_links_on_a_figure_of_eight() if name == "eight-links" else load(name)
    problems = []
    for kind, fig in _cli_figures(scenario).items():
        problems += hidden_data(fig, f"{name}/{kind}")
    assert not problems, "\n".join(problems)


def _has_band(ax) -> bool:
    from snakepath.metrics import CONVERGENCE_BAND_M

    lines = [ln for ln in ax.get_lines() if list(ln.get_ydata()) == [CONVERGENCE_BAND_M] * 2]
    return bool(lines) or bool(ax.patches)  # axhline at the band, or an axhspan


def test_band_limits_and_titles():
    data = load("robot_loop").to_dict()
    data["simulation"]["t_final"] = 10.0
    data["actuators"]["joint_limit"] = 1.2
    loop = simulate(Scenario.from_dict(data))
    assert figures.applied_limits(loop) == (0.5, 1.2)
    torque = figures.summary(loop).axes[3]
    assert any("torque limit" in str(ln.get_label()) for ln in torque.get_lines())
    joints = figures.fig3_joints(loop).axes[0]
    assert any("joint limit" in str(ln.get_label()) for ln in joints.get_lines())
    eight = _eight_links_on_a_figure_of_eight(30.0)
    result = simulate(eight)
    fig5 = figures.fig5_path(result, path=eight.path.build())
    assert not fig5.axes[0].get_title().startswith("Fig. 5")  # the paper's Fig. 5 is the x-axis
    short = Scenario.paper().to_dict()
    short["simulation"]["t_final"] = 5.0
    assert figures.fig5_path(simulate(Scenario.from_dict(short))).axes[0].get_title().startswith("Fig. 5")
    # every cross-track plot shows the band
    assert _has_band(figures.summary(result).axes[1])
    assert _has_band(fig5.axes[1])
    assert _has_band(path_figures.cross_track_and_speed(result).axes[0])
    # the closed path is drawn once around: its dashes never overlap
    (dashed,) = [ln for ln in path_figures.trajectory(result, eight.path.build()).axes[0].get_lines()
                 if ln.get_label() == "desired path"]  # fmt: skip
    assert isinstance(dashed, matplotlib.lines.Line2D)
    xy = dashed.get_xydata()
    assert abs(xy[0] - xy[-1]).max() < 1e-6 and len(xy) == len({tuple(p) for p in xy.round(9)}) + 1


def test_compare_figure_hides_nothing():
    data = Scenario.paper().to_dict()
    data["simulation"]["t_final"] = 60.0
    scenario = Scenario.from_dict(data)
    rows, traces = run_comparison(scenario, ("vhc", "classic-los", "open-loop"), workers=1, progress=False)
    from snakepath.viz.declutter import declutter

    assert not hidden_data(declutter(compare_figure(rows, traces, scenario)), "compare")  # as the CLI
