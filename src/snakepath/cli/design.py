"""``snakepath design``: the values the design rules derive for a scenario (docs/design.md)."""

from __future__ import annotations

import sys
from pathlib import Path as FilePath

from .common import UserError, load_scenario


def designed(scenario, *, torque: bool = True):
    """The designed scenario, its derived values and the feasibility warnings; a one-line
    error (exit 2) when a check says the run cannot work."""
    from ..design import design, feasibility, refuse_infeasible

    result = design(scenario)
    warnings = refuse_infeasible(feasibility(result.scenario, torque=torque))
    return result, warnings


def cmd_design(args) -> int:
    scenario = load_scenario(args.scenario)
    result, warnings = designed(scenario)
    if not result.derived:
        print("every field of [gait], [controller] and [guidance] is written; nothing derived")
    for d in result.derived:
        print(d.line())
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.out:
        out = FilePath(args.out)
        try:
            out.write_text(result.scenario.to_toml())
        except OSError as exc:
            raise UserError(f"--out: cannot write {out} ({exc.strerror})") from None
        print(f"wrote {out}")
    return 0


def add_subcommands(sub) -> None:
    """Register ``design``."""
    p = sub.add_parser(
        "design", help="derive the unwritten gait, controller and guidance fields from the robot"
    )
    p.add_argument("scenario", nargs="?", metavar="SCENARIO",
                   help="a TOML file or a shipped scenario's name (default: the paper's)")  # fmt: skip
    p.add_argument("--out", default=None, metavar="FILE", help="write the completed scenario as TOML")
    p.set_defaults(func=cmd_design)
