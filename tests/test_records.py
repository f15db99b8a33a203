"""Run records that survive: validation of what the store reads, a full disk, resumed tables.

Every fault is one named line (or a named status), loses no complete record and shows no
traceback (docs/reliability.md).
"""

from __future__ import annotations

import csv
import errno
import json
import os

import pytest

from snakepath import Scenario
from snakepath.cli import main
from snakepath.record_check import parse_line, seal
from snakepath.store import STORE_FILE, RunStore, StoreError, run_key


def _short(t_final=1.0, y=1.0) -> Scenario:
    data = Scenario.paper().to_dict()
    data["simulation"].update(t_final=t_final, sample_dt=0.1)
    data["initial"]["p"] = [0.0, y]
    return Scenario.from_dict(data)


def _record(y=1.0, **changes):
    record = {
        "key": run_key(_short(y=y)),
        "status": "completed",
        "metrics": {"cross_track_final_m": 0.5, "peak_torque_Nm": 1.25},
        "error": None,
        "attempts": 1,
        "wall_time_s": 0.1,
    }
    record.update(changes)
    return record


def _lines(path):
    return path.read_text().splitlines()


def test_a_record_edited_by_hand_is_named_and_not_used(tmp_path):
    store = RunStore(tmp_path / STORE_FILE)
    store.add(_record(1.0))
    store.add(_record(2.0))
    lines = _lines(store.path)
    lines[1] = lines[1].replace('"peak_torque_Nm":1.25', '"peak_torque_Nm":999')
    store.path.write_text("\n".join(lines) + "\n")
    again = RunStore(store.path)
    assert run_key(_short(y=1.0)) in again and run_key(_short(y=2.0)) not in again
    assert again.problems == [f"{store.path} line 2: altered after it was written (checksum mismatch); "
                              "that run is computed again"]  # fmt: skip


@pytest.mark.parametrize(
    "line, problem",
    [
        (b'{"key": "ab", "status": "compl', "not JSON (cut short or damaged)"),
        (b"[1, 2]", "not a JSON object (a list)"),
        (b'{"status": "completed"}', "no run key"),
        (json.dumps({k: v for k, v in _record().items() if k != "status"}).encode(), "no status"),
        (json.dumps(_record(status=5)).encode(), "status 5 is not a run status"),
        (json.dumps(_record(metrics=[1, 2])).encode(), "metrics is not an object (a list)"),
        (json.dumps(_record(attempts=0)).encode(), "attempts 0 is not a whole number >= 1"),
        (json.dumps(_record(wall_time_s="fast")).encode(), "wall_time_s 'fast' is not a number >= 0"),
        (json.dumps(_record()).replace("0.5", "NaN").encode(), "not finite"),
        (json.dumps(_record()).encode(), "no checksum"),
    ],
)
def test_every_kind_of_bad_line_is_named(tmp_path, line, problem):
    record, found = parse_line(line)
    assert record is None and problem in found
    path = tmp_path / STORE_FILE
    good = json.dumps(seal(_record(3.0))).encode()
    path.write_bytes(good + b"\n" + line + b"\n")
    store = RunStore(path)
    assert len(store) == 1 and store.lines() == 1
    assert len(store.problems) == 1 and store.problems[0].startswith(f"{path} line 2: ")


def test_a_sealed_record_reads_back(tmp_path):
    record, problem = parse_line(json.dumps(seal(_record())).encode())
    assert problem is None and record["metrics"]["peak_torque_Nm"] == 1.25


class _FullDisk:
    """``os`` for the store, with a disk that fills after ``room`` bytes."""

    def __init__(self, room):
        self.room = room

    def __getattr__(self, name):
        return getattr(os, name)

    def write(self, fd, data):
        if len(data) <= self.room:
            self.room -= len(data)
            return os.write(fd, data)
        os.write(fd, data[: self.room])  # a cut-off line, as a full disk leaves it
        self.room = 0
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_a_full_disk_is_one_error_and_keeps_every_complete_record(tmp_path, monkeypatch):
    import snakepath.store as store_module

    store = RunStore(tmp_path / STORE_FILE)
    store.add(_record(1.0))
    size = store.path.stat().st_size
    monkeypatch.setattr(store_module, "os", _FullDisk(room=10))
    with pytest.raises(StoreError) as exc:
        store.add(_record(2.0))
    message = str(exc.value)
    assert "No space left on device" in message and "1 complete records are kept" in message
    assert "\n" not in message
    monkeypatch.undo()
    assert store.path.stat().st_size == size  # the cut-off line was taken back
    again = RunStore(store.path)
    assert len(again) == 1 and again.problems == []


def test_sweep_on_a_full_disk_exits_2_with_one_line(tmp_path, monkeypatch, capsys):
    import snakepath.store as store_module

    out = tmp_path / "s"
    argv = ["sweep", "--set", "initial.p=[0,0.5],[0,1.5]", "--t-final", "1", "--workers", "1", "--quiet"]
    monkeypatch.setattr(store_module, "os", _FullDisk(room=0))
    code = main([*argv, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert "cannot write the run store (No space left on device)" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    monkeypatch.undo()
    assert not (out / STORE_FILE).exists() or (out / STORE_FILE).read_bytes() == b""


def _table(out):
    with (out / "sweep.csv").open() as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def test_a_resumed_sweep_keeps_every_column_in_the_same_order(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["sweep", "--set", "initial.p=[0,0.5],[0,1.5]", "--t-final", "1", "--workers", "1", "--quiet"]
    assert main([*argv, "--out", str(out)]) == 0
    header, rows = _table(out)
    fresh = json.loads((out / "sweep.json").read_text())
    assert main([*argv, "--out", str(out)]) == 0  # every run from the store
    header2, rows2 = _table(out)
    resumed = json.loads((out / "sweep.json").read_text())
    assert header2 == header
    assert [list(r) for r in resumed] == [list(r) for r in fresh]
    for name in ("engine", "wall_time_s", "status"):
        k = header.index(name)
        assert all(r[k] for r in rows2), name
        assert [r[k] for r in rows2] == [r[k] for r in rows], name
    # a hand-edited record: named on stderr and computed again, the table unchanged in shape
    path = out / STORE_FILE
    lines = _lines(path)
    lines[0] = lines[0].replace('"status":"completed"', '"status":"completed","note":1')
    path.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main([*argv, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"{path} line 1: altered after it was written" in err and "Traceback" not in err
    assert _table(out)[0] == header
    # the altered run computed once more (a third line), the other not
    assert len(_lines(path)) == 3 and RunStore(path).lines() == 2 and len(RunStore(path)) == 2


def test_a_store_that_cannot_be_read_is_one_line(tmp_path, monkeypatch, capsys):
    out = tmp_path / "s"
    out.mkdir()
    (out / STORE_FILE).mkdir()  # a folder where the file should be: EISDIR on reading
    code = main(
        ["sweep", "--set", "initial.p=[0,0.5]", "--t-final", "1", "--quiet", "--force", "--out", str(out)]
    )
    err = capsys.readouterr().err
    assert code == 2 and "cannot read the run store" in err and "Traceback" not in err


@pytest.mark.parametrize(
    "content, what", [(b"", "is empty (0 bytes)"), (b"not a database " * 40, "is not an SQLite database")]
)
def test_a_damaged_or_empty_study_storage_is_one_line_naming_it(tmp_path, capsys, content, what):
    pytest.importorskip("optuna")
    out = tmp_path / "o"
    out.mkdir()
    db = out / "study.db"
    db.write_bytes(content)
    code = main(["tune", "--trials", "2", "--t-final", "2", "--workers", "1", "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert f"{db} {what}" in err and "move it aside" in err and "--storage sqlite:///NEW.db" in err
    assert db.read_bytes() == content  # left as it was
