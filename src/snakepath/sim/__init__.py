"""Closed-loop simulation (the readable and the compiled engine) and its results."""

from .budget import BudgetError, RunBudget, check_budget, run_budget
from .engine import ENGINES, choose_engine, run_closed_loop
from .envelope import Envelope, Violation, divergence, first_violation
from .result import Result, ResultFileError, Status
from .simulate import Divergence, SolverOptions, closed_loop_rhs, integrate, simulate_system

__all__ = [
    "BudgetError",
    "ENGINES",
    "Divergence",
    "Envelope",
    "Result",
    "ResultFileError",
    "RunBudget",
    "SolverOptions",
    "Status",
    "Violation",
    "check_budget",
    "choose_engine",
    "closed_loop_rhs",
    "divergence",
    "first_violation",
    "integrate",
    "run_budget",
    "run_closed_loop",
    "simulate_system",
]
