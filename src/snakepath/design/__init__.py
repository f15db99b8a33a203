"""Controllers that design themselves from the robot: the rules (:mod:`.rules`), the step
that fills a scenario's unwritten fields (:func:`design`), the checks before a run
(:func:`feasibility`) and the progress test after it (:func:`stall_reason`); docs/design.md."""

from .apply import Derived, Design, design, path_min_radius, written_fields
from .checks import Finding, feasibility, refuse_infeasible
from .progress import stall_reason

__all__ = [
    "Derived", "Design", "Finding", "design", "feasibility", "path_min_radius", "refuse_infeasible",
    "stall_reason", "written_fields",
]  # fmt: skip
