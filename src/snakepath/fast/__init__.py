"""Compiled fast path: Numba kernels of the model (O(N) per call), the fused closed-loop
right-hand side of the paper's VHC controller, and a compiled DOP853 integrator.

Check :func:`supports` (robot) and :func:`supports_controller` first; otherwise fall back to
the readable reference model in :mod:`snakepath.model` and :mod:`snakepath.sim`. Compiled
code is cached on disk (``cache=True``), so only the first process pays for compilation.

Numba checks a cached kernel against its *own* source file only, so a kernel that inlines
code from another file of this package (the integrator compiles the closed-loop RHS into
itself) could load a stale cache after that other file changed. The cache therefore lives in
a folder named after a digest of every source file of this package,
``<user cache>/snakepath/numba-<digest>`` (``$XDG_CACHE_HOME`` or ``~/.cache``): any change to
the compiled code starts a fresh cache. ``NUMBA_CACHE_DIR``, if set, wins.
"""

import hashlib as _hashlib
import os as _os
from pathlib import Path as _Path

import numba as _numba


def _source_digest() -> str:
    here = _Path(__file__).resolve().parent
    h = _hashlib.sha256(_numba.__version__.encode())
    for path in sorted(here.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> str | None:
    if _os.environ.get("NUMBA_CACHE_DIR"):
        return None
    base = _Path(_os.environ.get("XDG_CACHE_HOME") or _Path.home() / ".cache")
    return str(base / "snakepath" / f"numba-{_source_digest()}")


CACHE_DIR = _cache_dir()
_previous = _numba.config.CACHE_DIR
if CACHE_DIR is not None:  # read by numba when each @njit(cache=True) is decorated, i.e. on import
    _numba.config.CACHE_DIR = CACHE_DIR
try:
    from .closed_loop import FastClosedLoop, pack_controller, pack_gains, supports_controller
    from .integrator import integrate_closed_loop, run_closed_loop, sample_grid, simulate_system
    from .plant import FastModel, pack_robot, supports
finally:
    _numba.config.CACHE_DIR = _previous  # no side effect on other packages' caches

__all__ = [
    "CACHE_DIR",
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
