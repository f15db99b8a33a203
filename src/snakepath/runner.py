"""``simulate(scenario)``: build plant and controller from a scenario and run them."""

from __future__ import annotations

from .scenario import Scenario
from .sim import Result, SolverOptions, simulate_system


def simulate(
    scenario: Scenario | None = None, *, progress: bool = False, engine: str = "reference"
) -> Result:
    """Run a scenario (the paper's by default) and return its :class:`~snakepath.sim.Result`.

    Parameters
    ----------
    scenario : Scenario, optional
        What to run; ``Scenario.paper()`` if omitted.
    progress : bool
        Show a progress bar over simulated time.
    engine : {"reference"}
        ``"reference"``: the readable NumPy model with SciPy's solver.
    """
    scenario = scenario or Scenario.paper()
    if engine != "reference":
        raise ValueError(f"engine must be 'reference' (got {engine!r})")
    plant = scenario.build_plant()
    controller = scenario.build_controller(plant)
    x0, xdot0 = scenario.initial_state()
    sim = scenario.simulation
    options = SolverOptions(method=sim.method, rtol=sim.rtol, atol=sim.atol, sample_dt=sim.sample_dt)
    return simulate_system(
        plant,
        controller,
        x0,
        xdot0,
        sim.t_final,
        options,
        progress=progress,
        metadata={"scenario": scenario.to_dict(), "engine": engine},
    )
