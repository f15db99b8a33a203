"""The documentation site builds with zero warnings, and every gallery example runs in it.

The same build as ``python -m sphinx -W -b html docs docs/_build/html`` (README), done on a copy
of ``docs/`` and ``examples/`` in a temporary folder so that no stale gallery output is reused
and nothing is written into the repository. Needs the ``docs`` extra (Sphinx, numpydoc,
myst-parser, sphinx-gallery) and Optuna for the tuning example.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

for module in ("sphinx", "numpydoc", "myst_parser", "sphinx_gallery", "optuna"):
    pytest.importorskip(module)

ROOT = Path(__file__).resolve().parents[1]


def test_docs_build_without_warnings_and_run_every_example(tmp_path):
    shutil.copytree(ROOT / "docs", tmp_path / "docs", ignore=shutil.ignore_patterns(
        "_build", "generated", "auto_examples", "sg_execution_times.rst"))  # fmt: skip
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "MPLBACKEND": "Agg"}
    out = tmp_path / "html"
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
           "-d", str(tmp_path / "doctrees"), "docs", str(out)]  # fmt: skip
    done = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, f"sphinx-build failed:\n{done.stdout[-4000:]}\n{done.stderr[-8000:]}"
    # every example of examples/ ran and its page shows at least one figure
    scripts = sorted(p.stem for p in (ROOT / "examples").glob("plot_*.py"))
    assert len(scripts) >= 6
    for name in scripts:
        page = out / "auto_examples" / f"{name}.html"
        assert page.exists(), f"no gallery page for examples/{name}.py"
        assert f"sphx_glr_{name}_001.png" in page.read_text(), f"examples/{name}.py drew no figure"
    # the API reference has a page per public name, and the Markdown pages are in
    api = out / "api" / "index.html"
    for name in ("snakepath.Scenario", "snakepath.simulate", "snakepath.Result", "snakepath.SnakeRobot"):
        assert (out / "api" / "generated" / f"{name}.html").exists(), name
        assert name in api.read_text()
    for page in ("model", "controller", "results", "robot-loop", "tuning"):
        assert (out / f"{page}.html").exists(), page
