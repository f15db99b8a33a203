"""Compiled fast path: Numba kernels of the model, the fused closed-loop right-hand side of
the paper's VHC controller, and a compiled DOP853 integrator.

Use :func:`supports` to check that a robot (its friction law) can be compiled; otherwise
fall back to the readable reference model in :mod:`snakepath.model`.
"""

from .plant import FastModel, pack_robot, supports

__all__ = ["FastModel", "pack_robot", "supports"]
