"""Closed-loop simulation of plant + controller with SciPy's ODE solvers.

The integration uses the solver classes behind :func:`scipy.integrate.solve_ivp` (``RK45``,
``DOP853``, ``Radau``, ``BDF``, ``LSODA``), stepped one step at a time so that a run that
diverges stops with a named reason and keeps every sample computed before it, and so that
long runs can show a progress bar. Samples are taken on a uniform grid from each step's
dense output, exactly as ``solve_ivp(t_eval=...)`` does.

Before a run starts, :func:`~snakepath.sim.budget.check_budget` refuses one whose samples
would pass ``SolverOptions.max_memory_gb``. While it runs, every new block of samples and every
step's end state is checked against the physical envelope (:mod:`snakepath.sim.envelope`):
a run that leaves it stops with ``left_envelope`` or ``diverged`` and a reason. Only accepted
states are checked: the trial stages of a step that error control rejects may pass through
large values and mean nothing (a trial stage that is not finite still stops the run). A numerical
failure inside the model (``LinAlgError``, ``OverflowError``, ``ZeroDivisionError``,
``FloatingPointError``) stops the run with ``numerical_error``. In every case the samples
computed before are kept.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import scipy  # scipy.integrate loads on first use (SciPy's lazy submodules)
from tqdm.auto import tqdm

from ..control.base import Controller, ControllerError
from ..model import SnakeRobot
from .budget import DEFAULT_MAX_MEMORY_GB, check_budget
from .envelope import Envelope, divergence, first_violation
from .result import Result, Status

#: the names of SciPy's public solver classes, as ``solve_ivp`` takes them
METHODS = ("RK23", "RK45", "DOP853", "Radau", "BDF", "LSODA")
#: exceptions of a numerical failure inside the model; they end a run with ``numerical_error``
NUMERICAL_ERRORS = (np.linalg.LinAlgError, OverflowError, ZeroDivisionError, FloatingPointError)


class Divergence(RuntimeError):
    """The closed loop left the region where its numbers mean anything."""


@dataclass(frozen=True)
class SolverOptions:
    """Integrator settings. Defaults are tight enough that rtol=1e-10 changes nothing visible
    in the paper scenario (see ``tests/test_simulation.py``).

    ``max_state`` bounds the joint angles and velocities only (:func:`~snakepath.sim.envelope.divergence`);
    ``envelope`` holds the physical thresholds (:class:`~snakepath.sim.envelope.Envelope`);
    ``max_memory_gb`` caps the memory of the samples (:func:`~snakepath.sim.budget.check_budget`), GiB.

    Parameters
    ----------
    method : str
        A SciPy solver class of :data:`METHODS` (``"DOP853"``, ``"RK45"``, ``"Radau"`` ...).
    rtol, atol : float
        Relative and absolute tolerances of the adaptive step, > 0.
    sample_dt : float
        Spacing of the uniform sample grid, s, > 0.
    max_step : float
        Largest step the solver may take, s (``inf``: no bound).
    max_state : float
        Bound on the joint angles (rad) and velocities (rad/s, m/s) beyond which a run stops
        with ``diverged``.
    envelope : Envelope
        The physical thresholds of the run (``left_envelope``).
    max_memory_gb : float
        Largest memory the samples may take, GiB; a longer run is refused before it starts.
    """

    method: str = "DOP853"
    rtol: float = 1e-8
    atol: float = 1e-9
    sample_dt: float = 0.05
    max_step: float = math.inf
    max_state: float = 1e6
    envelope: Envelope = Envelope()
    max_memory_gb: float = DEFAULT_MAX_MEMORY_GB

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {sorted(METHODS)} (got {self.method!r})")
        for name in ("rtol", "atol", "sample_dt", "max_step", "max_state", "max_memory_gb"):
            v = float(getattr(self, name))
            if not v > 0 or math.isnan(v):
                raise ValueError(f"{name} must be > 0 (got {v})")
        if not isinstance(self.envelope, Envelope):
            raise TypeError(f"envelope must be a snakepath.sim.Envelope (got {self.envelope!r})")


def closed_loop_rhs(plant: SnakeRobot, controller: Controller, max_state: float = 1e6):
    """``s_dot = f(t, s)`` for ``s = [x, xdot, z]``: the controller's torques drive the plant.

    Raises :class:`Divergence` when ``s`` is not finite or a joint angle or velocity passes
    ``max_state`` (:func:`~snakepath.sim.envelope.divergence`). ``rhs.last`` holds
    ``(t, s, tau)`` of the latest call, so the torques at a step's end (which explicit
    Runge-Kutta methods evaluate last) need no second controller call.

    Parameters
    ----------
    plant : SnakeRobot
        The simulated robot.
    controller : Controller
        Gives the joint torques ``tau`` and its own state derivative ``zdot``.
    max_state : float
        Bound on the joint angles and velocities, rad and rad/s.

    Returns
    -------
    callable
        ``rhs(t, s) -> s_dot``, arrays of shape ``(2 (N+2) + n_z,)``.
    """
    n = plant.n_coordinates
    n_links = plant.n_links

    def rhs(t, s):
        reason = divergence(s, n_links, max_state)
        if reason is not None:
            raise Divergence(f"{reason} at t = {t:.6g} s")
        x, xdot, z = s[:n], s[n : 2 * n], s[2 * n :]
        out = controller.evaluate(t, x, xdot, z)
        xddot = plant.forward_dynamics(x, xdot, out.tau)
        rhs.last = (t, np.array(s), out.tau)
        return np.concatenate([xdot, xddot, out.zdot])

    rhs.last = None
    return rhs


def envelope_check(plant: SnakeRobot, controller: Controller, options: SolverOptions, rhs=None):
    """``check(t, S, with_torque=True) -> Violation | None`` for blocks of closed-loop states
    ``S = [x, xdot, z]`` (rows): :func:`~snakepath.sim.envelope.first_violation` with
    ``options.envelope`` and ``options.max_state``. With ``with_torque`` the torques are taken
    from ``rhs.last`` (:func:`closed_loop_rhs`) when it was called at that very state, else
    recomputed by ``controller``.

    Parameters
    ----------
    plant : SnakeRobot
        The simulated robot (its size and physical envelope).
    controller : Controller
        Recomputes the torques at states ``rhs`` did not see last.
    options : SolverOptions
        Gives ``envelope`` and ``max_state``.
    rhs : callable, optional
        The :func:`closed_loop_rhs` of the run, whose ``last`` call is reused.

    Returns
    -------
    callable
        ``check(t, S, with_torque=True)``: ``t`` shape (k,), ``S`` shape (k, 2 (N+2) + n_z);
        the first :class:`~snakepath.sim.envelope.Violation` or None.
    """
    n = plant.n_coordinates
    nj = plant.n_links - 1

    def torques(t, S):
        tau = np.full((len(t), nj), np.nan)
        last = getattr(rhs, "last", None)
        for i in range(len(t)):
            if last is not None and last[0] == t[i] and np.array_equal(last[1], S[i]):
                tau[i] = last[2]
                continue
            try:
                tau[i] = controller.evaluate(t[i], S[i, :n], S[i, n : 2 * n], S[i, 2 * n :]).tau
            except (ControllerError, *NUMERICAL_ERRORS):  # undefined here: the run itself will say why
                continue
        return tau

    def check(t, S, with_torque=True):
        x, xdot = S[:, :n], S[:, n : 2 * n]
        hit = first_violation(t, x, xdot, None, plant, options.envelope, max_state=options.max_state)
        if hit is not None or not with_torque:
            return hit
        tau = torques(t, S)
        return first_violation(t, x, xdot, tau, plant, options.envelope, max_state=options.max_state)

    return check


def integrate(rhs, s0, t_final, options: SolverOptions, progress=False, *, check=None):
    """Step a SciPy solver from 0 to ``t_final``; sample on a uniform grid.

    ``check(t, S, with_torque)``, e.g. :func:`envelope_check`, is called on each step's end state
    (with torques) and on every new block of samples (states only, unless the step's end
    violated the envelope: then with torques, to find the first sample outside); a
    :class:`~snakepath.sim.envelope.Violation` stops the run, keeping the samples up to and
    including the violating one (a violating step end between two grid points becomes a last,
    off-grid sample). Returns ``(t, S, status, message)``; on failure the samples up to the
    failure are kept.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, s) -> s_dot``, e.g. :func:`closed_loop_rhs`.
    s0 : array_like, shape (n_s,)
        Initial state at t = 0.
    t_final : float
        End time, s.
    options : SolverOptions
        Solver method, tolerances, ``max_step`` and ``sample_dt``.
    progress : bool
        Show a tqdm progress bar over simulated seconds.
    check : callable, optional
        ``check(t, S, with_torque)``; None checks nothing.

    Returns
    -------
    t : ndarray, shape (k,)
        Sample times, s: the grid ``0, sample_dt, ...`` up to ``t_final`` or the failure.
    S : ndarray, shape (k, n_s)
        The states at ``t``.
    status : Status
        How the run ended.
    message : str
        Why, in one line.
    """
    n_samples = int(math.floor(t_final / options.sample_dt + 1e-9)) + 1
    t_grid = np.arange(n_samples) * options.sample_dt
    if t_grid[-1] < t_final - 1e-12:
        t_grid = np.append(t_grid, t_final)
    samples = np.empty((len(t_grid), len(s0)))
    samples[0] = s0
    k = 1
    status, message = Status.COMPLETED, "reached t_final"
    hit = check(t_grid[:1], samples[:1]) if check is not None else None
    if hit is not None:  # the initial state is already outside
        return t_grid[:1], samples[:1], hit.status, hit.reason
    bar = progress_bar(t_final) if progress else None
    solver = None
    try:
        solver = getattr(scipy.integrate, options.method)(
            rhs,
            0.0,
            np.asarray(s0, dtype=float),
            t_final,
            rtol=options.rtol,
            atol=options.atol,
            max_step=options.max_step,
        )
        while solver.status == "running":
            solver.step()
            if solver.status == "failed":
                status, message = (
                    Status.SOLVER_FAILED,
                    f"solver failed at t = {solver.t:.6g} s: step size too small",
                )
                break
            # the step's end first: its torques are still in rhs.last before the dense output
            end = check(np.array([solver.t]), solver.y[None, :]) if check is not None else None
            j = np.searchsorted(t_grid, solver.t, side="right")
            if j > k:
                samples[k:j] = solver.dense_output()(t_grid[k:j]).T
                hit = check(t_grid[k:j], samples[k:j], with_torque=end is not None) if check else None
                if hit is not None:
                    k += hit.index + 1
                    status, message = hit.status, hit.reason
                    break
                k = j
            if end is not None:
                status, message = end.status, end.reason
                if k < len(t_grid):  # keep the violating state as a last, off-grid sample
                    t_grid = t_grid.copy()
                    t_grid[k], samples[k] = solver.t, solver.y
                    k += 1
                break
            if bar is not None:
                bar.update(solver.t - bar.n)
    except KeyboardInterrupt as exc:  # Ctrl-C (or SIGTERM, raised as one by the CLI): keep the samples
        where = solver.t if solver is not None else 0.0
        status, message = Status.INTERRUPTED, f"{interrupt_reason(exc)} at t = {where:.6g} s"
    except ControllerError as exc:
        status, message = Status.CONTROLLER_ERROR, f"{exc} near t = {solver.t if solver else 0.0:.6g} s"
    except Divergence as exc:
        status, message = Status.DIVERGED, str(exc)
    except NUMERICAL_ERRORS as exc:
        where = f"{solver.t:.6g}" if solver is not None else "0"
        status, message = Status.NUMERICAL_ERROR, f"{type(exc).__name__} near t = {where} s: {exc}"
    finally:
        if bar is not None:
            bar.close()
    return t_grid[:k], samples[:k], status, message


def interrupt_reason(exc: BaseException) -> str:
    """``"interrupted (SIGTERM)"`` for the CLI's ``Terminated``, else ``"interrupted (Ctrl-C)"``.

    Parameters
    ----------
    exc : BaseException
        The ``KeyboardInterrupt`` caught.

    Returns
    -------
    str
    """
    return "interrupted (SIGTERM)" if type(exc).__name__ == "Terminated" else "interrupted (Ctrl-C)"


def warn_if_discontinuous(plant, stacklevel: int = 2) -> None:
    """Warn before integrating a plant with exact-sign Coulomb friction (both engines).

    Parameters
    ----------
    plant : SnakeRobot
        The plant about to be integrated.
    stacklevel : int
        As for :func:`warnings.warn`.
    """
    if not plant.friction.is_smooth:
        warnings.warn(
            "the plant's friction is discontinuous (exact-sign Coulomb, smoothing = 0): adaptive "
            "solvers take tiny steps through every velocity reversal and the run may crawl; "
            "CoulombFriction(smoothing=1e-3) or more is usually indistinguishable and far faster",
            RuntimeWarning,
            stacklevel=stacklevel + 1,
        )


def progress_bar(total):
    """A tqdm bar over simulated seconds.

    Parameters
    ----------
    total : float
        Simulated time the bar runs to, s.

    Returns
    -------
    tqdm.tqdm
        Advance it with ``update(seconds)``; ``close()`` it at the end.
    """
    return tqdm(
        total=total, unit="s sim", bar_format="{l_bar}{bar}| {n:.1f}/{total:.0f} s [{elapsed}<{remaining}]"
    )


def simulate_system(
    plant: SnakeRobot,
    controller: Controller,
    x0,
    xdot0,
    t_final: float,
    options: SolverOptions | None = None,
    *,
    progress: bool = False,
    metadata: dict | None = None,
) -> Result:
    """Simulate ``plant`` driven by ``controller`` from ``(x0, xdot0)`` for ``t_final`` seconds.

    Raises :class:`~snakepath.sim.budget.BudgetError` (a ``ValueError``, one line) before
    starting when the samples would pass ``options.max_memory_gb``. Every way a started run can
    end is a :class:`~snakepath.sim.Status` of the returned :class:`~snakepath.sim.Result`
    (module docstring), never an exception.

    Parameters
    ----------
    plant : SnakeRobot
        The simulated robot; its friction law is the ground's.
    controller : Controller
        Gives the joint torques; carries its own model and internal state ``z``.
    x0 : array_like, shape (N+2,)
        Initial state ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot0 : array_like, shape (N+2,)
        Initial velocity, rad/s and m/s.
    t_final : float
        Simulated time, s (finite, > 0).
    options : SolverOptions, optional
        Integrator settings; ``SolverOptions()`` by default.
    progress : bool
        Show a tqdm progress bar over simulated seconds.
    metadata : dict, optional
        Copied into ``Result.metadata``.

    Returns
    -------
    Result
        The samples every ``options.sample_dt`` s up to where the run ended, its ``status``
        and ``message``.
    """
    options = options or SolverOptions()
    if not (math.isfinite(t_final) and t_final > 0):
        raise ValueError(f"t_final must be finite and > 0 (got {t_final})")
    x0 = plant.check_state(x0, "x0")
    xdot0 = plant.check_state(xdot0, "xdot0")
    check_budget(t_final, options.sample_dt, plant.n_links, controller.n_states, options.max_memory_gb)
    warn_if_discontinuous(plant, stacklevel=2)
    z0 = controller.initial_state(x0, xdot0)
    s0 = np.concatenate([x0, xdot0, z0])
    # stages of a step that the error control will reject can be wild: only accepted states
    # (each step's end and every sample, in `check`) are held to max_state and the envelope
    rhs = closed_loop_rhs(plant, controller, math.inf)
    check = envelope_check(plant, controller, options, rhs)
    t, S, status, message = integrate(rhs, s0, t_final, options, progress=progress, check=check)
    return Result.from_samples(plant, controller, t, S, status, message, metadata or {})
