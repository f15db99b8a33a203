"""Run in a fresh interpreter: time the import, the first and a second ``simulate()`` of the
paper scenario (300 s, the compiled engine, per-sample outputs included).

Usage: ``python benchmarks/cold_start.py [--kernels]``.

Prints one JSON line. With an empty cache (``SNAKEPATH_CACHE_DIR`` pointing at a new folder)
the first run includes the JIT compilation; a second process with the same folder loads the
compiled code from disk. ``--kernels`` adds where the compile goes: every compiled function
with its signature count and its compile CPU time (Numba's ``numba:compile`` events,
``numba.core.event``), inclusive of the functions its compile compiled, and exclusive (its own
typing, lowering and LLVM work, which includes optimising and emitting again the code of every
function linked into it), and the CPU time spent holding the LLVM lock (Numba is then imported
before the clocks start). From an empty cache a forked process compiles some kernels aside
(``snakepath._aside.compile_aside``): they are not listed, and ``children_cpu`` is its CPU time;
``SNAKEPATH_COMPILE_ASIDE=0`` compiles (and lists) every kernel in this process.
"""

import json
import os
import sys
import time
from collections import defaultdict

if "--kernels" in sys.argv:
    from numba.core import event

    _stack: list = []
    _compiled: dict = defaultdict(lambda: [0, 0.0, 0.0])  # name -> [signatures, inclusive, exclusive]
    _llvm = [0.0, 0.0]  # total, start of the current hold

    class _Compiles(event.Listener):
        def on_start(self, ev):
            _stack.append([ev.data["dispatcher"].py_func.__qualname__, time.process_time(), 0.0])

        def on_end(self, ev):
            name, start, inner = _stack.pop()
            spent = time.process_time() - start
            if _stack:
                _stack[-1][2] += spent
            row = _compiled[name]
            row[0] += 1
            row[1] += spent
            row[2] += spent - inner

    class _Llvm(event.Listener):
        def on_start(self, ev):
            _llvm[1] = time.process_time()

        def on_end(self, ev):
            _llvm[0] += time.process_time() - _llvm[1]

    event.register("numba:compile", _Compiles())
    event.register("numba:llvm_lock", _Llvm())

t0 = time.perf_counter()
c0 = time.process_time()
from snakepath import Scenario, simulate  # noqa: E402

t_import = time.perf_counter() - t0
scenario = Scenario.paper()
times, cpu = [], []
for _ in range(2):
    t1, c1 = time.perf_counter(), time.process_time()
    result = simulate(scenario)
    times.append(time.perf_counter() - t1)
    cpu.append(time.process_time() - c1)
    assert result.ok and result.metadata["engine"] == "fast"
total = time.perf_counter() - t0
record = {"import": t_import, "first_run": times[0], "second_run": times[1], "total": total}
children = os.times()
record |= {"first_run_cpu": cpu[0], "total_cpu": time.process_time() - c0}
record["children_cpu"] = children.children_user + children.children_system
if "--kernels" in sys.argv:
    rows = sorted(_compiled.items(), key=lambda item: -item[1][2])
    record["compiled_functions"] = len(rows)
    record["compiled_signatures"] = sum(r[0] for _, r in rows)
    record["llvm_lock_cpu"] = _llvm[0]
    record["kernels"] = {
        name: {"signatures": n, "cpu": incl, "own_cpu": excl} for name, (n, incl, excl) in rows
    }
print(json.dumps(record))
