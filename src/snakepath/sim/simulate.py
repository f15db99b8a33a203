"""Closed-loop simulation of plant + controller with SciPy's ODE solvers.

The integration uses the solver classes behind :func:`scipy.integrate.solve_ivp` (``RK45``,
``DOP853``, ``Radau``, ``BDF``, ``LSODA``), stepped one step at a time so that a run that
diverges stops with a named reason and keeps every sample computed before it, and so that
long runs can show a progress bar. Samples are taken on a uniform grid from each step's
dense output, exactly as ``solve_ivp(t_eval=...)`` does.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.integrate

from ..control.base import Controller, ControllerError
from ..model import SnakeRobot
from .result import Result, Status

#: SciPy's public solver classes, by the names ``solve_ivp`` takes
METHODS = {
    name: getattr(scipy.integrate, name) for name in ("RK23", "RK45", "DOP853", "Radau", "BDF", "LSODA")
}


class Divergence(RuntimeError):
    """The closed loop left the region where its numbers mean anything."""


@dataclass(frozen=True)
class SolverOptions:
    """Integrator settings. Defaults are tight enough that rtol=1e-10 changes nothing visible
    in the paper scenario (see ``tests/test_simulation.py``)."""

    method: str = "DOP853"
    rtol: float = 1e-8
    atol: float = 1e-9
    sample_dt: float = 0.05
    max_step: float = math.inf
    max_state: float = 1e6

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {sorted(METHODS)} (got {self.method!r})")
        for name in ("rtol", "atol", "sample_dt", "max_step", "max_state"):
            v = float(getattr(self, name))
            if not v > 0 or math.isnan(v):
                raise ValueError(f"{name} must be > 0 (got {v})")


def closed_loop_rhs(plant: SnakeRobot, controller: Controller, max_state: float = 1e6):
    """``s_dot = f(t, s)`` for ``s = [x, xdot, z]``: the controller's torques drive the plant."""
    n = plant.n_coordinates

    def rhs(t, s):
        if not np.all(np.isfinite(s)):
            raise Divergence(f"state is not finite at t = {t:.6g} s")
        if np.abs(s).max() > max_state:
            raise Divergence(f"state exceeded {max_state:g} at t = {t:.6g} s")
        x, xdot, z = s[:n], s[n : 2 * n], s[2 * n :]
        out = controller.evaluate(t, x, xdot, z)
        xddot = plant.forward_dynamics(x, xdot, out.tau)
        return np.concatenate([xdot, xddot, out.zdot])

    return rhs


def integrate(rhs, s0, t_final, options: SolverOptions, progress=False):
    """Step a SciPy solver from 0 to ``t_final``; sample on a uniform grid.

    Returns ``(t, S, status, message)``; on failure the samples up to the failure are kept.
    """
    n_samples = int(math.floor(t_final / options.sample_dt + 1e-9)) + 1
    t_grid = np.arange(n_samples) * options.sample_dt
    if t_grid[-1] < t_final - 1e-12:
        t_grid = np.append(t_grid, t_final)
    samples = np.empty((len(t_grid), len(s0)))
    samples[0] = s0
    k = 1
    status, message = Status.COMPLETED, "reached t_final"
    bar = progress_bar(t_final) if progress else None
    solver = None
    try:
        solver = METHODS[options.method](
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
            j = np.searchsorted(t_grid, solver.t, side="right")
            if j > k:
                samples[k:j] = solver.dense_output()(t_grid[k:j]).T
                k = j
            if bar is not None:
                bar.update(solver.t - bar.n)
    except ControllerError as exc:
        status, message = Status.CONTROLLER_ERROR, f"{exc} near t = {solver.t if solver else 0.0:.6g} s"
    except Divergence as exc:
        status, message = Status.DIVERGED, str(exc)
    finally:
        if bar is not None:
            bar.close()
    return t_grid[:k], samples[:k], status, message


def progress_bar(total):
    """A tqdm bar over simulated seconds."""
    from tqdm.auto import tqdm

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
    """Simulate ``plant`` driven by ``controller`` from ``(x0, xdot0)`` for ``t_final`` seconds."""
    options = options or SolverOptions()
    if not (math.isfinite(t_final) and t_final > 0):
        raise ValueError(f"t_final must be finite and > 0 (got {t_final})")
    x0 = plant.check_state(x0, "x0")
    xdot0 = plant.check_state(xdot0, "xdot0")
    if not plant.friction.is_smooth:
        warnings.warn(
            "the plant's friction is discontinuous (exact-sign Coulomb, smoothing = 0): adaptive "
            "solvers take tiny steps through every velocity reversal and the run may crawl; "
            "CoulombFriction(smoothing=1e-3) or more is usually indistinguishable and far faster",
            RuntimeWarning,
            stacklevel=2,
        )
    z0 = controller.initial_state(x0, xdot0)
    s0 = np.concatenate([x0, xdot0, z0])
    rhs = closed_loop_rhs(plant, controller, options.max_state)
    t, S, status, message = integrate(rhs, s0, t_final, options, progress=progress)
    return Result.from_samples(plant, controller, t, S, status, message, metadata or {})
