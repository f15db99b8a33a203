"""The ``snakepath`` command (also ``python -m snakepath``).

Every subcommand lives in a module of this package and is listed in :data:`SUBCOMMANDS`
(an explicit registry: a module that fails to import is an error, never a silently missing
subcommand). User errors (a bad scenario file, a damaged result file, a missing path, a bad
option, an output folder that cannot be written) print one line and exit with code 2; no
traceback (docs/reliability.md).

Lazy imports, the one pattern of this package: parsing the arguments loads no Numba, SciPy,
Matplotlib or optional extra (``snakepath --help`` answers at once; tests/test_startup.py).
A subcommand module imports at its top only what its parser needs (light modules such as
:mod:`snakepath.viz.formats`, :mod:`snakepath.comparison.names`,
:mod:`snakepath.tuning.defaults`) and packages, whose attributes load on first access
(every package ``__init__`` uses ``lazy_loader.attach``); a plain module it needs only to run
is a ``lazy_loader.load`` module attribute (``_store``) or is imported by the handler. To add
a subcommand: a module here with ``add_subcommands(sub)`` following that rule, and its name
in :data:`SUBCOMMANDS`.
"""

from __future__ import annotations

import importlib
import os
import signal
import sys
import threading

from .. import scenario as _scenario
from .. import sim as _sim
from .._version import __version__
from .common import Parser, UserError

#: modules of this package that register subcommands, in the order ``--help`` lists them
SUBCOMMANDS = (
    "run", "design", "compare", "sweep", "robustness", "tune", "animate", "scenarios", "mujoco", "warmup",
)  # fmt: skip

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


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that every ``finally`` runs (workers stopped, partial
    output folders removed) before the command exits with 128 + 15."""


def _raise_terminated(signum, frame):
    raise Terminated


def main(argv=None) -> int:
    """Run ``snakepath ARGV`` (default: ``sys.argv[1:]``; paths may be ``os.PathLike``)."""
    if argv is not None:
        argv = [os.fspath(a) if isinstance(a, os.PathLike) else a for a in argv]
    previous = None
    if threading.current_thread() is threading.main_thread():  # before the subcommands are imported
        previous = signal.signal(signal.SIGTERM, _raise_terminated)
    args = None
    try:
        args = build_parser().parse_args(argv)  # an interrupt while importing: the same contract
        return args.func(args)
    except Exception as exc:
        if not isinstance(exc, _user_errors()):
            raise
        print(f"snakepath {getattr(args, 'command', '')}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except Terminated:
        print("snakepath: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM
    except KeyboardInterrupt:
        print("snakepath: interrupted", file=sys.stderr)
        return 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _user_errors() -> tuple[type[Exception], ...]:
    """The errors printed as one line (their modules are loaded once one of them is raised)."""
    return (_scenario.ScenarioError, UserError, _sim.ResultFileError)


def _one_line(exc: Exception) -> str:
    return " ".join(str(exc).split())


if __name__ == "__main__":
    sys.exit(main())
