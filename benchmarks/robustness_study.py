"""snakepath robustness: wall time of the 75-cell grid (c_t, c_n scales {0.3, 0.5, 1, 2, 3}^2 x
mass {0.8, 1, 1.2}) x the controllers x 300 s, on local processes.

Usage::

    python benchmarks/robustness_study.py [--controllers vhc,vhc-robust,classic-los] [--workers 2]
        [--repeats 2]

Each repeat runs the real command into a fresh folder (so nothing comes from a run store),
after one short run that loads the compiled kernels' cache. Prints a markdown table of the wall
times and each controller's % bounded / % converged; the machine may be shared, so expect noise.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import statistics
import tempfile
import time
from pathlib import Path

from snakepath.cli import main as snakepath


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controllers", default="vhc,vhc-robust,classic-los")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args(argv)
    common = ["robustness", "--controllers", args.controllers, "--samples", "0", "--coulomb", "none",
              "--friction-step", "none", "--quiet", "--workers", str(args.workers)]  # fmt: skip
    walls, summary, runs = [], {}, 0
    with tempfile.TemporaryDirectory() as tmp:
        with contextlib.redirect_stdout(io.StringIO()):
            snakepath([*common, "--grid", "1", "--masses", "1", "--t-final", "2", "--out", f"{tmp}/warm"])
            for k in range(args.repeats):
                out = Path(tmp) / f"run{k}"
                start = time.perf_counter()
                snakepath([*common, "--out", str(out)])
                walls.append(time.perf_counter() - start)
                document = json.loads((out / "robustness.json").read_text())
                summary, runs = document["summary"], document["study"]["runs"]
    print(f"## snakepath robustness: {runs} runs of 300 s ({args.workers} workers)\n")
    print("| median wall [s] | min [s] | max [s] |")
    print("|---|---|---|")
    print(f"| {statistics.median(walls):.1f} | {min(walls):.1f} | {max(walls):.1f} |\n")
    print("| controller | grid: bounded [%] | grid: converged [%] | nominal: converged at [s] |")
    print("|---|---|---|---|")
    for controller, s in summary.items():
        nominal = s["nominal_converged_at_s"]
        shown = f"{nominal:.1f}" if nominal is not None else "—"
        print(f"| {controller} | {s['grid_bounded_pct']:.0f} | {s['grid_converged_pct']:.0f} | {shown} |")


if __name__ == "__main__":
    main()
