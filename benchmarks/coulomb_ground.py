"""Coulomb ground against viscous ground: wall time of the 6-link robot, 600 s, compiled engine.

Usage::

    python benchmarks/coulomb_ground.py [--repeat 3] [--t-final 600]

The robot: N = 6, the paper's links, viscous ``ct = 0.5, cn = 5`` plus Coulomb
``mu_t = 0.05, mu_n = 0.3`` with the default smoothing (the gait's, stated below), against
the same robot on the viscous ground alone; the paper's VHC on the x-axis, default solver
settings (DOP853, rtol 1e-8, atol 1e-9). Then the same Coulomb robot at other smoothing
speeds, and the exact law (``simulation.method = "moreau"``) timed on ``--moreau-seconds``
and scaled. Medians of ``--repeat`` warm runs (the machine is shared: expect noise).
"""

from __future__ import annotations

import argparse
import statistics
import time

from snakepath import Scenario, simulate


def scenario(t_final: float, coulomb: bool, smoothing: float | None = None, method: str = "DOP853"):
    """The benchmark robot; ``coulomb`` adds eq. (15) to the viscous ground."""
    friction = {"viscous": {"ct": 0.5, "cn": 5.0}}
    if coulomb:
        friction["coulomb"] = {"mu_t": 0.05, "mu_n": 0.3}
        if smoothing is not None:
            friction["coulomb"]["smoothing"] = smoothing
    return Scenario.from_dict(
        {"robot": {"n_links": 6, "friction": friction}, "simulation": {"t_final": t_final, "method": method}}
    )


def timed(s, repeat: int):
    """``(median wall time, result)`` of ``repeat`` runs of ``s``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = simulate(s)
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--t-final", type=float, default=600.0)
    p.add_argument("--moreau-seconds", type=float, default=10.0)
    p.add_argument("--smoothing", type=float, nargs="*", default=[0.1, 0.03, 0.01, 0.003, 0.001])
    args = p.parse_args()
    simulate(scenario(1.0, True))  # compile
    simulate(scenario(1.0, False))
    base, viscous = timed(scenario(args.t_final, False), args.repeat)
    print(
        f"viscous ground: {base:.3f} s  (engine {viscous.metadata['engine']}, "
        f"x_final = {viscous.x[-1, -2]:.3f} m)"
    )
    wall, default = timed(scenario(args.t_final, True), args.repeat)
    print(
        f"Coulomb, default smoothing: {wall:.3f} s = {wall / base:.2f} x viscous "
        f"(engine {default.metadata['engine']}, x_final = {default.x[-1, -2]:.3f} m)"
    )
    print(f"  {default.metadata['ground']}")
    for eps in args.smoothing:
        w, r = timed(scenario(args.t_final, True, eps), args.repeat)
        print(
            f"Coulomb, smoothing {eps:g} m/s: {w:.3f} s = {w / base:.2f} x viscous "
            f"(x_final = {r.x[-1, -2]:.3f} m)"
        )
    s = scenario(args.moreau_seconds, True, method="moreau")
    simulate(scenario(0.1, True, method="moreau"))
    w, r = timed(s, 1)
    print(f"Coulomb exact (moreau, 1 ms steps): {w:.2f} s for {args.moreau_seconds:g} s simulated, "
          f"{w * args.t_final / args.moreau_seconds:.0f} s scaled to {args.t_final:g} s")  # fmt: skip


if __name__ == "__main__":
    main()
