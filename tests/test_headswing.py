"""The head-swing VHC: Phi_N = Phi_LOS + H(eta), H from the free gait's periodic steady state."""

import math

import numpy as np
import pytest

from helpers import assert_outputs_decay_in_closed_form
from snakepath import Scenario, Serpenoid, SnakeRobot, ViscousFriction, simulate, simulate_system
from snakepath.control import HeadSwing, HeadSwingVHC, OpenLoopGait, free_gait_head_swing
from snakepath.control.free_gait import manifold_gait_speed
from snakepath.control.headswing import max_speed_head_swing, triple_pole_filter
from snakepath.sim import SolverOptions

#: the paper's robot and gait, and a different N, alpha, delta, omega
ROBOTS_AND_GAITS = [
    (SnakeRobot.paper(), Serpenoid()),
    (
        SnakeRobot(6, 0.3, 0.1, 0.001, ViscousFriction(0.5, 8.0)),
        Serpenoid(amplitude=0.4, frequency=2.0, phase_shift=1.0),
    ),
]
TIGHT = SolverOptions(rtol=1e-11, atol=1e-12, sample_dt=0.1)


@pytest.mark.parametrize(
    "head_reference, design, swing_design",
    [
        ("filtered", "triple-pole", "max-speed"),
        ("filtered", "paper", "free-gait"),
        ("exact", "triple-pole", "max-speed"),
    ],
)
def test_outputs_follow_the_closed_form_decay(head_reference, design, swing_design):
    """(53) and (59) still hold with the swing in the head constraint, for either filter design
    and either swing design."""
    sc = Scenario.paper()
    plant = sc.build_plant()
    ctrl = HeadSwingVHC(
        model=plant, head_reference=head_reference, reference_design=design, swing_design=swing_design
    )
    x0, xdot0 = sc.initial_state()
    res = simulate_system(plant, ctrl, x0, xdot0, 10.0, TIGHT)
    assert res.ok, res.message
    assert_outputs_decay_in_closed_form(res, ctrl.gains, tol=1e-6)
    # the head error includes the swing: y_N(0) = theta_N(0) - (reference(0) + H(0)); the
    # triple-pole filter starts at the body's heading (0), the paper's on Phi_LOS(0)
    ref0 = 0.0 if (design, head_reference) == ("triple-pole", "filtered") else -math.atan(1 / 3)
    assert res.y[0, -1] == pytest.approx(-ref0 - ctrl.swing(0.0)[0])


def test_triple_pole_filter_places_the_los_loop_poles():
    """e' = U Omega_1 with (62) driven by -e/Delta: a triple pole at -3 U / Delta."""
    U, D = 0.0515, 3.0
    f = triple_pole_filter(U, D)
    wn, z = f.natural_frequency, f.damping
    roots = np.roots([1.0, 2 * z * wn, wn**2, wn**2 * U / D])
    assert np.allclose(roots, -3 * U / D, atol=1e-4)  # a triple root is ill-conditioned: ~cbrt(eps)
    ctrl = Scenario.from_dict({"controller": {"type": "vhc-headswing"}}).build_controller()
    assert ctrl.reference_design == "triple-pole"
    assert ctrl.swing_design == "free-gait" and ctrl.swing.scale == 1.0  # the gait's own head swing
    assert ctrl.reference_filter == triple_pole_filter(ctrl.swing.speed, 3.0)  # the controlled gait's U
    paper = Scenario.from_dict({"controller": {"type": "vhc-headswing", "swing_reference": "paper"}})
    assert paper.build_controller().reference_filter.natural_frequency == 0.8
    with pytest.raises(ValueError, match="reference_design"):
        HeadSwingVHC(model=SnakeRobot.paper(), reference_design="fast")


def test_max_speed_head_swing_reaches_the_band_first_and_moves_fastest():
    """Paper scenario, max-speed design: |e| < 5 cm from 73 s on (classic LOS: 125.5 s) and over
    8 m along the path in 100 s (classic LOS and the free gait: about 0.051 m/s)."""
    spec = {"type": "vhc-headswing", "swing_design": "max-speed"}
    sc = Scenario.from_dict({"controller": spec, "simulation": {"t_final": 100.0}})
    res = simulate(sc)
    assert res.ok, res.message
    assert np.abs(res.cross_track[res.t >= 73.0]).max() < 0.05
    assert res.x[-1, sc.robot.n_links] > 0.08 * 100.0
    assert np.abs(res.tau).max() < 0.7  # steady 0.61 N m: bounded, no spikes


def test_triple_pole_head_swing_reaches_the_band_before_111_s():
    """Default (free-gait swing), paper scenario (Delta = 3 m): |e| < 5 cm from 111 s on
    (classic: 125.5 s)."""
    sc = Scenario.from_dict({"controller": {"type": "vhc-headswing"}, "simulation": {"t_final": 130.0}})
    res = simulate(sc)
    assert res.ok, res.message
    assert np.abs(res.cross_track[res.t >= 111.0]).max() < 0.05
    assert res.x[-1, sc.robot.n_links] > 0.05 * 130.0 - 0.3  # near the free gait's speed


def _unsteered_head_swing(robot, gait, periods=5):
    """The head angle of the open-loop gait on the full plant, minus its mean, last period."""
    n = robot.n_links
    x0 = robot.straight_state()
    xdot0 = np.zeros(n + 2)
    x0[: n - 1] = gait.value(n - 1, 0.0)
    xdot0[: n - 1] = gait.frequency * gait.d_eta(n - 1, 0.0)
    T = gait.period
    opts = SolverOptions(rtol=1e-10, atol=1e-11, sample_dt=T / 64)
    res = simulate_system(robot, OpenLoopGait(model=robot, gait=gait), x0, xdot0, periods * T, opts)
    assert res.ok
    last = res.t >= (periods - 1) * T - 1e-9
    theta = res.x[last, n - 1][:-1]  # one whole period
    eta = res.state("eta")[last][:-1]
    return eta, theta - theta.mean()


@pytest.mark.parametrize("robot, gait", ROBOTS_AND_GAITS, ids=["paper", "N6"])
def test_swing_matches_the_unsteered_gait(robot, gait):
    """H(eta), fitted from the reduced model, is the head swing the full plant shows under the
    open-loop gait (with its own joint PD), any N, alpha, delta, omega."""
    swing = free_gait_head_swing(robot, gait, harmonics=3)
    eta, observed = _unsteered_head_swing(robot, gait)
    H = np.array([swing(e)[0] for e in eta])
    assert swing.amplitude > 0.05  # a real swing, not a trivial zero
    assert np.abs(H - H.mean() - observed).max() <= 2e-4
    assert swing.residual_rms < 1e-3


def test_swing_of_the_paper_gait():
    """The paper's robot and gait: about 0.43 rad of head swing, first harmonic dominant."""
    swing = free_gait_head_swing(SnakeRobot.paper(), Serpenoid(), harmonics=2)
    assert 0.3 < swing.amplitude < 0.5
    assert abs(swing.cosines[1]) < 1e-3 and abs(swing.sines[1]) < 1e-3
    assert abs(swing.drift_rate) < 1e-3
    assert swing.speed == pytest.approx(0.0515, abs=2e-3)


@pytest.mark.parametrize("robot, gait", ROBOTS_AND_GAITS, ids=["paper", "N6"])
def test_max_speed_swing_maximises_the_controlled_gait_speed(robot, gait):
    """The max-speed design is the free gait's H scaled to the speed maximum of the head-swing
    VHC's own gait on its manifold; scale 1 reproduces the free gait (speed and swing)."""
    base = free_gait_head_swing(robot, gait)
    v1, _ = manifold_gait_speed(robot, gait, base)
    assert v1 == pytest.approx(base.speed, rel=2e-3)  # head on the free gait's H: phi_0 ~ 0
    best = max_speed_head_swing(robot, gait)
    assert best.scale > 1.0 and best.speed > 1.1 * base.speed
    assert best.cosines[0] / base.cosines[0] == pytest.approx(best.scale)
    assert best.sines[0] / base.sines[0] == pytest.approx(best.scale)
    for factor in (0.9, 1.1):
        other = HeadSwing(cosines=(factor * best.cosines[0],), sines=(factor * best.sines[0],))
        assert manifold_gait_speed(robot, gait, other)[0] < best.speed
    assert max_speed_head_swing(robot, gait) == best  # the search is cached per (robot, gait)


def test_swing_derivatives_match_finite_differences():
    swing = HeadSwing(cosines=(0.2, -0.05), sines=(0.3, 0.01), offset=0.1)
    for eta in np.linspace(0, 7, 9):
        h = 1e-5
        hp, hm = swing(eta + h), swing(eta - h)
        assert swing(eta)[1] == pytest.approx((hp[0] - hm[0]) / (2 * h), abs=1e-8)
        assert swing(eta)[2] == pytest.approx((hp[1] - hm[1]) / (2 * h), abs=1e-8)
    assert swing.phase == pytest.approx(math.atan2(0.2, 0.3))


def test_scenario_selects_the_controllers():
    for kind, cls_name in [
        ("vhc", "VHCController"),
        ("vhc-headswing", "HeadSwingVHC"),
        ("classic-los", "ClassicLOSController"),
        ("open-loop", "OpenLoopGait"),
    ]:
        own = {"vhc-headswing": {"swing_harmonics": 2}, "classic-los": {"heading_gain": 0.3}}.get(kind, {})
        sc = Scenario.from_dict({"controller": {"type": kind, **own}})
        ctrl = sc.build_controller()
        assert type(ctrl).__name__ == cls_name
        assert ctrl.name == kind
    assert Scenario.paper().controller.type == "vhc"
    assert (
        Scenario.from_dict({"controller": {"type": "vhc-headswing", "swing_harmonics": 2}})
        .build_controller()
        .swing.harmonics
        == 2
    )
    free = Scenario.from_dict({"controller": {"type": "vhc-headswing", "swing_design": "free-gait"}})
    assert free.build_controller().swing.scale == 1.0
    with pytest.raises(ValueError, match="swing_design"):
        HeadSwingVHC(model=SnakeRobot.paper(), swing_design="fast")


def test_swing_scale_trades_speed_for_effort():
    """A larger head swing than the gait's own is a faster gait; the filter is designed with
    that gait's own speed."""
    base = Scenario.from_dict({"controller": {"type": "vhc-headswing"}}).build_controller()
    bigger = Scenario.from_dict(
        {"controller": {"type": "vhc-headswing", "swing_scale": 1.2}}
    ).build_controller()
    assert bigger.swing.scale == pytest.approx(1.2)
    assert bigger.swing.amplitude == pytest.approx(1.2 * base.swing.amplitude)
    assert bigger.swing.speed > 1.05 * base.swing.speed
    assert bigger.reference_filter == triple_pole_filter(bigger.swing.speed, 3.0)
    with pytest.raises(ValueError, match="swing_scale"):
        HeadSwingVHC(model=SnakeRobot.paper(), swing_design="max-speed", swing_scale=2.0)
    with pytest.raises(ValueError, match="swing_scale"):
        HeadSwingVHC(model=SnakeRobot.paper(), swing_scale=0.0)


class _CustomViscous(ViscousFriction):
    """A friction law the compiled kernels do not know (a subclass): the design falls back to SciPy."""


@pytest.mark.parametrize("robot, gait", ROBOTS_AND_GAITS + [(SnakeRobot.paper(), Serpenoid(0.79, 2.3, 0.7))],
                         ids=["paper", "N6", "fast-gait"])  # fmt: skip
def test_compiled_design_equals_scipy(robot, gait):
    """The two design integrations on the compiled DOP853 (O(N) kernels) take SciPy's steps over
    the matrix-form model: H, the free gait's speed and the manifold speed agree to 1e-10."""
    from snakepath.control.free_gait import simulate_free_gait
    from snakepath.control.headswing import fit_head_swing

    fast, ref = (simulate_free_gait(robot, gait, compiled=c) for c in (True, False))
    assert np.abs(fast.theta_N - ref.theta_N).max() < 1e-10
    assert np.abs(fast.p - ref.p).max() < 1e-10
    sw_fast, sw_ref = fit_head_swing(fast, 3), fit_head_swing(ref, 3)
    assert np.allclose(sw_fast.cosines + sw_fast.sines, sw_ref.cosines + sw_ref.sines, rtol=0, atol=1e-10)
    assert sw_fast.speed == pytest.approx(sw_ref.speed, rel=1e-10)
    scaled = HeadSwing(
        cosines=tuple(1.4 * c for c in sw_fast.cosines), sines=tuple(1.4 * b for b in sw_fast.sines)
    )
    v_fast, off_fast = manifold_gait_speed(robot, gait, scaled, compiled=True)
    v_ref, off_ref = manifold_gait_speed(robot, gait, scaled, compiled=False)
    assert v_fast > 0 and v_fast == pytest.approx(v_ref, rel=1e-10)
    assert off_fast == pytest.approx(off_ref, abs=1e-10)


def test_design_of_a_custom_friction_law_falls_back_to_scipy():
    """A friction law the kernels cannot compile is designed with SciPy and the matrix model."""
    paper = SnakeRobot.paper()
    custom = SnakeRobot(paper.n_links, paper.mass, paper.half_length, paper.inertia,
                        _CustomViscous(paper.friction.ct, paper.friction.cn))  # fmt: skip
    swing, same = free_gait_head_swing(custom, Serpenoid()), free_gait_head_swing(paper, Serpenoid())
    assert np.allclose(swing.cosines + swing.sines, same.cosines + same.sines, rtol=0, atol=1e-10)
    with pytest.raises(ValueError, match="compiled=True"):
        manifold_gait_speed(custom, Serpenoid(), swing, compiled=True)
