"""The run store's pieces on their own (fast; the kill/resume behaviour is in
tests/test_reliability.py): the run key, NaN-free JSON, append/read-back, a torn last line."""

import json
import math

import pytest

from snakepath import Scenario
from snakepath.record_check import CHECKSUM_FIELD, checksum, seal
from snakepath.store import STORE_FILE, RunStore, json_safe, run_key


def _scenario(**simulation) -> Scenario:
    data = Scenario.paper().to_dict()
    data["simulation"].update(simulation)
    return Scenario.from_dict(data)


def test_the_key_is_what_the_run_computes():
    base = _scenario()
    key = run_key(base)
    assert len(key) == 64 and int(key, 16) >= 0
    labelled = base.model_copy(update={"name": "other name", "description": "other words"})
    assert run_key(labelled) == key  # labels do not enter
    assert run_key(_scenario(t_final=base.simulation.t_final + 1)) != key
    assert run_key(base, engine=base.simulation.engine) == key  # the scenario's own engine by default
    assert run_key(base, engine="reference") != key != run_key(base, engine="fast")
    assert run_key(base, engine="reference") != run_key(base, engine="fast")


def test_json_safe_replaces_nan_and_infinities_everywhere():
    value = {"a": math.nan, 1: [1.0, math.inf, (-math.inf, 2.5)], "b": {"c": "text", "d": None, "e": 3}}
    assert json_safe(value) == {
        "a": None,
        "1": [1.0, None, [None, 2.5]],
        "b": {"c": "text", "d": None, "e": 3},
    }
    assert json_safe(0.5) == 0.5 and json_safe(math.nan) is None and json_safe("x") == "x"
    assert json_safe(7) == 7 and json_safe(True) is True


def _body(record: dict) -> dict:
    """A record as the test wrote it: without the checksum the store adds."""
    return {k: v for k, v in record.items() if k != CHECKSUM_FIELD}


def _line(record: dict) -> str:
    """A record's line as the store writes it (sealed with a valid checksum, compact JSON)."""
    return json.dumps(seal(record), separators=(",", ":"))


def test_records_are_appended_and_read_back(tmp_path):
    store = RunStore.in_folder(tmp_path / "new")
    assert store.path == tmp_path / "new" / STORE_FILE and len(store) == 0 and store.lines() == 0
    assert "a" not in store and store.get("a") is None and store.records() == []
    store.add({"key": "a", "status": "completed", "value": math.nan})
    store.add({"key": "b", "status": "completed", "value": 1})
    # a newer record of a key wins, every line counts
    store.add({"key": "a", "status": "completed", "value": 2})
    assert ("a" in store, "b" in store, len(store), store.lines()) == (True, True, 2, 3)
    assert _body(store.get("a")) == {"key": "a", "status": "completed", "value": 2}
    assert store.get("a")[CHECKSUM_FIELD] == checksum(store.get("a"))  # sealed as written
    again = RunStore.in_folder(tmp_path / "new")
    assert (len(again), again.lines(), again.problems) == (2, 3, [])  # every line read back and trusted
    assert [r["key"] for r in again.records()] == ["a", "b"] and again.get("a")["value"] == 2
    assert again.get("a") == store.get("a")  # checksum included: read back as written
    first = json.loads(again.path.read_text().splitlines()[0])
    assert _body(first) == {"key": "a", "status": "completed", "value": None}  # NaN written as null
    assert first[CHECKSUM_FIELD] == checksum(first)
    with pytest.raises(ValueError, match="string 'key'"):
        store.add({"key": 3})
    with pytest.raises(ValueError, match="string 'key'"):
        store.add({"value": 1})


def test_a_torn_last_line_is_skipped_and_the_next_record_starts_fresh(tmp_path):
    path = tmp_path / STORE_FILE
    good = _line({"key": "a", "status": "completed", "v": 1})
    torn = _line({"key": "b", "status": "completed", "v": 2})[:-7]  # a kill cut the last write short
    path.write_text(good + "\n\n[1, 2]\n" + _line({"no": "key"}) + "\n" + _line({"key": 5}) + "\n" + torn)
    store = RunStore(path)
    assert (len(store), store.lines(), "a" in store, "b" in store) == (1, 1, True, False)
    # named: [1, 2], no key, a non-string key, the torn line (the blank line is no problem)
    assert len(store.problems) == 4
    assert all(f"line {n}:" in p for n, p in zip((3, 4, 5, 6), store.problems, strict=True)), store.problems
    assert "not JSON" in store.problems[-1]
    store.add({"key": "c", "status": "completed", "v": 3})
    lines = path.read_text().split("\n")
    assert lines[-3] == torn  # the torn line is left as it was ...
    c = _line({"key": "c", "status": "completed", "v": 3})
    assert lines[-2] == c and lines[-1] == ""  # ... and c starts on a line of its own
    again = RunStore(path)
    assert [r["key"] for r in again.records()] == ["a", "c"] and again.lines() == 2
    assert _body(again.get("c")) == {"key": "c", "status": "completed", "v": 3}


def test_the_key_is_the_digest_of_the_canonical_json():
    """The key's formula is part of every store on disk: sorted keys, compact separators."""
    import hashlib

    from snakepath._version import __version__

    sc = _scenario()
    data = {k: v for k, v in sc.to_dict().items() if k not in ("name", "description")}
    payload = {"scenario": data, "engine": sc.simulation.engine, "version": __version__}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=False)
    assert run_key(sc) == hashlib.sha256(text.encode()).hexdigest()


def test_the_store_file_is_not_executable(tmp_path):
    import stat

    store = RunStore(tmp_path / STORE_FILE)
    store.add({"key": "a"})
    mode = stat.S_IMODE(store.path.stat().st_mode)
    assert mode & 0o111 == 0 and mode & 0o600 == 0o600, oct(mode)


def test_records_are_one_per_line_with_no_blank_lines(tmp_path):
    store = RunStore(tmp_path / "a" / "b" / STORE_FILE)  # folders made as needed
    store.add({"key": "a", "status": "completed"})
    store.add({"key": "b", "status": "error"})
    text = store.path.read_text()
    a, b = _line({"key": "a", "status": "completed"}), _line({"key": "b", "status": "error"})
    assert text == a + "\n" + b + "\n"
    lines = text.split("\n")
    assert len(lines) == 3 and lines[-1] == "" and all(lines[:-1])  # two lines, each ended, none blank
    assert [_body(json.loads(line)) for line in lines[:-1]] == [
        {"key": "a", "status": "completed"},
        {"key": "b", "status": "error"},
    ]
