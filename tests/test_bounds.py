"""Bounds with reasons: a refused limit says why; large-N figures draw a legend only when readable."""

from __future__ import annotations

import pytest

from snakepath import Scenario, simulate
from snakepath.scenario import ScenarioError
from snakepath.viz import figures


@pytest.mark.parametrize(
    "n, reason", [(1, "at least two links and one joint"), (1001, "the cost of a run grows with N")]
)
def test_n_links_limits_say_why(n, reason):
    with pytest.raises(ScenarioError) as exc:
        Scenario.from_dict({"robot": {"n_links": n}})
    message = str(exc.value)
    assert "robot.n_links" in message and reason in message and "\n" not in message


def test_a_legend_is_drawn_only_when_it_can_be_read():
    data = Scenario.paper().to_dict()
    data["robot"]["n_links"] = 30
    data["simulation"].update(t_final=0.5, sample_dt=0.05)
    result = simulate(Scenario.from_dict(data))
    fig = figures.torque_and_power(result)
    top = fig.axes[0]
    assert top.get_legend() is None
    assert any("no legend" in t.get_text() for t in top.texts)
    small = simulate(Scenario.from_dict({**data, "robot": {**data["robot"], "n_links": 4}}))
    assert figures.torque_and_power(small).axes[0].get_legend() is not None
