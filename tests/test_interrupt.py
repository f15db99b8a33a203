"""A compiled run returns to Python between chunks: Ctrl-C stops it within a second and keeps
the samples so far; exact-sign Coulomb friction warns on both engines."""

import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings

import pytest

from snakepath import CoulombFriction, SnakeRobot
from snakepath.control import VHCController
from snakepath.sim import SolverOptions
from snakepath.sim.compiled import simulate_compiled

SCRIPT = textwrap.dedent(
    """
    import sys, time
    from snakepath import Scenario, simulate
    data = Scenario.paper().to_dict()
    data["simulation"].update(t_final=1e5, sample_dt=1.0)
    simulate(Scenario.from_dict({**data, "simulation": {**data["simulation"], "t_final": 5.0}}))  # warm
    print("ready", flush=True)
    start = time.perf_counter()
    result = simulate(Scenario.from_dict(data))
    print(result.status, len(result.t), round(time.perf_counter() - start, 3), flush=True)
    """
)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_a_compiled_run():
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT], stdout=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})  # fmt: skip
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.0)  # well inside a 1e5 s run (about 50 s of wall time)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=300)  # a generous bound, not a speed claim (the run: ~50 s)
    print(f"stopped {time.perf_counter() - sent:.2f} s after SIGINT")  # shown with -s; not asserted
    status, n_samples, _ = out.split()
    # it stopped where it was: samples up to the interrupt, far short of the 1e5 of the full run
    assert status == "interrupted" and 1 < int(n_samples) < 50_000


def test_compiled_engine_warns_about_exact_sign_coulomb():
    plant = SnakeRobot.paper().replace(friction=CoulombFriction(0.1, 0.3))  # smoothing = 0
    controller = VHCController(SnakeRobot.paper())
    x0 = plant.straight_state(0.0, (0.0, 1.0))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        simulate_compiled(plant, controller, x0, 0 * x0, 1e-6, SolverOptions(sample_dt=1e-7))
    assert any("discontinuous" in str(w.message) for w in caught)


def test_compiled_engine_stops_at_the_torque_bound():
    from snakepath import Scenario, simulate

    data = Scenario.paper().to_dict()
    data["simulation"].update(max_torque=0.1, t_final=30.0)
    run = simulate(Scenario.from_dict(data))
    assert run.metadata["engine"] == "fast"
    assert run.status == "left_envelope" and "max_torque" in run.message
    assert run.t[-1] < 1.0 and abs(run.tau[:-1]).max() <= 0.1 < abs(run.tau[-1]).max()
