"""``simulate(scenario)``: build plant and controller from a scenario and run them."""

from __future__ import annotations

from .scenario import Scenario, ScenarioError
from .sim import Result, SolverOptions, simulate_system

ENGINES = ("auto", "fast", "reference")


def fast_engine_applies(plant, controller, options: SolverOptions) -> bool:
    """True when the compiled engine (``snakepath.fast``) can run this closed loop exactly.

    Parameters
    ----------
    plant : SnakeRobot
        The plant.
    controller : Controller
        The controller.
    options : SolverOptions
        Solver settings.

    Returns
    -------
    bool
    """
    from . import fast

    return options.method == "DOP853" and fast.supports(plant) and fast.supports_controller(controller)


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
        whenever it covers the plant, controller and method, else the reference.

    Returns
    -------
    Result
        The run; ``metadata`` holds the scenario and the engine used.
    """
    scenario = scenario or Scenario.paper()
    engine = engine or scenario.simulation.engine
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES} (got {engine!r})")
    plant = scenario.build_plant()
    controller = scenario.build_controller(plant)
    x0, xdot0 = scenario.initial_state()
    sim = scenario.simulation
    options = SolverOptions(method=sim.method, rtol=sim.rtol, atol=sim.atol, sample_dt=sim.sample_dt)
    applies = engine != "reference" and fast_engine_applies(plant, controller, options)
    if engine == "fast" and not applies:
        raise ScenarioError(
            "simulation.engine: 'fast' covers vhc/vhc-headswing with LOS or integral LOS on a straight line "
            "or closed circle, built-in friction, no speed loop and method DOP853 only "
            f"(controller {controller.name!r}, method {options.method!r}); "
            "use 'auto' or 'reference'"
        )
    use_fast = applies
    if use_fast:
        from . import fast

        run = fast.simulate_system
        used = "fast"
    else:
        run = simulate_system
        used = "reference"
    return run(
        plant, controller, x0, xdot0, sim.t_final, options, progress=progress,
        metadata={"scenario": scenario.to_dict(), "engine": used},
    )  # fmt: skip
