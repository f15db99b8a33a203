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


def test_the_centre_of_a_circle_projects_onto_the_hint_or_the_start():
    circle = Circle((0.0, 0.0), 2.0)
    assert circle.project((0.0, 0.0)).s == 0.0
    assert circle.project((0.0, 0.0), 1.3).s == 1.3
    assert circle.project((0.0, 0.0)).cross_track == pytest.approx(2.0)


def test_an_arc_hint_far_from_the_point_stays_within_the_window_towards_it():
    """The polar candidate (s = 5) lies more than a window from the hint (s = 1): the search
    stays on the tracked branch and moves a window towards the point, not away from it."""
    arc = Circle((0.0, 0.0), 2.0, start_angle=0.0, sweep=3.0)
    p = (2 * math.cos(2.5), 2 * math.sin(2.5))
    assert arc.project(p).s == pytest.approx(5.0)
    tracked = arc.project(p, 1.0)
    assert tracked.s == pytest.approx(1.0 + arc.search_window, abs=1e-9)


def test_wrap_angle_lands_in_minus_pi_to_pi():
    from snakepath.paths.kernels import wrap_angle

    for a, expected in [
        (4 * math.pi + 0.1, 0.1),
        (-4 * math.pi - 0.1, -0.1),
        (3.0, 3.0),
        (7.0, 7.0 - 2 * math.pi),
    ]:
        assert wrap_angle(a) == pytest.approx(expected, abs=1e-12)
    assert wrap_angle(math.pi) == pytest.approx(-math.pi)  # [-pi, pi)
