"""The hints of rejected inputs: the field a misspelt name meant, the unit a value was typed in."""

from snakepath import Scenario
from snakepath._hints import did_you_mean, fields_at, unit_hint


def test_a_misspelt_field_gets_the_closest_name():
    assert did_you_mean("look_ahed", fields_at(Scenario, ("controller", "look_ahed"))) == (
        " (did you mean `look_ahead`?)"
    )
    assert "`amplitude`" in did_you_mean("amplitud", fields_at(Scenario, ("gait", "amplitud")))
    assert "`gait`" in did_you_mean("gaitt", fields_at(Scenario, ("gaitt",)))
    assert did_you_mean("zzz", fields_at(Scenario, ("controller", "zzz"))) == ""


def test_a_frequency_in_degrees_per_second_is_named():
    hint = unit_hint("gait.frequency", 80)
    assert "degrees per second" in hint and "1.396 rad/s" in hint
    assert unit_hint("gait.frequency", 1.4) == "" and unit_hint("gait.amplitude", 80) == ""
