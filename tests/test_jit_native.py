"""Kernels calling a right-hand side by its address (``_jit.call_native``) and the compile aside
(``_aside.compile_aside``): the stepper integrates a small right-hand side given by address, a
status it returns stops the run, and the kernels compiled in a forked process are loaded from the
disk cache (nothing is forked when they are there already)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numba import typeof

from snakepath._jit import kernel, native_address
from snakepath.ode.dop853 import N_STATS, make_native_integrator, sample_grid

SRC = Path(__file__).resolve().parents[1] / "src"


@kernel
def decay(t, y, p1, p2, p3, p4, work, D, out):
    """``y' = -p1[0] y``; status 7 from ``t > p1[1]`` on."""
    if t > p1[1]:
        return 7
    for i in range(y.shape[0]):
        out[i] = -p1[0] * y[i]
    return 0


def _run(t_stop):
    p1, empty, work, D = np.array([0.5, t_stop]), np.zeros(1), np.zeros((1, 1)), np.zeros(1)
    y, f, stats = np.array([1.0, 2.0]), np.empty(2), np.zeros(N_STATS)
    t_eval = sample_grid(2.0, 0.5)
    samples = np.zeros((len(t_eval), 2))
    fn = native_address(decay, 0.0, y, p1, empty, empty, empty, work, D, y)
    step = make_native_integrator()
    code, k = step(p1, empty, empty, empty, work, D, y, f, stats, 2.0, t_eval, samples, 1e-10, 1e-12,
                   math.inf, 1000, fn)  # fmt: skip
    return code, k, stats, t_eval, samples


def test_the_stepper_calls_a_right_hand_side_by_address():
    code, k, stats, t_eval, samples = _run(10.0)
    assert (code, k) == (0, len(t_eval))
    exact = np.exp(-0.5 * t_eval)[:, None] * np.array([1.0, 2.0])
    np.testing.assert_allclose(samples, exact, rtol=1e-8)
    code, k, stats, _, _ = _run(0.7)  # the right-hand side's status stops the run
    assert code == 7 and k < len(t_eval) and stats[6] > 0.7


ASIDE = """
import json, sys
sys.path.insert(0, {here!r})
from snakepath import _aside
from aside_kernels import twice

first = _aside.compile_aside([(twice, (1.0,))])
ok = first.wait() if first is not None else None
value = twice(2.0)
again = _aside.compile_aside([(twice, (1.0,))])
print(json.dumps({{"forked": first is not None, "ok": ok, "value": value, "again": again is not None,
                  "hits": sum(twice.stats.cache_hits.values()),
                  "misses": sum(twice.stats.cache_misses.values())}}))
"""


def _aside(tmp_path, **env):
    (tmp_path / "aside_kernels.py").write_text(
        "from snakepath._jit import kernel\n\n\n@kernel\ndef twice(x):\n    return 2.0 * x\n"
    )
    script = tmp_path / "aside.py"
    script.write_text(ASIDE.format(here=str(tmp_path)))
    env = dict(
        os.environ, SNAKEPATH_CACHE_DIR=str(tmp_path / "cache"), **{"SNAKEPATH_COMPILE_ASIDE": "1", **env}
    )
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), env.get("PYTHONPATH", "")])
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not hasattr(os, "fork") or len(os.sched_getaffinity(0)) < 2, reason="one core")
def test_compile_aside_fills_the_cache_that_this_process_loads(tmp_path):
    got = _aside(tmp_path)
    assert got == {"forked": True, "ok": True, "value": 4.0, "again": False, "hits": 1, "misses": 0}
    got = _aside(tmp_path)  # warm: nothing forked, loaded
    assert got == {"forked": False, "ok": None, "value": 4.0, "again": False, "hits": 1, "misses": 0}


def test_compile_aside_is_off_with_the_environment_variable(tmp_path):
    got = _aside(tmp_path, SNAKEPATH_COMPILE_ASIDE="0")
    assert got["forked"] is False and got["misses"] == 1 and got["value"] == 4.0


def test_the_loop_compiles_aside_what_its_run_calls(monkeypatch):
    """Every kernel of ``aside_jobs`` is compiled for exactly the types the job gives by the run
    itself (else the process aside compiles a version the run does not use): the three plant
    kernels the right-hand side calls by address and the outputs kernel."""
    from numba import types

    from snakepath import Scenario, simulate
    from snakepath.fast.driver import LoopDriver

    loops = []
    original = LoopDriver.aside_jobs
    monkeypatch.setattr(LoopDriver, "aside_jobs", lambda self: loops.append(self) or original(self))
    data = Scenario.paper().to_dict()
    simulate(Scenario.from_dict({**data, "simulation": {**data["simulation"], "t_final": 0.5}}))
    jobs = original(loops[0])
    assert len(jobs) == 4
    for k, args in jobs:
        sig = tuple(a if isinstance(a, types.Type) else typeof(a) for a in args)
        assert sig in k.signatures, k


def test_the_right_hand_side_by_address_is_the_linked_one_to_the_bit(monkeypatch):
    """The loop's right-hand side calls the partial linearization, the control law, the torques
    and the plant by address (``fast.loop.native_rhs``); ``closed_loop_rhs``, the one the sampled
    and stepped loops link into themselves, calls them directly: the same numbers to the bit."""
    from snakepath import Scenario, simulate
    from snakepath.fast.driver import LoopDriver
    from snakepath.fast.loop import closed_loop_rhs
    from snakepath.paths.kernels import KIND, for_kind

    loops = []
    original = LoopDriver.aside_jobs
    monkeypatch.setattr(LoopDriver, "aside_jobs", lambda self: loops.append(self) or original(self))
    data = Scenario.paper().to_dict()
    result = simulate(Scenario.from_dict({**data, "simulation": {**data["simulation"], "t_final": 0.5}}))
    loop = loops[0]
    linked = for_kind(closed_loop_rhs, loop.P[KIND])
    for k in (0, len(result.t) - 1):
        s = np.concatenate([result.x[k], result.xdot[k], result.z[k]])
        native = loop.rhs(result.t[k], s)
        direct = np.empty_like(native)
        arrays = (loop.pp, loop.pc, loop.C, loop.P, loop.work.copy(), loop.D.copy())
        assert linked(float(result.t[k]), s, *arrays, direct) == 0
        assert np.array_equal(native, direct) and np.isfinite(native).all()
