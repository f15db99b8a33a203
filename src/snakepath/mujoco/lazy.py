"""Lazy top-level attributes for ``snakepath`` (so ``snakepath.export_mjcf`` costs nothing
until used). ``snakepath/__init__.py`` forwards its module ``__getattr__`` here.
"""

from __future__ import annotations

_TOP_LEVEL = {"export_mjcf": "snakepath.mujoco.export"}


def package_getattr(name: str):
    """Resolve a lazily exported ``snakepath.<name>``; AttributeError for anything else."""
    if name in _TOP_LEVEL:
        from importlib import import_module

        return getattr(import_module(_TOP_LEVEL[name]), name)
    raise AttributeError(f"module 'snakepath' has no attribute {name!r}")
