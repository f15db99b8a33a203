"""Compiled fast path: Numba kernels of the model (O(N) per call), the fused closed-loop
right-hand side of the paper's VHC controller, and a compiled DOP853 integrator.

Check :func:`supports` (robot) and :func:`supports_controller` first; otherwise fall back to
the readable reference model in :mod:`snakepath.model` and :mod:`snakepath.sim`. Compiled
code is cached on disk (``cache=True``), so only the first process pays for compilation.
"""

from .closed_loop import FastClosedLoop, pack_controller, pack_gains, supports_controller
from .integrator import integrate_closed_loop, run_closed_loop, sample_grid, simulate_system
from .plant import FastModel, pack_robot, supports

__all__ = [
    "FastClosedLoop",
    "FastModel",
    "integrate_closed_loop",
    "pack_controller",
    "pack_gains",
    "pack_robot",
    "run_closed_loop",
    "sample_grid",
    "simulate_system",
    "supports",
    "supports_controller",
]
