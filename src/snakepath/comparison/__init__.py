"""Controllers side by side: ``snakepath compare`` (the paper's VHC, the head-swing VHC, the
classic LOS baseline and the open-loop gait on the same robot, path and initial state)."""

import lazy_loader as _lazy

__getattr__, __dir__, _ = _lazy.attach(
    __name__,
    submod_attrs={
        "compare": [
            "CONTROLLERS",
            "Case",
            "EXTRA_KEYS",
            "case_row",
            "case_scenario",
            "failed_row",
            "figure",
            "markdown_table",
            "run_case",
            "run_comparison",
        ],
    },
)

__all__ = [
    "CONTROLLERS",
    "EXTRA_KEYS",
    "Case",
    "case_row",
    "case_scenario",
    "failed_row",
    "figure",
    "markdown_table",
    "run_case",
    "run_comparison",
]
