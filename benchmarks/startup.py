"""Start-up of the ``snakepath`` command and of the first run, each in fresh processes.

Usage: ``python benchmarks/startup.py [--repeat 5] [--cold-repeat 1] [--write]``.

Every measure is the wall time of a whole process (``subprocess`` start to exit), the median
of ``--repeat`` processes: ``snakepath --help``, ``snakepath scenarios``, ``snakepath run
--check paper``, ``python -c "import snakepath"``, ``snakepath reproduce`` with a warm cache,
and ``snakepath reproduce`` with a new, empty cache folder each time (``SNAKEPATH_CACHE_DIR``,
``--cold-repeat`` processes: each compiles every kernel the run calls). ``--write`` puts the
table into benchmarks/RESULTS.md (section "Start-up of the command"). Run it on an idle
machine; the load average is printed with the table.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Start-up of the command (`python benchmarks/startup.py`)"


def _env(cache: str) -> dict:
    path = os.pathsep.join(filter(None, [str(ROOT / "src"), os.environ.get("PYTHONPATH")]))
    return dict(os.environ, PYTHONPATH=path, SNAKEPATH_CACHE_DIR=cache, MPLBACKEND="Agg")


def _time(argv: list[str], env: dict, cwd: str) -> float:
    start = time.perf_counter()
    subprocess.run(argv, env=env, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def measure(repeat: int, cold_repeat: int) -> list[tuple[str, list[float]]]:
    """Wall times of each measure, in seconds.

    Parameters
    ----------
    repeat : int
        Processes per measure.
    cold_repeat : int
        Processes of the empty-cache ``reproduce`` (each compiles).

    Returns
    -------
    list of (str, list of float)
        Measure name and its times.
    """
    cli = [sys.executable, "-m", "snakepath"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        warm = str(Path(tmp) / "warm")
        env = _env(warm)
        subprocess.run([*cli, "warmup"], env=env, cwd=tmp, check=True, capture_output=True)
        light = {
            "`snakepath --help`": [*cli, "--help"],
            "`snakepath scenarios`": [*cli, "scenarios"],
            "`snakepath run --check paper`": [*cli, "run", "--check", "paper"],
            '`python -c "import snakepath"`': [sys.executable, "-c", "import snakepath"],
            "`snakepath reproduce`, warm cache (figures included)": [*cli, "reproduce", "--out", "out"],
        }
        for name, argv in light.items():
            rows.append((name, [_time(argv, env, tmp) for _ in range(repeat)]))
        cold = []
        for k in range(cold_repeat):
            cold.append(_time([*cli, "reproduce", "--out", "out"], _env(str(Path(tmp) / f"cold{k}")), tmp))
        rows.append(("first `snakepath reproduce`, empty cache (compiles; figures included)", cold))
    return rows


def table(rows) -> str:
    """The rows as a Markdown table (median, min, max).

    Parameters
    ----------
    rows : list of (str, list of float)

    Returns
    -------
    str
    """
    lines = ["| measure (whole process) | median (s) | min-max (s) | processes |", "|---|---:|---:|---:|"]
    for name, times in rows:
        lines.append(
            f"| {name} | {statistics.median(times):.2f} | {min(times):.2f}-{max(times):.2f} | {len(times)} |"
        )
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
    parser.add_argument("--cold-repeat", type=int, default=1)
    parser.add_argument("--write", action="store_true", help="update benchmarks/RESULTS.md")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    text = table(measure(args.repeat, args.cold_repeat))
    note = f"Load average at the start: {load:.1f} on {os.cpu_count()} cores."
    print(text + "\n\n" + note)
    if args.write:
        results = ROOT / "benchmarks" / "RESULTS.md"
        old = results.read_text(encoding="utf-8")
        head = old.split(SECTION)[0].rstrip("\n")
        tail = old.split(SECTION)[1].split("\n## ", 1) if SECTION in old else ["", ""]
        rest = "\n\n## " + tail[1] if len(tail) > 1 else ""
        results.write_text(f"{head}\n\n{SECTION}\n\n{text}\n\n{note}\n{rest}", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
