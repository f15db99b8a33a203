"""The LOS angle's time derivatives against finite differences along a known CM trajectory.

:meth:`LOSGuidance.reference` returns ``Phi_N`` (eq. 44, or integral LOS) with its exact first
and second time derivatives from the CM's position, velocity and acceleration; the compensator
(58) feeds ``Phi_N''`` into the head constraint (59) when the head follows ``Phi_N`` exactly.
Here the CM moves on a cubic in time near a curved path and the derivatives are compared with
central differences of the angle itself (and of the projection's arc length for ``s'``): every
term of ``gamma'' = kappa' s'^2 + kappa s''`` and of the atan term's derivatives must be right.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from snakepath.control import IntegralLOSGuidance, LOSGuidance
from snakepath.paths import Circle, CubicSplinePath, Polyline, StraightLine

H = 1e-3  # the central differences' step, s: truncation ~1e-7, round-off ~1e-10 (rad/s^2)

PATHS = {
    "line": lambda: StraightLine((0.3, -0.2), 0.4),
    "circle": lambda: Circle((0.0, 3.0), 3.0, start_angle=-math.pi / 2),
    "circle-cw": lambda: Circle((1.0, -1.0), 3.0, clockwise=True, start_angle=0.7),
    "spline": lambda: CubicSplinePath([(0, 0), (3, 1), (6, -0.5), (9, 1.5)]),
    "polyline": lambda: Polyline([(-4, 0), (0.3, 0), (3.3, 2.5)], corner_radius=2.0),
}


def _trajectory(path, t0=0.0):
    """A CM trajectory p(t) = p0 + v t + a t^2 / 2 + j t^3 / 6 starting 0.6 m left of the
    path point at s = 1.0 (the fillet of the polyline, where its curvature is 1/2)."""
    s0 = 1.0 if not isinstance(path, Polyline) else 4.0
    point, gamma, _, _ = path.frame(s0)
    normal = np.array([-math.sin(gamma), math.cos(gamma)])
    tangent = np.array([math.cos(gamma), math.sin(gamma)])
    p0 = point + 0.6 * normal
    v = 0.3 * tangent - 0.1 * normal
    a = np.array([0.05, -0.08])
    j = np.array([-0.02, 0.03])

    def at(t):
        dt = t - t0
        return (
            p0 + v * dt + a * dt**2 / 2 + j * dt**3 / 6,
            v + a * dt + j * dt**2 / 2,
            a + j * dt,
        )

    return at, s0


@pytest.mark.parametrize("path_name", PATHS)
@pytest.mark.parametrize("look_ahead", [0.7, 3.0])
def test_los_rate_and_acceleration_match_finite_differences(path_name, look_ahead):
    path = PATHS[path_name]()
    guidance = LOSGuidance(look_ahead, path)
    at, s0 = _trajectory(path)
    for t in (0.0, 0.4, 0.9):
        p, pd, pdd = at(t)
        ref = guidance.reference(p, pd, pdd, s_hint=s0)
        angles = [guidance.reference(*at(t + k * H), s_hint=s0) for k in (-1, 1)]
        phi_m, phi_p = angles[0].angle, angles[1].angle
        rate_fd = (phi_p - phi_m) / (2 * H)
        acc_fd = (phi_p - 2 * ref.angle + phi_m) / H**2
        sdot_fd = (angles[1].projection.s - angles[0].projection.s) / (2 * H)
        assert ref.rate == pytest.approx(rate_fd, abs=1e-6), f"t={t}"
        assert ref.acceleration == pytest.approx(acc_fd, abs=1e-5), f"t={t}"
        assert ref.path_rate == pytest.approx(sdot_fd, abs=1e-6), f"t={t}"
        # the trajectory's angle really turns: the test is not about a constant
        assert abs(ref.acceleration) > 1e-3
    if path_name != "line":
        assert abs(ref.projection.curvature) > 0.1


@pytest.mark.parametrize("path_name", ["circle", "spline", "line"])
def test_integral_los_rates_match_finite_differences(path_name):
    """Integral LOS without lead: the state's rate and the angle's derivatives are exact."""
    path = PATHS[path_name]()
    guidance = IntegralLOSGuidance(2.0, path, 0.3, 0.0)
    at, s0 = _trajectory(path)

    def rate(t, y):
        return [guidance.reference(*at(t), s_hint=s0, state=[y[0]]).state_rate[0]]

    sol = solve_ivp(rate, (0.0, 0.6), [0.2], rtol=1e-12, atol=1e-14, dense_output=True)
    for t in (0.2, 0.5):
        y_int = sol.sol(t)[0]
        ref = guidance.reference(*at(t), s_hint=s0, state=[y_int])
        phis = [
            guidance.reference(*at(t + k * H), s_hint=s0, state=[sol.sol(t + k * H)[0]]).angle
            for k in (-1, 1)
        ]
        assert ref.rate == pytest.approx((phis[1] - phis[0]) / (2 * H), abs=1e-6)
        assert ref.acceleration == pytest.approx((phis[1] - 2 * ref.angle + phis[0]) / H**2, abs=1e-5)
        y_fd = (sol.sol(t + H)[0] - sol.sol(t - H)[0]) / (2 * H)
        assert ref.state_rate[0] == pytest.approx(y_fd, abs=1e-7)


def test_curvature_lead_adds_its_rate():
    """With a lead d the angle gains d kappa; its rate d kappa' s' is included (spline)."""
    path = PATHS["spline"]()
    guidance = IntegralLOSGuidance(2.0, path, 0.0, 0.5)
    at, s0 = _trajectory(path)
    t = 0.3
    ref = guidance.reference(*at(t), s_hint=s0, state=[0.0])
    plain = LOSGuidance(2.0, path).reference(*at(t), s_hint=s0)
    assert ref.angle == pytest.approx(plain.angle + 0.5 * ref.projection.curvature, abs=1e-12)
    assert abs(ref.projection.dcurvature) > 1e-3
    extra = 0.5 * ref.projection.dcurvature * ref.path_rate
    assert ref.rate == pytest.approx(plain.rate + extra, abs=1e-12)
