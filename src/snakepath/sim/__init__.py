"""Closed-loop simulation and its results."""

from .budget import BudgetError, RunBudget, check_budget, run_budget
from .envelope import Envelope, Violation, divergence, first_violation
from .result import Result, Status
from .simulate import Divergence, SolverOptions, closed_loop_rhs, integrate, simulate_system

__all__ = [
    "BudgetError",
    "Divergence",
    "Envelope",
    "Result",
    "RunBudget",
    "SolverOptions",
    "Status",
    "Violation",
    "check_budget",
    "closed_loop_rhs",
    "divergence",
    "first_violation",
    "integrate",
    "run_budget",
    "simulate_system",
]
