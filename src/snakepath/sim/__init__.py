"""Closed-loop simulation (the readable and the compiled engine) and its results."""

from .engine import ENGINES, choose_engine, run_closed_loop
from .result import Result, ResultFileError, Status
from .simulate import Divergence, SolverOptions, closed_loop_rhs, integrate, simulate_system

__all__ = [
    "ENGINES",
    "Divergence",
    "Result",
    "ResultFileError",
    "SolverOptions",
    "Status",
    "choose_engine",
    "closed_loop_rhs",
    "integrate",
    "run_closed_loop",
    "simulate_system",
]
