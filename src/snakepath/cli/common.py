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


def load_scenario(path) -> Scenario:
    return Scenario.paper() if path is None else Scenario.from_toml(path)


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


def format_value(value) -> str:
    """A metric for people: 6 significant digits, an em dash for None, lists as ``[a, b]``."""
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    return str(value)


def format_metrics(metrics: dict) -> str:
    width = max(len(k) for k in metrics)
    return "\n".join(f"{key:<{width}}  {format_value(value)}" for key, value in metrics.items())
