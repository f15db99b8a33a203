"""The compiled path kernels (:mod:`snakepath.paths.kernels`): cost per call and start-up.

Usage::

    python benchmarks/path_kernels.py [--quick]

Prints three tables (medians over repeats; the machine is shared, expect noise):

* per call from compiled code: ``path_project`` tracking a point 0.1 m off the path with
  the previous ``s`` as hint (what a closed loop does), ``path_project`` without a hint
  (global search, once per run) and ``path_eval``, each from inside a compiled loop;
* per call from Python: ``path.project(p, s_hint)`` of the frozen path objects (kernel call
  plus the ``Projection``), beside the same call on the Python classes they replaced
  (``tests/path_reference.py``), which is what a readable-engine run pays per evaluation;
* start-up in fresh interpreters: ``import snakepath.paths``, then the first ``project`` /
  ``frame`` / ``sample`` on one path of each kind, with an empty Numba cache (compiles) and
  again with that cache (loads it).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

from snakepath.paths import Circle, CubicSplinePath, CustomPath, Polyline, StraightLine, kernels  # noqa: E402


def _paths():
    u = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    waist = np.c_[3 * np.cos(u), 1.5 * np.sin(u) * (0.1 + np.cos(u) ** 2)]
    return {
        "line": ("StraightLine", ((0.0, 0.0), 0.3), {}),
        "circle": ("Circle", ((0.0, 0.0), 2.0), {}),
        "arc": ("Circle", ((0.0, 0.0), 2.0), {"sweep": 2.0}),
        "polyline (closed, 5 corners)": (
            "Polyline",
            ([[0, 0], [6, 0], [6, 4], [2, 6], [-1, 3]],),
            {"corner_radius": 1.0, "closed": True},
        ),
        "spline (closed, 200 points)": ("CubicSplinePath", (waist,), {"closed": True, "search_window": 0.5}),
        "custom (figure eight, 1000 samples)": (
            "CustomPath",
            (lambda v: (3 * math.sin(v), 1.5 * math.sin(2 * v)), 0.0, 2 * math.pi),
            {"closed": True},
        ),
    }


NEW = {"StraightLine": StraightLine, "Circle": Circle, "Polyline": Polyline}
NEW |= {"CubicSplinePath": CubicSplinePath, "CustomPath": CustomPath}


@numba.njit
def _track(P, points, repeat):
    s_sum = 0.0
    for _ in range(repeat):
        s = 0.0
        for i in range(points.shape[0]):
            s, e, g, k, dk = kernels.path_project(P, points[i, 0], points[i, 1], s, True)
            s_sum += e
    return s_sum


@numba.njit
def _global(P, points, repeat):
    total = 0.0
    for _ in range(repeat):
        for i in range(points.shape[0]):
            total += kernels.path_project(P, points[i, 0], points[i, 1], 0.0, False)[1]
    return total


@numba.njit
def _eval(P, s_values, repeat):
    total = 0.0
    for _ in range(repeat):
        for i in range(s_values.shape[0]):
            total += kernels.path_eval(P, s_values[i])[0]
    return total


def _median_per_call(fn, args, calls, repeats=5):
    fn(*args[:-1], 1)  # compile
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t)
    return float(np.median(times)) / calls


def _track_points(path):
    top = 2.0 * path.length if math.isfinite(path.length) else 20.0
    s = np.linspace(0.0, top, 400)
    rows = []
    for v in s:
        x, y, g, _, _ = path._eval(v)
        rows.append((x - 0.1 * math.sin(g), y + 0.1 * math.cos(g)))
    return s, np.array(rows)


def compiled_table(quick):
    rows = []
    for name, (kind, args, kwargs) in _paths().items():
        path = NEW[kind](*args, **kwargs)
        P = path.pack()
        s, pts = _track_points(path)
        rep = 20 if quick else 100
        t_track = _median_per_call(_track, (P, pts, rep), rep * len(pts))
        t_eval = _median_per_call(_eval, (P, s, rep * 4), rep * 4 * len(s))
        few = pts[:: 40 if quick else 10]
        t_global = _median_per_call(_global, (P, few, 1), len(few))
        rows.append((name, t_track * 1e6, t_global * 1e6, t_eval * 1e6))
    print("## Per call from compiled code (µs)\n")
    print("| path | path_project, hint (tracking) | path_project, no hint (global) | path_eval |")
    print("|---|---:|---:|---:|")
    for name, a, b, c in rows:
        print(f"| {name} | {a:.3f} | {b:.1f} | {c:.3f} |")
    print()


def python_table(quick):
    sys.path.insert(0, str(ROOT / "tests"))
    try:
        import path_reference as ref
    except ImportError:
        ref = None
    print("## Per call from Python: `path.project(p, s_hint)` (µs)\n")
    print("| path | frozen path (kernel) | Python class it replaced | ratio |")
    print("|---|---:|---:|---:|")
    for name, (kind, args, kwargs) in _paths().items():
        path = NEW[kind](*args, **kwargs)
        _, pts = _track_points(path)
        pts = pts[:: 8 if quick else 2]
        results = []
        for impl in [path] + ([getattr(ref, kind)(*args, **kwargs)] if ref else []):
            impl.project(pts[0], 0.0)
            t = time.perf_counter()
            hint = 0.0
            for p in pts:
                hint = impl.project(p, hint).s
            results.append((time.perf_counter() - t) / len(pts) * 1e6)
        old = f"{results[1]:.1f}" if len(results) > 1 else "-"
        ratio = f"{results[1] / results[0]:.0f}x" if len(results) > 1 else "-"
        print(f"| {name} | {results[0]:.2f} | {old} | {ratio} |")
    print()


START = r"""
import json, math, time
t0 = time.perf_counter()
import snakepath.paths as sp
t_import = time.perf_counter() - t0
paths = [sp.StraightLine(), sp.Circle((0.0, 0.0), 2.0),
         sp.Polyline([[0, 0], [4, 0], [4, 3]], corner_radius=1.0),
         sp.CubicSplinePath([[0, 0], [1, 1], [2, 0], [3, 1]])]
t1 = time.perf_counter()
sp.kernels.wrap_angle(0.5)  # a tiny cached kernel: numba's one-time start, whatever it loads
t_numba = time.perf_counter() - t1
t1 = time.perf_counter()
paths[0].project([1.0, 1.0])
t_first = time.perf_counter() - t1
for p in paths:
    p.project([1.0, 0.5], 0.5), p.frame(0.3), p.sample(10)
t_all = time.perf_counter() - t1
print(json.dumps({"import": t_import, "numba": t_numba, "first_project": t_first, "all_kinds": t_all}))
"""


def startup_table():
    def run(cache):
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT / "src"))
        out = subprocess.run(
            [sys.executable, "-c", START], env=env, capture_output=True, text=True, check=True
        )
        return json.loads(out.stdout.strip().splitlines()[-1])

    with tempfile.TemporaryDirectory() as cache:
        cold, warm, warm2 = run(cache), run(cache), run(cache)
    print("## Start-up in a fresh interpreter (s)\n")
    print("`import snakepath.paths` (imports the whole package); the first call of a tiny cached kernel")
    print("(numba's one-time start in a process); then the first `project` (line: loads or compiles")
    print("`path_call`), then `project`, `frame` and `sample` on a line, a circle, a polyline and a")
    print("spline (adds `path_eval_many`).\n")
    print("| Numba cache | import snakepath.paths | numba start | first project | first calls, every kind |")
    print("|---|---:|---:|---:|---:|")
    for label, r in (("empty (compiles)", cold), ("warm (loads)", warm), ("warm, again", warm2)):
        cells = [r[key] for key in ("import", "numba", "first_project", "all_kinds")]
        print(f"| {label} | " + " | ".join(f"{v:.3f}" for v in cells) + " |")
    print()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args(argv)
    print(f"# Path kernels\n\nnumba {numba.__version__}, {os.cpu_count()} cores (shared); medians.\n")
    compiled_table(args.quick)
    python_table(args.quick)
    startup_table()


if __name__ == "__main__":
    main()
