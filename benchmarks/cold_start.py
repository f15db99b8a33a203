"""Run in a fresh interpreter: time the import, the first and a second ``simulate()`` of the
paper scenario (300 s, the compiled engine, per-sample outputs included).

Prints one JSON line. With an empty ``NUMBA_CACHE_DIR`` the first run includes the JIT
compilation; a second process with the same directory loads the compiled code from disk.
"""

import json
import time

t0 = time.perf_counter()
from snakepath import Scenario, simulate  # noqa: E402

t_import = time.perf_counter() - t0
scenario = Scenario.paper()
times = []
for _ in range(2):
    t1 = time.perf_counter()
    result = simulate(scenario)
    times.append(time.perf_counter() - t1)
    assert result.ok and result.metadata["engine"] == "fast"
total = time.perf_counter() - t0
print(json.dumps({"import": t_import, "first_run": times[0], "second_run": times[1], "total": total}))
