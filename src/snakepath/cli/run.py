"""``snakepath run``, ``reproduce`` and ``plot``."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path as FilePath

from .. import scenario as _scenario
from .common import (
    OutputFolder,
    UserError,
    format_metrics,
    format_value,
    load_scenario,
    progress_wanted,
    with_t_final,
)

#: the output folder of ``run``, ``reproduce`` and ``plot`` without ``--out``
DEFAULT_OUT = "out"


def _simulate(scenario, quiet):
    from ..runner import simulate

    return simulate(scenario, progress=progress_wanted(quiet))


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


def _check_extras(args, out):
    """Check ``--animate``/``--view`` file names before simulating."""
    from .animate import check_animation_target

    if getattr(args, "animate", None):
        check_animation_target(out / args.animate, args.speedup, args.fps, folder_made_later=True)
    if getattr(args, "view", None) and FilePath(args.view).suffix.lower() not in (".html", ".htm"):
        raise UserError(f"--view must name an .html file (got {args.view!r})")


def _write_extras(args, result, out) -> list[FilePath]:
    """The ``--animate`` video and the ``--view`` page of a finished run."""
    written = []
    if getattr(args, "animate", None):
        from .animate import write_animation

        written.append(write_animation([result], out / args.animate, [result.controller],
                                       speedup=args.speedup, fps=args.fps, quiet=args.quiet))  # fmt: skip
    if getattr(args, "view", None):
        from ..viz import viewer

        written.append(viewer.write_html(result, out / args.view))
    return written


def _has_path_figures(scenario) -> bool:
    """Curved paths and speed loops get ``path_trajectory`` and ``cross_track_speed`` too."""
    return scenario.path.type != "line" or scenario.speed is not None


#: the paper's figures in two shares of about equal drawing time, one per figure worker
PAPER_SHARES = (
    ("torque_power", "fig3_joints", "fig4_head_angle"),
    ("fig5_path", "phase_portrait", "fig2_compensator"),
)
_FIGURES = "snakepath.viz.figures"


def _figure_workers(count: int = 2):
    """Figure workers started now, to import Matplotlib while the run is simulated
    (:mod:`snakepath.viz.background`)."""
    from ..viz import background

    return background.start(count)


def _paper_shares(result, out: FilePath, path, robot, *, dpi, fmt) -> list[list]:
    """The paper's figures (:data:`snakepath.viz.figures.PAPER_FIGURES`) as the workers' shares."""
    from ..viz.background import Call

    return [
        [
            Call(_FIGURES, "write", name, result, out / f"{name}.{fmt}", path=path, robot=robot, dpi=dpi)
            for name in share
        ]
        for share in PAPER_SHARES
    ]


#: the order of :data:`snakepath.viz.figures.PAPER_FIGURES` (read without importing Matplotlib)
PAPER_ORDER = (
    "fig2_compensator",
    "fig3_joints",
    "fig4_head_angle",
    "fig5_path",
    "phase_portrait",
    "torque_power",
)


def _in_paper_order(paths: list[FilePath]) -> list[FilePath]:
    """The paper figures' files in the order of :data:`PAPER_ORDER` (the order they are listed)."""
    return sorted(paths, key=lambda p: PAPER_ORDER.index(FilePath(p).stem))


def _run_figure_shares(result, scenario, out: FilePath, *, fmt, dpi) -> list[list]:
    """``run``'s figures as the workers' shares: the summary; the path figures of curved paths
    and speed loops."""
    from ..viz.background import Call

    path, robot = scenario.path.build(), scenario.build_plant()
    shares = [
        [Call(_FIGURES, "write", "summary", result, out / f"summary.{fmt}", path=path, robot=robot, dpi=dpi)]
    ]
    if _has_path_figures(scenario):
        shares.append(
            [
                Call(
                    "snakepath.viz.path_figures",
                    "save_path_figures",
                    result,
                    out,
                    path,
                    robot,
                    dpi=dpi,
                    fmt=fmt,
                )
            ]
        )
    return shares


def _flat(values) -> list[FilePath]:
    """Files returned by the figure calls (a path, or a list of paths), in order."""
    return [p for v in values for p in (v if isinstance(v, list) else [v])]


def _write_run_files(result, scenario, out: FilePath, *, workers=None, summary=True, fmt="png", dpi=120):
    """Every file of a run into ``out``; returns their paths in the order written. The figures
    are drawn by ``workers`` (:mod:`snakepath.viz.background`) while the data files are written."""
    pending = None
    if summary:
        if workers is None:
            workers = _figure_workers(0)
        pending = workers.submit(_run_figure_shares(result, scenario, out, fmt=fmt, dpi=dpi))
    written = [out / "result.npz", out / "trajectory.csv", out / "scenario.toml", out / "metrics.json"]
    result.save(written[0])
    result.to_csv(written[1])
    written[2].write_text(scenario.to_toml())
    written[3].write_text(json.dumps(run_record(result), indent=2) + "\n")
    if pending is not None:
        written += _flat(pending.wait())
    return written


def wrote_line(written, folder: FilePath) -> str:
    """``wrote a, b, c to FOLDER``: every file by name, in the order written."""
    return f"wrote {', '.join(FilePath(p).name for p in written)} to {folder}"


def run_record(result) -> dict:
    """The metrics of ``result`` plus which engine ran it and why (``engine``, ``engine_reason``)."""
    meta = result.metadata
    record = {**result.metrics(), "engine": meta.get("engine"), "engine_reason": meta.get("engine_reason")}
    if meta.get("ground"):
        record["ground"] = meta["ground"]
    if meta.get("design"):  # `run --design`: the derived values, rule and source each
        record["design"] = meta["design"]
    if result.status == "stalled":
        record["stall_reason"] = result.message
    return record


def engine_line(result) -> str:
    meta = result.metadata
    line = f"engine: {meta.get('engine', '?')} ({meta.get('engine_reason', 'not recorded')})"
    return line + (f"\nground: {meta['ground']}" if meta.get("ground") else "")


def _check(args, scenario: _scenario.Scenario) -> int:
    """``--check``: the scenario and ``--out`` are valid; nothing simulated or written.

    Builds the robot, the path, the guidance and the controller with its initial state, as a
    run would (the head-swing VHC's fit of ``H`` is left out: it takes a simulation). The
    kernels of the initial state run interpreted: nothing is compiled."""
    from .._jit import interpreted

    plant = scenario.build_plant()
    with interpreted():
        if scenario.controller.type not in ("vhc-headswing", "vhc-robust"):
            controller = scenario.build_controller(plant)
            controller.initial_state(*scenario.initial_state())
        else:
            scenario.build_guidance()
            scenario.gait.build()
            scenario.build_controller_model(plant)
    r = scenario
    print(
        f"{args.scenario or 'the paper scenario'}: valid ({r.name}: {r.robot.n_links} links, "
        f"{r.controller.type} on a {r.path.type} path, {r.simulation.t_final:g} s)"
    )
    return 0


def _designed(args, scenario):
    """``--design``: the unwritten fields derived (printed); the feasibility checks always
    (warnings on stderr, a one-line error for a run that cannot work; the open-loop torque
    estimate with ``--design`` only, as it costs a short simulation)."""
    from .design import designed

    if getattr(args, "design", False) or (scenario.design is not None and scenario.design.auto):
        result, warnings = designed(scenario)
        if not (args.quiet or args.json):
            for d in result.derived:
                print(f"design: {d.line()}")
        scenario, records = result.scenario, result.records()
    else:
        from .._jit import interpreted
        from ..design import feasibility, refuse_infeasible

        with interpreted():  # path curvature samples: NumPy, nothing compiled
            warnings, records = refuse_infeasible(feasibility(scenario, torque=False)), None
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    return scenario, records


def _output_folder(args, command: str):
    """The checked output folder, or None for ``--check`` without ``--out`` (nothing is written,
    so the default ``out/`` is neither checked nor refused)."""
    if args.out is None:
        if args.check:
            return None
        args.out = DEFAULT_OUT
    return OutputFolder(args.out, command=command, force=args.force)  # refuses before simulating


def _folder_or_check(args, command: str, scenario):
    """``(folder, None)``: the output folder of ``command``, refused before anything runs when it
    cannot be written; ``(None, exit code)`` for ``--check``, which only checks ``scenario``."""
    folder = _output_folder(args, command)
    if folder is not None:
        _check_extras(args, folder.target)
    if folder is None or args.check:
        return None, _check(args, scenario)
    return folder, None


def cmd_run(args) -> int:
    scenario = with_t_final(load_scenario(args.scenario), args.t_final)
    scenario, records = _designed(args, scenario)
    folder, code = _folder_or_check(args, "run", scenario)
    if folder is None:
        return code
    with _figure_workers(2 if _has_path_figures(scenario) else 1) as workers:
        result = _simulate(scenario, args.quiet or args.json)
        if records is not None:
            result.metadata["design"] = records
        if _no_samples(result, "run"):
            return 1
        with folder as tmp:
            try:
                written = _write_run_files(result, scenario, tmp, workers=workers, fmt=args.format,
                                           dpi=args.dpi or 120)  # fmt: skip
            finally:
                workers.close()  # no worker still writes into the folder when it is put in place
            written += _write_extras(args, result, tmp)
    out = folder.target
    if args.json:
        print(json.dumps(run_record(result)))
    else:
        print(engine_line(result))
        print(format_metrics(result.metrics()))
        print(wrote_line(written, out))
        if not result.ok and result.status != "interrupted":
            print(f"run stopped early: {result.message}", file=sys.stderr)
    return exit_code(result, out)


def exit_code(result, out) -> int:
    """0 completed, 1 stopped early; an interrupted run (its samples written) 130, or 143 for
    SIGTERM, with one line saying what was kept (docs/reliability.md)."""
    if result.status != "interrupted":
        return 0 if result.ok else 1
    print(
        f"snakepath: {result.message}; kept the {len(result.t)} samples computed "
        f"(status interrupted) in {out}",
        file=sys.stderr,
    )
    return 143 if "SIGTERM" in result.message else 130


def cmd_reproduce(args) -> int:
    scenario = with_t_final(load_scenario(args.scenario), args.t_final)
    folder, code = _folder_or_check(args, "reproduce", scenario)
    if folder is None:
        return code
    start = time.perf_counter()
    with _figure_workers() as workers:  # Matplotlib imported on the other core meanwhile
        result = _simulate(scenario, args.quiet)
        sim_seconds = time.perf_counter() - start
        if _no_samples(result, "reproduce"):
            return 1
        with folder as tmp:
            try:
                shares = _paper_shares(result, tmp, scenario.path.build(), scenario.build_plant(),
                                       dpi=args.dpi or 130, fmt=args.format)  # fmt: skip
                pending = workers.submit(shares)
                files = _write_run_files(result, scenario, tmp, summary=False)
                (tmp / "report.md").write_text(_report(scenario, result, sim_seconds, args.format))
                written = _in_paper_order(pending.wait()) + files
            finally:
                workers.close()  # no worker still writes into the folder when it is put in place
            written += _write_extras(args, result, tmp)
            written.append(tmp / "report.md")
    out = folder.target
    total = time.perf_counter() - start
    if not args.quiet:
        print(engine_line(result))
        print(format_metrics(result.metrics()))
    print(f"{wrote_line(written, out)} in {total:.1f} s")
    return exit_code(result, out)


def _report(scenario: _scenario.Scenario, result, sim_seconds: float, fmt: str = "png") -> str:
    x0, xdot0 = scenario.initial_state()
    z0 = result.z[0]
    m = result.metrics()
    rows = "\n".join(f"| `{k}` | {format_value(v)} |" for k, v in m.items())
    names = ", ".join(result.state_names)
    r, g, c = scenario.robot, scenario.gait, scenario.controller
    eel = "eel-like (joint i's amplitude α (N-i)/(N+1)), " if g.type == "eel" else ""
    return f"""# Reproduction of Rezapour et al., Section V

Scenario `{scenario.name}`: {scenario.description or "(no description)"}

Robot: N = {r.n_links}, m = {r.mass} kg, l = {r.half_length} m,
J = {r.inertia} kg m². Gait: {eel}α = {g.amplitude:.6g} rad,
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
  {result.metadata.get("engine", "?")} ({result.metadata.get("engine_reason", "not recorded")});
  wall time {sim_seconds:.1f} s.
- status: {result.status} ({result.message})

## Metrics

| metric | value |
|---|---|
{rows}

## Figures

- `fig2_compensator.{fmt}`: φ0 and φ̇0 (paper Fig. 2: "the states of the dynamic compensator remain bounded").
- `fig3_joints.{fmt}`: joints against the serpenoid references, and the joint errors (Fig. 3).
- `fig4_head_angle.{fmt}`: the head-angle error y_N (Fig. 4).
- `fig5_path.{fmt}`: the CM path against the desired path, the x-axis (Fig. 5), the robot at
  labelled times, and the cross-track error along the path.
- `phase_portrait.{fmt}`: e against ė, and φ0 against φ̇0 (the compensator (58)).
- `torque_power.{fmt}`: the joint torques τ_i, the actuator power Σ|τ_i q̇_i| and the energy spent.
"""


def cmd_plot(args) -> int:
    from ..sim import Result
    from .common import check_out

    path = FilePath(args.result)
    if not path.is_file():
        raise UserError(f"no result file at {path}")
    result = Result.load(path)
    source = f"{path} (metadata.scenario)"
    scenario = (
        _scenario.Scenario.from_dict(result.metadata["scenario"], source=source)
        if "scenario" in result.metadata
        else _scenario.Scenario.paper()
    )
    if scenario.robot.n_links != result.n_links:
        raise UserError(
            f"{path}: holds a {result.n_links}-link run but its metadata.scenario has "
            f"robot.n_links = {scenario.robot.n_links}; the file is not one snakepath wrote"
        )
    missing = [name for name in ("phi_0", "dphi_0") if name not in result.state_names]
    if missing:
        raise UserError(
            f"{path}: has no controller state {', '.join(missing)} (states: "
            f"{', '.join(result.state_names) or 'none'}), which the figures plot"
        )
    args.out = args.out or DEFAULT_OUT
    into_source = check_out(args.out) == FilePath(path).resolve().parent  # redraw beside the run
    folder = OutputFolder(args.out, command="plot", force=args.force, update=into_source)
    with folder as tmp:
        try:
            with _figure_workers() as workers:  # the figures drawn on two processors
                paper = _paper_shares(result, tmp, scenario.path.build(), scenario.build_plant(),
                                      dpi=args.dpi or 130, fmt=args.format)  # fmt: skip
                more = _run_figure_shares(result, scenario, tmp, fmt=args.format, dpi=args.dpi or 120)
                shares = [paper[0] + more[0], paper[1] + [c for share in more[1:] for c in share]]
                files = _flat(workers.submit(shares).wait())
            written = _in_paper_order([p for p in files if p.stem in PAPER_ORDER])
            written += [p for p in files if p.stem not in PAPER_ORDER]  # the summary, then the path figures
        except (ValueError, OverflowError, FloatingPointError) as exc:  # values no figure can show
            raise UserError(f"{path}: cannot draw its figures ({type(exc).__name__}: {exc})") from None
    print(wrote_line(written, folder.target))
    return 0


def add_subcommands(sub) -> None:
    """Register ``run``, ``reproduce`` and ``plot``."""
    from .animate import add_video_and_viewer_options

    def scenario_arg(p):
        p.add_argument(
            "scenario",
            nargs="?",
            metavar="SCENARIO",
            help="a TOML file or a shipped scenario's name (`snakepath scenarios`; default: the paper's)",
        )
        p.add_argument("--t-final", type=float, default=None, help="override simulation.t_final, s")
        p.add_argument(
            "--quiet", action="store_true", help="no progress bar (none either when not a terminal)"
        )
        figure_args(p)
        add_video_and_viewer_options(p, "run", "also the run")

    def figure_args(p):
        from ..viz.formats import FORMATS

        p.add_argument("--format", choices=FORMATS, default="png", help="figure format (default: png)")
        p.add_argument("--dpi", type=float, default=None, help="figure resolution (default: 120-130)")

    def out_args(p):
        p.add_argument(
            "--out", default=None, help=f"output folder, replaced as a whole (default: {DEFAULT_OUT})"
        )
        p.add_argument(
            "--force", action="store_true",
            help="write into a folder that holds files snakepath did not write (they are kept)",
        )  # fmt: skip

    def check_arg(p):
        p.add_argument(
            "--check", action="store_true",
            help="only validate the scenario and --out; simulate and write nothing",
        )  # fmt: skip

    p = sub.add_parser("run", help="simulate a scenario; write result, CSV and a summary figure")
    scenario_arg(p)
    out_args(p)
    check_arg(p)
    p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    p.add_argument(
        "--design", action="store_true",
        help="derive the unwritten gait, controller and guidance fields first (`snakepath design`)",
    )  # fmt: skip
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("reproduce", help="the paper's Figures 2-5, trajectory.csv and report.md")
    scenario_arg(p)
    out_args(p)
    check_arg(p)
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("plot", help="redraw the figures of a saved result.npz without simulating")
    p.add_argument("result", metavar="RESULT.npz")
    out_args(p)
    figure_args(p)
    p.set_defaults(func=cmd_plot)
