"""``simulate(scenario)``: build plant and controller from a scenario and run them."""

from __future__ import annotations

from .scenario import Scenario, ScenarioError
from .sim import ENGINES, Result, choose_engine, run_closed_loop

__all__ = ["ENGINES", "simulate"]


def simulate(
    scenario: Scenario | None = None, *, progress: bool = False, engine: str | None = None
) -> Result:
    """Run a scenario (the paper's by default) and return its :class:`~snakepath.sim.Result`.

    Parameters
    ----------
    scenario : Scenario, optional
        What to run; ``Scenario.paper()`` if omitted.
    progress : bool
        Show a progress bar over simulated time (reference engine; the fast one needs none).
    engine : {"auto", "fast", "reference"}, optional
        ``"reference"``: the readable NumPy model stepped by SciPy's solver. ``"fast"``: the
        compiled model, controller and DOP853 of :mod:`snakepath.fast` (same equations, same
        error control; agrees with the reference to ~1e-12, ``tests/test_fast.py``).
        ``"auto"`` (default: the scenario's ``simulation.engine``) takes the fast engine
        whenever it covers the plant, controller and method, else the reference; the
        result's ``metadata["engine"]`` and ``metadata["engine_reason"]`` say which and why
        (:func:`snakepath.fast.why_not`).

    Returns
    -------
    Result
        The run; ``metadata`` holds the scenario, the engine used and why.
    """
    scenario = scenario or Scenario.paper()
    engine = engine or scenario.simulation.engine
    plant = scenario.build_plant()
    controller = scenario.build_controller(plant)
    x0, xdot0 = scenario.initial_state()
    sim = scenario.simulation
    options = sim.solver_options()  # envelope thresholds and the memory limit included
    try:
        choose_engine(plant, controller, options, engine)
    except ValueError as exc:
        raise ValueError(str(exc)) from None
    except TypeError as exc:
        raise ScenarioError(f"simulation.engine: {exc}; use 'auto' or 'reference'") from None
    return run_closed_loop(
        plant, controller, x0, xdot0, sim.t_final, options, engine=engine, progress=progress,
        metadata={"scenario": scenario.to_dict()},
    )  # fmt: skip
