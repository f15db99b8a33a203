"""Run in a fresh interpreter: time import, the first and a second paper-scenario run
(:func:`snakepath.fast.simulate_system`: the compiled run plus the per-sample outputs).

Prints one JSON line. With an empty ``NUMBA_CACHE_DIR`` the first run includes the JIT
compilation; a second process with the same directory loads the compiled code from disk.
"""

import json
import time

t0 = time.perf_counter()
import numpy as np  # noqa: E402

from snakepath import SnakeRobot  # noqa: E402
from snakepath.control import VHCController  # noqa: E402
from snakepath.fast import simulate_system  # noqa: E402
from snakepath.sim import SolverOptions  # noqa: E402

t_import = time.perf_counter() - t0

plant = SnakeRobot.paper()
controller = VHCController(plant)
x0 = plant.straight_state(0.0, (0.0, 1.0))
options = SolverOptions(rtol=1e-8, atol=1e-9, sample_dt=0.05)
times = []
for _ in range(2):
    t1 = time.perf_counter()
    result = simulate_system(plant, controller, x0, np.zeros(6), 300.0, options)
    times.append(time.perf_counter() - t1)
    assert result.ok
total = time.perf_counter() - t0
print(json.dumps({"import": t_import, "first_run": times[0], "second_run": times[1], "total": total}))
