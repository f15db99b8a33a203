"""The physical envelope, the divergence guard, the memory budget and absurd settings.

A run that leaves the envelope stops with a named status and a reason (keeping its samples);
the guard never mistakes the gait phase, an arc length or a far-away position for divergence;
a run that would not fit in memory is refused before it starts; and no setting, however
absurd, ends in a traceback on the reference engine.
"""

import math

import numpy as np
import pytest

from snakepath import Scenario, SnakeRobot, simulate
from snakepath.cli import main
from snakepath.scenario import ScenarioError
from snakepath.sim import (
    BudgetError,
    Envelope,
    SolverOptions,
    Status,
    check_budget,
    closed_loop_rhs,
    divergence,
    first_violation,
    simulate_system,
)
from snakepath.sim.budget import GIB, run_budget, sample_count
from snakepath.sim.envelope import STANDARD_GRAVITY
from snakepath.sim.simulate import integrate

PAPER = SnakeRobot.paper()
N = PAPER.n_links


def _scenario(**sections) -> Scenario:
    kind = sections.get("controller", {}).get("type", "vhc")
    data = Scenario.paper().with_controller(kind).to_dict()
    for section, fields in sections.items():
        data[section] = {**(data.get(section) or {}), **fields}
    return Scenario.from_dict(data)


def _samples(T=6, n=N):
    t = np.arange(T) * 0.1
    x = np.zeros((T, n + 2))
    xdot = np.zeros((T, n + 2))
    tau = np.zeros((T, n - 1))
    return t, x, xdot, tau


# -- Envelope ---------------------------------------------------------------------------------
def test_envelope_defaults_scale_with_the_robot():
    lim = Envelope().limits(PAPER)
    assert lim.joint == math.pi
    assert lim.angular_rate == 100.0
    assert lim.speed == pytest.approx(100 * 1.2)  # 100 body lengths (2 N l = 1.2 m) per second
    assert lim.torque == pytest.approx(100 * 2.0 * STANDARD_GRAVITY * 1.2)
    assert lim.kinetic_energy == pytest.approx(0.5 * 2.0 * 120.0**2)
    big = PAPER.replace(mass=50.0, half_length=1.5)
    assert Envelope().limits(big).torque == pytest.approx(100 * 200.0 * STANDARD_GRAVITY * 12.0)
    own = Envelope(max_speed=3.0, max_torque=7.0, max_kinetic_energy=11.0).limits(PAPER)
    assert (own.speed, own.torque, own.kinetic_energy) == (3.0, 7.0, 11.0)


@pytest.mark.parametrize(
    "kwargs, error",
    [
        (dict(joint_limit=3.5), ValueError),
        (dict(joint_limit=0.0), ValueError),
        (dict(max_angular_rate=-1.0), ValueError),
        (dict(max_torque=math.inf), ValueError),
        (dict(max_speed=math.nan), ValueError),
        (dict(max_kinetic_energy="big"), TypeError),
        (dict(max_angular_rate=None), TypeError),
    ],
)
def test_envelope_refuses_bad_thresholds(kwargs, error):
    with pytest.raises(error, match=next(iter(kwargs))):
        Envelope(**kwargs)


def test_a_robot_with_its_own_joint_limit_uses_the_smaller():
    class Limited(SnakeRobot):
        joint_limit = 1.0

    robot = Limited(4, 0.5, 0.15, 0.0016)
    assert Envelope().limits(robot).joint == 1.0
    assert Envelope(joint_limit=0.5).limits(robot).joint == 0.5


# -- first_violation ----------------------------------------------------------------------------
def test_inside_the_envelope_is_no_violation():
    t, x, xdot, tau = _samples()
    x[:, : N - 1] = 3.0
    xdot[:, : N - 1] = 99.0
    assert first_violation(t, x, xdot, tau, PAPER) is None
    assert first_violation(t[:0], x[:0], xdot[:0], tau[:0], PAPER) is None


def test_joints_through_each_other_are_named():
    t, x, xdot, tau = _samples()
    x[3:, 1] = math.pi + 0.01  # q_2 from sample 3 on
    x[4:, 2] = -4.0  # q_3 later
    hit = first_violation(t, x, xdot, tau, PAPER)
    assert hit.index == 3 and hit.status == Status.LEFT_ENVELOPE
    assert "q_2" in hit.reason and "q_3" not in hit.reason and "q_1" not in hit.reason
    assert "t = 0.3 s" in hit.reason and "through each other" in hit.reason
    index, status, reason = hit  # unpacks as (index, status, reason)
    assert (index, status) == (3, "left_envelope")
    tighter = first_violation(t, x, xdot, tau, PAPER, Envelope(joint_limit=1.0))
    assert "joint limits" in tighter.reason


@pytest.mark.parametrize(
    "kind, words",
    [
        ("rate", ("dq_1", "max_angular_rate")),
        ("head_rate", ("dtheta_N",)),
        ("speed", ("speed", "max_speed")),
        ("torque", ("tau_2", "max_torque")),
        ("energy", ("kinetic energy", "max_kinetic_energy")),
    ],
)
def test_each_threshold_stops_with_its_reason(kind, words):
    t, x, xdot, tau = _samples()
    envelope = Envelope()
    if kind == "rate":
        xdot[2:, 0] = 150.0
    elif kind == "head_rate":
        xdot[2:, N - 1] = -150.0
    elif kind == "speed":
        xdot[2:, N] = 200.0
    elif kind == "torque":
        tau[2:, 1] = -1e4
    else:  # every rate inside, the energy not
        xdot[2:, N] = 5.0
        envelope = Envelope(max_kinetic_energy=10.0)
    hit = first_violation(t, x, xdot, tau, PAPER, envelope)
    assert hit.index == 2 and hit.status == Status.LEFT_ENVELOPE
    for w in words:
        assert w in hit.reason


def test_unknown_torques_are_not_a_violation():
    t, x, xdot, tau = _samples()
    tau[:] = np.nan
    assert first_violation(t, x, xdot, tau, PAPER) is None
    assert first_violation(t, x, xdot, None, PAPER) is None


def test_divergence_comes_before_the_envelope_at_the_same_sample():
    t, x, xdot, tau = _samples()
    x[2, 0] = 4.0
    xdot[2, 1] = np.nan
    hit = first_violation(t, x, xdot, tau, PAPER)
    assert (hit.index, hit.status) == (2, Status.DIVERGED) and "not finite" in hit.reason
    xdot[2, 1] = 2e6
    assert first_violation(t, x, xdot, tau, PAPER).status == Status.DIVERGED


# -- the divergence guard ------------------------------------------------------------------------
def test_divergence_ignores_phase_arc_length_head_angle_and_position():
    nq = N + 2
    s = np.zeros(2 * nq + 6)
    s[N - 1] = 1e7  # theta_N after many turns
    s[N : N + 2] = [2e6, -3e8]  # map coordinates
    s[2 * nq + 2] = 7.2e5  # eta = omega t after 1e6 s
    s[2 * nq + 5] = 1e9  # an arc-length or integral state
    assert divergence(s, N, 1e6) is None
    s[nq + 1] = 2e6  # a velocity
    assert "velocity" in divergence(s, N, 1e6)
    s[nq + 1] = 0.0
    s[1] = -2e6  # a joint angle
    assert "joint angle" in divergence(s, N, 1e6)
    s[1] = 0.0
    s[-1] = np.inf
    assert "not finite" in divergence(s, N, 1e6)


def test_closed_loop_rhs_far_from_the_origin_late_in_a_run():
    sc = _scenario(initial={"p": [2e6, 1.0]})
    plant = sc.build_plant()
    controller = sc.build_controller(plant)
    x0, xdot0 = sc.initial_state()
    z0 = controller.initial_state(x0, xdot0)
    z0[controller.state_names.index("eta")] = 7.2e5
    rhs = closed_loop_rhs(plant, controller, max_state=1e6)
    assert np.isfinite(rhs(7.0e5, np.concatenate([x0, xdot0, z0]))).all()


def test_a_start_at_two_million_metres_is_not_diverged():
    result = simulate(_scenario(initial={"p": [2e6, 1.0]}, simulation={"t_final": 2.0}), engine="reference")
    assert result.status == "completed", result.message
    assert len(result.t) == 41 and result.t[-1] == pytest.approx(2.0)


def test_a_million_second_run_with_coarse_sampling_reports_no_false_divergence():
    # a straight robot coasting at 2 m/s without friction under the open-loop gait of zero
    # amplitude: the exact motion is p_x = 2 t, eta = omega t, nothing diverges. The old guard
    # (|s| < 1e6 over every state) called it diverged at t = 557 434 s.
    sc = _scenario(
        robot={"friction": {}},
        gait={"amplitude": 0.0},
        controller={"type": "open-loop"},
        initial={"p": [0.0, 0.0], "dp": [2.0, 0.0]},
        simulation={"t_final": 1e6, "sample_dt": 1000.0},
    )
    result = simulate(sc, engine="reference")
    assert result.status == "completed", result.message
    assert len(result.t) == 1001
    assert result.x[-1, N] == pytest.approx(2e6)
    assert result.state("eta")[-1] == pytest.approx(sc.gait.frequency * 1e6)


# -- leaving the envelope in a real run ----------------------------------------------------------
def test_less_ground_friction_than_the_model_leaves_the_envelope_within_20_s():
    """Plant c_n at 0.6x the controller's model on the paper scenario: the joints spin up."""
    data = Scenario.paper().to_dict()
    data["robot"]["friction"] = {"viscous": {"ct": 1.0, "cn": 6.0}}
    data["controller"]["model"] = {"friction": {"viscous": {"ct": 1.0, "cn": 10.0}}}
    data["simulation"]["t_final"] = 20.0
    result = simulate(Scenario.from_dict(data), engine="reference")
    assert result.status != "completed" and result.status == Status.LEFT_ENVELOPE
    assert "joints q_" in result.message
    assert result.t[-1] < 20.0
    q = result.x[:, : N - 1]
    assert len(result.t) > 5 and (np.abs(q[:-1]) < math.pi).all()  # samples kept up to the exit
    assert (np.abs(q[-1]) >= math.pi).any()  # the violating sample is the last one kept


def test_scenario_thresholds_reach_the_run():
    sc = _scenario(simulation={"t_final": 2.0, "max_torque": 0.15, "engine": "reference"})
    options = sc.simulation.solver_options()
    assert options.envelope == Envelope(max_torque=0.15)
    plant = sc.build_plant()
    x0, xdot0 = sc.initial_state()
    result = simulate_system(plant, sc.build_controller(plant), x0, xdot0, 2.0, options)
    assert result.status == Status.LEFT_ENVELOPE and "max_torque = 0.15 N m" in result.message
    assert len(result.t) > 2  # the paper's torques pass 0.15 N m at about t = 0.15 s
    assert np.nanmax(np.abs(result.tau[:-1])) <= 0.15 < np.nanmax(np.abs(result.tau[-1]))


def test_a_start_outside_the_envelope_stops_at_t_0_with_one_sample():
    sc = _scenario(initial={"dp": [500.0, 0.0]}, simulation={"t_final": 1.0})
    result = simulate(sc, engine="reference")
    assert result.status == Status.LEFT_ENVELOPE and "t = 0 s" in result.message
    assert len(result.t) == 1


@pytest.mark.parametrize(
    "error",
    [
        np.linalg.LinAlgError("Singular matrix"),
        OverflowError("x"),
        ZeroDivisionError("y"),
        FloatingPointError(),
    ],
)
def test_numerical_failures_are_a_named_status_keeping_samples(error):
    class Fragile(SnakeRobot):
        def forward_dynamics(self, x, xdot, tau):
            if abs(x[N]) > 0.01:  # the CM has moved 1 cm: the model "breaks"
                raise error
            return super().forward_dynamics(x, xdot, tau)

    sc = _scenario(initial={"dp": [0.05, 0.0]})
    plant = Fragile(4, 0.5, 0.15, 0.0016, sc.build_plant().friction)
    x0, xdot0 = sc.initial_state()
    result = simulate_system(plant, sc.build_controller(plant), x0, xdot0, 2.0)
    assert result.status == Status.NUMERICAL_ERROR
    assert type(error).__name__ in result.message and "near t = " in result.message
    assert len(result.t) > 1 and result.t[-1] < 2.0


# -- the memory budget ---------------------------------------------------------------------------
@pytest.mark.parametrize("t_final, dt", [(1.0, 0.3), (300.0, 0.05), (2.0, 0.1), (1e6, 1000.0), (0.7, 0.7)])
def test_sample_count_matches_the_integrators_grid(t_final, dt):
    def rhs(t, s):
        return np.zeros_like(s)

    t, _, status, _ = integrate(rhs, np.zeros(3), t_final, SolverOptions(sample_dt=dt))
    assert status == Status.COMPLETED and len(t) == sample_count(t_final, dt)


def test_budget_refuses_in_one_line_before_the_run():
    budget = run_budget(300.0, 0.05, 4, 5)
    assert budget.n_samples == 6001 and budget.bytes == 6001 * 8 * (9 * 4 + 2 * 5 + 15)
    with pytest.raises(BudgetError) as info:
        check_budget(1e6, 0.05, 4)
    message = str(info.value)
    assert "\n" not in message and "sample_dt" in message and "max_memory_gb = 2 GiB" in message
    assert check_budget(1e6, 0.05, 4, max_memory_gb=16).gib < 16
    sc = Scenario.paper()
    plant = sc.build_plant()
    x0, xdot0 = sc.initial_state()
    with pytest.raises(BudgetError, match="max_memory_gb"):  # refused up front, nothing simulated
        simulate_system(
            plant, sc.build_controller(plant), x0, xdot0, 300.0, SolverOptions(max_memory_gb=1e-3)
        )


def test_scenario_budget_is_checked_when_the_scenario_is_built():
    with pytest.raises(ScenarioError) as info:
        _scenario(simulation={"t_final": 1e6})
    message = str(info.value)
    assert "\n" not in message and "simulation.sample_dt" in message and "simulation.max_memory_gb" in message
    assert _scenario(simulation={"t_final": 1e6, "max_memory_gb": 16.0}).simulation.max_memory_gb == 16.0
    assert _scenario(simulation={"t_final": 1e6, "sample_dt": 10.0}).simulation.t_final == 1e6
    assert 1e6 / 0.05 * 8 * (9 * 4 + 2 * 10 + 15) > 2 * GIB  # the arithmetic of the refusal


# -- plausible ranges and absurd settings --------------------------------------------------------
@pytest.mark.parametrize(
    "section, fields, named",
    [
        ("robot", {"mass": 1e300}, "robot.mass"),
        ("robot", {"mass": 1e-300}, "robot.mass"),
        ("robot", {"inertia": 1e-300}, "robot.inertia"),
        ("robot", {"half_length": 1e3}, "robot.half_length"),
        ("robot", {"mass": 1e4}, "robot.inertia"),  # J / (m l^2) of a 10 t link with J = 0.0016
        ("robot", {"friction": {"viscous": {"ct": 1.0, "cn": 1e300}}}, "robot.friction.viscous.cn"),
        ("robot", {"friction": {"viscous": {"ct": 1.0, "cn": 600.0}}}, "robot.friction.viscous"),
        ("robot", {"friction": {"coulomb": {"mu_t": 1e300, "mu_n": 0.5}}}, "robot.friction.coulomb.mu_t"),
        ("gait", {"amplitude": 1e3}, "gait.amplitude"),
        ("gait", {"frequency": 1e300}, "gait.frequency"),
        ("controller", {"kp": 1e300}, "controller.kp"),
        ("controller", {"look_ahead": 1e-300}, "controller.look_ahead"),
        ("controller", {"model": {"inertia": 1e-9}}, "controller.model.inertia"),
        ("path", {"origin": [1e300, 0.0]}, "path.origin"),
        ("initial", {"q": [0.0, 3.5, 0.0]}, "initial.q"),
        ("initial", {"dp": [1e300, 0.0]}, "initial.dp"),
        ("simulation", {"sample_dt": 1e-9}, "simulation.sample_dt"),
        ("simulation", {"atol": 1e-300}, "simulation.atol"),
        ("simulation", {"joint_limit": 4.0}, "simulation.joint_limit"),
        ("simulation", {"max_memory_gb": 0.0}, "simulation.max_memory_gb"),
    ],
)
def test_implausible_values_are_refused_naming_the_field(section, fields, named):
    with pytest.raises(ScenarioError) as info:
        _scenario(**{section: fields})
    message = str(info.value)
    assert "\n" not in message
    assert message.split(": ", 1)[1].startswith(named), message


def test_initial_joints_must_lie_inside_the_joint_limit():
    with pytest.raises(ScenarioError, match=r"initial\.q: entry 2 = 1\.2 is outside"):
        _scenario(initial={"q": [0.0, 1.2, 0.0]}, simulation={"joint_limit": 1.0})


#: absurd but well-typed settings: each is refused (ScenarioError) or ends with a named status
ABSURD = [
    ("robot", {"mass": 1e300}),
    ("robot", {"mass": 1e-300}),
    ("robot", {"inertia": 1e-300}),
    ("robot", {"inertia": 1e300}),
    ("robot", {"half_length": 1e-300}),
    ("robot", {"n_links": 2}),
    ("robot", {"n_links": 40}),
    ("robot", {"friction": {"viscous": {"ct": 1e300, "cn": 1e300}}}),
    ("robot", {"friction": {"viscous": {"ct": 0.0, "cn": 0.0}}}),
    ("robot", {"friction": {"viscous": {"ct": 1.0, "cn": 500.0}}}),
    ("robot", {"friction": {"coulomb": {"mu_t": 10.0, "mu_n": 10.0, "smoothing": 0.05}}}),
    ("gait", {"amplitude": 1.5, "frequency": 100.0}),
    ("gait", {"frequency": 0.0}),
    ("gait", {"frequency": -1.4}),
    ("controller", {"kp": 1e3, "kd": 1e3, "kp_head": 1e3, "kd_head": 1e3}),
    ("controller", {"look_ahead": 1e-4}),
    ("controller", {"look_ahead": 1e4}),
    ("controller", {"filter_natural_frequency": 100.0, "filter_damping": 1e-6}),
    ("controller", {"type": "classic-los", "heading_gain": 100.0}),
    ("controller", {"model": {"mass": 1e4, "inertia": 1e3}}),
    ("initial", {"p": [1e9, -1e9]}),
    ("initial", {"theta_N": 1e3}),
    ("initial", {"dtheta_N": 1e3}),
    ("initial", {"dq": [1e3, -1e3, 1e3]}),
    ("initial", {"q": [3.14, -3.14, 3.14]}),
    ("simulation", {"sample_dt": 1e-9}),
    ("simulation", {"sample_dt": 1e-6}),
    ("simulation", {"t_final": 1e6}),
    ("simulation", {"rtol": 0.1, "atol": 1.0}),
    ("simulation", {"rtol": 1e-13, "atol": 1e-15}),
    ("simulation", {"max_speed": 1e-9, "max_torque": 1e-9, "max_kinetic_energy": 1e-300}),
    ("simulation", {"method": "Radau"}),
]


@pytest.mark.parametrize("section, fields", ABSURD, ids=[f"{s}-{'-'.join(f)}" for s, f in ABSURD])
def test_absurd_settings_are_refused_or_end_with_a_named_status(section, fields):
    horizon = {} if section == "simulation" and {"sample_dt", "t_final"} & set(fields) else {"t_final": 0.3}
    data = Scenario.paper().to_dict()
    data[section] = {**(data.get(section) or {}), **fields}
    data["simulation"] = {**data["simulation"], **horizon}
    try:
        scenario = Scenario.from_dict(data)
    except ScenarioError as exc:
        assert "\n" not in str(exc)
        return
    result = simulate(scenario, engine="reference")
    assert result.status in {s.value for s in Status}
    assert len(result.t) >= 1 and isinstance(result.message, str) and result.message
    result.metrics()  # never raises either


def test_cli_refuses_an_absurd_scenario_in_one_line(tmp_path, capsys):
    path = tmp_path / "absurd.toml"
    path.write_text("[robot]\nmass = 1e300\n")
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "robot.mass" in err and "plausible range" in err and len(err.splitlines()) == 1
