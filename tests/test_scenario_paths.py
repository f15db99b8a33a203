"""Scenario sections of issue 4: [path] types, [guidance], [speed]; malformed fields name
themselves; the shipped scenarios build."""

import math
from pathlib import Path

import pytest

from helpers import assert_scenario_error_names
from snakepath import Scenario, scenarios
from snakepath.control.integral_los import IntegralLOSGuidance
from snakepath.control.speed import SpeedRegulator
from snakepath.paths import Circle, CubicSplinePath, Polyline, StraightLine

SCENARIOS = Path(scenarios.__file__).parent  # the shipped TOML files


def test_paper_scenario_is_unchanged_by_the_new_sections():
    sc = Scenario.paper()
    assert sc.speed is None and sc.guidance.type == "los"
    assert isinstance(sc.path.build(), StraightLine)
    ctrl = sc.build_controller()
    assert ctrl.state_names == ("phi_0", "dphi_0", "eta", "Omega_1", "Omega_2") and ctrl.speed is None


@pytest.mark.parametrize(
    "name, kind, states",
    [
        ("circle", Circle, ("path_s", "los_integral")),
        ("waypoints", Polyline, ("path_s", "los_integral")),
        ("speed_step", StraightLine, ("speed_lp1", "speed_lp2", "speed_integral", "omega")),
    ],
)
def test_shipped_scenarios_build(name, kind, states, tmp_path):
    sc = Scenario.from_toml(SCENARIOS / f"{name}.toml")
    assert isinstance(sc.path.build(), kind)
    ctrl = sc.build_controller()
    assert ctrl.state_names[5:] == states
    f = tmp_path / "s.toml"
    f.write_text(sc.to_toml())
    assert Scenario.from_toml(f) == sc


def test_circle_and_spline_fields_reach_the_objects():
    sc = Scenario.from_dict(
        {
            "path": {"type": "circle", "center": [1.0, 2.0], "radius": 3.0, "clockwise": True, "sweep": 1.0},
            "guidance": {"type": "integral_los", "integral_gain": 0.1, "curvature_lead": 0.4},
            "speed": {"v_ref": 0.03},
        }
    )
    c = sc.path.build()
    assert (c.center, c.radius, c.clockwise, c.length) == ((1.0, 2.0), 3.0, True, pytest.approx(3.0))
    g = sc.build_guidance()
    assert isinstance(g, IntegralLOSGuidance) and (g.integral_gain, g.curvature_lead) == (0.1, 0.4)
    speed = sc.speed.build()
    assert isinstance(speed, SpeedRegulator) and speed.reference(5.0) == 0.03
    sp = Scenario.from_dict({"path": {"type": "spline", "points": [[0, 0], [1, 1], [2, 0]]}}).path.build()
    assert isinstance(sp, CubicSplinePath) and not sp.closed
    steps = Scenario.from_dict({"speed": {"steps": [[0, 0.02], [50, 0.04]]}}).speed.build()
    assert steps.reference(49.9) == 0.02 and steps.reference(50.0) == 0.04


MALFORMED = [
    ("path.radius", "[path]\ntype = 'circle'\n"),
    ("path.radius", "[path]\ntype = 'circle'\nradius = -2.0\n"),
    ("path.radius", "[path]\ntype = 'line'\nradius = 2.0\n"),
    ("path.center", "[path]\ntype = 'circle'\nradius = 2.0\ncenter = [1.0]\n"),
    ("path.sweep", "[path]\ntype = 'circle'\nradius = 2.0\nsweep = 0\n"),
    ("path.points", "[path]\ntype = 'waypoints'\n"),
    ("path.points", "[path]\ntype = 'waypoints'\npoints = [[0.0, 0.0]]\n"),
    ("path.points", "[path]\ntype = 'spline'\npoints = [[0.0, 0.0], [1.0]]\n"),
    ("path.points", "[path]\ntype = 'waypoints'\nclosed = true\npoints = [[0.0, 0.0], [1.0, 0.0]]\n"),
    (
        "path.corner_radius",
        "[path]\ntype = 'waypoints'\npoints = [[0.0, 0.0], [1.0, 0.0]]\ncorner_radius = 0\n",
    ),
    ("path.corner_radius", "[path]\ntype = 'spline'\npoints = [[0.0, 0.0], [1.0, 0.0]]\ncorner_radius = 1\n"),
    ("path.closed", "[path]\ntype = 'circle'\nradius = 1.0\nclosed = true\n"),
    ("path.type", "[path]\ntype = 'clothoid'\n"),
    ("guidance.type", "[guidance]\ntype = 'pure_pursuit'\n"),
    ("guidance.integral_gain", "[guidance]\ntype = 'integral_los'\nintegral_gain = -1\n"),
    ("guidance.curvature_lead", "[guidance]\ncurvature_lead = 'far'\n"),
    ("speed.v_ref", "[speed]\n"),
    ("speed.v_ref", "[speed]\nv_ref = 0\n"),
    ("speed.v_ref", "[speed]\nv_ref = 0.02\nsteps = [[0.0, 0.02]]\n"),
    ("speed.steps", "[speed]\nsteps = [[0.0, 0.02], [0.0, 0.03]]\n"),
    ("speed.steps", "[speed]\nsteps = [[5.0, 0.02]]\n"),
    ("speed.steps", "[speed]\nsteps = [[0.0, 0.02], [10.0, -0.03]]\n"),
    ("speed.steps", "[speed]\nsteps = [[0.0, 0.02, 3.0]]\n"),
    ("speed.omega_min", "[speed]\nv_ref = 0.02\nomega_min = 3.0\nomega_max = 1.0\n"),
    ("speed.kp", "[speed]\nv_ref = 0.02\nkp = -1\n"),
    ("speed.vref", "[speed]\nvref = 0.02\n"),
]


@pytest.mark.parametrize("field, text", MALFORMED, ids=[m[0] + str(i) for i, m in enumerate(MALFORMED)])
def test_malformed_new_fields_name_the_field(tmp_path, field, text):
    assert_scenario_error_names(tmp_path, field, text)


def test_arc_scenario_length():
    sc = Scenario.from_dict({"path": {"type": "circle", "radius": 2.0, "sweep": math.pi}})
    assert sc.path.build().length == pytest.approx(2 * math.pi)
