"""Figures and animations; ``snakepath.viz.plot(result, kind)`` draws a run's figures."""

import lazy_loader as _lazy

__getattr__, __dir__, _ = _lazy.attach(
    __name__,
    submod_attrs={
        "figures": ["plot"],
    },
)

__all__ = ["plot"]
