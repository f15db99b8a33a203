"""The compiled path kernels (snakepath.paths.kernels) against the Python path classes as they
were before (tests/path_reference.py): evaluation and projection agree to 1e-12 (m, rad) at
random points near every built-in path, hint tracking included; the kernels run from inside
another compiled function; the path objects are frozen and pack(); paths written in Python
keep working and say they have no packed form."""

import math
import pickle
from dataclasses import FrozenInstanceError

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import path_reference as ref
from snakepath._jit import kernel
from snakepath.paths import (
    Circle,
    CubicSplinePath,
    CustomPath,
    FinitePath,
    Path,
    Polyline,
    Projection,
    StraightLine,
    kernels,
    packable,
)

TOL = 1e-12


def _waist_points():
    u = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    return np.c_[3 * np.cos(u), 1.5 * np.sin(u) * (0.1 + np.cos(u) ** 2)]


def _figure_eight(u):
    return 3 * math.sin(u), 1.5 * math.sin(2 * u)


def _wiggle(u):
    return u, 0.5 * math.sin(2 * u) + 0.1 * u * u


x_cubic = np.linspace(-3, 3, 9)

#: name -> (arguments, keyword arguments, class name): built alike by both implementations
CASES = {
    "circle-ccw": ("Circle", ((1.0, -2.0), 2.0), {"start_angle": 0.3}),
    "circle-cw": ("Circle", ((0.5, 0.2), 1.3), {"clockwise": True, "start_angle": -2.0}),
    "arc-ccw": ("Circle", ((0.0, 0.0), 2.0), {"start_angle": -math.pi / 2, "sweep": math.pi / 2}),
    "arc-cw-wide": ("Circle", ((1.0, 1.0), 1.5), {"clockwise": True, "start_angle": 1.0, "sweep": 4.5}),
    "polyline-closed": (
        "Polyline",
        ([[0, 0], [6, 0], [6, 4], [2, 6], [-1, 3]],),
        {"corner_radius": 1.0, "closed": True},
    ),
    "square-closed": (
        "Polyline",
        ([[0, 0], [5, 0], [5, 5], [0, 5]],),
        {"corner_radius": 1.0, "closed": True},
    ),
    "polyline-shrunk": ("Polyline", ([[0, 0], [4, 0], [4, 0.5], [8, 0.5]],), {"corner_radius": 2.0}),
    "polyline-closed-shrunk": (
        "Polyline",
        ([[0, 0], [3, 0], [3, 0.4], [0, 0.4]],),
        {"corner_radius": 1.0, "closed": True, "search_window": 0.5},
    ),
    "hairpin": ("Polyline", ([[0, 0], [10, 0], [10, 0.3], [0, 0.3]],), {"corner_radius": 0.15}),
    "spline-open": ("CubicSplinePath", ([[0, 0], [1, 1], [2, 0], [3.5, 0.5]],), {}),
    "spline-cubic": ("CubicSplinePath", (np.c_[x_cubic, x_cubic**3 / 10 - x_cubic],), {"parameter": x_cubic}),
    "spline-closed": ("CubicSplinePath", ([[0, 0], [4, -1], [6, 2], [3, 5], [-1, 3]],), {"closed": True}),
    "spline-waist": ("CubicSplinePath", (_waist_points(),), {"closed": True, "search_window": 0.5}),
    "custom-closed": ("CustomPath", (_figure_eight, 0.0, 2 * math.pi), {"closed": True, "samples": 300}),
    "custom-open": ("CustomPath", (_wiggle, -1.0, 2.0), {"samples": 200}),
}

NEW = {"Circle": Circle, "Polyline": Polyline, "CubicSplinePath": CubicSplinePath, "CustomPath": CustomPath}


def _build(name):
    kind, args, kwargs = CASES[name]
    return NEW[kind](*args, **kwargs), getattr(ref, kind)(*args, **kwargs)


PATHS = {name: _build(name) for name in CASES}
FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _assert_same(new, old, what):
    new, old = np.asarray(new, dtype=float), np.asarray(old, dtype=float)
    assert new.shape == old.shape, what
    assert np.abs(new - old).max() <= TOL, f"{what}: {new} vs {old}"


def _near_point(path, s, offset):
    x, y, g, _, _ = path._eval(s)
    return np.array([x - offset * math.sin(g), y + offset * math.cos(g)])


def test_every_case_has_the_old_attributes():
    for name, (new, old) in PATHS.items():
        for attr in ("length", "turning", "closed", "search_window", "end", "tracked"):
            assert getattr(new, attr) == getattr(old, attr), (name, attr)
        assert repr(new) == repr(old)
        assert packable(new) and new.pack()[kernels.KIND] == new._kind
    np.testing.assert_array_equal(
        PATHS["polyline-shrunk"][0].corner_radii, PATHS["polyline-shrunk"][1].corner_radii
    )


@pytest.mark.parametrize("name", list(CASES))
@FAST
@given(fraction=st.floats(-0.4, 2.6), offset=st.floats(-1.0, 1.0), hint_shift=st.floats(-2.5, 2.5))
def test_eval_and_project_agree_with_the_python_classes(name, fraction, offset, hint_shift):
    new, old = PATHS[name]
    s = fraction * new.length
    if not new.closed and name.startswith("arc"):
        s = min(s, new.length + 2.0)
    _assert_same(new._eval(s), old._eval(s), f"eval at s={s}")
    _assert_same(new._core(min(max(s, 0.0), new.length)), old._core(min(max(s, 0.0), old.length)), "core")
    _assert_same(new.frame(s)[0], old.point(s), "point")
    assert abs(new.tangent_angle(s) - old.tangent_angle(s)) <= TOL
    assert abs(new.curvature(s) - old.curvature(s)) <= TOL
    assert abs(new.dcurvature(s) - old.dcurvature(s)) <= TOL
    p = _near_point(old, s, offset)
    hint = s + hint_shift * new.search_window
    _assert_same(new.project(p, hint), old.project(p, hint), f"project {p} from hint {hint}")


@pytest.mark.parametrize("name", list(CASES))
@settings(max_examples=8, deadline=None)
@given(fraction=st.floats(-0.2, 1.2), offset=st.floats(-1.5, 1.5))
def test_global_projection_agrees_with_the_python_classes(name, fraction, offset):
    new, old = PATHS[name]
    p = _near_point(old, fraction * new.length, offset)
    pr = new.project(p)
    assert isinstance(pr, Projection) and all(type(v) is float for v in pr)
    _assert_same(pr, old.project(p), f"global project {p}")


@FAST
@given(
    origin=st.tuples(st.floats(-50, 50), st.floats(-50, 50)),
    angle=st.floats(-20, 20),
    s=st.floats(-100, 100),
    p=st.tuples(st.floats(-100, 100), st.floats(-100, 100)),
)
def test_line_agrees_with_the_python_class(origin, angle, s, p):
    new, old = StraightLine(origin, angle), ref.StraightLine(origin, angle)
    assert new == StraightLine(origin, angle) and hash(new) == hash(StraightLine(origin, angle))
    _assert_same(new.point(s), old.point(s), "point")
    assert new.tangent_angle(s) == old.tangent_angle(s) and new.curvature(s) == 0.0 == new.dcurvature(s)
    _assert_same(new.project(p), old.project(p), "project")
    _assert_same(new.project(p, s_hint=s), old.project(p), "the hint is ignored")
    _assert_same(new.sample(7, s_max=s, s_min=-3.0), old.sample(7, s_max=s, s_min=-3.0), "sample")


@FAST
@given(
    center=st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
    radius=st.floats(0.2, 10.0),
    clockwise=st.booleans(),
    start=st.floats(-7, 7),
    sweep=st.one_of(st.none(), st.floats(0.05, 7.0)),
    polar=st.floats(-4, 4),
    r=st.floats(0.0, 3.0),
    hint=st.floats(-60, 60),
)
def test_random_circles_and_arcs_agree(center, radius, clockwise, start, sweep, polar, r, hint):
    args = (center, radius, clockwise, start, sweep)
    new, old = Circle(*args), ref.Circle(*args)
    p = np.asarray(center) + r * radius * np.array([math.cos(polar), math.sin(polar)])
    _assert_same(new._eval(hint), old._eval(hint), "eval")
    _assert_same(new.project(p, hint), old.project(p, hint), "project with hint")
    _assert_same(new.project(p), old.project(p), "project")


def test_sample_agrees():
    for name, (new, old) in PATHS.items():
        _assert_same(new.sample(50), old.sample(50), name)
        _assert_same(new.sample(50, s_max=2.5 * new.length), old.sample(50, s_max=2.5 * old.length), name)


@pytest.mark.parametrize("name", ["hairpin", "spline-waist", "polyline-closed-shrunk", "custom-closed"])
def test_hint_tracking_follows_the_same_branch(name):
    """Tracked a point 0.16 m to the left of the path (nearer the opposite branch on the hairpin
    and the waist) over two laps (or past both ends), hint from the last projection."""
    new, old = PATHS[name]
    s_values = np.linspace(-0.5, 2 * new.length if new.closed else new.length + 0.5, 600)
    hint_new = hint_old = s_values[0]
    for v in s_values:
        p = _near_point(old, v, 0.16)
        a, b = new.project(p, hint_new), old.project(p, hint_old)
        _assert_same(a, b, f"s={v}")
        hint_new, hint_old = a.s, b.s


def test_kernels_agree_with_their_python_source():
    """The functions run uncompiled (``py_func``, as a readable engine may) give the compiled numbers."""
    for name, (new, _) in PATHS.items():
        P = new.pack()
        for s in np.linspace(-1.0, 2.2 * new.length, 7):
            _assert_same(kernels.path_eval.py_func(P, s), kernels.path_eval(P, s), name)
        p = _near_point(new, 0.3 * new.length, 0.2)
        _assert_same(
            kernels.path_project.py_func(P, p[0], p[1], 0.25 * new.length, True),
            kernels.path_project(P, p[0], p[1], 0.25 * new.length, True),
            name,
        )


@kernel
def _track(P, points, s0):
    """Projection of each point from the previous one, inside a cached compiled function (as
    the fused closed loop calls them)."""
    out = np.empty((points.shape[0], 10))
    s = s0
    for i in range(points.shape[0]):
        s, e, g, k, dk = kernels.path_project(P, points[i, 0], points[i, 1], s, True)
        x, y, g2, k2, dk2 = kernels.path_eval(P, s)
        out[i] = (s, e, g, k, dk, x, y, g2, k2, dk2)
    return out


def test_kernels_run_inside_another_compiled_function():
    for name in ("circle-ccw", "arc-cw-wide", "polyline-closed", "spline-waist", "custom-open"):
        path = PATHS[name][0]
        s = np.linspace(0.0, 1.5 * path.length, 40)
        points = np.array([_near_point(path, v, 0.1) for v in s])
        out = _track(path.pack(), points, 0.0)
        hint = 0.0
        for row, p in zip(out, points, strict=True):
            pr = path.project(p, hint)
            _assert_same(row[:5], pr, name)
            _assert_same(row[5:], path._eval(pr.s), name)
            hint = pr.s
    line = StraightLine((1.0, 2.0), 0.4)
    _assert_same(_track(line.pack(), np.array([[3.0, -1.0]]), 0.0)[0, :5], line.project([3.0, -1.0]), "line")
    # called with a literal True from compiled code and with a bool from Python: one
    # compiled implementation serves both (a literal is a type of its own to numba)
    assert len(kernels._project.signatures) == 1 and len(kernels._eval.signatures) == 1


# -- frozen parameter objects, pack(), paths written in Python ---------------------------------
def test_header_layout():
    circle = Circle((1.0, 2.0), 3.0, clockwise=True, start_angle=0.5, sweep=2.0)
    P = circle.pack()
    assert P[kernels.KIND] == kernels.CIRCLE and P[kernels.CLOSED] == 0.0 and P[kernels.TRACKED] == 1.0
    assert (P[kernels.LENGTH], P[kernels.TURNING], P[kernels.SEARCH_WINDOW]) == (6.0, -2.0, 0.75 * math.pi)
    np.testing.assert_array_equal(P[kernels.HEADER :], [1.0, 2.0, 3.0, -1.0, 0.5, 2.0])
    line = StraightLine((1.0, 2.0), 0.4).pack()
    assert (
        line[kernels.KIND] == kernels.LINE and line[kernels.LENGTH] == math.inf and line[kernels.TRACKED] == 0
    )
    np.testing.assert_array_equal(line[kernels.HEADER :], [1.0, 2.0, 0.4])
    assert PATHS["spline-closed"][0].pack()[kernels.CLOSED] == 1.0
    assert PATHS["custom-open"][0].pack()[kernels.KIND] == kernels.SPLINE
    assert PATHS["hairpin"][0].pack()[kernels.KIND] == kernels.POLYLINE


@pytest.mark.parametrize("name", ["circle-ccw", "polyline-closed", "spline-open", "custom-open"])
def test_paths_are_frozen_and_pack_a_copy(name):
    path = PATHS[name][0]
    P = path.pack()
    assert P.dtype == float and P.ndim == 1 and P.flags.c_contiguous and P.flags.writeable
    assert P is not path.pack()
    P[kernels.LENGTH] = 123.0  # a copy: the path is unchanged
    assert path.pack()[kernels.LENGTH] == path.length != 123.0
    P = path.pack()
    for attr in ("length", "closed", "search_window", "turning", "new_attribute"):
        with pytest.raises(AttributeError, match="frozen"):
            setattr(path, attr, 1.0)
    with pytest.raises(AttributeError, match="frozen"):
        del path.length
    for name, value in vars(path).items():
        if isinstance(value, np.ndarray) and not name.startswith("_"):
            assert not value.flags.writeable, name
    copy = pickle.loads(pickle.dumps(path)) if name != "custom-open" else path
    np.testing.assert_array_equal(copy.pack(), P)
    with pytest.raises(AttributeError, match="frozen"):
        copy.length = 1.0


def test_the_inputs_are_copied_not_frozen_in_place():
    waypoints = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0]])
    path = Polyline(waypoints, corner_radius=0.5)
    assert waypoints.flags.writeable and path.waypoints is not waypoints
    with pytest.raises(FrozenInstanceError):
        StraightLine().angle = 1.0


class Ellipse(FinitePath):
    """A path written in Python, as docs/extending.md describes: only ``_core``."""

    def __init__(self, a=2.0, b=1.0, n=4000):
        self.a, self.b = a, b
        u = np.linspace(0.0, 2 * math.pi, n + 1)
        ds = np.hypot(a * np.sin(u), b * np.cos(u))
        self._u, self._s = u, np.concatenate([[0.0], np.cumsum(0.5 * (ds[1:] + ds[:-1]) * np.diff(u))])
        self.length, self.closed, self.turning, self.search_window = (
            float(self._s[-1]),
            True,
            2 * math.pi,
            1.0,
        )

    def _core(self, s):
        u = float(np.interp(s, self._s, self._u))
        dx, dy = -self.a * math.sin(u), self.b * math.cos(u)
        return self.a * math.cos(u), self.b * math.sin(u), math.atan2(dy, dx) % (2 * math.pi), 0.0, 0.0


def test_a_path_written_in_python_still_works_and_is_not_packable():
    path = Ellipse()
    assert not packable(path) and not packable("a string")
    with pytest.raises(TypeError, match="Ellipse is written in Python"):
        path.pack()
    pr = path.project([0.0, 1.3], s_hint=0.25 * path.length)
    assert pr.s == pytest.approx(0.25 * path.length, abs=1e-3) and pr.cross_track == pytest.approx(
        -0.3, abs=1e-3
    )
    path.a = 2.0  # not a built-in: not frozen
    assert path.sample(10).shape == (10, 2)


def test_a_subclass_of_a_built_in_that_overrides_the_geometry_runs_its_own_code():
    class Shifted(Circle):
        def _core(self, s):
            x, y, g, k, dk = super()._core(s)
            return x + 10.0, y, g, k, dk

    class Labelled(Circle):
        def __init__(self, *args, label="", **kwargs):
            super().__init__(*args, **kwargs)
            self.label = label  # set during construction: allowed

        def describe(self):
            return self.label

    shifted = Shifted((0.0, 0.0), 1.0)
    assert not packable(shifted)
    with pytest.raises(TypeError, match="Shifted is written in Python"):
        shifted.pack()
    np.testing.assert_allclose(shifted.point(0.0), [11.0, 0.0], atol=1e-12)
    assert shifted.project([11.5, 0.0], s_hint=0.0).cross_track == pytest.approx(-0.5)
    labelled = Labelled((0.0, 0.0), 1.0, label="ring")
    assert packable(labelled) and labelled.describe() == "ring"
    with pytest.raises(AttributeError, match="frozen"):
        labelled.label = "other"

    class MyLine(StraightLine):
        def project(self, p, s_hint=None):
            return super().project(p, s_hint)

    assert not packable(MyLine()) and isinstance(MyLine(), Path)
