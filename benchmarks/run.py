"""Benchmarks of the compiled fast path against the reference model and MuJoCo.

Usage::

    python benchmarks/run.py [--quick] [--out benchmarks/RESULTS.md]

Every number is a median over repeats (the machine is shared: expect noise). Columns:

* forward dynamics ``x_ddot(x, xdot, tau)``: fast kernel, reference NumPy model, MuJoCo's
  ``mj_forward`` and ``mj_step`` (RK4, 4 evaluations) on a plain MJCF chain of the same links;
* closed-loop RHS (plant + VHC controller): the fused kernel vs :func:`snakepath.sim.closed_loop_rhs`;
* the paper scenario (300 s, DOP853, rtol 1e-8, atol 1e-9, samples every 0.05 s): the compiled
  integrator vs :func:`snakepath.sim.integrate` (SciPy) on the reference model. The reference
  is run for 300 s at N = 4 and for 20 s otherwise, scaled by 15 (marked ``*``);
* a fitted growth exponent ``cost ~ N^k`` (least squares in log-log over N = 4 ... 100);
* every shipped scenario: which engine runs it by default, its simulation wall time (warm),
  and the readable engine's (timed on 60 s and scaled);
* ``snakepath compare`` (paper scenario, in a warm process);
* first and second process start: a fresh interpreter with an empty Numba cache, then another.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
import timeit
from pathlib import Path

# One BLAS thread: on a shared 2-core machine a multithreaded OpenBLAS makes the reference
# model's 100 x 100 solves ~250x slower (threads spin against other processes).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from mujoco_chain import make_chain  # noqa: E402
from snakepath import Scenario, SnakeRobot, scenarios, simulate  # noqa: E402
from snakepath.control import VHCController  # noqa: E402
from snakepath.fast import CompiledLoop, pack_robot, sample_grid  # noqa: E402
from snakepath.model.kernels import forward_dynamics_kernel, make_work  # noqa: E402
from snakepath.sim import SolverOptions, closed_loop_rhs, integrate  # noqa: E402

SIZES = (4, 10, 20, 50, 100)
T_FINAL, RTOL, ATOL, DT = 300.0, 1e-8, 1e-9, 0.05


def per_call(fn, budget=0.25, repeat=7) -> float:
    """Median seconds per call of ``fn()``."""
    fn()
    number = 1
    while True:
        t = timeit.timeit(fn, number=number)
        if t > budget / repeat / 4 or number > 1e6:
            break
        number *= 4
    number = max(1, int(number * (budget / repeat) / max(t, 1e-9)))
    return float(np.median(timeit.repeat(fn, number=number, repeat=repeat))) / number


def wall(fn, repeat) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def paper_setup(n):
    plant = SnakeRobot.paper().replace(n_links=n)
    controller = VHCController(plant)
    x0 = plant.straight_state(0.0, (0.0, 1.0))
    xdot0 = np.zeros(n + 2)
    s0 = np.concatenate([x0, xdot0, controller.initial_state(x0, xdot0)])
    return plant, controller, s0


def bench_size(n, quick):
    plant, controller, s0 = paper_setup(n)
    loop = CompiledLoop(plant, controller)
    # A state from the middle of a run, for the per-call timings.
    _, S, _, _, _ = loop.integrate(s0, 10.0, np.array([10.0]), RTOL, ATOL)
    s = S[-1].copy()
    x, xdot = s[: n + 2].copy(), s[n + 2 : 2 * n + 4].copy()
    tau = np.linspace(-0.1, 0.1, n - 1)
    out = np.empty(loop.n_states)
    xdd = np.empty(n + 2)
    pp, work = pack_robot(plant), make_work(n)
    row = {"N": n}
    row["fd_fast"] = per_call(lambda: forward_dynamics_kernel(x, xdot, tau, pp, work, xdd))
    row["fd_ref"] = per_call(lambda: plant.forward_dynamics(x, xdot, tau))
    import mujoco

    model, data = make_chain(n, plant.mass, plant.half_length, plant.inertia)
    row["mj_forward"] = per_call(lambda: mujoco.mj_forward(model, data))
    row["mj_step"] = per_call(lambda: mujoco.mj_step(model, data))
    row["rhs_fast"] = per_call(lambda: loop.rhs_into(0.0, s, out))
    ref = closed_loop_rhs(plant, controller)
    row["rhs_ref"] = per_call(lambda: ref(0.0, s))

    t_final = 30.0 if quick else T_FINAL
    grid = sample_grid(t_final, DT)
    info = {}

    def fast_run():
        info.update(loop.integrate(s0, t_final, grid, RTOL, ATOL)[4])

    run_wall = wall(fast_run, 5)
    row["scen_fast"] = run_wall * T_FINAL / t_final
    row["nfev_fast"] = info["nfev"]
    # the cost of one evaluation as the simulation pays it: the compiled run over its evaluations
    # (the stepping and the dense output included, no dispatch from Python)
    row["rhs_in_run"] = run_wall / info["nfev"]
    t_ref = T_FINAL if (n == 4 and not quick) else (5.0 if quick else 20.0)
    opts = SolverOptions(method="DOP853", rtol=RTOL, atol=ATOL, sample_dt=DT)
    t0 = time.perf_counter()
    integrate(ref, s0, t_ref, opts)
    row["scen_ref"] = (time.perf_counter() - t0) * T_FINAL / t_ref
    row["scen_ref_scaled"] = t_ref != T_FINAL
    return row


def bench_scenarios(quick):
    """Each shipped scenario: default engine, warm compiled wall, readable wall (60 s, scaled)."""
    rows = []
    for name in scenarios.names():
        sc = scenarios.load(name)
        if quick:
            data = sc.to_dict()
            data["simulation"]["t_final"] = 30.0
            sc = Scenario.from_dict(data)
        simulate(sc)  # warm: compile or load the kernels once
        run = simulate(sc)
        fast = wall(lambda sc=sc: simulate(sc), 3)
        data = sc.to_dict()
        t_ref = min(60.0, data["simulation"]["t_final"])
        data["simulation"]["t_final"] = t_ref
        short = Scenario.from_dict(data)
        t0 = time.perf_counter()
        simulate(short, engine="reference")
        ref = (time.perf_counter() - t0) * sc.simulation.t_final / t_ref
        rows.append({"name": name, "engine": run.metadata.get("engine"), "t_final": sc.simulation.t_final,
                     "loop": run.metadata.get("loop", "continuous"), "fast": fast, "ref": ref})  # fmt: skip
    return rows


def bench_compare():
    """``snakepath compare`` in this (warm) process, 4 controllers and the default list."""
    from snakepath.cli import main as cli

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        four = ["--controllers", "vhc", "vhc-headswing", "classic-los", "open-loop"]
        cases = (("vhc, vhc-headswing, classic-los, open-loop", four), ("default (all five)", []))
        for label, extra in cases:
            folder = str(Path(tmp) / f"c{len(out)}")
            argv = ["compare", "--out", folder, "--quiet", "--force", *extra]
            cli(argv)
            out[label] = wall(lambda argv=argv: cli(argv), 3)
    return out


def cold_start():
    """Two fresh interpreters sharing a new, empty Numba cache directory."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        runs = []
        for _ in range(2):
            t0 = time.perf_counter()
            res = subprocess.run([sys.executable, str(HERE / "cold_start.py")], env=env, capture_output=True,
                                 text=True, check=True)  # fmt: skip
            d = json.loads(res.stdout.strip().splitlines()[-1])
            d["process"] = time.perf_counter() - t0
            runs.append(d)
    return runs


def exponent(ns, values) -> float:
    return float(np.polyfit(np.log(ns), np.log(values), 1)[0])


def us(v):
    return f"{v * 1e6:.1f}" if v < 1e-3 else f"{v * 1e6:,.0f}"


def table(rows, starts, quick, scen=(), compare=None) -> str:
    lines = [
        "# Benchmarks: the compiled engine",
        "",
        f"`python benchmarks/run.py{' --quick' if quick else ''}` on "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores (shared), "
        f"Python {platform.python_version()}, one BLAS thread. Medians; times per call in µs.",
        "",
        "## Per call and per scenario",
        "",
        "| N | FD fast | FD reference | mj_forward | mj_step RK4 | RHS fast | RHS in the run "
        "| RHS reference | RHS ref/fast | RHS fast / mj_step | scenario fast (s) | scenario reference (s) "
        "| scenario ref/fast |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        star = "*" if r["scen_ref_scaled"] else ""
        lines.append(
            f"| {r['N']} | {us(r['fd_fast'])} | {us(r['fd_ref'])} | {us(r['mj_forward'])} "
            f"| {us(r['mj_step'])} "
            f"| {us(r['rhs_fast'])} | {us(r['rhs_in_run'])} | {us(r['rhs_ref'])} "
            f"| {r['rhs_ref'] / r['rhs_fast']:.0f}x "
            f"| {r['rhs_fast'] / r['mj_step']:.2f} | {r['scen_fast']:.3f} | {r['scen_ref']:.1f}{star} "
            f"| {r['scen_ref'] / r['scen_fast']:.0f}x |"
        )
    keys = ["fd_fast", "fd_ref", "mj_forward", "mj_step", "rhs_fast", "rhs_in_run", "rhs_ref"]
    for label, lo in (("all N", 0), ("N >= 20", 20)):
        sel = [r for r in rows if r["N"] >= lo]
        if len(sel) < 2:
            continue
        ns_sel = [r["N"] for r in sel]
        exps = {k: exponent(ns_sel, [r[k] for r in sel]) for k in keys + ["scen_fast", "scen_ref"]}
        lines.append(
            f"| exponent k, {label} (cost ~ N^k) | " + " | ".join(f"{exps[k]:.2f}" for k in keys) + " | | "
            f"| {exps['scen_fast']:.2f} | {exps['scen_ref']:.2f} | |"
        )
    lines += [
        "",
        f"Scenario: the paper's (Section V), {T_FINAL:.0f} s, DOP853 rtol {RTOL:g} atol {ATOL:g}, "
        f"samples every {DT} s; `*` = reference timed on a shorter run and scaled to {T_FINAL:.0f} s. "
        "RHS evaluations of the fast run: " + ", ".join(f"N={r['N']}: {r['nfev_fast']}" for r in rows) + ".",
        "FD fast and RHS fast are the compiled kernels called from Python (dispatch of their array "
        "arguments included, ~1-1.5 µs); RHS in the run is the compiled run's wall time over its RHS "
        "evaluations (stepping and dense output included): the cost a simulation pays per evaluation.",
        "MuJoCo: a plain MJCF chain with the same links (`benchmarks/mujoco_chain.py`), joint damping "
        "instead of ground friction, called from Python.",
        "The fast path costs O(N) per call: no N x N matrix is formed (prefix sums for K, V = K^T K), "
        "forward dynamics solves a block-tridiagonal system in the joint forces, and the controller needs "
        "only the last row of M_a; the exponent below 1 over all N is the fixed per-call cost.",
        "",
        "## Process start (`snakepath.simulate(Scenario.paper())`, 300 s, N = 4)",
        "",
        "The run includes the compiled per-sample controller outputs of the `Result` (6001 samples).",
        "",
        "| process | import (s) | first run (s) | second run, same process (s) | whole process (s) |",
        "|---|---:|---:|---:|---:|",
    ]
    names = ("first (empty Numba cache: compiles)", "second (loads the cache)")
    for name, d in zip(names, starts, strict=True):
        lines.append(
            f"| {name} | {d['import']:.2f} | {d['first_run']:.2f} | {d['second_run']:.3f} "
            f"| {d['process']:.2f} |"
        )
    if scen:
        lines += ["", "## Shipped scenarios (`snakepath run NAME`: the simulation only, warm process)", "",
                  "| scenario | simulated (s) | loop | default engine | compiled wall (s) "
                  "| readable wall (s) | readable / compiled |",
                  "|---|---:|---|---|---:|---:|---:|"]  # fmt: skip
        for r in scen:
            lines.append(f"| {r['name']} | {r['t_final']:g} | {r['loop']} | {r['engine']} | {r['fast']:.3f} "
                         f"| {r['ref']:.1f}* | {r['ref'] / r['fast']:.0f}x |")  # fmt: skip
        lines.append("")
        lines.append("`*` the readable engine timed on the first 60 s and scaled to the scenario's length.")
    if compare:
        lines += ["", "## `snakepath compare` (paper scenario, 300 s, warm process, 2 workers)", "",
                  "| controllers | wall (s) |", "|---|---:|"]  # fmt: skip
        for label, value in compare.items():
            lines.append(f"| {label} | {value:.2f} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs, for a smoke test")
    ap.add_argument("--out", default=str(HERE / "RESULTS.md"))
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)))
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    starts = cold_start()
    rows = []
    for n in map(int, args.sizes.split(",")):
        rows.append(bench_size(n, args.quick))
        print(f"N={n} done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    scen = bench_scenarios(args.quick)
    print(f"scenarios done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    compare = bench_compare()
    text = table(rows, starts, args.quick, scen, compare)
    print(text)
    Path(args.out).write_text(text)
    print(f"wrote {args.out} in {time.perf_counter() - t0:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
