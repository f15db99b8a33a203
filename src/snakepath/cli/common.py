"""Pieces every subcommand shares: the one-line user error, the parser class, scenario and
output-folder handling."""

from __future__ import annotations

import argparse
from pathlib import Path as FilePath

from ..scenario import Scenario


class UserError(Exception):
    """Something the user can fix; printed as one line, exit code 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of usage + message
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def load_scenario(spec) -> Scenario:
    """The paper's scenario for None, else a TOML file path or a shipped name (``circle``)."""
    from ..scenarios import resolve

    return Scenario.paper() if spec is None else resolve(spec)


def progress_wanted(quiet: bool) -> bool:
    """A progress bar only when not ``--quiet`` and stderr is a terminal (a redirected log gets
    no carriage-return updates)."""
    import sys

    return not quiet and sys.stderr.isatty()


def load_result(path):
    """A saved ``result.npz``, or a one-line :class:`UserError`."""
    from ..sim import Result

    path = FilePath(path)
    if not path.is_file():
        raise UserError(f"no result file at {path}")
    try:
        return Result.load(path)
    except (OSError, ValueError, KeyError) as exc:
        raise UserError(f"{path}: not a snakepath result file ({exc})") from None


def out_dir(path) -> FilePath:
    out = FilePath(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot create output folder {out}: {exc.strerror}") from None
    return out


def with_t_final(scenario: Scenario, t_final):
    if t_final is None:
        return scenario
    if not t_final > 0:
        raise UserError(f"--t-final must be > 0 (got {t_final})")
    sim = scenario.simulation.model_copy(update={"t_final": float(t_final)})
    return Scenario.from_dict({**scenario.to_dict(), "simulation": sim.model_dump()})


def format_metrics(metrics: dict) -> str:
    width = max(len(k) for k in metrics)
    lines = []
    for key, value in metrics.items():
        shown = "—" if value is None else (f"{value:.6g}" if isinstance(value, float) else str(value))
        lines.append(f"{key:<{width}}  {shown}")
    return "\n".join(lines)
