"""Coulomb ground against viscous ground: wall time of the 6-link robot, 600 s, compiled engine.

Usage::

    python benchmarks/coulomb_ground.py [--repeat 3] [--t-final 600]

The robot: N = 6, the paper's links, viscous ``ct = 0.5, cn = 5`` plus Coulomb
``mu_t = 0.05, mu_n = 0.3`` with the default smoothing (the gait's, stated below), against
the same robot on the viscous ground alone; the paper's VHC on the x-axis, default solver
settings (DOP853, rtol 1e-8, atol 1e-9). Then the same Coulomb robot at other smoothing
speeds; the exact law (``simulation.method = "moreau"``, the compiled Moreau-Jean loop of
``snakepath.fast.moreau``); and the fixed-step schemes for the regularized law that were tried
as a faster default (friction-implicit Euler and ROS2, ``SteppedLoop(mode=...)``) with their
error against DOP853 at rtol 1e-10 after ``--error-seconds``. Medians of ``--repeat`` warm runs
(the machine is shared: expect noise).
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import statistics
import time
from pathlib import Path

import numba
import numpy as np
import scipy.integrate
from scipy.linalg import lu_factor, lu_solve

from snakepath import Scenario, fast, simulate
from snakepath.fast.moreau import IMPLICIT_EULER, ROS2, SteppedLoop
from snakepath.ode.dop853 import sample_grid


def scenario(t_final: float, coulomb: bool, smoothing: float | None = None, method: str = "DOP853"):
    """The benchmark robot; ``coulomb`` adds eq. (15) to the viscous ground."""
    friction = {"viscous": {"ct": 0.5, "cn": 5.0}}
    if coulomb:
        friction["coulomb"] = {"mu_t": 0.05, "mu_n": 0.3}
        if smoothing is not None:
            friction["coulomb"]["smoothing"] = smoothing
    return Scenario.from_dict(
        {"robot": {"n_links": 6, "friction": friction}, "simulation": {"t_final": t_final, "method": method}}
    )


CPU = {}  # the median CPU time of each scenario timed, s (beside the wall time timed returns)


def timed(s, repeat: int):
    """``(median wall time, result)`` of ``repeat`` runs of ``s``; the median CPU time in ``CPU[id(s)]``."""
    times, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = simulate(s)
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    CPU[id(s)] = statistics.median(cpu)
    return statistics.median(times), result


def closed_loop(t_final: float, coulomb: bool = True):
    """``(loop, s0, grid)``: the compiled closed loop of the Coulomb (or viscous) robot, its start,
    its samples."""
    s = scenario(t_final, coulomb)
    plant = s.build_plant()
    controller = s.build_controller(plant)
    x0, v0 = s.initial_state()
    loop = fast.make_loop(plant, controller)
    return loop, np.concatenate([x0, v0, controller.initial_state(x0, v0)]), sample_grid(t_final, 0.05)


def stepped_rows(t_final: float, error_seconds: float, repeat: int, base_wall: float) -> None:
    """Wall time (scaled from ``error_seconds`` to ``t_final``) and error of the fixed-step schemes."""
    loop, s0, grid = closed_loop(error_seconds)
    ref = loop.integrate(s0, error_seconds, grid, 1e-10, 1e-11, max_steps=500)[1]
    scale = np.linalg.norm(ref[-1, 6:8] - ref[0, 6:8])  # the CM's displacement (N = 6: p at 6, 7)

    def row(name, run):
        times = []
        for _ in range(repeat):
            start = time.perf_counter()
            S = run()
            times.append(time.perf_counter() - start)
        wall = statistics.median(times) * t_final / error_seconds
        err = np.abs(S[:, 6:8] - ref[:, 6:8]).max() / scale
        print(f"{name}: {wall:.3f} s scaled to {t_final:g} s = {wall / base_wall:.2f} x viscous, "
              f"CM error {100 * err:.2g} % of its displacement after {error_seconds:g} s")  # fmt: skip

    row("Coulomb, default smoothing, DOP853", lambda: loop.integrate(s0, error_seconds, grid, 1e-8, 1e-9)[1])
    for mode, name in ((IMPLICIT_EULER, "friction-implicit Euler"), (ROS2, "ROS2 (friction Jacobian)")):
        for h in (1e-3, 4e-3):
            stepped = SteppedLoop(loop, h, mode=mode)
            stepped.integrate(s0, 0.1, grid[:3])  # compile
            row(f"Coulomb, default smoothing, {name}, h = {h * 1e3:g} ms",
                lambda stepped=stepped: stepped.integrate(s0, error_seconds, grid)[1])  # fmt: skip


# --- linearly implicit (Rosenbrock) methods, written out in NumPy to count what they need ---------
# Hairer & Wanner, "Solving ODEs II" (1996), IV.7: (I / (h gamma) - J) k_i = f(t + c_i h,
# y + sum_j a_ij k_j) + sum_j C_ij k_j / h + h d_i f_t;  y1 = y + sum_i m_i k_i, error sum_i e_i k_i.
def rodas3():
    """Rodas3 (Sandu et al., Atmos. Environ. 31, 1997): order 3, L-stable, stiffly accurate."""
    a = np.array([[0, 0, 0, 0], [0, 0, 0, 0], [2, 0, 0, 0], [2, 0, 1, 0]], float)
    C = np.array([[0, 0, 0, 0], [4, 0, 0, 0], [1, -1, 0, 0], [1, -1, -8 / 3, 0]], float)
    return {"gamma": 0.5, "a": a, "C": C, "m": np.array([2, 0, 1, 1.0]), "e": np.array([0, 0, 0, 1.0]),
            "c": np.array([0, 0, 1, 1.0]), "d": np.array([0.5, 1.5, 0, 0]), "order": 3}  # fmt: skip


def rodas4():
    """Rodas4 (Hairer & Wanner 1996, the code RODAS): order 4(3), L-stable, stiffly accurate."""
    a, C = np.zeros((6, 6)), np.zeros((6, 6))
    a[1, 0] = 1.544
    a[2, :2] = [0.9466785280815826, 0.2557011698983284]
    a[3, :3] = [3.314825187068521, 2.896124015972201, 0.9986419139977817]
    a[4, :4] = [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950]
    a[5, :5] = [*a[4, :4], 1.0]
    C[1, 0] = -5.6688
    C[2, :2] = [-2.430093356833875, -0.2063599157091915]
    C[3, :3] = [-0.1073529058151375, -9.594562251023355, -20.47028614809616]
    C[4, :4] = [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.70890893206160]
    C[5, :5] = [
        8.083246795921522,
        -7.981132988064893,
        -31.52159432874371,
        16.31930543123136,
        -6.058818238834054,
    ]
    return {"gamma": 0.25, "a": a, "C": C, "m": np.r_[a[4, :4], 1.0, 1.0], "e": np.r_[np.zeros(5), 1.0],
            "c": np.array([0, 0.386, 0.21, 0.63, 1, 1]),
            "d": np.array([0.25, -0.1043, 0.1035, -0.0362, 0, 0]), "order": 4}  # fmt: skip


class Counted:
    """The closed loop's right-hand side, counting its calls (``stages``, ``jacobian``)."""

    def __init__(self, loop):
        self.loop, self.stages, self.jacobian = loop, 0, 0

    def __call__(self, t, y):
        self.stages += 1
        return self.loop.rhs(t, y)

    def jac(self, t, y, f0):
        """``(J, f_t)`` by one-sided differences (n + 1 evaluations)."""
        n = len(y)
        J = np.empty((n, n))
        for j in range(n):
            d = 1e-7 * max(1.0, abs(y[j]))
            yy = y.copy()
            yy[j] += d
            J[:, j] = (self.loop.rhs(t, yy) - f0) / d
        self.jacobian += n + 1
        return J, (self.loop.rhs(t + 1e-7, y) - f0) / 1e-7


def rosenbrock(f, y0, grid, rtol, atol, tab=None):
    """Integrate with the Rosenbrock method ``tab`` (None: MATLAB's ode23s, Shampine & Reichelt,
    SIAM J. Sci. Comput. 18, 1997, first same as last), a fresh Jacobian every step, steps landing
    on the sample grid. Returns ``(samples, accepted, rejected)``."""
    t, y, h, out, acc, rej = 0.0, y0.copy(), 1e-3, [y0.copy()], 0, 0
    f0 = f(t, y)
    q = 3 if tab is None else tab["order"]
    for t_next in grid[1:]:
        while t < t_next - 1e-12:
            J, ft = f.jac(t, y, f0)
            while True:
                hh = min(h, t_next - t)
                ynew, e, fnew = _step(f, t, y, f0, J, ft, hh, tab)
                sc = atol + rtol * np.maximum(abs(y), abs(ynew))
                err = float(np.sqrt(np.mean((e / sc) ** 2)))
                err = err if np.isfinite(err) else 1e10
                h = hh * min(5.0, max(0.2, 0.9 * err ** (-1.0 / q))) if err > 0 else 5 * hh
                if err <= 1:
                    t, y, acc = t + hh, ynew, acc + 1
                    f0 = fnew if fnew is not None else f(t, y)
                    break
                rej += 1
        out.append(y.copy())
    return np.array(out), acc, rej


def _step(f, t, y, f0, J, ft, h, tab):
    """One step: ``(y1, error estimate, f(t + h, y1) or None)``."""
    n = len(y)
    if tab is None:  # ode23s
        d, e32 = 1 / (2 + np.sqrt(2)), 6 + np.sqrt(2)
        lu = lu_factor(np.eye(n) - h * d * J)
        k1 = lu_solve(lu, f0 + h * d * ft)
        f1 = f(t + 0.5 * h, y + 0.5 * h * k1)
        k2 = lu_solve(lu, f1 - k1) + k1
        y1 = y + h * k2
        f2 = f(t + h, y1)
        k3 = lu_solve(lu, f2 - e32 * (k2 - f1) - 2 * (k1 - f0) + h * d * ft)
        return y1, h / 6 * (k1 - 2 * k2 + k3), f2
    lu = lu_factor(np.eye(n) / (h * tab["gamma"]) - J)
    K = np.zeros((len(tab["m"]), n))
    for i in range(len(K)):
        fi = f0 if i == 0 else f(t + tab["c"][i] * h, y + tab["a"][i, :i] @ K[:i])
        K[i] = lu_solve(lu, fi + tab["C"][i, :i] @ K[:i] / h + h * tab["d"][i] * ft)
    return y + tab["m"] @ K, tab["e"] @ K, None


ROSENBROCK_SECTION = (
    "## Coulomb ground: linearly implicit integrators "
    "(`python benchmarks/coulomb_ground.py --rosenbrock --write`)"
)


def rosenbrock_rows(seconds: float, write: bool) -> None:
    """DOP853 against Rosenbrock methods with an exact (finite-difference) Jacobian on the same run:
    steps, evaluations and the CM's error against DOP853 at rtol 1e-12; ``write``: into RESULTS.md."""
    loop, s0, grid = closed_loop(seconds)
    ref = loop.integrate(s0, seconds, grid, 1e-12, 1e-13, max_steps=500)[1]
    scale = np.linalg.norm(ref[-1, 6:8] - ref[0, 6:8])

    def error(S):
        return np.abs(S[:, 6:8] - ref[: len(S), 6:8]).max() / scale

    rows, base = [], None
    for rtol in (1e-6, 1e-8, 1e-10):
        _, S, _, _, info = loop.integrate(s0, seconds, grid, rtol, rtol / 10)
        base = info["nfev"] if rtol == 1e-8 else base
        rows.append((f"DOP853 (compiled){', default' if rtol == 1e-8 else ''}", rtol,
                     f"{info['n_steps']} ({info['n_rejected']})", info["nfev"], 0, error(S)))  # fmt: skip
    for name, tab, tols in (("ode23s (W-method, order 2)", None, (1e-6, 1e-7)),
                            ("Rodas3 (order 3)", rodas3(), (1e-6, 1e-8)),
                            ("Rodas4 (order 4)", rodas4(), (1e-6, 1e-8, 1e-9))):  # fmt: skip
        for rtol in tols:
            f = Counted(loop)
            S, acc, rej = rosenbrock(f, s0, grid, rtol, rtol / 10, tab)
            rows.append((name, rtol, f"{acc} ({rej})", f.stages, f.jacobian, error(S)))
            print(rows[-1], flush=True)
    for name in ("Radau", "BDF"):  # SciPy's implicit methods, with the same Jacobian
        for rtol in (1e-6, 1e-8):
            f = Counted(loop)
            jac = lambda t, y, f=f: f.jac(t, y, loop.rhs(t, y))[0]  # noqa: E731
            solver = getattr(scipy.integrate, name)(f, 0.0, s0, seconds, rtol=rtol, atol=rtol / 10, jac=jac)
            S, k, steps = np.empty((len(grid), len(s0))), 0, 0
            while solver.status == "running":
                solver.step()
                steps += 1
                j = np.searchsorted(grid, solver.t, side="right")
                if j > k:
                    S[k:j] = solver.dense_output()(grid[k:j]).T
                    k = j
            rows.append((f"SciPy {name}", rtol, f"{steps}", f.stages, f.jacobian, error(S)))
            print(rows[-1], flush=True)
    lines = [
        "| method | rtol | steps (rejected) | f in the stages | f in the Jacobians | CM error | "
        "stages / DOP853's default |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, rtol, steps, stages, jac, err in rows:
        lines.append(f"| {name} | {rtol:g} | {steps} | {stages} | {jac} | {err:.2g} | {stages / base:.2f} |")
    text = "\n".join(lines)
    print(text)
    if write:
        results = Path(__file__).with_name("RESULTS.md")
        old = results.read_text(encoding="utf-8")
        head, _, rest = old.partition(ROSENBROCK_SECTION)
        tail = rest.split("\n## ", 1)[1] if "\n## " in rest else None
        body = ROSENBROCK_INTRO.format(seconds=seconds, load=os.getloadavg()[0]) + "\n\n" + text
        new = f"{head.rstrip()}\n\n{ROSENBROCK_SECTION}\n\n{body}\n"
        results.write_text(new + (f"\n## {tail}" if tail else ""), encoding="utf-8")


ROSENBROCK_INTRO = """\
The robot above, {seconds:g} s. Each method's CM error is the largest coordinate error of the CM
over the samples from DOP853 at rtol 1e-12, divided by the CM's displacement; atol = rtol / 10.
The Rosenbrock methods are written out in NumPy in this script (their wall time means nothing):
a fresh finite-difference Jacobian of the whole closed loop at every step, steps landing on the
0.05 s sample grid. SciPy's Radau (order 5) and BDF (orders 1-5) get the same Jacobian when they
ask for one (their own reuse strategy; steps without rejections). The Rosenbrock methods'
evaluations in the stages are a lower bound on the cost of any compiled version of them, even
one whose Jacobian and linear solves were free. Load average {load:.1f}."""


# --- what Coulomb ground costs: per evaluation and against the tolerance ---------------------
@numba.njit
def _call_many(rhs, S, pp, pc, C, P, W, D, out, reps):  # pragma: no cover - compiled
    """``rhs`` at each state of ``S`` in turn, ``reps`` calls in all (compiled: no dispatch)."""
    acc = 0.0
    for k in range(reps):
        rhs(0.05 * k, S[k % S.shape[0]], pp, pc, C, P, W, D, out)
        acc += out[0]
    return acc


@numba.njit
def _tanh_many(v, eps, reps):  # pragma: no cover - compiled
    acc = 0.0
    for _ in range(reps):
        for i in range(v.shape[0]):
            acc += math.tanh(v[i] / eps)
    return acc


def _cpu(fn, repeat):
    """The median CPU time of ``repeat`` calls of ``fn``, s."""
    times = []
    for _ in range(repeat):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return statistics.median(times)


def evaluation_cost(repeat: int, reps: int = 100_000) -> list[str]:
    """One closed-loop evaluation, viscous and Coulomb, called from compiled code over the states
    of a 60 s run, and the share of its ``tanh`` calls, timed in turn over ``3 repeat`` rounds
    (medians, and the median of the rounds' Coulomb / viscous ratios); lines of text."""
    calls = {}
    for coulomb in (False, True):
        loop, s0, grid = closed_loop(60.0, coulomb)
        S = np.ascontiguousarray(loop.integrate(s0, 60.0, grid)[1])
        args = (
            loop._rhs.dispatcher,
            S,
            loop.pp,
            loop.pc,
            loop.C,
            loop.P,
            loop.work,
            loop.D,
            np.empty(S.shape[1]),
        )
        _call_many(*args, 100)  # compile
        calls[coulomb] = functools.partial(_call_many, *args, reps)
    n, nc, eps = loop.n_links, int(loop.pp[5]), loop.pp[8]
    v = np.linspace(-5 * eps, 5 * eps, 2 * n * nc)  # the 2 N tanh of each Coulomb term
    _tanh_many(v, eps, 10)
    calls["tanh"] = functools.partial(_tanh_many, v, eps, reps)
    times = {key: [] for key in calls}
    for _ in range(3 * repeat):
        for key, call in calls.items():
            times[key].append(_cpu(call, 1) / reps * 1e6)
    vis, cou, tanh = (statistics.median(times[key]) for key in (False, True, "tanh"))
    ratio = statistics.median(c / v for v, c in zip(times[False], times[True], strict=True))
    return [
        f"one evaluation, viscous ground: {vis:.3f} µs; Coulomb ground: {cou:.3f} µs ({ratio:.2f}x, "
        f"the median of the rounds' ratios)",
        f"  the {2 * n * nc} tanh(v / eps) of one Coulomb evaluation, timed alone: {tanh:.3f} µs "
        f"({100 * tanh / cou:.0f} % of it)",
    ]


def tolerance_rows(t_final: float, repeat: int, rtols=(1e-8, 1e-6, 1e-5, 1e-4, 1e-3)) -> list[str]:
    """For the viscous and the Coulomb robot at each of ``rtols`` (atol = rtol / 10; 1e-8 is the
    default): evaluations, steps, the integration's CPU time (``repeat`` rounds over all the runs
    in turn, so that the machine's load falls on all alike; medians), the CM's error against
    DOP853 at rtol 1e-11; markdown lines."""
    runs = []
    for coulomb in (False, True):
        loop, s0, grid = closed_loop(t_final, coulomb)
        ref = loop.integrate(s0, t_final, grid, 1e-11, 1e-12, max_steps=500)[1]
        moved = np.linalg.norm(ref[-1, -2:] - ref[0, -2:])
        for rtol in rtols:
            run = functools.partial(loop.integrate, s0, t_final, grid, rtol, rtol / 10)
            _, S, status, _, info = run()
            err = np.abs(S[:, -2:] - ref[: len(S), -2:]).max() if status == "completed" else math.nan
            runs.append((coulomb, rtol, run, info, err, err / moved, []))
    for _ in range(repeat):
        for *_, run, _, _, _, cpu in runs:
            cpu.append(_cpu(run, 1))
    cpu = {(coulomb, rtol): statistics.median(c) for coulomb, rtol, *_, c in runs}
    nfev = {(coulomb, rtol): info["nfev"] for coulomb, rtol, _, info, *_ in runs}
    rows = []
    for coulomb, rtol, _, info, err, rel, _ in runs:
        name = "+ Coulomb, default smoothing" if coulomb else "viscous only"
        c = cpu[coulomb, rtol]
        rows.append(f"| {name} | {rtol:g}{' (default)' if rtol == 1e-8 else ''} | {info['nfev']} | "
                    f"{info['nfev'] / nfev[False, 1e-8]:.2f} | {info['n_steps']} | {info['n_rejected']} | "
                    f"{c:.3f} | {c / cpu[False, 1e-8]:.2f} | {c / cpu[False, rtol]:.2f} | {err:.2g} | "
                    f"{rel:.1e} |")  # fmt: skip
    head = ["| ground | rtol | evaluations | x viscous default | accepted steps | rejected | CPU (s) | "
            "x viscous default | x viscous, same rtol | CM error (m) | CM error / CM displacement |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
    return head + rows


TOLERANCE_SECTION = (
    "### Coulomb ground: cost per evaluation and against the tolerance "
    "(`python benchmarks/coulomb_ground.py --only-tolerance --write`)"
)

TOLERANCE_INTRO = """\
The robot above, {t_final:g} s, compiled DOP853, atol = rtol / 10. CPU time of the integration
(`CompiledLoop.integrate`, no outputs), median of {repeat} rounds over all the runs in turn; the
CM error is the largest coordinate error of the CM over the 0.05 s samples against DOP853 at
rtol 1e-11 / atol 1e-12 of the same law (the CM moves about 60 m). One evaluation: the compiled
closed loop called from compiled code at the states of a 60 s run (no dispatch), medians of
3 x {repeat} rounds that time the two and the `tanh` alone in turn. The whole run: `simulate()`
(outputs and metrics included), the two robots in turn, medians of {repeat}. Load average {load}
on 2 cores. Evaluations and steps are exact; the CPU times move by tens of percent with the
machine's load (the ratios less)."""


def whole_runs(t_final: float, repeat: int) -> str:
    """The CPU time of ``simulate()`` of the viscous and the Coulomb robot, in turn; one line."""
    runs = {coulomb: scenario(t_final, coulomb) for coulomb in (False, True)}
    cpu = {False: [], True: []}
    for _ in range(repeat):
        for coulomb, s in runs.items():
            start = time.process_time()
            simulate(s)
            cpu[coulomb].append(time.process_time() - start)
    v, c = statistics.median(cpu[False]), statistics.median(cpu[True])
    return f"whole run, {t_final:g} s: viscous {v:.3f} s CPU, Coulomb {c:.3f} s CPU ({c / v:.2f}x)"


def write_section(section: str, body: str) -> None:
    """Replace (or append) ``section`` and its text in RESULTS.md, up to the next heading of
    the same or a higher level."""
    results = Path(__file__).with_name("RESULTS.md")
    old = results.read_text(encoding="utf-8")
    level = section.split(" ", 1)[0]
    if section not in old:
        anchor = "\n## Coulomb ground: linearly implicit integrators"
        head, _, rest = old.partition(anchor)
        results.write_text(
            f"{head.rstrip()}\n\n{section}\n\n{body}\n\n{anchor.lstrip()}{rest}", encoding="utf-8"
        )
        return
    head, _, rest = old.partition(section)
    marks = [i for i in (rest.find("\n## "), rest.find(f"\n{level} ")) if i >= 0]
    tail = rest[min(marks) :] if marks else ""
    results.write_text(f"{head.rstrip()}\n\n{section}\n\n{body}\n{tail}", encoding="utf-8")


def tolerance_part(t_final: float, repeat: int, write: bool) -> None:
    """``--only-tolerance``: the evaluation cost and the tolerance table (``write``: into RESULTS.md)."""
    load = os.getloadavg()[0]
    simulate(scenario(1.0, True))  # compile
    simulate(scenario(1.0, False))
    lines = [*evaluation_cost(repeat), whole_runs(t_final, repeat)]
    print("\n".join(lines), flush=True)
    table = tolerance_rows(t_final, repeat)
    text = "\n".join(table)
    print(text)
    if write:
        loads = sorted((load, os.getloadavg()[0]))
        span = f"{loads[0]:.1f}-{loads[1]:.1f}"
        intro = TOLERANCE_INTRO.format(t_final=t_final, repeat=repeat, load=span)
        write_section(
            TOLERANCE_SECTION, intro + "\n\n" + "\n".join(f"- {x.strip()}" for x in lines) + "\n\n" + text
        )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--t-final", type=float, default=600.0)
    p.add_argument("--moreau-seconds", type=float, default=60.0)
    p.add_argument("--error-seconds", type=float, default=20.0)
    p.add_argument("--only-stepped", action="store_true", help="the viscous run and the fixed-step rows only")
    p.add_argument(
        "--only-default", action="store_true", help="the viscous and the default Coulomb runs only"
    )
    p.add_argument("--rosenbrock", action="store_true", help="only DOP853 against Rosenbrock methods")
    p.add_argument("--only-tolerance", action="store_true",
                   help="only the cost of one evaluation and the runs at rtol 1e-8 ... 1e-4")  # fmt: skip
    p.add_argument("--write", action="store_true",
                   help="with --rosenbrock or --only-tolerance: its table into RESULTS.md")  # fmt: skip
    p.add_argument("--smoothing", type=float, nargs="*", default=[0.1, 0.03, 0.01, 0.003, 0.001])
    args = p.parse_args()
    if args.rosenbrock:
        rosenbrock_rows(args.error_seconds, args.write)
        return
    if args.only_tolerance:
        tolerance_part(args.t_final, args.repeat, args.write)
        return
    simulate(scenario(1.0, True))  # compile
    simulate(scenario(1.0, False))
    load = os.getloadavg()[0]
    s_viscous = scenario(args.t_final, False)
    base, viscous = timed(s_viscous, args.repeat)
    print(
        f"viscous ground: {base:.3f} s wall, {CPU[id(s_viscous)]:.3f} s CPU  (engine "
        f"{viscous.metadata['engine']}, x_final = {viscous.x[-1, -2]:.3f} m; load {load:.1f})"
    )
    if args.only_stepped:
        stepped_rows(args.t_final, args.error_seconds, args.repeat, base)
        return
    s_default = scenario(args.t_final, True)
    wall, default = timed(s_default, args.repeat)
    cpu = CPU[id(s_default)]
    print(
        f"Coulomb, default smoothing: {wall:.3f} s wall = {wall / base:.2f} x viscous, {cpu:.3f} s CPU = "
        f"{cpu / CPU[id(s_viscous)]:.2f} x viscous (engine {default.metadata['engine']}, "
        f"x_final = {default.x[-1, -2]:.3f} m; load {os.getloadavg()[0]:.1f})"
    )
    print(f"  {default.metadata['ground']}")
    if args.only_default:
        return
    for eps in args.smoothing:
        w, r = timed(scenario(args.t_final, True, eps), args.repeat)
        print(
            f"Coulomb, smoothing {eps:g} m/s: {w:.3f} s = {w / base:.2f} x viscous "
            f"(x_final = {r.x[-1, -2]:.3f} m)"
        )
    s = scenario(args.moreau_seconds, True, method="moreau")
    simulate(scenario(0.1, True, method="moreau"))
    w, r = timed(s, args.repeat)
    scaled = w * args.t_final / args.moreau_seconds
    print(f"Coulomb exact (moreau, 1 ms steps, {r.metadata['engine_reason'].split(', ')[-1]}): {w:.2f} s for "
          f"{args.moreau_seconds:g} s simulated, {scaled:.1f} s scaled to {args.t_final:g} s = "
          f"{scaled / base:.1f} x viscous (status {r.status}, CM moved "
          f"{np.linalg.norm(r.x[-1, -2:] - r.x[0, -2:]):.3g} m)")  # fmt: skip
    stepped_rows(args.t_final, args.error_seconds, args.repeat, base)


if __name__ == "__main__":
    main()
