"""Small things that cost a newcomer minutes: output folders made, ``--check`` alone, the
"wrote" line, ``plot`` on a curved run, ``export-mjcf`` sizes, labels, the README's list."""

import re
from pathlib import Path

import pytest

from snakepath.cli import main
from snakepath.scenarios import names

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def curved_run(tmp_path_factory):
    """A 3 s run on the shipped waypoints path (curved: it writes the path figures too)."""
    out = tmp_path_factory.mktemp("small") / "wp"
    assert main(["run", "waypoints", "--t-final", "3", "--out", str(out), "--quiet"]) == 0
    return out


def test_run_wrote_line_names_every_file(curved_run, capsys):
    out = curved_run.parent / "again"
    assert main(["run", "waypoints", "--t-final", "3", "--out", str(out), "--quiet", "--view"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("wrote ") and line.endswith(f" to {out}")
    files = {p.name for p in out.iterdir()} - {"snakepath-manifest.json"}  # the folder's bookkeeping
    assert {
        "path_trajectory.png",
        "cross_track_speed.png",
        "metrics.json",
        "scenario.toml",
        "run.html",
    } <= files
    listed = set(line[len("wrote ") : -len(f" to {out}")].split(", "))
    assert listed == files


def test_plot_of_a_curved_run_redraws_its_path_figures(curved_run, capsys):
    (curved_run / "path_trajectory.png").unlink()
    assert main(["plot", str(curved_run / "result.npz"), "--out", str(curved_run)]) == 0
    assert (curved_run / "path_trajectory.png").is_file()
    assert "path_trajectory.png" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["animate", "view"])
def test_animate_and_view_make_their_output_folder(curved_run, tmp_path, command):
    out = tmp_path / "new" / "deeper" / ("still.png" if command == "animate" else "run.html")
    assert main([command, str(curved_run / "result.npz"), "--out", str(out)]) == 0
    assert out.is_file() and out.stat().st_size > 0


def test_animate_with_a_bad_input_makes_no_folder(tmp_path):
    out = tmp_path / "never" / "run.mp4"
    assert main(["animate", str(tmp_path / "missing.npz"), "--out", str(out)]) == 2
    assert not out.parent.exists()


def test_run_check_without_out_leaves_the_default_folder_alone(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "notes.txt").write_text("mine")  # a folder snakepath would refuse
    assert main(["run", "--check", "circle"]) == 0
    assert "valid" in capsys.readouterr().out
    assert main(["reproduce", "--check"]) == 0
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["notes.txt"]
    assert main(["run", "--check", "circle", "--out", "out"]) == 2  # named: checked, and refused
    assert "--force" in capsys.readouterr().err


def test_export_mjcf_reports_sizes_as_mujoco_loads_them(tmp_path, capsys):
    mujoco = pytest.importorskip("mujoco")
    out = tmp_path / "robot.xml"
    assert main(["export-mjcf", "--contact-friction", "--out", str(out)]) == 0
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nq == model.nv == 7  # the base_z slide of the contact model
    assert f"nq = {model.nq}, nv = {model.nv}, nu = {model.nu}" in capsys.readouterr().out


def test_tuning_axis_labels_do_not_read_like_minutes():
    from snakepath.tuning.front import _label

    assert _label("converge_time") == "converge time [s], lower is better"
    assert _label("speed").endswith("higher is better")


def test_readme_lists_every_shipped_scenario():
    readme = (ROOT / "README.md").read_text()
    start = readme.index("scenario shipped with the package")
    listed = set(re.findall(r"`([a-z_]+)`", readme[start : start + 600]))
    assert set(names()) <= listed
