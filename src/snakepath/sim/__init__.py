"""Closed-loop simulation and its results."""

from .result import Result, ResultFileError, Status
from .simulate import Divergence, SolverOptions, closed_loop_rhs, integrate, simulate_system

__all__ = [
    "Divergence",
    "Result",
    "ResultFileError",
    "SolverOptions",
    "Status",
    "closed_loop_rhs",
    "integrate",
    "simulate_system",
]
