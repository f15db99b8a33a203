"""Start-up: ``import snakepath`` and the CLI's argument parsing load none of the heavy modules.

Each check runs in a fresh interpreter (the test process has imported everything already) and
reads ``sys.modules`` after the import or the command; times are measured by
benchmarks/startup.py, never asserted.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
HEAVY = ("numba", "scipy.integrate", "scipy.special", "mujoco", "matplotlib", "optuna", "dask", "pandas")
#: what parsing the arguments of a command that reads no scenario loads neither
PARSING = (*HEAVY, "numpy", "pydantic", "scipy", "tqdm")


def _loaded_after(code: str, modules=HEAVY) -> list[str]:
    probe = (
        code + f"\nimport json, sys\nprint(json.dumps([m for m in {tuple(modules)!r} if m in sys.modules]))"
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    env.pop("EAGER_IMPORT", None)
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_snakepath_loads_no_heavy_module():
    assert _loaded_after("import snakepath") == []


CLI = """
import contextlib, io, sys
from snakepath.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        main({argv!r})
    except SystemExit:
        pass
"""


@pytest.mark.parametrize(
    "argv", [["--help"], ["scenarios"], ["scenarios", "paper"], ["run", "--help"], ["tune", "--help"]]
)
def test_cli_parsing_loads_no_heavy_module(argv):
    """Not even NumPy or pydantic: the parsers' choices are static tuples (checked below)."""
    assert _loaded_after(CLI.format(argv=argv), PARSING) == []


def test_run_check_compiles_nothing():
    """``run --check`` validates with the kernels interpreted: Numba is never imported."""
    assert _loaded_after(CLI.format(argv=["run", "--check", "paper"])) == []


def test_static_parser_choices_agree_with_their_sources():
    from snakepath.cli.mujoco import VALIDATE_CASES
    from snakepath.scenario import CONTROLLER_SPECS, CONTROLLER_TYPES, ScenarioError, names

    assert names.CONTROLLER_TYPES == tuple(CONTROLLER_SPECS) == CONTROLLER_TYPES
    assert names.ScenarioError is ScenarioError
    pytest.importorskip("mujoco")
    from snakepath.mujoco.validate import CASES

    assert tuple(CASES) == VALIDATE_CASES


def test_public_names_resolve():
    import snakepath

    for name in snakepath.__all__:
        assert getattr(snakepath, name) is not None, name
    assert set(snakepath.__all__) <= set(dir(snakepath))
    from snakepath import Scenario, simulate  # noqa: F401 - the documented imports


@pytest.mark.parametrize(
    "package",
    [
        "comparison",
        "control",
        "fast",
        "metrics",
        "model",
        "mujoco",
        "ode",
        "paths",
        "robustness",
        "scenario",
        "sim",
        "tuning",
        "viz",
    ],
)
def test_package_names_resolve(package):
    import importlib

    module = importlib.import_module(f"snakepath.{package}")
    for name in module.__all__:
        assert hasattr(module, name), f"snakepath.{package}.{name}"
    assert set(module.__all__) <= set(dir(module))


def _paths():
    from snakepath.paths import Circle, CubicSplinePath, CustomPath, Polyline, StraightLine

    return [
        StraightLine((0.5, -1.0), 0.3),
        Circle((1.0, 2.0), 3.0),
        Circle((0.0, 0.0), 2.0, clockwise=True, start_angle=0.4, sweep=2.0),
        Polyline([(0, 0), (4, 0), (4, 3), (8, 5)], corner_radius=0.8),
        CubicSplinePath([(0, 0), (2, 1), (4, -1), (6, 0.5)]),
        CubicSplinePath([(0, 0), (3, 0), (3, 3), (0, 3)], closed=True),
        CustomPath(lambda u: (np.cos(u), 0.5 * np.sin(u)), 0.0, 2 * np.pi, closed=True),
    ]


def test_interpreted_kernels_agree_with_compiled():
    """The NumPy run of the path kernels (validation) gives the compiled numbers."""
    from snakepath._jit import interpreted

    rng = np.random.default_rng(3)
    for path in _paths():
        for p in rng.uniform(-3.0, 6.0, size=(4, 2)):
            compiled = path.project(p)
            with interpreted():
                plain = path.project(p)
            np.testing.assert_allclose(plain, compiled, rtol=1e-12, atol=1e-12, err_msg=repr(path))
            hint = compiled.s + 0.05
            with interpreted():
                plain = path.project(p, hint)
            np.testing.assert_allclose(plain, path.project(p, hint), rtol=1e-12, atol=1e-12)
        for s in (-1.0, 0.3, 2.5, 40.0):
            with interpreted():
                plain = path.frame(s)
            compiled = path.frame(s)
            for a, b in zip(plain, compiled, strict=True):
                np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


# -- compile what the run uses ------------------------------------------------------------------
def _own_kernels():
    """Path kind -> the code objects of the kernels of that kind only."""
    from snakepath.paths import kernels as K

    finite = {K._finite_project.py_func.__code__}
    return {
        K.LINE: {K._line.py_func.__code__, K._line_project.py_func.__code__},
        K.CIRCLE: {K._circle.py_func.__code__, K._circle_project.py_func.__code__},
        K.POLYLINE: {K._polyline.py_func.__code__} | finite,
        K.SPLINE: {K._spline.py_func.__code__} | finite,
    }


def _reached(k, seen=None):
    from snakepath import _jit

    seen = {} if seen is None else seen
    if id(k) not in seen:
        seen[id(k)] = k
        for value in _jit._callees(k).values():
            if isinstance(value, _jit.Direct):  # a call site bound to one kernel
                value = value.kernel
            if isinstance(value, _jit.Kernel):
                _reached(value, seen)
    return {v.py_func.__code__ for v in seen.values()}


@pytest.mark.parametrize("kind", [0, 1, 2, 3])
def test_the_loop_of_one_path_kind_calls_no_other_kind(kind):
    """The fused loop for one path kind reaches that kind's kernels and no other kind's, nor
    the dispatch on ``P[KIND]`` (checked on the call graph: nothing is compiled)."""
    from snakepath.fast.loop import closed_loop_rhs, native_rhs, outputs_kernel
    from snakepath.paths import kernels as K

    own = _own_kernels()
    others = set().union(*(v for k, v in own.items() if k != kind)) - own[kind]
    dispatch = {K._core.py_func.__code__, K._project.py_func.__code__}
    for k in (closed_loop_rhs, native_rhs(), outputs_kernel, K.path_call, K.path_eval_many):
        reached = _reached(K.for_kind(k, kind))
        assert reached & own[kind], k
        assert not reached & (others | dispatch), k


LINE_RUN = """
import json
from snakepath import Scenario, simulate, _jit
from snakepath.paths import kernels as K

data = Scenario.paper().to_dict()
scenario = Scenario.from_dict({**data, "simulation": {**data["simulation"], "t_final": 0.5}})
result = simulate(scenario)
assert result.status == "completed", result.status
scenario.path.build().sample(20)  # the Python methods too
compiled = [k for k in _jit.registered() if k._dispatcher is not None and k._dispatcher.signatures]
print(json.dumps([k.py_func.__qualname__ for k in compiled]))
"""


def test_a_line_run_compiles_no_other_path_kind():
    """After a run on the paper's straight line, no kernel of another path kind nor the
    dispatch on ``P[KIND]`` has a compiled (or cache-loaded) version."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", LINE_RUN], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    compiled = set(json.loads(out.stdout.strip().splitlines()[-1]))
    # the line kind's loop ran (the stepper and the outputs kernel call its rhs by address)
    assert {"_dop853_native", "outputs_native", "closed_loop_rhs_native__line"} <= compiled
    other = {"_circle", "_polyline", "_spline", "_circle_project", "_finite_project", "_core", "_project"}
    assert not compiled & other
    assert not any(name.endswith(("__circle", "__polyline", "__spline")) for name in compiled)
