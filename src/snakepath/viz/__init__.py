"""Figures and animations; ``snakepath.viz.plot(result, kind)`` draws a run's figures."""

from .figures import plot

__all__ = ["plot"]
