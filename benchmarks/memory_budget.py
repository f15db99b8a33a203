"""The memory estimate of ``snakepath.sim.budget`` against the measured peak of ``snakepath run``.

Usage::

    python benchmarks/memory_budget.py

Each case runs ``snakepath run`` in a fresh process and reads its peak resident memory
(``ru_maxrss``); the per-sample cost is the difference between a long and a short run of the
same robot over the difference in samples, set against ``run_budget``'s bytes per sample. The
extremes: a small ``sample_dt`` (N = 4, 1e-4 s) and many links (N = 200, 1000).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

from snakepath import Scenario
from snakepath.sim.budget import run_budget

CASES = [  # name, links, short t_final, long t_final, sample_dt
    ("sample_dt = 1e-4", 4, 10.0, 20.0, 1e-4),
    ("200 links", 200, 1.0, 20.0, 0.01),
    ("1000 links", 1000, 0.05, 2.0, 0.01),
]
CHILD = (
    "import resource, sys; from snakepath.cli import main; main(sys.argv[1:]); "
    "print('PEAK', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
)


def peak_bytes(n_links: int, t_final: float, sample_dt: float, folder: Path) -> int:
    """Peak resident memory of ``snakepath run`` on the paper's scenario with these settings."""
    data = Scenario.paper().to_dict()
    data["robot"]["n_links"] = n_links
    data["simulation"].update(t_final=t_final, sample_dt=sample_dt)
    path = folder / f"n{n_links}-t{t_final:g}.toml"
    path.write_text(Scenario.from_dict(data).to_toml())
    out = folder / f"out-{path.stem}"
    proc = subprocess.run([sys.executable, "-c", CHILD, "run", str(path), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, env=os.environ.copy())  # fmt: skip
    line = next(x for x in proc.stdout.splitlines() if x.startswith("PEAK"))
    return int(line.split()[1]) * 1024  # kB on Linux


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for name, n, short, long, dt in CASES:
            a, b = peak_bytes(n, short, dt, Path(tmp)), peak_bytes(n, long, dt, Path(tmp))
            samples = run_budget(long, dt, n, 5).n_samples - run_budget(short, dt, n, 5).n_samples
            measured = (b - a) / samples
            estimate = run_budget(long, dt, n, 5).bytes / run_budget(long, dt, n, 5).n_samples
            print(f"{name}: measured {measured / 1e3:.3g} kB a sample, estimate {estimate / 1e3:.3g} kB "
                  f"({estimate / measured:.2f} x)")  # fmt: skip


if __name__ == "__main__":
    main()
