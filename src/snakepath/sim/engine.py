"""Which engine runs a closed loop, and running it.

``"fast"``: the compiled engine (:mod:`snakepath.fast` through :mod:`.compiled`), for every
built-in controller, path and friction law with DOP853. ``"reference"``: the readable NumPy
model stepped by SciPy's solver classes (:mod:`.simulate`). ``"auto"`` takes the compiled
engine whenever :func:`snakepath.fast.why_not` finds no reason against it. Both engines run
the same control law (:func:`snakepath.control.kernels.control_law`); only the plant has two
formulations.
"""

from __future__ import annotations

from .. import fast
from .compiled import simulate_compiled
from .result import Result
from .simulate import SolverOptions, simulate_system

ENGINES = ("auto", "fast", "reference")


def choose_engine(plant, controller, options: SolverOptions, engine: str = "auto") -> tuple[str, str]:
    """``(engine used, why)`` for ``engine`` in :data:`ENGINES`.

    Raises ``ValueError`` for an unknown engine and ``TypeError`` when ``"fast"`` is asked for
    a loop it cannot run (the message says why).

    Parameters
    ----------
    plant : SnakeRobot
        The simulated robot.
    controller : Controller
        The controller of the loop.
    options : SolverOptions
        Integrator settings (the compiled engine runs DOP853 only).
    engine : {"auto", "fast", "reference"}
        The engine asked for.

    Returns
    -------
    engine : str
        ``"fast"`` or ``"reference"``.
    why : str
        One line: why that engine.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES} (got {engine!r})")
    if engine == "reference":
        return "reference", "asked for (engine = 'reference')"
    reason = fast.why_not(plant, controller, options)
    if reason is None:
        return "fast", "compiled: every part of this loop is built in"
    if engine == "fast":
        raise TypeError(f"engine 'fast' cannot run this loop: {reason}")
    return "reference", reason


def run_closed_loop(
    plant, controller, x0, xdot0, t_final, options: SolverOptions | None = None, *, engine: str = "auto",
    progress: bool = False, metadata: dict | None = None, terrain=(),
) -> Result:  # fmt: skip
    """Simulate ``plant`` driven by ``controller`` on the engine :func:`choose_engine` picks; the
    result's metadata records ``engine`` and ``engine_reason``.

    Parameters
    ----------
    plant : SnakeRobot
        The simulated robot; its friction law is the ground's.
    controller : Controller
        Gives the joint torques.
    x0 : array_like, shape (N+2,)
        Initial state ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot0 : array_like, shape (N+2,)
        Initial velocity, rad/s and m/s.
    t_final : float
        Simulated time, s (finite, > 0).
    options : SolverOptions, optional
        Integrator settings; ``SolverOptions()`` by default.
    engine : {"auto", "fast", "reference"}
        See :func:`choose_engine`.
    progress : bool
        Show a tqdm progress bar over simulated seconds.
    metadata : dict, optional
        Copied into ``Result.metadata``, beside ``engine`` and ``engine_reason``.
    terrain : sequence of (float, SnakeRobot)
        Changes of ground (``[terrain] friction_steps``): the plant from time ``t`` on; compiled
        engine only.

    Returns
    -------
    Result
        As :func:`~snakepath.sim.simulate_system` returns it, from either engine.
    """
    options = options or SolverOptions()
    used, why = choose_engine(plant, controller, options, engine)
    meta = {**(metadata or {}), "engine": used, "engine_reason": why}
    if terrain:  # a change of ground mid-run: the compiled engine restarts its integrator there
        if used != "fast":
            raise TypeError("a change of ground ([terrain] friction_steps) runs on the compiled engine only")
        return simulate_compiled(plant, controller, x0, xdot0, t_final, options, progress=progress,
                                 metadata=meta, terrain=terrain)  # fmt: skip
    run = simulate_compiled if used == "fast" else simulate_system
    return run(plant, controller, x0, xdot0, t_final, options, progress=progress, metadata=meta)
