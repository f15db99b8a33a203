"""simulate_many: 200 paper-scenario runs of 60 s on 1 and 2 worker processes.

Usage::

    python benchmarks/many_runs.py [--runs 200] [--t-final 60] [--repeats 3]

Each scenario differs in its initial offset so no two runs are the same. Prints a markdown
table of median wall times and the speed-up; the machine is shared, so expect noise.
"""

from __future__ import annotations

import argparse
import statistics
import time

from snakepath import Scenario
from snakepath.sweep import simulate_many


def scenarios(runs: int, t_final: float) -> list[Scenario]:
    base = Scenario.paper().to_dict()
    out = []
    for k in range(runs):
        data = {**base, "name": f"offset-{k}", "initial": {**base["initial"], "p": [0.0, 0.5 + k / runs]},
                "simulation": {**base["simulation"], "t_final": t_final}}  # fmt: skip
        out.append(Scenario.from_dict(data))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--t-final", type=float, default=60.0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    batch = scenarios(args.runs, args.t_final)
    simulate_many(batch[:2], workers=1)  # load the Numba cache in this process first
    rows = []
    times = {}
    for workers in (1, 2):
        samples = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            results = simulate_many(batch, workers=workers)
            samples.append(time.perf_counter() - start)
            assert all(r.ok for r in results), [r for r in results if not r.ok][:1]
        times[workers] = statistics.median(samples)
        rows.append((workers, times[workers], min(samples), max(samples)))
    print(f"## simulate_many: {args.runs} paper-scenario runs of {args.t_final:g} s\n")
    print("| workers | median wall (s) | min (s) | max (s) | speed-up vs 1 |")
    print("|---:|---:|---:|---:|---:|")
    for workers, med, lo, hi in rows:
        print(f"| {workers} | {med:.2f} | {lo:.2f} | {hi:.2f} | {times[1] / med:.2f}x |")


if __name__ == "__main__":
    main()
