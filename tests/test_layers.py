"""The package's layers hold: the import-linter contract of pyproject.toml is kept, and the CLI's
registry lists every subcommand module (a broken import is an error, not a missing command)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_import_contract_is_kept():
    beside = Path(sys.executable).parent / "lint-imports"
    if not beside.is_file():
        pytest.skip("import-linter is not installed (it comes with the test extra)")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run([str(beside), "--no-cache"], cwd=ROOT, capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 broken" in proc.stdout


def test_contract_would_catch_an_upward_import(tmp_path):
    """The contract is not vacuous: a model module importing the controller layer breaks it."""
    beside = Path(sys.executable).parent / "lint-imports"
    if not beside.is_file():
        pytest.skip("import-linter is not installed (it comes with the test extra)")
    import shutil

    copy = tmp_path / "src"
    shutil.copytree(ROOT / "src" / "snakepath", copy / "snakepath")
    (copy / "snakepath" / "model" / "upward.py").write_text("from ..control import VHCController\n")
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    env = {**os.environ, "PYTHONPATH": str(copy)}
    proc = subprocess.run([str(beside), "--no-cache"], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert proc.returncode != 0 and "snakepath.model.upward -> snakepath.control" in proc.stdout


def test_every_subcommand_module_is_registered():
    from snakepath import cli

    modules = {p.stem for p in (ROOT / "src" / "snakepath" / "cli").glob("*.py")} - {"__init__", "common"}
    assert modules == set(cli.SUBCOMMANDS)
    commands = cli.build_parser()._subparsers._group_actions[0].choices
    assert {"run", "reproduce", "plot", "compare", "sweep", "validate", "export-mjcf"} <= set(commands)


def _tool(name):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_no_import_cycles_counting_function_level_imports():
    """tools/import_cycles.py: no strongly connected component in grimp's module graph (which
    holds the imports inside functions too)."""
    pytest.importorskip("grimp", reason="grimp comes with import-linter (the test extra)")
    tool = _tool("import_cycles")
    graph = tool.module_graph()
    assert "snakepath._version" in graph["snakepath.store"]  # the graph is the package's
    assert tool.cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert tool.cycles(graph) == []


def test_contract_has_no_ignore_list():
    import tomllib

    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]
    assert all(not c.get("ignore_imports") for c in contracts)


#: functions allowed over tools/sizes.py's FUNCTION_LIMIT, each with the reason at its definition
#: (one compiled Numba function each: splitting would add calls inside the integrator's loop).
LONG_FUNCTIONS = {
    "snakepath/control/kernels.py:control_law",
    "snakepath/ode/dop853.py:_chunk_template",
}


def test_module_and_function_sizes():
    """tools/sizes.py: every module <= 600 lines, every function <= 120 (but LONG_FUNCTIONS)."""
    tool = _tool("sizes")
    modules = tool.module_sizes()
    assert max(modules.values()) <= tool.MODULE_LIMIT, max(modules, key=modules.get)
    long = {name for name, n in tool.function_sizes().items() if n > tool.FUNCTION_LIMIT}
    assert long == LONG_FUNCTIONS
