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
