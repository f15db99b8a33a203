"""The sampled-data loop measured: the compiled tick loop against the Python one (wall time),
the deviation from the continuous loop as the rate grows, the lowest rate at which each
controller stays bounded and converges, and the noisy robot of the shipped ``robot_loop``
scenario.

    python benchmarks/robot_loop.py [--quick]

Prints markdown tables (docs/robot-loop.md quotes them). Not part of the test suite.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from snakepath import Scenario, scenarios, simulate

CONTROLLERS = ("vhc", "vhc-headswing", "vhc-robust", "classic-los")
RATES = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)


ENGINE_RATES = (10.0, 100.0, 1000.0)
ORDER_RATES = (25.0, 50.0, 100.0, 200.0, 400.0, 1000.0)


def _wall(sc, engine, repeats):
    simulate(sc, engine=engine)  # compiled code loaded, caches warm
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        simulate(sc, engine=engine)
        walls.append(time.perf_counter() - start)
    return statistics.median(walls)


def _scenario(controller, rate=None, t_final=300.0, base="paper"):
    data = scenarios.load(base).with_controller(controller).to_dict()
    data["simulation"]["t_final"] = t_final
    if rate is None:
        data.pop("control", None)
        data.pop("sensors", None)
        data.pop("actuators", None)
    else:
        data["control"] = {"rate_hz": rate}
    return Scenario.from_dict(data)


def verdict(run) -> str:
    m = run.metrics()
    if run.status != "completed":
        return run.status
    return f"{m['converged_at_s']:.0f} s" if m["converged_at_s"] is not None else "bounded, not in band"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    t_final = 100.0 if args.quick else 300.0
    repeats = 1 if args.quick else 5
    print(f"## Wall time per {t_final:g} s run (paper scenario, vhc, perfect sensors; median of {repeats})\n")
    print("| rate | engine | wall [s] |")
    print("|---|---|---:|")
    print(f"| continuous | fast | {_wall(_scenario('vhc', None, t_final), 'fast', repeats):.3f} |")
    for rate in ENGINE_RATES:
        for engine in ("fast", "reference"):
            n = repeats if engine == "fast" else max(1, repeats // 2)
            print(
                f"| {rate:g} Hz | {engine} | {_wall(_scenario('vhc', rate, t_final), engine, n):.3f} |",
                flush=True,
            )
    print(
        f"\n## Deviation from the continuous loop as the rate grows (vhc, {t_final:g} s, perfect sensors)\n"
    )
    print("| rate | e(t_final) - continuous [mm] | max over t of abs(e - continuous) [mm] | order |")
    print("|---|---:|---:|---:|")
    cont = simulate(_scenario("vhc", None, t_final))
    previous = None
    for rate in ORDER_RATES:
        run = simulate(_scenario("vhc", rate, t_final))
        d_end = (run.cross_track[-1] - cont.cross_track[-1]) * 1e3
        d_max = np.abs(run.cross_track - cont.cross_track).max() * 1e3
        order = "" if previous is None else f"{np.log(previous[1] / d_max) / np.log(rate / previous[0]):.2f}"
        print(f"| {rate:g} Hz | {d_end:.4f} | {d_max:.4f} | {order} |", flush=True)
        previous = (rate, d_max)
    print("\n## 100 Hz, perfect sensors, against the continuous loop (paper scenario)\n")
    print("| controller | continuous e(300 s) [m] | 100 Hz e(300 s) [m] | difference [mm] | wall [s] |")
    print("|---|---:|---:|---:|---:|")
    for c in CONTROLLERS:
        cont = simulate(_scenario(c, None, t_final))
        start = time.perf_counter()
        samp = simulate(_scenario(c, 100.0, t_final))
        wall = time.perf_counter() - start
        d = abs(samp.cross_track[-1] - cont.cross_track[-1]) * 1e3
        print(f"| {c} | {cont.cross_track[-1]:.4f} | {samp.cross_track[-1]:.4f} | {d:.2f} | {wall:.2f} |")
    print("\n## Lowest rate, perfect sensors (paper scenario, 300 s): time into the 5 cm band\n")
    print("| controller | " + " | ".join(f"{r:g} Hz" for r in RATES) + " |")
    print("|---|" + "---:|" * len(RATES))
    for c in CONTROLLERS:
        cells = [verdict(simulate(_scenario(c, r, t_final))) for r in RATES]
        print(f"| {c} | " + " | ".join(cells) + " |")
    print("\n## The shipped robot_loop scenario (100 Hz, noisy sensors, 0.5 N m limit)\n")
    print("| controller | status | converged at [s] | e RMS after conv. [m] | peak torque [N m] |")
    print("|---|---|---:|---:|---:|")
    for c in CONTROLLERS:
        data = scenarios.load("robot_loop").with_controller(c).to_dict()
        data["simulation"]["t_final"] = t_final
        run = simulate(Scenario.from_dict(data))
        m = run.metrics()
        conv = m["converged_at_s"]
        rms = m["cross_track_rms_after_convergence_m"]
        print(f"| {c} | {run.status} | {conv if conv is None else round(conv, 1)} | "
              f"{rms if rms is None else round(rms, 4)} | {np.nanmax(np.abs(run.tau)):.3f} |")  # fmt: skip


if __name__ == "__main__":
    main()
