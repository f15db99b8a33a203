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
    progress: bool = False, metadata: dict | None = None,
) -> Result:  # fmt: skip
    """Simulate ``plant`` driven by ``controller`` on the engine :func:`choose_engine` picks; the
    result's metadata records ``engine`` and ``engine_reason``."""
    options = options or SolverOptions()
    used, why = choose_engine(plant, controller, options, engine)
    meta = {**(metadata or {}), "engine": used, "engine_reason": why}
    run = simulate_compiled if used == "fast" else simulate_system
    return run(plant, controller, x0, xdot0, t_final, options, progress=progress, metadata=meta)
