"""The compiled engine behind :func:`snakepath.sim.simulate_system`: the same arguments and the
same :class:`~snakepath.sim.Result` as the readable engine, the closed loop of
:mod:`snakepath.fast` integrated in chunks (Ctrl-C stops a run within a chunk, keeping its
samples)."""

from __future__ import annotations

import math
import warnings

import numpy as np

from .. import fast
from .result import Result, Status

#: accepted steps per compiled chunk (a few milliseconds of wall time at N = 4)
CHUNK_STEPS = 4000


def simulate_compiled(plant, controller, x0, xdot0, t_final, options, *, progress=False, metadata=None):
    """Run ``plant`` + ``controller`` on the compiled engine; see :func:`snakepath.sim.simulate_system`.

    Raises ``TypeError`` when :func:`snakepath.fast.why_not` names a reason.
    """
    from .simulate import SolverOptions, progress_bar

    options = options or SolverOptions()
    reason = fast.why_not(plant, controller, options)
    if reason is not None:
        raise TypeError(f"the compiled engine cannot run this: {reason}")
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
            stacklevel=3,
        )
    loop = fast.CompiledLoop(plant, controller, options.max_state)
    s0 = np.concatenate([x0, xdot0, controller.initial_state(x0, xdot0)])
    t_eval = fast.sample_grid(t_final, options.sample_dt)
    bar = progress_bar(t_final) if progress else None

    def after_chunk(t_reached, k, samples):
        if bar is not None:
            bar.update(min(t_reached, t_final) - bar.n)
        return None

    try:
        t, S, status, message, info = loop.integrate(
            s0, t_final, t_eval, options.rtol, options.atol, options.max_step, max_steps=CHUNK_STEPS,
            after_chunk=after_chunk,
        )  # fmt: skip
    finally:
        if bar is not None:
            bar.close()
    tau, y, ydot, e, los, path_s, v_ref = loop.outputs(t, S)
    nq = plant.n_links + 2
    path = controller.guidance.path
    length = getattr(path, "length", math.inf)
    if getattr(path, "closed", False) and math.isfinite(length) and np.isfinite(path_s).all():
        path_s = np.unwrap(path_s, period=length)  # as Result.from_samples (a no-op with a tracked s)
    return Result(
        t=np.asarray(t), x=S[:, :nq], xdot=S[:, nq : 2 * nq], z=S[:, 2 * nq :], tau=tau, y=y, ydot=ydot,
        cross_track=e, los_angle=los, path_s=path_s, status=Status(status).value, message=message,
        state_names=tuple(controller.state_names), controller=controller.name,
        metadata=dict(metadata or {}), v_ref=v_ref if controller.speed_loop else None,
        path_length=float(length) if math.isfinite(length) else None,
    )  # fmt: skip
