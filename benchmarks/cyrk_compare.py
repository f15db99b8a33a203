"""Optional: the same closed loop integrated with CyRK's ``nbsolve_ivp`` (DOP853), if installed.

    python benchmarks/cyrk_compare.py  (with CyRK installed: pip install CyRK)

Prints wall times (medians) and the largest difference to SciPy's DOP853 on the same RHS.
CyRK is not a dependency of snakepath; this only measured whether it would be worth one.
"""

import time

import numpy as np
from CyRK import nbsolve_ivp
from numba import njit
from scipy.integrate import solve_ivp
from snakepath.fast.closed_loop import closed_loop_rhs

from snakepath import SnakeRobot
from snakepath.control import VHCController
from snakepath.fast import FastClosedLoop, integrate_closed_loop, sample_grid


@njit
def diffeq(t, y, pp, pc, cp, work):
    out = np.empty_like(y)
    closed_loop_rhs(t, y, pp, pc, cp, work, out)
    return out


def main():
    plant = SnakeRobot.paper()
    controller = VHCController(plant)
    loop = FastClosedLoop(plant, controller)
    x0 = plant.straight_state(0.0, (0.0, 1.0))
    s0 = np.concatenate([x0, np.zeros(6), controller.initial_state(x0, np.zeros(6))])
    args = (loop.pp, loop.pc, loop.cp, loop.work)
    p = args[:3]
    for t_final in (20.0, 300.0):
        grid = sample_grid(t_final, 0.05)
        res = {}
        for name, run in (
            ("snakepath.fast", lambda tf=t_final: integrate_closed_loop(*p, s0, tf, 0.05, 1e-8, 1e-9)[1]),
            ("CyRK nbsolve_ivp", lambda tf=t_final, g=grid: nbsolve_ivp(
                diffeq, (0.0, tf), s0, args, 1e-8, 1e-9, rk_method=2, warnings=False, t_eval=g
            ).y.T),
        ):
            run()
            times = []
            for _ in range(3):
                t0 = time.perf_counter()
                S = run()
                times.append(time.perf_counter() - t0)
            res[name] = (np.median(times), S)
        sol = solve_ivp(loop.rhs, (0.0, t_final), s0, method="DOP853", rtol=1e-8, atol=1e-9, t_eval=grid)
        for name, (t, S) in res.items():
            err = np.max(np.abs(S - sol.y.T))
            print(f"{t_final:5.0f} s  {name:18s} {t:.3f} s   max|S - scipy| = {err:.2e}")


if __name__ == "__main__":
    main()
