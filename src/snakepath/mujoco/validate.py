"""snakepath against MuJoCo: the same robot, torques and friction in two independent engines.

For each number of links, four cases run side by side in lockstep on a
:class:`~snakepath.mujoco.plant.MujocoPlant` (MuJoCo RK4, the paper's friction applied in every
stage) and a :class:`~snakepath.mujoco.plant.ReferencePlant` (``robot.forward_dynamics``, eq. 11,
by DOP853 at rtol = atol = 1e-12). The joint torques are held over each MuJoCo step on both
sides (zero-order hold), so the only differences are the two formulations of the dynamics and
MuJoCo's RK4 truncation error (O(dt^4): halving ``dt`` divides the deviations by ~16).

Cases
-----
free
    No friction, no torques, a bent body with moderate random velocities, 3 s. Energy is
    conserved. Observed 4e-14 m (N = 3) to 6e-9 m (N = 8, 1.7 J): MuJoCo's RK4 truncation,
    which drops 16-fold when ``dt`` is halved. Large velocities or long runs are avoided on
    purpose: the frictionless chain is chaotic and would amplify any difference.
viscous
    The paper's viscous friction (eq. 16, c_t = 1, c_n = 10) and open-loop sinusoidal joint
    torques ``tau_i = A r(t) sin(2 pi f t + (i-1) pi/2)`` (A = 0.1 N m, f = 1 Hz, ``r`` a
    half-cosine ramp over 2 s), 10 s. No joint stiffness: the joints drift up to ~3 rad, which
    is fine without contacts. Observed 1e-10 - 3e-7 m.
coulomb
    The same torques with smoothed anisotropic Coulomb friction (eq. 15 with ``tanh(v/eps)``,
    mu_t = 0.1, mu_n = 0.5, eps = 0.02 m/s) plus weak viscous friction (c_t = 0.2, c_n = 1),
    10 s. Observed 6e-11 - 4e-8 m.
closed-loop
    The paper's controller (:class:`~snakepath.control.VHCController`, eq. 43-62, Section V
    gains) driving each plant from the canonical initial state (CM at (0, 1) m, straight,
    at rest), 20 s. The controller is evaluated at the start of each step on that plant's own
    state; its states ``z`` advance by explicit Euler over the step on both sides, so both
    runs use the identical discrete-time controller. Observed ~1e-10 m.

Each row reports the largest distance between corresponding link centres (MuJoCo's own
``xpos`` against eq. 2-8 of the reference state) and the largest difference of kinetic energy
(MuJoCo's ``energy[1]`` against eq. 9), both sampled every 10 ms.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

from ..control import VHCController
from ..model import CoulombFriction, NoFriction, SnakeRobot, ViscousFriction
from ..scenario import Scenario
from .plant import MujocoPlant, ReferencePlant

__all__ = ["CASES", "ValidationRow", "compare", "format_table", "run_case", "run_validation", "tolerances"]

#: case -> (duration s, position tolerance m, energy tolerance J) at dt = 1e-3 s. Observed values
#: are 15 - 1e6 times smaller (module docstring, ``snakepath validate``). For larger steps the
#: tolerances grow like RK4's error, ``(dt / 1e-3)^4`` (:func:`tolerances`).
CASES: dict[str, tuple[float, float, float]] = {
    "free": (3.0, 1e-7, 1e-7),
    "viscous": (10.0, 1e-5, 1e-6),
    "coulomb": (10.0, 1e-5, 1e-6),
    "closed-loop": (20.0, 1e-4, 1e-5),
}

TORQUE_AMPLITUDE = 0.1  # N m
TORQUE_FREQUENCY = 1.0  # Hz
TORQUE_RAMP = 2.0  # s
COULOMB = CoulombFriction(mu_t=0.1, mu_n=0.5, smoothing=0.02)
WEAK_VISCOUS = ViscousFriction(ct=0.2, cn=1.0)


@dataclass(frozen=True)
class ValidationRow:
    """One case for one robot: deviations of MuJoCo from snakepath's reference.

    Attributes
    ----------
    case : str
        ``free``, ``viscous``, ``coulomb`` or ``closed-loop``.
    n_links : int
    duration, timestep : float
        Simulated time and MuJoCo step (= torque hold), s.
    max_position_deviation : float
        Largest link-centre distance over all links and samples, m.
    max_energy_deviation : float
        Largest kinetic-energy difference, J.
    max_energy : float
        Largest kinetic energy of the reference run (scale of the energy error), J.
    position_tolerance, energy_tolerance : float
        Limits for :attr:`passed`.
    wall_time : float
        Seconds for both runs.
    message : str
        Empty, or why the case could not run.
    """

    case: str
    n_links: int
    duration: float
    timestep: float
    max_position_deviation: float
    max_energy_deviation: float
    max_energy: float
    position_tolerance: float
    energy_tolerance: float
    wall_time: float
    message: str = ""

    @property
    def passed(self) -> bool:
        return (
            not self.message
            and self.max_position_deviation <= self.position_tolerance
            and self.max_energy_deviation <= self.energy_tolerance
        )

    def to_dict(self) -> dict:
        """Plain JSON-ready values (NaN of a case that did not run becomes ``None``).

        Returns
        -------
        dict
        """
        data = {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in asdict(self).items()}
        return {**data, "passed": self.passed}


# -- torque policies (zero-order hold; the same object type drives either plant) -------------
class OpenLoopTorque:
    """``tau_i(t) = A r(t) sin(2 pi f t + (i-1) pi/2)`` with a half-cosine ramp ``r`` (N m).

    Parameters
    ----------
    n_links : int
        Number of links ``N``.
    amplitude : float
        ``A``, N m.
    frequency : float
        ``f``, Hz.
    ramp : float
        Duration of the ramp, s (0: none).
    """

    def __init__(self, n_links, amplitude=TORQUE_AMPLITUDE, frequency=TORQUE_FREQUENCY, ramp=TORQUE_RAMP):
        self.phases = 0.5 * math.pi * np.arange(n_links - 1)
        self.amplitude, self.frequency, self.ramp = amplitude, frequency, ramp

    def reset(self, x0, xdot0) -> None:
        """Start a run (nothing to reset).

        Parameters
        ----------
        x0 : array_like, shape (N+2,)
            Initial state.
        xdot0 : array_like, shape (N+2,)
            Initial velocities.
        """
        return None

    def torque(self, t, x, xdot) -> np.ndarray:
        """The torques at time ``t``.

        Parameters
        ----------
        t : float
            Time, s.
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (N-1,)
            N m.
        """
        r = 1.0 if self.ramp <= 0 or t >= self.ramp else 0.5 - 0.5 * math.cos(math.pi * t / self.ramp)
        return self.amplitude * r * np.sin(2 * math.pi * self.frequency * t + self.phases)

    def advance(self, dt) -> None:
        """Move on by ``dt`` (no state).

        Parameters
        ----------
        dt : float
            Time step, s.
        """
        return None


class ZeroTorque(OpenLoopTorque):
    """No torque at all: the unforced robot.

    Parameters
    ----------
    n_links : int
        Number of links ``N``.
    """

    def __init__(self, n_links):
        super().__init__(n_links, amplitude=0.0)


class SampledController:
    """A :class:`~snakepath.control.Controller` sampled every step: ``tau`` held, ``z`` by Euler.

    Parameters
    ----------
    controller : Controller
        The controller to sample.
    """

    def __init__(self, controller):
        self.controller = controller
        self.z = None
        self._zdot = None

    def reset(self, x0, xdot0) -> None:
        """Start a run: the controller's initial states.

        Parameters
        ----------
        x0 : array_like, shape (N+2,)
            Initial state.
        xdot0 : array_like, shape (N+2,)
            Initial velocities.
        """
        self.z = np.asarray(self.controller.initial_state(x0, xdot0), dtype=float)

    def torque(self, t, x, xdot) -> np.ndarray:
        """The controller's torque at ``(t, x, xdot)`` and its current states.

        Parameters
        ----------
        t : float
            Time, s.
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (N-1,)
            N m.
        """
        out = self.controller.evaluate(t, x, xdot, self.z)
        self._zdot = np.asarray(out.zdot, dtype=float)
        return np.asarray(out.tau, dtype=float)

    def advance(self, dt) -> None:
        """Advance the controller states by one Euler step of ``dt``.

        Parameters
        ----------
        dt : float
            Time step, s.
        """
        self.z = self.z + dt * self._zdot


# -- the comparison -------------------------------------------------------------------------
def compare(robot, x0, xdot0, make_policy, duration, *, timestep=1e-3, sample_every=10):
    """Run MuJoCo and the reference in lockstep; return the deviations.

    Parameters
    ----------
    robot : SnakeRobot
        Plant of both runs (its friction is applied in MuJoCo through the passive callback).
    x0, xdot0 : array_like, shape (N+2,)
        Initial state in the paper's coordinates.
    make_policy : callable
        ``make_policy()`` returns a fresh torque policy (``reset``, ``torque``, ``advance``).
    duration, timestep : float
        Simulated time and MuJoCo step = torque hold, s.
    sample_every : int
        Compare every this many steps.

    Returns
    -------
    dict
        ``position`` (m), ``energy`` (J), ``max_energy`` (J): the largest deviations and the
        largest reference kinetic energy.
    """
    plants = (MujocoPlant(robot, timestep=timestep), ReferencePlant(robot, timestep=timestep))
    policies = (make_policy(), make_policy())
    for plant, policy in zip(plants, policies, strict=True):
        plant.set_state(x0, xdot0)
        policy.reset(np.asarray(x0, dtype=float), np.asarray(xdot0, dtype=float))
    n_steps = int(round(duration / timestep))
    worst_pos = worst_energy = max_energy = 0.0
    mj, ref = plants
    with mj:
        for k in range(n_steps + 1):
            if k % sample_every == 0 or k == n_steps:
                mj.refresh()
                gap = np.linalg.norm(mj.link_positions() - ref.link_positions(), axis=-1)
                worst_pos = max(worst_pos, float(gap.max()))
                e_ref = ref.kinetic_energy()
                worst_energy = max(worst_energy, abs(mj.kinetic_energy() - e_ref))
                max_energy = max(max_energy, e_ref)
            if k == n_steps:
                break
            t = k * timestep
            for plant, policy in zip(plants, policies, strict=True):
                x, xdot = plant.state()
                plant.step(policy.torque(t, x, xdot))
                policy.advance(timestep)
    return {"position": worst_pos, "energy": worst_energy, "max_energy": max_energy}


def tolerances(case: str, timestep: float = 1e-3) -> tuple[float, float]:
    """Position (m) and energy (J) tolerances of a case: :data:`CASES`, scaled by
    ``max(1, (timestep / 1e-3)^4)`` (the global error order of MuJoCo's RK4).

    Parameters
    ----------
    case : str
        A key of :data:`CASES`.
    timestep : float
        MuJoCo timestep, s.

    Returns
    -------
    position, energy : float
        m and J.
    """
    _, pos_tol, e_tol = CASES[case]
    scale = max(1.0, (float(timestep) / 1e-3) ** 4)
    return pos_tol * scale, e_tol * scale


def _robot(n_links: int, case: str) -> SnakeRobot:
    paper = SnakeRobot.paper().replace(n_links=n_links)
    if case == "free":
        return paper.replace(friction=NoFriction())
    if case == "coulomb":
        return paper.replace(friction=WEAK_VISCOUS + COULOMB)
    return paper  # viscous and closed-loop: the paper's c_t = 1, c_n = 10


def _initial_state(robot: SnakeRobot, case: str, seed: int):
    n = robot.n_links
    rng = np.random.default_rng(seed + n)
    if case == "closed-loop":
        x0 = robot.straight_state(position=Scenario.paper().initial.p)  # the canonical start
        return x0, np.zeros(n + 2)
    x0 = robot.straight_state()
    x0[: n - 1] = rng.uniform(-0.5, 0.5, n - 1)
    xdot0 = 0.5 * rng.normal(size=n + 2) if case == "free" else np.zeros(n + 2)
    return x0, xdot0


def _policy_factory(robot: SnakeRobot, case: str):
    n = robot.n_links
    if case == "free":
        return lambda: ZeroTorque(n)
    if case in ("viscous", "coulomb"):
        return lambda: OpenLoopTorque(n)
    return lambda: SampledController(VHCController(model=robot))


def run_case(
    case: str, n_links: int, *, timestep: float = 1e-3, duration: float | None = None, seed: int = 0
) -> ValidationRow:
    """One :class:`ValidationRow`; ``duration`` defaults to the case's (see :data:`CASES`).

    Parameters
    ----------
    case : str
        A key of :data:`CASES`.
    n_links : int
        Number of links ``N``.
    timestep : float
        MuJoCo timestep, s.
    duration : float, optional
        Simulated time, s.
    seed : int
        Seed of the random initial state.

    Returns
    -------
    ValidationRow
    """
    if case not in CASES:
        raise ValueError(f"case must be one of {sorted(CASES)} (got {case!r})")
    default_duration = CASES[case][0]
    pos_tol, e_tol = tolerances(case, timestep)
    duration = default_duration if duration is None else float(duration)
    robot = _robot(n_links, case)
    x0, xdot0 = _initial_state(robot, case, seed)
    start = time.perf_counter()
    message = ""
    try:
        dev = compare(robot, x0, xdot0, _policy_factory(robot, case), duration, timestep=timestep)
    except (RuntimeError, ValueError) as exc:  # ControllerError is a RuntimeError
        dev, message = {"position": math.nan, "energy": math.nan, "max_energy": math.nan}, str(exc)
    return ValidationRow(
        case,
        n_links,
        duration,
        timestep,
        dev["position"],
        dev["energy"],
        dev["max_energy"],
        pos_tol,
        e_tol,
        time.perf_counter() - start,
        message,
    )


def run_validation(
    n_links_list=(3, 4, 8), *, cases=tuple(CASES), timestep: float = 1e-3, seed: int = 0, progress=None
) -> list[ValidationRow]:
    """Every case for every number of links (see the module docstring).

    Parameters
    ----------
    n_links_list : sequence of int
    cases : sequence of str
        A subset of :data:`CASES`.
    timestep : float
        MuJoCo step and torque hold, s.
    seed : int
        Seed of the random initial shapes and velocities.
    progress : callable, optional
        Called with each finished row (e.g. to print as you go).

    Returns
    -------
    list of ValidationRow
    """
    rows = []
    for n in n_links_list:
        for case in cases:
            row = run_case(case, int(n), timestep=timestep, seed=seed)
            rows.append(row)
            if progress is not None:
                progress(row)
    return rows


def format_table(rows) -> str:
    """A markdown table of the rows, then one line naming the worst case (relative to tolerance).

    Parameters
    ----------
    rows : list of ValidationRow
        The validation results.

    Returns
    -------
    str
    """
    head = (
        "| case | N | T (s) | dt (s) | max link-centre dev (m) | tol (m) | max energy dev (J) | tol (J) "
        "| max KE (J) | ok |"
    )
    lines = [head, "|" + "---|" * 10]
    for r in rows:
        ok = "yes" if r.passed else ("FAIL" if not r.message else f"ERROR: {r.message}")
        lines.append(
            f"| {r.case} | {r.n_links} | {r.duration:g} | {r.timestep:g} | {r.max_position_deviation:.2e} "
            f"| {r.position_tolerance:.0e} | {r.max_energy_deviation:.2e} | {r.energy_tolerance:.0e} "
            f"| {r.max_energy:.3g} | {ok} |"
        )
    lines.append("")
    lines.append(summary_line(rows))
    return "\n".join(lines)


def summary_line(rows) -> str:
    """``worst case: ...`` -- the row closest to (or furthest beyond) its tolerance.

    Parameters
    ----------
    rows : list of ValidationRow
        The validation results.

    Returns
    -------
    str
    """
    if not rows:
        return "worst case: (no cases run)"

    def ratio(r):
        if r.message:
            return math.inf
        return max(
            r.max_position_deviation / r.position_tolerance, r.max_energy_deviation / r.energy_tolerance
        )

    worst = max(rows, key=ratio)
    n_failed = sum(not r.passed for r in rows)
    verdict = f"{n_failed} of {len(rows)} cases FAILED" if n_failed else f"all {len(rows)} cases passed"
    if worst.message:
        detail = f"{worst.case} N={worst.n_links} did not run ({worst.message})"
    else:
        detail = (
            f"{worst.case} N={worst.n_links}: link centres {worst.max_position_deviation:.2e} m "
            f"(tol {worst.position_tolerance:.0e}), energy {worst.max_energy_deviation:.2e} J "
            f"(tol {worst.energy_tolerance:.0e}), {ratio(worst):.1e} of tolerance"
        )
    return f"worst case: {detail}; {verdict}"
