"""The ``snakepath`` command (also ``python -m snakepath``).

User errors (a bad scenario file, a missing path, a bad option) print one line and exit with
code 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path as FilePath

from . import __version__
from .scenario import Scenario, ScenarioError


class UserError(Exception):
    """Something the user can fix; printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of usage + message
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _load_scenario(path) -> Scenario:
    return Scenario.paper() if path is None else Scenario.from_toml(path)


def _out_dir(path) -> FilePath:
    out = FilePath(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot create output folder {out}: {exc.strerror}") from None
    return out


def _with_t_final(scenario: Scenario, t_final):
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


def _simulate(scenario, quiet):
    from .runner import simulate

    return simulate(scenario, progress=not quiet)


def _write_run_files(result, scenario, out: FilePath, *, summary=True):
    import matplotlib.pyplot as plt

    from .viz import figures

    result.save(out / "result.npz")
    result.to_csv(out / "trajectory.csv")
    (out / "scenario.toml").write_text(scenario.to_toml())
    (out / "metrics.json").write_text(json.dumps(result.metrics(), indent=2) + "\n")
    if summary:
        fig = figures.summary(result, path=scenario.path.build(), robot=scenario.build_plant())
        fig.savefig(out / "summary.png", dpi=120)
        plt.close(fig)
        if scenario.path.type != "line" or scenario.speed is not None:  # issue 4 figures
            from .viz import path_figures

            path_figures.save_path_figures(result, out, scenario.path.build(), scenario.build_plant())


def cmd_run(args) -> int:
    scenario = _with_t_final(_load_scenario(args.scenario), args.t_final)
    out = _out_dir(args.out)
    result = _simulate(scenario, args.quiet or args.json)
    _write_run_files(result, scenario, out)
    metrics = result.metrics()
    if args.json:
        print(json.dumps(metrics))
    else:
        print(format_metrics(metrics))
        print(f"wrote {out / 'result.npz'}, {out / 'trajectory.csv'}, {out / 'summary.png'}")
        if not result.ok:
            print(f"run stopped early: {result.message}", file=sys.stderr)
    return 0 if result.ok else 1


def cmd_reproduce(args) -> int:
    from .viz import figures

    scenario = _with_t_final(_load_scenario(args.scenario), args.t_final)
    out = _out_dir(args.out)
    start = time.perf_counter()
    result = _simulate(scenario, args.quiet)
    sim_seconds = time.perf_counter() - start
    _write_run_files(result, scenario, out, summary=False)
    written = figures.save_paper_figures(
        result, out, path=scenario.path.build(), robot=scenario.build_plant()
    )
    report = _report(scenario, result, sim_seconds)
    (out / "report.md").write_text(report)
    total = time.perf_counter() - start
    if not args.quiet:
        print(format_metrics(result.metrics()))
    print(f"wrote {', '.join(p.name for p in written)}, trajectory.csv, report.md to {out} in {total:.1f} s")
    return 0 if result.ok else 1


def _report(scenario: Scenario, result, sim_seconds: float) -> str:
    x0, xdot0 = scenario.initial_state()
    z0 = result.z[0]
    m = result.metrics()
    rows = "\n".join(
        f"| `{k}` | {'—' if v is None else (f'{v:.6g}' if isinstance(v, float) else v)} |"
        for k, v in m.items()
    )
    names = ", ".join(result.state_names)
    r, g, c = scenario.robot, scenario.gait, scenario.controller
    return f"""# Reproduction of Rezapour et al., Section V

Scenario `{scenario.name}`: {scenario.description or "(no description)"}

Robot: N = {r.n_links}, m = {r.mass} kg, l = {r.half_length} m,
J = {r.inertia} kg m². Gait: α = {g.amplitude:.6g} rad,
ω = {g.frequency:.6g} rad/s, δ = {g.phase_shift:.6g} rad.
Gains: k_p = {c.kp}, k_d = {c.kd}, k_pθN = {c.kp_head}, k_dθN = {c.kd_head},
Δ = {c.look_ahead} m, ω_n = {c.filter_natural_frequency},
ψ_f = {c.filter_damping}; head reference: {c.head_reference}.

## Initial state (not given in the paper; the canonical choice)

- x(0) = {list(map(float, x0))}  (q_1…q_{{N-1}}, θ_N, p_x, p_y)
- ẋ(0) = {list(map(float, xdot0))}
- controller states ({names}) = {list(map(float, z0))} — the filter at rest at the initial LOS angle.
- simulated for {scenario.simulation.t_final:g} s with {scenario.simulation.method},
  rtol = {scenario.simulation.rtol:g}, atol = {scenario.simulation.atol:g}, engine
  {result.metadata.get("engine", "?")}; wall time {sim_seconds:.1f} s.
- status: {result.status} ({result.message})

## Metrics

| metric | value |
|---|---|
{rows}

## Figures

- `fig2_compensator.png`: φ0 and φ̇0 (paper Fig. 2: "the states of the dynamic compensator remain bounded").
- `fig3_joints.png`: joints against the serpenoid references, and the joint errors (Fig. 3).
- `fig4_head_angle.png`: the head-angle error y_N (Fig. 4).
- `fig5_path.png`: the CM path against the desired path, the x-axis (Fig. 5).
"""


def cmd_plot(args) -> int:
    import matplotlib.pyplot as plt

    from .sim import Result
    from .viz import figures

    path = FilePath(args.result)
    if not path.is_file():
        raise UserError(f"no result file at {path}")
    result = Result.load(path)
    scenario = (
        Scenario.from_dict(result.metadata["scenario"]) if "scenario" in result.metadata else Scenario.paper()
    )
    out = _out_dir(args.out)
    written = figures.save_paper_figures(
        result, out, path=scenario.path.build(), robot=scenario.build_plant()
    )
    fig = figures.summary(result, path=scenario.path.build(), robot=scenario.build_plant())
    fig.savefig(out / "summary.png", dpi=120)
    plt.close(fig)
    print(f"wrote {', '.join(p.name for p in written)}, summary.png to {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="snakepath", description="Planar snake robots: exact dynamics and VHC path following."
    )
    parser.add_argument("--version", action="version", version=f"snakepath {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    def scenario_arg(p):
        p.add_argument(
            "scenario", nargs="?", metavar="SCENARIO.toml", help="scenario file (default: the paper's)"
        )
        p.add_argument("--t-final", type=float, default=None, help="override simulation.t_final, s")
        p.add_argument("--quiet", action="store_true", help="no progress bar")

    p = sub.add_parser("run", help="simulate a scenario; write result, CSV and a summary figure")
    scenario_arg(p)
    p.add_argument("--out", default="out", help="output folder (default: out)")
    p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("reproduce", help="the paper's Figures 2-5, trajectory.csv and report.md")
    scenario_arg(p)
    p.add_argument("--out", default="out", help="output folder (default: out)")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("plot", help="redraw the figures of a saved result.npz without simulating")
    p.add_argument("result", metavar="RESULT.npz")
    p.add_argument("--out", default="out", help="output folder (default: out)")
    p.set_defaults(func=cmd_plot)

    for register in _plugins():
        register(sub)
    return parser


def _plugins():
    """Subcommands that live beside their subsystems."""
    found = []
    for module in ("snakepath.mujoco.cli", "snakepath.comparison.cli", "snakepath.sweep_cli"):
        try:
            mod = __import__(module, fromlist=["add_subcommands"])
        except ImportError:
            continue
        found.append(mod.add_subcommands)
    return found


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
