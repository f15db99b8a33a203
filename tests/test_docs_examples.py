"""The Python blocks of docs/extending.md run, in order, in one namespace."""

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

DOC = Path(__file__).resolve().parents[1] / "docs" / "extending.md"


def test_extending_examples_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) >= 4
    namespace: dict = {}
    for i, block in enumerate(blocks):
        exec(compile(block, f"{DOC.name}[block {i}]", "exec"), namespace)  # noqa: S102
    out = capsys.readouterr().out
    assert "completed" in out


def test_robot_loop_example_runs(capsys):
    """docs/robot-loop.md: a real robot's tick calling SampledController.step."""
    doc = DOC.parent / "robot-loop.md"
    blocks = re.findall(r"```python\n(.*?)```", doc.read_text(), flags=re.S)
    assert len(blocks) == 1
    exec(compile(blocks[0], f"{doc.name}[block 0]", "exec"), {})  # noqa: S102
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 4 and all(line.startswith("0.0") for line in lines)


def test_architecture_recipes_run(capsys):
    """docs/architecture.md: the four "where do I add" recipes (plant, controller, path, metric)."""
    doc = DOC.parent / "architecture.md"
    blocks = re.findall(r"```python\n(.*?)```", doc.read_text(), flags=re.S)
    assert len(blocks) == 4
    namespace: dict = {}
    for i, block in enumerate(blocks):
        exec(compile(block, f"{doc.name}[block {i}]", "exec"), namespace)  # noqa: S102
    out = capsys.readouterr().out
    for recipe in ("plant: completed", "controller: completed", "path: completed", "metric: "):
        assert recipe in out, out
