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

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
HEAVY = ("numba", "scipy.integrate", "scipy.special", "mujoco", "matplotlib", "optuna", "dask", "pandas")


def _loaded_after(code: str) -> list[str]:
    probe = code + f"\nimport json, sys\nprint(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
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


@pytest.mark.parametrize("argv", [["--help"], ["scenarios"], ["scenarios", "paper"], ["run", "--help"]])
def test_cli_parsing_loads_no_heavy_module(argv):
    assert _loaded_after(CLI.format(argv=argv)) == []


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
