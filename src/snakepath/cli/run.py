"""``snakepath run``, ``reproduce`` and ``plot``."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path as FilePath

from ..scenario import Scenario
from .common import UserError, format_metrics, format_value, load_scenario, out_dir, with_t_final


def _simulate(scenario, quiet):
    from ..runner import simulate

    return simulate(scenario, progress=not quiet)


def _no_samples(result, command: str) -> bool:
    """A run without a single sample writes no files: say so on stderr (exit code 1)."""
    if len(result.t):
        return False
    print(
        f"snakepath {command}: the run produced no samples "
        f"({result.status}: {result.message}); nothing written",
        file=sys.stderr,
    )
    return True


def _write_run_files(result, scenario, out: FilePath, *, summary=True):
    import matplotlib.pyplot as plt

    from ..viz import figures

    result.save(out / "result.npz")
    result.to_csv(out / "trajectory.csv")
    (out / "scenario.toml").write_text(scenario.to_toml())
    (out / "metrics.json").write_text(json.dumps(result.metrics(), indent=2) + "\n")
    if summary:
        fig = figures.summary(result, path=scenario.path.build(), robot=scenario.build_plant())
        fig.savefig(out / "summary.png", dpi=120)
        plt.close(fig)
        if scenario.path.type != "line" or scenario.speed is not None:  # issue 4 figures
            from ..viz import path_figures

            path_figures.save_path_figures(result, out, scenario.path.build(), scenario.build_plant())


def cmd_run(args) -> int:
    scenario = with_t_final(load_scenario(args.scenario), args.t_final)
    out = out_dir(args.out)
    result = _simulate(scenario, args.quiet or args.json)
    if _no_samples(result, "run"):
        return 1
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
    from ..viz import figures

    scenario = with_t_final(load_scenario(args.scenario), args.t_final)
    out = out_dir(args.out)
    start = time.perf_counter()
    result = _simulate(scenario, args.quiet)
    sim_seconds = time.perf_counter() - start
    if _no_samples(result, "reproduce"):
        return 1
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
    rows = "\n".join(f"| `{k}` | {format_value(v)} |" for k, v in m.items())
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

    from ..sim import Result
    from ..viz import figures

    path = FilePath(args.result)
    if not path.is_file():
        raise UserError(f"no result file at {path}")
    result = Result.load(path)
    scenario = (
        Scenario.from_dict(result.metadata["scenario"]) if "scenario" in result.metadata else Scenario.paper()
    )
    out = out_dir(args.out)
    written = figures.save_paper_figures(
        result, out, path=scenario.path.build(), robot=scenario.build_plant()
    )
    fig = figures.summary(result, path=scenario.path.build(), robot=scenario.build_plant())
    fig.savefig(out / "summary.png", dpi=120)
    plt.close(fig)
    print(f"wrote {', '.join(p.name for p in written)}, summary.png to {out}")
    return 0


def add_subcommands(sub) -> None:
    """Register ``run``, ``reproduce`` and ``plot``."""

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
