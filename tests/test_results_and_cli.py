"""Result files (CSV contract, lossless npz) and the command line."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from snakepath import Result, Scenario, simulate
from snakepath.cli import main

METRIC_KEYS = {
    "converged_at_s",
    "cross_track_final_m",
    "cross_track_rms_after_convergence_m",
    "cross_track_max_after_convergence_m",
    "mean_forward_speed_mps",
    "phi0_max_abs_rad",
    "joint_error_rms_after_20s_rad",
    "peak_torque_Nm",
    "energy_J",
    "status",
}


@pytest.fixture(scope="module")
def short_result():
    sc = Scenario.paper()
    data = sc.to_dict()
    data["simulation"]["t_final"] = 25.0
    return simulate(Scenario.from_dict(data))


def test_csv_has_the_contract_columns(short_result, tmp_path):
    path = short_result.to_csv(tmp_path / "trajectory.csv")
    with path.open() as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    required = [
        "t",
        "q_1",
        "q_2",
        "q_3",
        "theta_N",
        "p_x",
        "p_y",
        "dq_1",
        "dq_2",
        "dq_3",
        "dtheta_N",
        "dp_x",
        "dp_y",
        "phi_0",
        "dphi_0",
        "eta",
        "tau_1",
        "tau_2",
        "tau_3",
    ]
    assert all(name in header for name in required)
    assert len(rows) == len(short_result.t) + 1
    last = dict(zip(header, map(float, rows[-1]), strict=True))
    assert last["p_x"] == pytest.approx(short_result.x[-1, 4], rel=1e-15)
    assert last["tau_2"] == pytest.approx(short_result.tau[-1, 1], rel=1e-15)


def test_npz_round_trip_is_lossless(short_result, tmp_path):
    loaded = Result.load(short_result.save(tmp_path / "r.npz"))
    for name in ("t", "x", "xdot", "z", "tau", "y", "cross_track", "path_s"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(short_result, name))
    assert loaded.metrics() == short_result.metrics()
    assert loaded.state_names == short_result.state_names
    assert Scenario.from_dict(loaded.metadata["scenario"]).simulation.t_final == 25.0


def test_metrics_keys_and_meaning(short_result):
    m = short_result.metrics()
    assert set(m) >= METRIC_KEYS
    assert m["converged_at_s"] is None  # 25 s is far too short to reach the 5 cm band
    assert m["cross_track_final_m"] == pytest.approx(abs(short_result.x[-1, 5]))
    assert 0 < m["peak_torque_Nm"] < 1 and m["energy_J"] > 0
    t, x = short_result  # unpacks like python-control's responses
    assert x.shape == (len(t), 6)


def test_cli_run_json(tmp_path, capsys):
    code = main(["run", "--t-final", "2", "--out", str(tmp_path), "--json", "--quiet"])
    assert code == 0
    metrics = json.loads(capsys.readouterr().out)
    assert set(metrics) >= METRIC_KEYS
    for name in ("result.npz", "trajectory.csv", "summary.png", "metrics.json", "scenario.toml"):
        assert (tmp_path / name).is_file()


def test_cli_reproduce_and_plot(tmp_path, capsys):
    assert main(["reproduce", "--t-final", "3", "--out", str(tmp_path), "--quiet"]) == 0
    for name in (
        "fig2_compensator.png",
        "fig3_joints.png",
        "fig4_head_angle.png",
        "fig5_path.png",
        "phase_portrait.png",
        "torque_power.png",
        "trajectory.csv",
        "report.md",
    ):
        assert (tmp_path / name).stat().st_size > 0
    assert "Initial state" in (tmp_path / "report.md").read_text()
    assert "`torque_power.png`" in (tmp_path / "report.md").read_text()
    replot = tmp_path / "replot"
    assert main(["plot", str(tmp_path / "result.npz"), "--out", str(replot)]) == 0
    assert (replot / "fig5_path.png").is_file()
    argv = ["plot", str(tmp_path / "result.npz"), "--out", str(replot), "--format", "svg", "--dpi", "50"]
    assert main(argv) == 0
    assert (replot / "torque_power.svg").read_text().startswith("<?xml")


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["run", "missing.toml"], "cannot read"),
        (["run", "--t-final", "-1"], "t-final"),
        (["plot", "nothing.npz"], "no result file"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_cli_user_errors_exit_2_with_one_line(argv, needle, tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "snakepath", *argv], capture_output=True, text=True, cwd=tmp_path
    )
    assert proc.returncode == 2
    assert needle in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr


def test_cli_bad_scenario_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot]\nn_links = 1\n")
    proc = subprocess.run(
        [sys.executable, "-m", "snakepath", "run", str(bad)], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "robot.n_links" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_help_everywhere():
    for argv in (["--help"], ["run", "--help"], ["reproduce", "--help"], ["plot", "--help"]):
        proc = subprocess.run([sys.executable, "-m", "snakepath", *argv], capture_output=True, text=True)
        assert proc.returncode == 0 and "usage" in proc.stdout
