"""snakepath sweep: a grid of variations, one CSV row per run, field errors named."""

import csv
import json
import subprocess
import sys

import pytest

from snakepath import Scenario, ScenarioError
from snakepath.cli import main
from snakepath.cli.sweep import parse_assignment, variants


def test_parse_and_product():
    assert parse_assignment("gait.amplitude=0.4,0.6") == ("gait.amplitude", [0.4, 0.6])
    assert parse_assignment("robot.n_links=3") == ("robot.n_links", [3])
    runs = variants(Scenario.paper(), [("controller.look_ahead", [1.0, 2.0]), ("initial.p", [[0.0, 0.5]])])
    assert [s for s, _ in runs] == [
        {"controller.look_ahead": 1.0, "initial.p": [0.0, 0.5]},
        {"controller.look_ahead": 2.0, "initial.p": [0.0, 0.5]},
    ]
    assert runs[1][1].controller.look_ahead == 2.0
    with pytest.raises(ScenarioError, match="controller.look_ahead"):
        variants(Scenario.paper(), [("controller.look_ahead", [-1.0])])
    with pytest.raises(ScenarioError, match="FIELD=VALUE"):
        parse_assignment("gait.amplitude")


def test_sweep_writes_one_row_per_run(tmp_path, capsys):
    argv = [
        "sweep",
        "--set",
        "controller.look_ahead=1,3",
        "--set",
        "simulation.t_final=2",
        "--out",
        str(tmp_path),
    ]
    assert main([*argv, "--workers", "2", "--quiet", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["controller.look_ahead"] for r in rows] == [1, 3]
    assert all(r["status"] == "completed" for r in rows)
    with (tmp_path / "sweep.csv").open() as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 2 and "mean_forward_speed_mps" in table[0]


def test_sweep_user_errors_exit_2(tmp_path):
    for argv in (
        ["sweep"],
        ["sweep", "--set", "robot.n_links=1"],
        ["sweep", "--set", "x=1", "--workers", "0"],
    ):
        proc = subprocess.run([sys.executable, "-m", "snakepath", *argv, "--out", str(tmp_path)],
                              capture_output=True, text=True)  # fmt: skip
        assert proc.returncode == 2, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
