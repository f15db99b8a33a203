"""Projection edge cases of the closed-form circle: the lap nearest the hint on a full circle."""

import math

import pytest

from snakepath.paths import Circle


def test_a_full_circle_projects_onto_the_lap_nearest_the_hint():
    R = 2.0
    circle = Circle((0.0, 0.0), R, start_angle=0.0)  # s = 0 at (R, 0), counter-clockwise
    lap = 2 * math.pi * R
    # the point opposite the hint's point: the nearest lap is half a lap back, not a local
    # minimum next to the hint
    p = (-1.5 * math.cos(0.01), -1.5 * math.sin(0.01))  # polar angle pi + 0.01
    s0 = R * (math.pi + 0.01)
    pr = circle.project(p, 0.0)
    assert pr.s == pytest.approx(s0 - lap, abs=1e-12)
    assert pr.cross_track == pytest.approx(R - 1.5, abs=1e-12)
    # many laps on: the same point lands on the lap of the hint
    pr = circle.project(p, 3 * lap + s0 - 0.2)
    assert pr.s == pytest.approx(3 * lap + s0, abs=1e-9)
    assert circle.project(p).s == pytest.approx(s0, abs=1e-12)  # no hint: the first lap
