"""Closed-loop simulation (the readable and the compiled engine) and its results."""

import lazy_loader as _lazy

__getattr__, __dir__, _ = _lazy.attach(
    __name__,
    submod_attrs={
        "budget": ["BudgetError", "RunBudget", "check_budget", "run_budget"],
        "engine": ["ENGINES", "choose_engine", "run_closed_loop"],
        "envelope": ["Envelope", "Violation", "divergence", "first_violation"],
        "result": ["Result", "Status"],
        "result_io": ["ResultFileError"],
        "simulate": ["Divergence", "SolverOptions", "closed_loop_rhs", "integrate", "simulate_system"],
    },
)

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
