"""Paths: projection, tangent and curvature against closed forms; continuity over laps; no
branch jump on a nearly self-touching path."""

import math

import numpy as np
import pytest

from snakepath.paths import Circle, CubicSplinePath, CustomPath, Polyline, StraightLine

RNG = np.random.default_rng(4)


def _finite_difference_checks(path, s_values, h=1e-5, tol=1e-6):
    """dc/ds = (cos gamma, sin gamma), |dc/ds| = 1, dgamma/ds = kappa, dkappa/ds = dkappa."""
    for s in s_values:
        dc = (path.point(s + h) - path.point(s - h)) / (2 * h)
        g = path.tangent_angle(s)
        np.testing.assert_allclose(dc, [math.cos(g), math.sin(g)], atol=tol)
        dg = (path.tangent_angle(s + h) - path.tangent_angle(s - h)) / (2 * h)
        assert dg == pytest.approx(path.curvature(s), abs=tol * 10)


# -- straight line --------------------------------------------------------------------------
def test_line_projection_closed_form():
    for _ in range(50):
        origin, angle = RNG.normal(size=2), RNG.uniform(-4, 4)
        line = StraightLine(tuple(origin), angle)
        p = RNG.normal(size=2) * 5
        pr = line.project(p)
        t = np.array([math.cos(angle), math.sin(angle)])
        n = np.array([-t[1], t[0]])
        assert pr.s == pytest.approx((p - origin) @ t)
        assert pr.cross_track == pytest.approx((p - origin) @ n)
        np.testing.assert_allclose(line.point(pr.s) + pr.cross_track * n, p, atol=1e-12)
        assert pr.curvature == 0 and not line.tracked


# -- circle ---------------------------------------------------------------------------------
@pytest.mark.parametrize("clockwise", [False, True])
def test_circle_projection_tangent_curvature_closed_form(clockwise):
    c, R, a0 = np.array([1.0, -2.0]), 2.0, 0.3
    circ = Circle(tuple(c), R, clockwise=clockwise, start_angle=a0)
    d = -1.0 if clockwise else 1.0
    assert circ.length == pytest.approx(2 * math.pi * R) and circ.closed and circ.end == "loop"
    for _ in range(50):
        phi, r = RNG.uniform(-math.pi, math.pi), RNG.uniform(0.3, 4.0)
        p = c + r * np.array([math.cos(phi), math.sin(phi)])
        pr = circ.project(p)
        assert pr.cross_track == pytest.approx(d * (R - r))
        np.testing.assert_allclose(
            circ.point(pr.s), c + R * np.array([math.cos(phi), math.sin(phi)]), atol=1e-12
        )
        assert math.cos(pr.tangent_angle - (phi + d * math.pi / 2)) == pytest.approx(1.0)
        assert pr.curvature == d / R
    _finite_difference_checks(circ, np.linspace(-3, 30, 17))


def test_arc_stops_and_extends_along_its_end_tangent():
    arc = Circle((0.0, 0.0), 2.0, start_angle=-math.pi / 2, sweep=math.pi / 2)  # from (0,-2) to (2,0)
    assert not arc.closed and arc.end == "stop" and arc.length == pytest.approx(math.pi)
    np.testing.assert_allclose(arc.point(arc.length), [2.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(arc.point(arc.length + 1.5), [2.0, 1.5], atol=1e-12)
    pr = arc.project([1.7, 1.0], s_hint=arc.length)  # past the end: on the tangent extension
    assert pr.s == pytest.approx(arc.length + 1.0) and pr.cross_track == pytest.approx(0.3)
    assert pr.curvature == 0.0


# -- spline -------------------------------------------------------------------------------
def test_spline_reproduces_a_cubic_and_its_curvature():
    """A not-a-knot cubic spline on the parameter x is exact for y = x^3/10 - x."""

    def y(x):
        return x**3 / 10 - x

    def dy(x):
        return 0.3 * x**2 - 1

    x = np.linspace(-3, 3, 9)
    sp = CubicSplinePath(np.c_[x, y(x)], parameter=x)
    # arc length: closed-form integrand, fine quadrature
    xf = np.linspace(-3, 3, 200001)
    speed = np.sqrt(1 + dy(xf) ** 2)
    assert sp.length == pytest.approx(np.trapezoid(speed, xf), rel=1e-8)
    for xq in RNG.uniform(-2.9, 2.9, 20):
        p_on = np.array([xq, y(xq)])
        n = np.array([-dy(xq), 1.0]) / math.sqrt(1 + dy(xq) ** 2)
        pr = sp.project(p_on + 0.05 * n, s_hint=None)
        np.testing.assert_allclose(sp.point(pr.s), p_on, atol=1e-7)
        assert pr.cross_track == pytest.approx(0.05, abs=1e-7)
        assert math.tan(pr.tangent_angle) == pytest.approx(dy(xq), rel=1e-6, abs=1e-6)
        assert pr.curvature == pytest.approx(0.6 * xq / (1 + dy(xq) ** 2) ** 1.5, rel=1e-6, abs=1e-7)
        # dkappa/ds = (dkappa/dx) / sqrt(1 + y'^2)
        h = 1e-5
        k = [0.6 * v / (1 + dy(v) ** 2) ** 1.5 for v in (xq - h, xq + h)]
        assert pr.dcurvature == pytest.approx((k[1] - k[0]) / (2 * h) / math.sqrt(1 + dy(xq) ** 2), rel=1e-5)
    _finite_difference_checks(sp, np.linspace(0.1, sp.length - 0.1, 15))


def test_closed_spline_and_custom_curve_approximate_a_circle():
    th = np.linspace(0, 2 * np.pi, 33)[:-1]
    sp = CubicSplinePath(np.c_[2 * np.cos(th), 2 * np.sin(th)], closed=True)
    cu = CustomPath(lambda u: (2 * math.cos(u), 2 * math.sin(u)), 0.0, 2 * math.pi, closed=True, samples=400)
    for path in (sp, cu):
        assert path.length == pytest.approx(4 * math.pi, rel=1e-5)
        assert path.turning == pytest.approx(2 * math.pi)
        for s in np.linspace(0, 40, 23):
            assert path.curvature(s) == pytest.approx(0.5, rel=5e-3)
            assert np.hypot(*path.point(s)) == pytest.approx(2.0, rel=1e-5)
        pr = path.project([2.5, 0.0], s_hint=0.0)
        assert pr.cross_track == pytest.approx(-0.5, abs=1e-5)


# -- polyline with fillets -------------------------------------------------------------------
def test_square_course_with_fillets_closed_form():
    side, r = 5.0, 1.0
    sq = Polyline([[0, 0], [side, 0], [side, side], [0, side]], corner_radius=r, closed=True)
    assert sq.length == pytest.approx(4 * (side - 2 * r) + 2 * math.pi * r)
    assert sq.turning == pytest.approx(2 * math.pi)
    # the middle of the first fillet is at distance r (sqrt 2 - 1) from the corner, inside
    s_mid = (side - 2 * r) / 2 + math.pi * r / 4
    np.testing.assert_allclose(
        sq.point(s_mid), [side - r + r / math.sqrt(2), r - r / math.sqrt(2)], atol=1e-12
    )
    assert sq.curvature(s_mid) == pytest.approx(1 / r) and sq.curvature(0.0) == 0.0
    pr = sq.project([2.5, -0.4], s_hint=0.0)
    assert pr.s == pytest.approx(0.0) and pr.cross_track == pytest.approx(-0.4)
    _finite_difference_checks(sq, [v for v in np.linspace(0.05, 3 * sq.length, 41)])


def test_short_legs_shrink_the_fillets_to_fit():
    zig = Polyline([[0, 0], [4, 0], [4, 0.5], [8, 0.5]], corner_radius=2.0)
    assert max(zig.corner_radii) < 2.0
    s = np.linspace(-1, zig.length + 1, 4001)
    pts = np.array([zig.point(v) for v in s])
    assert np.hypot(*np.diff(pts, axis=0).T).max() <= (s[1] - s[0]) * (1 + 1e-9)


# -- continuity over laps ---------------------------------------------------------------------
@pytest.mark.parametrize(
    "path",
    [
        Circle((0, 0), 2.0),
        Circle((0, 0), 2.0, clockwise=True),
        Polyline([[0, 0], [6, 0], [6, 4], [2, 6], [-1, 3]], corner_radius=1.0, closed=True),
        CubicSplinePath([[0, 0], [4, -1], [6, 2], [3, 5], [-1, 3]], closed=True),
    ],
    ids=["circle-ccw", "circle-cw", "polyline", "spline"],
)
def test_point_and_tangent_are_continuous_over_laps(path):
    laps = 3
    s = np.linspace(0.0, laps * path.length, 6001)
    ds = s[1] - s[0]
    pts = np.array([path.point(v) for v in s])
    g = np.array([path.tangent_angle(v) for v in s])
    k = np.array([path.curvature(v) for v in s])
    assert np.hypot(*np.diff(pts, axis=0).T).max() <= ds * (1 + 1e-6)
    assert np.abs(np.diff(g)).max() <= np.abs(k).max() * ds * 1.01 + 1e-9  # no 2 pi jumps
    total = path.turning
    assert abs(total) == pytest.approx(2 * math.pi)
    assert g[-1] - g[0] == pytest.approx(laps * total, abs=1e-9)
    # the projection follows the point around all laps without jumping back a lap
    hint = 0.0
    for v in s[::50]:
        pr = path.project(path.point(v), s_hint=hint)
        assert pr.s == pytest.approx(v, abs=1e-7)
        hint = pr.s


# -- branch tracking ----------------------------------------------------------------------
def test_no_branch_jump_on_a_hairpin():
    """Two legs 0.3 m apart: a point 0.16 m above the lower leg is nearer the upper leg; with
    the hint on the lower leg the projection stays there."""
    hairpin = Polyline([[0, 0], [10, 0], [10, 0.3], [0, 0.3]], corner_radius=0.15)
    hint = 1.0
    for x in np.linspace(1.0, 8.0, 71):
        p = np.array([x, 0.16])
        pr = hairpin.project(p, s_hint=hint)
        assert pr.s == pytest.approx(x, abs=1e-9)
        assert pr.cross_track == pytest.approx(0.16)
        hint = pr.s
    far = hairpin.project([5.0, 0.16])  # no hint: the global closest point is on the upper leg
    assert far.cross_track == pytest.approx(0.14) and far.s > 10.0  # upper leg runs -x: left is -y


def test_no_branch_jump_on_a_nearly_self_touching_spline():
    """A closed spline with a 0.3 m waist (x = 3 cos u, y = 1.5 sin u (0.1 + cos^2 u)): a point
    0.16 m inside the loop at the waist is nearer the opposite branch; tracking keeps it."""
    u = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    pts = np.c_[3 * np.cos(u), 1.5 * np.sin(u) * (0.1 + np.cos(u) ** 2)]
    path = CubicSplinePath(pts, closed=True, search_window=0.5)
    offset = 0.16
    top = path.project([0.0, 0.15 - offset])  # global: the lower branch, 0.14 m away
    assert abs(top.cross_track) == pytest.approx(0.14, abs=1e-3)
    hint = 0.0
    s_track = [hint]
    for v in np.linspace(0.0, 2 * path.length, 801)[1:]:
        g = path.tangent_angle(v)
        p = path.point(v) + offset * np.array([-math.sin(g), math.cos(g)])
        pr = path.project(p, s_hint=hint)
        assert pr.s == pytest.approx(v, abs=1e-6)
        assert pr.cross_track == pytest.approx(offset, abs=1e-6)
        hint = pr.s
        s_track.append(hint)
    assert np.diff(s_track).min() > 0
