"""Which engine runs a closed loop, and running it.

``"fast"``: the compiled engine (:mod:`snakepath.fast` through :mod:`.compiled`), for every
built-in controller, path and friction law with DOP853. ``"reference"``: the readable NumPy
model stepped by SciPy's solver classes (:mod:`.simulate`). ``"auto"`` takes the compiled
engine whenever :func:`snakepath.fast.why_not` finds no reason against it. Both engines run
the same control law (:func:`snakepath.control.kernels.control_law`); only the plant has two
formulations.
"""

from __future__ import annotations

from typing import NamedTuple

from .. import fast
from ..fast import sampled as fast_sampled
from .compiled import simulate_compiled
from .result import Result
from .simulate import SolverOptions, simulate_system

ENGINES = ("auto", "fast", "reference")

#: the reason of a run on the reference engine because the caller asked for it
ASKED_FOR_REFERENCE = "asked for (engine = 'reference')"


class EngineChoice(NamedTuple):
    """The engine of one run, decided once (:func:`choose_engine`) and handed down to the loop.

    Unpacks as ``used, why = choice``.

    Parameters
    ----------
    engine : str
        ``"fast"`` or ``"reference"``.
    reason : str
        One line: why that engine (the reason against the compiled one, when it is not used).
    """

    engine: str
    reason: str


def choose_engine(
    plant, controller, options: SolverOptions | None, engine: str = "auto", *, sampled: bool = False
) -> EngineChoice:
    """The engine that runs a loop, for ``engine`` in :data:`ENGINES`.

    Raises ``ValueError`` for an unknown engine and ``TypeError`` when ``"fast"`` is asked for
    a loop it cannot run (the message says why). The answer is meant to be computed once per
    run and passed on (:func:`run_closed_loop` and :func:`~snakepath.sim.sampled.run_sampled`
    take it as their ``engine``), so the reason is looked for once.

    Parameters
    ----------
    plant : SnakeRobot or Plant
        The simulated robot (for the sampled loop, also any :class:`~snakepath.sim.plant.Plant`).
    controller : Controller
        The controller of the loop.
    options : SolverOptions or None
        Integrator settings of the closed loop (the compiled engine runs DOP853 only); not
        used by the sampled loop.
    engine : {"auto", "fast", "reference"}
        The engine asked for.
    sampled : bool
        The sampled-data loop (:func:`snakepath.fast.sampled.why_not`) instead of the
        continuous one (:func:`snakepath.fast.why_not`).

    Returns
    -------
    EngineChoice
        ``engine`` (``"fast"`` or ``"reference"``) and ``reason``.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES} (got {engine!r})")
    if engine == "reference":
        return EngineChoice("reference", ASKED_FOR_REFERENCE)
    if sampled:
        reason = fast_sampled.why_not(plant, controller)
    else:
        reason = fast.why_not(plant, controller, options)
    if reason is None:
        return EngineChoice("fast", "compiled: every part of this loop is built in")
    if engine == "fast":
        raise TypeError(f"engine 'fast' cannot run this {'sampled ' if sampled else ''}loop: {reason}")
    return EngineChoice("reference", reason)


def run_closed_loop(
    plant, controller, x0, xdot0, t_final, options: SolverOptions | None = None, *,
    engine: str | EngineChoice = "auto",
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
    engine : {"auto", "fast", "reference"} or EngineChoice
        See :func:`choose_engine`; an :class:`EngineChoice` already made for this run is used
        as it is.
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
    if not isinstance(engine, EngineChoice):
        engine = choose_engine(plant, controller, options, engine)
    used, why = engine
    meta = {**(metadata or {}), "engine": used, "engine_reason": why}
    if terrain:  # a change of ground mid-run: the compiled engine restarts its integrator there
        if used != "fast":
            raise TypeError("a change of ground ([terrain] friction_steps) runs on the compiled engine only")
    if used == "fast":
        return simulate_compiled(plant, controller, x0, xdot0, t_final, options, progress=progress,
                                 metadata=meta, terrain=terrain, checked=True)  # fmt: skip
    return simulate_system(plant, controller, x0, xdot0, t_final, options, progress=progress, metadata=meta)
