"""Scenario files: the shipped paper scenario, and malformed files that must name the field."""

import textwrap
from pathlib import Path

import pytest

from helpers import assert_scenario_error_names
from snakepath import Scenario, ScenarioError, scenarios

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = Path(scenarios.__file__).parent  # the shipped TOML files


def test_shipped_paper_scenario_equals_the_builtin():
    assert Scenario.from_toml(SCENARIOS / "paper.toml") == Scenario.paper()


def test_paper_scenario_values():
    sc = Scenario.paper()
    assert (sc.robot.n_links, sc.robot.mass, sc.robot.half_length, sc.robot.inertia) == (4, 0.5, 0.15, 0.0016)
    assert sc.robot.friction.viscous.ct == 1 and sc.robot.friction.viscous.cn == 10
    assert sc.robot.friction.coulomb is None
    c = sc.controller
    assert (c.kp, c.kd, c.kp_head, c.kd_head, c.look_ahead) == (5, 4, 5, 5, 3)
    assert (c.filter_natural_frequency, c.filter_damping) == (0.8, 0.8)
    x0, xdot0 = sc.initial_state()
    assert list(x0) == [0, 0, 0, 0, 0, 1] and not xdot0.any()
    assert sc.simulation.t_final == 300


def test_toml_round_trip(tmp_path):
    sc = Scenario.paper()
    f = tmp_path / "s.toml"
    f.write_text(sc.to_toml())
    assert Scenario.from_toml(f) == sc


def test_friction_sections_build_the_sum(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(
        textwrap.dedent("""
        [robot.friction.viscous]
        ct = 1.0
        cn = 5.0
        [robot.friction.coulomb]
        mu_t = 0.1
        mu_n = 0.3
        smoothing = 0.01
    """)
    )
    robot = Scenario.from_toml(f).build_plant()
    assert len(robot.friction.models) == 2


MALFORMED = [
    ("robot.n_links", "[robot]\nn_links = 1\n"),
    ("robot.n_links", "[robot]\nn_links = 4.5\n"),
    ("robot.n_links", "[robot]\nn_links = 'four'\n"),
    ("robot.mass", "[robot]\nmass = -0.5\n"),
    ("robot.mass", "[robot]\nmass = nan\n"),
    ("robot.half_length", "[robot]\nhalf_length = 0\n"),
    ("robot.inertia", "[robot]\ninertia = inf\n"),
    ("robot.masss", "[robot]\nmasss = 0.5\n"),
    ("robot.friction.viscous.cn", "[robot.friction.viscous]\nct = 1.0\ncn = -10.0\n"),
    ("robot.friction.viscous.ct", "[robot.friction.viscous]\ncn = 10.0\n"),
    (
        "robot.friction.coulomb.smoothing",
        "[robot.friction.coulomb]\nmu_t = 0.1\nmu_n = 0.2\nsmoothing = -1\n",
    ),
    ("controller.kp", "[controller]\nkp = 0\n"),
    ("controller.look_ahead", "[controller]\nlook_ahead = -3\n"),
    ("controller.head_reference", "[controller]\nhead_reference = 'smooth'\n"),
    ("controller.type", "[controller]\ntype = 'pid'\n"),
    ("gait.amplitude", "[gait]\namplitude = 'big'\n"),
    ("path.origin", "[path]\norigin = [1.0]\n"),
    ("path.type", "[path]\ntype = 'spiral'\n"),
    ("initial.q", "[initial]\nq = [0.1, 0.2]\n"),
    ("initial.p", "[initial]\np = [0.0, 1.0, 2.0]\n"),
    ("simulation.t_final", "[simulation]\nt_final = 0\n"),
    ("simulation.method", "[simulation]\nmethod = 'Euler'\n"),
    ("simulation.rtol", "[simulation]\nrtol = 2.0\n"),
    ("simulation.sample_dt", "[simulation]\nt_final = 1.0\nsample_dt = 5.0\n"),
    ("simulaton", "[simulaton]\nt_final = 10\n"),
    (
        "controller.swing_scale",
        "[controller]\ntype = 'vhc-headswing'\nswing_design = 'max-speed'\nswing_scale = 2.0\n",
    ),
    ("controller.swing_scale", "[controller]\nswing_scale = -1.0\n"),
]


@pytest.mark.parametrize("field, text", MALFORMED, ids=[m[0] + str(i) for i, m in enumerate(MALFORMED)])
def test_malformed_scenario_names_the_field(tmp_path, field, text):
    assert_scenario_error_names(tmp_path, field, text)


def test_invalid_toml_and_missing_file(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[robot\nn_links = 4")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        Scenario.from_toml(f)
    with pytest.raises(ScenarioError, match="cannot read"):
        Scenario.from_toml(tmp_path / "missing.toml")


def test_each_controller_type_has_its_own_fields():
    """One spec per controller type: a field of another type is an error naming the type and
    listing its fields; switching the type keeps the fields the new type has."""
    from snakepath.scenario import CONTROLLER_FIELDS, CONTROLLER_SPECS, CONTROLLER_TYPES, retype_controller

    assert CONTROLLER_TYPES == tuple(CONTROLLER_SPECS) == tuple(CONTROLLER_FIELDS)
    assert CONTROLLER_TYPES[0] == "vhc"
    with pytest.raises(ScenarioError) as err:
        Scenario.from_dict({"controller": {"type": "classic-los", "swing_scale": 1.0}})
    message = str(err.value)
    assert "controller.swing_scale: not a field of controller type 'classic-los'" in message
    assert "heading_gain" in message and "\n" not in message
    for kind in CONTROLLER_TYPES:
        sc = Scenario.paper().with_controller(kind)
        assert sc.controller.type == kind and type(sc.controller) is CONTROLLER_SPECS[kind]
        assert set(sc.to_dict()["controller"]) == set(CONTROLLER_FIELDS[kind])
        assert Scenario.from_dict(sc.to_dict()) == sc
    table = Scenario.from_dict({"controller": {"type": "vhc-robust", "kp": 7.0}}).to_dict()["controller"]
    assert retype_controller(table, "classic-los") == {
        "type": "classic-los", "kp": 7.0, "kd": 4.0, "look_ahead": 3.0, "model": None, "shape_limit": None,
    }  # fmt: skip


def test_a_saved_flat_controller_table_still_loads():
    """Results saved before the per-type specs hold every type's fields in [controller]."""
    from snakepath.scenario import CONTROLLER_FIELDS

    flat = {}
    for kind in CONTROLLER_FIELDS:
        flat.update(Scenario.paper().with_controller(kind).to_dict()["controller"])
    flat.update(type="classic-los", heading_gain=0.3)
    sc = Scenario.from_dict({"controller": flat})
    assert sc.controller.type == "classic-los" and sc.controller.heading_gain == 0.3


def test_friction_scaled():
    from snakepath.scenario import CoulombSpec, FrictionSpec, ViscousSpec

    f = FrictionSpec(
        viscous=ViscousSpec(ct=1.0, cn=10.0), coulomb=CoulombSpec(mu_t=0.1, mu_n=0.2, smoothing=0.01)
    )
    g = f.scaled(2.0)
    assert (g.viscous.ct, g.viscous.cn, g.coulomb.mu_t, g.coulomb.mu_n) == (2.0, 20.0, 0.2, 0.4)
    assert g.coulomb.smoothing == 0.01 and g.coulomb.g == f.coulomb.g
    h = f.scaled(ct=0.5, cn=3.0)
    assert (h.viscous.ct, h.viscous.cn, h.coulomb.mu_t) == (0.5, 30.0, 0.1)
    assert FrictionSpec().scaled(3.0) == FrictionSpec()
