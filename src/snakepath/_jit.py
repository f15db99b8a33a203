"""The one decorator for compiled kernels, wherever they live (model, paths, control, fast).

Numba checks a cached kernel against its *own* source file only, so a kernel that inlines
code from another file (the fused closed loop compiles the path, control and plant kernels
into itself) could load a stale cache after that other file changed. Every kernel of this
package is therefore cached in one folder named after a digest of every source file of the
package, ``<user cache>/snakepath/numba-<digest>`` (``$XDG_CACHE_HOME`` or ``~/.cache``): any
change to any source starts a fresh cache. ``NUMBA_CACHE_DIR``, if set, wins.

This module imports nothing else of the package, so every layer may use it.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_PACKAGE = Path(__file__).resolve().parent


def _source_digest() -> str:
    h = hashlib.sha256(numba.__version__.encode())
    for path in sorted(_PACKAGE.rglob("*.py")):
        h.update(str(path.relative_to(_PACKAGE)).encode() + b"\0" + path.read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> str | None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return str(base / "snakepath" / f"numba-{_source_digest()}")


#: where the compiled kernels are cached (None: numba's own ``NUMBA_CACHE_DIR``)
CACHE_DIR = _cache_dir()


def kernel(func=None, **options):
    """``numba.njit(cache=True, **options)`` with the package's digest-keyed cache folder.

    The cache folder is read by numba when a function is decorated, so it is set around the
    decoration only (no side effect on other packages' caches). The plain Python function
    stays available as ``kernel.py_func``.
    """

    def wrap(f):
        previous = numba.config.CACHE_DIR
        if CACHE_DIR is not None:
            numba.config.CACHE_DIR = CACHE_DIR
        try:
            compiled = numba.njit(cache=True, **options)(f)
            if compiled is f:  # NUMBA_DISABLE_JIT=1: njit hands back the function itself
                f.py_func = f
            return compiled
        finally:
            numba.config.CACHE_DIR = previous

    return wrap if func is None else wrap(func)
