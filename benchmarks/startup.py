"""Start-up of the ``snakepath`` command, of the first run and of a sweep's workers, each in
fresh processes, against the targets.

Usage: ``python benchmarks/startup.py [--repeat 5] [--cold-repeat 5] [--sweep-repeat 5] [--only ROWS]
[--write]`` (``--cold-repeat 0`` or ``--sweep-repeat 0`` leaves that row out).

Every time is the wall time of a whole process (``subprocess`` start to exit), the median of
``--repeat`` processes: ``snakepath --help``, ``snakepath scenarios``, ``snakepath run --check
paper``, ``python -c "import snakepath"`` and ``snakepath reproduce`` with a warm cache; then
``snakepath reproduce`` as after a fresh install, each process with a new, empty cache folder
(``SNAKEPATH_CACHE_DIR`` and ``NUMBA_CACHE_DIR``, ``--cold-repeat`` processes, each compiling
every kernel the run calls); then the worker start-up share of a 100-run sweep of the paper
scenario on 2 worker processes (warm cache, ``--sweep-repeat`` sweeps): the sweep's wall time
minus the runs' own time shared by the workers (the first run of each worker counted at the
median run's time: its cache load is start-up), over the wall time.

It prints one table (median, min-max, target, pass or fail) with the load average, and with
``--write`` puts it into benchmarks/RESULTS.md (section "Start-up of the command"). ``--only
cold,sweep`` measures those rows only (keys: ``help``, ``scenarios``, ``check``, ``import``,
``warm``, ``cold``, ``sweep``); ``--write`` then replaces them in the table and keeps the others
with their note. The targets hold on an idle machine; on a loaded one only the ratios between
rows mean much.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Start-up of the command (`python benchmarks/startup.py`)"
SWEEP_RUNS, SWEEP_WORKERS = 100, 2

HELP = "`snakepath --help`"
SCENARIOS = "`snakepath scenarios`"
CHECK = "`snakepath run --check paper`"
IMPORT = '`python -c "import snakepath"`'
WARM = "`snakepath reproduce`, warm cache (figures included)"
COLD = "first `snakepath reproduce` after the install, empty cache (compiles; figures included)"
SWEEP = f"worker start-up, share of a {SWEEP_RUNS}-run sweep on {SWEEP_WORKERS} workers (warm cache)"
#: the targets: seconds, a share for the sweep
TARGETS = {HELP: 0.3, SCENARIOS: 0.4, CHECK: 0.8, IMPORT: 0.25, WARM: 2.0, COLD: 8.0, SWEEP: 0.10}
#: the ``--only`` keys of the rows
KEYS = {"help": HELP, "scenarios": SCENARIOS, "check": CHECK, "import": IMPORT, "warm": WARM, "cold": COLD,
        "sweep": SWEEP}  # fmt: skip

#: the sweep, in a fresh process: prints the wall time and each run's own time as JSON
SWEEP_SCRIPT = f"""
import json, time
from snakepath import Scenario
from snakepath.sweep import simulate_many

data = Scenario.paper().to_dict()
scenarios = [
    Scenario.from_dict({{**data, "initial": {{**data["initial"], "p": [0.0, 0.5 + 0.01 * k]}}}})
    for k in range({SWEEP_RUNS})
]
seconds = [0.0] * len(scenarios)

def keep(i, result, s):
    seconds[i] = s

start = time.perf_counter()
results = simulate_many(scenarios, workers={SWEEP_WORKERS}, on_result=keep)
wall = time.perf_counter() - start
assert all(r.status == "completed" for r in results), [r.status for r in results]
print(json.dumps({{"wall": wall, "seconds": seconds}}))
"""


#: Numba's own first use in a fresh process, each part timed (the floor of a worker's start-up)
FIRST_USE_SCRIPT = """
import json, time
import numpy
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
import scipy.linalg  # what Numba's BLAS check imports when its registries load
t2 = time.perf_counter()
from numba.core.registry import cpu_target
cpu_target.target_context.refresh()
t3 = time.perf_counter()
print(json.dumps({"numba": t1 - t0, "scipy.linalg": t2 - t1, "registries": t3 - t2}))
"""


def _env(cache: str, pycache: str) -> dict:
    """The environment of a measured process: the package from this checkout, the kernels'
    cache in ``cache``, and the bytecode of the package in ``pycache`` as an installed package
    has it (``pip install`` compiles it; without it every process would compile the sources)."""
    path = os.pathsep.join(filter(None, [str(ROOT / "src"), os.environ.get("PYTHONPATH")]))
    env = dict(
        os.environ, PYTHONPATH=path, SNAKEPATH_CACHE_DIR=cache, NUMBA_CACHE_DIR=cache, MPLBACKEND="Agg",
        PYTHONPYCACHEPREFIX=pycache,
    )  # fmt: skip
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def _time(argv: list[str], env: dict, cwd: str) -> float:
    start = time.perf_counter()
    subprocess.run(argv, env=env, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def startup_share(wall: float, seconds: list[float], workers: int = SWEEP_WORKERS) -> float:
    """The share of a sweep's wall time its workers spent starting rather than running.

    Parameters
    ----------
    wall : float
        Wall time of the sweep, s.
    seconds : list of float
        Each run's own time in its worker, s, in input order (the first ``workers`` runs are
        the workers' first).
    workers : int
        Worker processes.

    Returns
    -------
    float
        ``(wall - busy / workers) / wall``, ``busy`` the runs' time with each worker's first
        run counted at the median of the others.
    """
    steady = statistics.median(seconds[workers:])
    busy = sum(seconds[workers:]) + workers * steady
    return max(0.0, wall - busy / workers) / wall


#: the parts of Numba's first use in a fresh process and each worker's share of the sweep's
#: runs, s (filled by :func:`measure` with the sweep row)
FLOOR: dict[str, list[float]] = {"runs per worker": []}


def floor_note() -> str:
    """The sweep's start-up floor in words: what Numba's first use in a fresh process costs
    against the runs each worker does ("" before the sweep row is measured).

    Returns
    -------
    str
    """
    if not FLOOR["runs per worker"] or len(FLOOR) < 2:
        return ""
    med = {part: statistics.median(values) for part, values in FLOOR.items()}
    runs = med.pop("runs per worker")
    first = sum(med.values())
    parts = ", ".join(f"{part} {value:.2f} s" for part, value in med.items())
    return (
        f"The sweep's floor: Numba's own first use in a fresh process (medians of {len(FLOOR['numba'])}) "
        f"is {first:.2f} s ({parts}), against {runs:.2f} s of runs per worker; a worker that "
        f"starts from nothing spends at least {100 * first / (first + runs):.1f} % of the sweep starting, "
        "before any kernel of the package is loaded."
    )


def measure(repeat: int, cold_repeat: int, sweep_repeat: int, only=None) -> list[tuple[str, list[float]]]:
    """Each measure's values: whole-process wall times in s, the sweep's start-up share.

    Parameters
    ----------
    repeat : int
        Processes per light measure (and of the warm ``reproduce``).
    cold_repeat : int
        Processes of the empty-cache ``reproduce`` (each compiles).
    sweep_repeat : int
        Sweeps.
    only : collection of str, optional
        The names of the rows to measure (default: every row).

    Returns
    -------
    list of (str, list of float)
        Measure name and its values.
    """
    cli = [sys.executable, "-m", "snakepath"]
    rows = []
    wanted = set(TARGETS) if only is None else set(only)
    with tempfile.TemporaryDirectory() as tmp:
        warm, pycache = str(Path(tmp) / "warm"), str(Path(tmp) / "pycache")
        env = _env(warm, pycache)
        if wanted - {COLD}:
            subprocess.run([*cli, "warmup"], env=env, cwd=tmp, check=True, capture_output=True)
            subprocess.run(
                [*cli, "reproduce", "--out", "out"], env=env, cwd=tmp, check=True, capture_output=True
            )
        light = {
            HELP: [*cli, "--help"],
            SCENARIOS: [*cli, "scenarios"],
            CHECK: [*cli, "run", "--check", "paper"],
            IMPORT: [sys.executable, "-c", "import snakepath"],
            WARM: [*cli, "reproduce", "--out", "out", "--force"],
        }
        for name, argv in light.items():
            if name in wanted:
                rows.append((name, [_time(argv, env, tmp) for _ in range(repeat)]))
        cold = []
        for k in range(cold_repeat if COLD in wanted else 0):
            fresh = str(Path(tmp) / f"cold{k}")
            cold.append(_time([*cli, "reproduce", "--out", f"out{k}"], _env(fresh, pycache), tmp))
        if cold:
            rows.append((COLD, cold))
        shares = []
        for _ in range(sweep_repeat if SWEEP in wanted else 0):
            out = subprocess.run(
                [sys.executable, "-c", SWEEP_SCRIPT],
                env=env,
                cwd=tmp,
                check=True,
                capture_output=True,
                text=True,
            )
            sweep = json.loads(out.stdout.strip().splitlines()[-1])
            shares.append(startup_share(sweep["wall"], sweep["seconds"]))
            FLOOR["runs per worker"].append(sum(sweep["seconds"][SWEEP_WORKERS:]) / SWEEP_WORKERS)
        if shares:
            rows.append((SWEEP, shares))
            for _ in range(repeat):
                out = subprocess.run(
                    [sys.executable, "-c", FIRST_USE_SCRIPT], env=env, cwd=tmp, check=True,
                    capture_output=True, text=True,
                )  # fmt: skip
                for part, value in json.loads(out.stdout.strip().splitlines()[-1]).items():
                    FLOOR.setdefault(part, []).append(value)
    return rows


def _fmt(name: str, value: float) -> str:
    return f"{100 * value:.1f} %" if name == SWEEP else f"{value:.2f} s"


def table(rows) -> str:
    """The rows as a Markdown table: median, min-max, target and whether the median meets it.

    Parameters
    ----------
    rows : list of (str, list of float or str)
        Measure name and its values, or the row's Markdown line as written before.

    Returns
    -------
    str
    """
    lines = [
        "| measure (whole process) | median | min-max | n | target | |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for name, values in rows:
        if isinstance(values, str):  # a row kept from the table already written
            lines.append(values)
            continue
        median, target = statistics.median(values), TARGETS[name]
        span = f"{_fmt(name, min(values))} - {_fmt(name, max(values))}"
        verdict = "pass" if median <= target else "FAIL"
        cells = [name, _fmt(name, median), span, str(len(values)), f"<= {_fmt(name, target)}", verdict]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> int:
    """Measure, print and optionally write the table.

    Returns
    -------
    int
        Exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--cold-repeat", type=int, default=5)
    parser.add_argument("--sweep-repeat", type=int, default=5)
    parser.add_argument("--only", help="comma-separated rows to measure: " + ",".join(KEYS))
    parser.add_argument("--write", action="store_true", help="update benchmarks/RESULTS.md")
    args = parser.parse_args()
    only = None
    if args.only:
        unknown = set(args.only.split(",")) - set(KEYS)
        if unknown:
            parser.error(f"--only: unknown rows {sorted(unknown)} (known: {', '.join(KEYS)})")
        only = [KEYS[k] for k in args.only.split(",")]
    before = os.getloadavg()
    rows = measure(args.repeat, args.cold_repeat, args.sweep_repeat, only)
    after = os.getloadavg()
    measured = "" if only is None else " (rows " + ", ".join(name for name, _ in rows) + ")"
    day = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    note = (
        f"Load average (1 min) {before[0]:.1f} at the start, {after[0]:.1f} at the end{measured}, on "
        f"{os.cpu_count()} cores; Python {sys.version.split()[0]}, {day}."
    )
    floor = floor_note()
    if floor:
        note = f"{floor}\n\n{note}"
    print(table(rows) + "\n\n" + note)
    if args.write:
        results = ROOT / "benchmarks" / "RESULTS.md"
        old = results.read_text(encoding="utf-8")
        head, _, rest = old.partition(SECTION)
        body, sep, tail = rest.partition("\n## ")
        if only is not None:  # keep the rows not measured now, and the notes written with them
            done = dict(rows)
            kept = [line for line in body.splitlines() if line.startswith("| ")]
            by_name = {line.split(" | ")[0][2:]: line for line in kept}  # the header too: not in TARGETS
            rows = [
                (name, done.get(name, by_name.get(name)))
                for name in TARGETS
                if name in done or name in by_name
            ]
            notes = [
                line
                for line in body.strip().splitlines()
                if line and not line.startswith("|") and not (floor and line.startswith("The sweep's floor"))
            ]
            note = "\n\n".join([*notes, note])
        new = f"{head.rstrip()}\n\n{SECTION}\n\n{table(rows)}\n\n{note}\n"
        results.write_text(new + (f"\n## {tail}" if sep else ""), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
