"""Run in a fresh interpreter: time import, the first and a second paper-scenario run.

Prints one JSON line. With an empty ``NUMBA_CACHE_DIR`` the first run includes the JIT
compilation; a second process with the same directory loads the compiled code from disk.
"""

import json
import time

t0 = time.perf_counter()
import numpy as np  # noqa: E402

from snakepath import SnakeRobot  # noqa: E402
from snakepath.control import VHCController  # noqa: E402
from snakepath.fast import FastClosedLoop, integrate_closed_loop  # noqa: E402

t_import = time.perf_counter() - t0

plant = SnakeRobot.paper()
controller = VHCController(plant)
loop = FastClosedLoop(plant, controller)
x0 = plant.straight_state(0.0, (0.0, 1.0))
s0 = np.concatenate([x0, np.zeros(6), controller.initial_state(x0, np.zeros(6))])
times = []
for _ in range(2):
    t1 = time.perf_counter()
    t, S, status, _ = integrate_closed_loop(loop.pp, loop.pc, loop.cp, s0, 300.0, 0.05, 1e-8, 1e-9)
    times.append(time.perf_counter() - t1)
    assert status == "completed"
total = time.perf_counter() - t0
print(json.dumps({"import": t_import, "first_run": times[0], "second_run": times[1], "total": total}))
