"""snakepath tune: wall and CPU time of a study, per controller (paper robot, 300 s runs).

Usage::

    python benchmarks/tune.py [--controllers vhc,vhc-headswing,classic-los] [--trials 1000]
        [--workers 2] [--repeats 1] [--batch N] [--profile]

Each repeat is a fresh study (NSGA-II, population 50, seed 0) of ``converge_time,
energy_per_m`` under ``peak_torque<=0.2`` over the controller's default space, in a temporary
folder (SQLite storage and run store as ``snakepath tune`` keeps them). Prints a markdown
table of the median wall time, the CPU time of this process and of its workers, the trials
per second and the load average; ``--profile`` adds this process's cProfile (the tuning loop
itself: sampler, storage, result handling). The machine may be shared: the load average is
printed with each row.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import resource
import statistics
import tempfile
import time
from pathlib import Path

from snakepath import Scenario
from snakepath.store import RunStore
from snakepath.tuning import Constraint, TuneSpec, default_space, optimize


def _cpu():
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


def warm(controllers) -> None:
    """Load (or compile) every kernel once, so that no row pays for compilation."""
    from snakepath.runner import simulate

    for controller in controllers:
        data = Scenario.paper().with_controller(controller).to_dict()
        data["simulation"]["t_final"] = 1.0
        if controller == "vhc-headswing":  # a scaled swing also integrates the gait on its manifold
            data["controller"]["swing_scale"] = 1.2
        simulate(Scenario.from_dict(data))


def one_study(controller: str, trials: int, workers: int, batch: int | None, profile: bool) -> dict:
    base = Scenario.paper()
    data = base.to_dict()
    data["simulation"]["t_final"] = 300.0
    base = Scenario.from_dict(data)
    controlled = base.with_controller(controller)
    space = default_space(controller, controlled)
    objectives, constraints = ("converge_time", "energy_per_m"), (Constraint.parse("peak_torque<=0.2"),)
    spec = TuneSpec(base, controller, objectives, space, constraints)
    with tempfile.TemporaryDirectory() as tmp:
        store = RunStore.in_folder(Path(tmp))
        profiler = cProfile.Profile() if profile else None
        load = os.getloadavg()[0]
        (own0, kids0), start = _cpu(), time.perf_counter()
        if profiler is not None:
            profiler.enable()
        study = optimize(spec, trials, storage=f"sqlite:///{tmp}/study.db", study_name=f"tune-{controller}",
                         workers=workers, store=store, batch=batch)  # fmt: skip
        if profiler is not None:
            profiler.disable()
        wall = time.perf_counter() - start
        own1, kids1 = _cpu()
        run_seconds = sum((t.user_attrs.get("result") or {}).get("wall_time_s") or 0.0 for t in study.trials)
        row = {
            "controller": controller, "trials": len(study.trials), "wall": wall, "cpu_own": own1 - own0,
            "cpu_workers": kids1 - kids0, "run_seconds": run_seconds, "load": (load + os.getloadavg()[0]) / 2,
        }  # fmt: skip
    if profiler is not None:
        print(f"\n### cProfile of the tuning loop ({controller})\n\n```")
        pstats.Stats(profiler).sort_stats("tottime").print_stats(20)
        print("```")
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controllers", default="vhc,vhc-headswing,classic-los")
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--batch", type=int, default=None)
    ap.add_argument("--profile", action="store_true")
    args = ap.parse_args(argv)
    rows = []
    warm(args.controllers.split(","))
    for controller in args.controllers.split(","):
        samples = [one_study(controller, args.trials, args.workers, args.batch, args.profile)
                   for _ in range(args.repeats)]  # fmt: skip
        med = {k: statistics.median(s[k] for s in samples) for k in samples[0] if k != "controller"}
        rows.append((controller, med, min(s["wall"] for s in samples), max(s["wall"] for s in samples)))
    print(f"\n## snakepath tune: {args.trials} trials of 300 s runs, {args.workers} workers, "
          f"median of {args.repeats}\n")  # fmt: skip
    print("| controller | trials | wall [s] (min-max) | trials/s | CPU this process [s] | CPU workers [s] "
          "| run time in workers [s] | load average |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for controller, m, lo, hi in rows:
        print(f"| {controller} | {m['trials']:.0f} | {m['wall']:.1f} ({lo:.1f}-{hi:.1f}) | "
              f"{m['trials'] / m['wall']:.2f} | {m['cpu_own']:.1f} | {m['cpu_workers']:.1f} | "
              f"{m['run_seconds']:.1f} | {m['load']:.1f} |")  # fmt: skip


if __name__ == "__main__":
    main()
