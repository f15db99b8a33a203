"""The ``snakepath`` command (also ``python -m snakepath``).

Every subcommand lives in a module of this package and is listed in :data:`SUBCOMMANDS`
(an explicit registry: a module that fails to import is an error, never a silently missing
subcommand). User errors (a bad scenario file, a missing path, a bad option) print one line
and exit with code 2; no traceback.
"""

from __future__ import annotations

import importlib
import sys

from .. import __version__
from ..scenario import ScenarioError
from .common import Parser, UserError

#: modules of this package that register subcommands, in the order ``--help`` lists them
SUBCOMMANDS = ("run", "compare", "sweep", "animate", "scenarios", "mujoco")

__all__ = ["SUBCOMMANDS", "UserError", "build_parser", "main"]


def build_parser() -> Parser:
    parser = Parser(
        prog="snakepath", description="Planar snake robots: exact dynamics and VHC path following."
    )
    parser.add_argument("--version", action="version", version=f"snakepath {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for name in SUBCOMMANDS:
        importlib.import_module(f"{__name__}.{name}").add_subcommands(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, UserError) as exc:
        print(f"snakepath {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("snakepath: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
