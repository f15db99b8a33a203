"""Self-describing result data: pandas indexed by t, xarray and NetCDF with units, the
trajectory.csv columns documented in docs/results.md, sweep.csv run id / engine / wall time."""

import csv
import json
import re
import time
from pathlib import Path

import numpy as np
import pytest

from snakepath import Result, Scenario, scenarios, simulate
from snakepath.cli import main
from snakepath.model import kinematics
from snakepath.sim.result import COLUMNS, column_info

DOC = Path(__file__).resolve().parents[1] / "docs" / "results.md"


def _short(scenario, t_final):
    data = scenario.to_dict()
    data["simulation"]["t_final"] = t_final
    return simulate(Scenario.from_dict(data))


@pytest.fixture(scope="module")
def paper_run():
    return _short(Scenario.paper(), 8.0)


@pytest.fixture(scope="module")
def speed_run():
    return _short(scenarios.load("speed_step"), 2.0)


def test_pandas_is_indexed_by_time(paper_run):
    df = paper_run.to_pandas()
    assert df.index.name == "t"
    np.testing.assert_array_equal(df.index.to_numpy(), paper_run.t)
    assert "t" not in df.columns
    np.testing.assert_array_equal(df["tau_2"].to_numpy(), paper_run.tau[:, 1])
    assert df.loc[4.0, "p_x"] == paper_run.x[80, 4]
    assert df.attrs["units"]["tau_2"] == "N m" and df.attrs["units"]["p_y"] == "m"


def test_the_csv_is_what_the_csv_module_writes(paper_run, tmp_path):
    import io

    expected = io.StringIO(newline="")
    writer = csv.writer(expected)
    writer.writerow(paper_run.column_names())
    writer.writerows(paper_run.table().tolist())  # nan (v_ref), negative zeros, exponents
    assert paper_run.to_csv(tmp_path / "t.csv").read_bytes() == expected.getvalue().encode()


def test_new_csv_columns(paper_run, speed_run, tmp_path):
    with paper_run.to_csv(tmp_path / "t.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    last = {k: float(v) for k, v in rows[-1].items()}
    n, x = paper_run.n_links, paper_run.x[-1]
    head = kinematics.head_position(x, 0.15)
    assert (last["head_x"], last["head_y"]) == pytest.approx(tuple(head), abs=1e-14)
    # the mean of the link centres is the CM (eq. 6)
    assert np.mean([last[f"link_{i}_x"] for i in range(1, n + 1)]) == pytest.approx(x[4], abs=1e-12)
    assert np.mean([last[f"link_{i}_y"] for i in range(1, n + 1)]) == pytest.approx(x[5], abs=1e-12)
    assert [last[f"dy_{i}"] for i in range(1, n + 1)] == pytest.approx(list(paper_run.ydot[-1]), rel=1e-15)
    assert np.isnan(last["v_ref"])  # no speed loop
    df = speed_run.to_pandas()
    np.testing.assert_array_equal(df["v_ref"].to_numpy(), speed_run.v_ref)
    assert len(set(df.columns)) == len(df.columns)  # the controller's path_s state is renamed
    bare = Result(**{k: getattr(paper_run, k) for k in
                     ("t", "x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s")},
                  state_names=paper_run.state_names)  # fmt: skip
    assert "head_x" not in bare.column_names() and "head_x" in bare.column_names(half_length=0.15)


def test_docs_list_every_column_with_its_unit(paper_run, speed_run):
    text = DOC.read_text()
    documented = dict(re.findall(r"^\| `([A-Za-z_0-9]+)` \| ([^|]+) \|", text, flags=re.M))
    for result in (paper_run, speed_run, _short(scenarios.load("circle"), 1.0)):
        for name in result.column_names():
            key = name if name in documented else re.sub(r"_\d+", "_i", name)
            assert key in documented, f"docs/results.md lacks column {name}"
            assert documented[key].strip() == column_info(name)[0], name
    assert set(COLUMNS) <= set(documented)


def test_xarray_has_units_and_netcdf_round_trip_is_lossless(speed_run, tmp_path):
    ds = speed_run.to_xarray()
    assert ds["tau"].attrs["units"] == "N m" and "eq. 24" in ds["tau"].attrs["long_name"]
    assert ds["t"].attrs["units"] == "s"
    assert list(ds["coordinate"].values[-2:]) == ["p_x", "p_y"]
    assert list(ds["state"].values) == list(speed_run.state_names)
    assert float(ds["x"].sel(coordinate="p_y")[-1]) == speed_run.x[-1, -1]
    back = Result.load_netcdf(speed_run.to_netcdf(tmp_path / "run.nc"))
    for name in ("t", "x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s", "v_ref"):
        np.testing.assert_array_equal(getattr(back, name), getattr(speed_run, name))
    assert back.state_names == speed_run.state_names
    assert back.metadata == json.loads(json.dumps(speed_run.metadata))
    assert back.metrics() == speed_run.metrics()


def test_sweep_csv_has_run_id_engine_and_wall_time(tmp_path):
    argv = ["sweep", "--set", "controller.look_ahead=1,3", "--set", "simulation.t_final=1",
            "--out", str(tmp_path), "--workers", "1", "--quiet"]  # fmt: skip
    start = time.perf_counter()
    assert main(argv) == 0
    elapsed = time.perf_counter() - start
    with (tmp_path / "sweep.csv").open() as fh:
        table = list(csv.DictReader(fh))
    assert [r["run_id"] for r in table] == ["0", "1"]
    assert {r["engine"] for r in table} == {"fast"}
    # each run's own time: positive, in seconds, inside the command's time (not a speed claim)
    walls = [float(r["wall_time_s"]) for r in table]
    assert all(0 < w for w in walls) and sum(walls) <= elapsed, (walls, elapsed)


def test_sweep_takes_toml_values_and_t_final(tmp_path, capsys):
    argv = ["sweep", "--set", "initial.p=[0,0.5],[0.0,1.0]", "--set", "controller.type=vhc,open-loop",
            "--t-final", "1", "--out", str(tmp_path), "--workers", "1", "--quiet", "--json"]  # fmt: skip
    assert main(argv) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["initial.p"] for r in rows] == [[0, 0.5], [0, 0.5], [0.0, 1.0], [0.0, 1.0]]
    assert [r["controller.type"] for r in rows] == ["vhc", "open-loop"] * 2
    result_ends = {r["status"] for r in rows}
    assert result_ends == {"completed"}
    assert main(["sweep", "--set", "initial.p=[0,0.5", "--out", str(tmp_path)]) == 2
    assert "not a valid TOML value" in capsys.readouterr().err


@pytest.mark.parametrize("module, method", [("pandas", "to_pandas"), ("xarray", "to_xarray")])
def test_missing_extra_names_the_install(paper_run, monkeypatch, module, method):
    monkeypatch.setitem(__import__("sys").modules, module, None)  # as if not installed
    with pytest.raises(ImportError, match=rf"needs the {module} extra .*: pip install -e '\.\[{module}\]'"):
        getattr(paper_run, method)()
