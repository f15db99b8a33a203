"""Malformed input never gives a traceback: one line naming the field or option, exit code 2.

The scenario cases are *generated* from the pydantic schema (every field of every section of
``Scenario``, found by walking ``model_fields``), so a field added to the schema is covered
without touching this file. Each case writes one TOML file and runs ``snakepath run --check``
in this process (validation and object building, no simulation). Values a field may legally
take (0, a negative or a huge number for some fields) may be accepted (exit 0) instead; NaN,
infinities, wrong types, unknown keys and wrong section types must be rejected.
"""

from __future__ import annotations

import math
import types
import typing
from dataclasses import dataclass

import numpy as np
import pytest
import tomli_w
from pydantic import BaseModel

from snakepath import Result, Scenario
from snakepath.cli import main
from snakepath.scenario import PATH_FIELDS

# -- running one command in this process ------------------------------------------------------


def run_cli(argv, capsys) -> tuple[int, str, str]:
    """Exit code, stdout and stderr of ``snakepath ARGV``; an exception escaping is a failure."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_one_line_error(code, err, needle=None, what=""):
    lines = err.strip().splitlines()
    assert code == 2, f"{what}: exit {code}, stderr {err!r}"
    assert len(lines) == 1, f"{what}: {len(lines)} lines on stderr: {err!r}"
    assert "Traceback" not in err, what
    if needle is not None:
        assert needle in err, f"{what}: {needle!r} not named in {err!r}"


# -- the cases, generated from the schema -----------------------------------------------------


@dataclass(frozen=True)
class Case:
    where: str  # dotted field or section
    label: str
    value: object
    must_reject: bool


def _unwrap(annotation):
    """``X | None`` -> ``X``; ``Annotated[X, ...]`` -> ``X``."""
    while True:
        origin = typing.get_origin(annotation)
        if origin is typing.Annotated:
            annotation = typing.get_args(annotation)[0]
        elif origin in (typing.Union, types.UnionType):
            rest = [a for a in typing.get_args(annotation) if a is not type(None)]
            annotation = rest[0]
        else:
            return annotation


def _kind(annotation):
    a = _unwrap(annotation)
    if isinstance(a, type) and issubclass(a, BaseModel):
        return "section", a
    if typing.get_origin(a) is typing.Literal:
        return "choice", a
    if typing.get_origin(a) is list:
        item = _unwrap(typing.get_args(a)[0])
        return ("points" if typing.get_origin(item) is list else "floats"), a
    if a is bool:
        return "bool", a
    if a is int:
        return "int", a
    if a is float:
        return "float", a
    if a is str:
        return "str", a
    raise AssertionError(f"a schema field of a kind this test does not know: {annotation!r}")


def schema_fields(model=Scenario, prefix=""):
    """``(dotted name, kind, field info)`` for every field and section, depth first."""
    for name, info in model.model_fields.items():
        kind, inner = _kind(info.annotation)
        yield prefix + name, kind, info
        if kind == "section":
            yield from schema_fields(inner, prefix + name + ".")


def _length(info) -> int:
    for m in info.metadata:
        if getattr(m, "min_length", None):
            return m.min_length
    return Scenario().robot.n_links - 1  # initial.q / initial.dq


def cases_for(where: str, kind: str, info) -> list[Case]:
    bad_type = Case(where, "wrong type (string)", "not-a-number", True)
    if kind in ("float", "int"):
        huge = 10**18 if kind == "int" else 1e300
        return [
            Case(where, "NaN", math.nan, True),
            Case(where, "inf", math.inf, True),
            Case(where, "-inf", -math.inf, True),
            Case(where, "zero", 0 if kind == "int" else 0.0, False),
            Case(where, "negative", -1 if kind == "int" else -1.5, False),
            Case(where, "huge", huge, False),
            bad_type,
            Case(where, "wrong type (list)", [1.0], True),
        ]
    if kind == "floats":
        n = _length(info)
        return [
            Case(where, "NaN entry", [math.nan] + [0.0] * (n - 1), True),
            Case(where, "inf entry", [math.inf] + [0.0] * (n - 1), True),
            Case(where, "wrong length", [0.0] * (n + 1), True),
            Case(where, "string entry", ["x"] * n, True),
            bad_type,
        ]
    if kind == "points":
        return [
            Case(where, "NaN coordinate", [[0.0, 0.0], [math.nan, 1.0], [2.0, 0.0]], True),
            Case(where, "three coordinates", [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]], True),
            Case(where, "flat list", [0.0, 1.0, 2.0], True),
            bad_type,
        ]
    if kind == "choice":
        return [Case(where, "unknown choice", "no-such-choice", True), Case(where, "number", 3, True)]
    if kind == "bool":
        return [Case(where, "string", "yes", True), Case(where, "number", 1, True)]
    if kind == "str":
        return [Case(where, "number", 5, True), Case(where, "table", {"a": 1}, True)]
    if kind == "section":
        return [
            Case(where, "unknown key", {"no_such_key": 1.0}, True),
            Case(where, "wrong type (number)", 5, True),
            Case(where, "wrong type (list)", [1, 2], True),
        ]
    raise AssertionError(kind)


PATH_BASES = {
    "line": {"type": "line"},
    "circle": {"type": "circle", "radius": 5.0},
    "waypoints": {"type": "waypoints", "points": [[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]]},
    "spline": {"type": "spline", "points": [[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]]},
}


def base_for(where: str) -> dict:
    """The smallest scenario in which ``where`` is in use (a circle path for path.radius...)."""
    parts = where.split(".")
    data: dict = {}
    if parts[0] == "path" and len(parts) > 1:
        kind = next((t for t, fields in PATH_FIELDS.items() if parts[1] in fields), "line")
        data["path"] = dict(PATH_BASES[kind])
    if parts[0] == "speed" and len(parts) > 1:
        data["speed"] = {"steps": [[0.0, 0.05]]} if parts[1] == "steps" else {"v_ref": 0.05}
    both = {"viscous": {"ct": 1.0, "cn": 10.0}, "coulomb": {"mu_t": 0.1, "mu_n": 0.2}}
    if where.startswith("robot.friction."):
        data["robot"] = {"friction": {k: dict(v) for k, v in both.items()}}
    if where.startswith("controller.model."):
        data["controller"] = {"model": {"friction": {k: dict(v) for k, v in both.items()}}}
    return data


def scenario_with(where: str, value) -> dict:
    data = base_for(where)
    node = data
    keys = where.split(".")
    for key in keys[:-1]:
        node = node.setdefault(key, {})
    if isinstance(value, dict) and isinstance(node.get(keys[-1]), dict):
        node[keys[-1]] = {**node[keys[-1]], **value}
    else:
        node[keys[-1]] = value
    if not data:
        data["name"] = "x"
    return data


ALL_CASES = [c for where, kind, info in schema_fields() for c in cases_for(where, kind, info)]
ALL_CASES += [Case("", "unknown section", {"no_such_section": {"a": 1}}, True)]


def test_the_generator_covers_every_field():
    fields = {where for where, _, _ in schema_fields()}
    assert {"robot.mass", "robot.friction.coulomb.g", "controller.model.friction.viscous.cn"} <= fields
    assert {"path.radius", "speed.steps", "simulation.t_final", "initial.q"} <= fields
    assert fields == {c.where for c in ALL_CASES if c.where}


def test_generated_malformed_scenarios(tmp_path, capsys):
    rejected = accepted = 0
    for k, case in enumerate(ALL_CASES):
        data = case.value if not case.where else scenario_with(case.where, case.value)
        path = tmp_path / f"case{k}.toml"
        path.write_text(tomli_w.dumps(data))
        what = f"{case.where or 'scenario'} = {case.label} ({case.value!r})"
        code, out, err = run_cli(["run", path, "--check", "--out", tmp_path / "out"], capsys)
        if code == 0 and not case.must_reject:
            # an accepted scenario may carry warnings (a start near another branch of the path),
            # never an error or a traceback
            noise = [line for line in err.splitlines() if line.strip() and not line.startswith("warning: ")]
            assert "valid" in out and not noise, what
            accepted += 1
            continue
        assert_one_line_error(code, err, needle=case.where.split(".")[-1] or "no_such_section", what=what)
        assert str(path) in err, f"{what}: the file is not named in {err!r}"
        rejected += 1
    # both branches ran: every must-reject case was rejected, and some legal values passed
    must = sum(c.must_reject for c in ALL_CASES)
    assert rejected >= must > 0 and accepted > 0, (rejected, must, accepted)
    with capsys.disabled():
        print(
            f"\ngenerated malformed-scenario cases: {len(ALL_CASES)} over "
            f"{len({c.where for c in ALL_CASES})} fields and sections: {rejected} rejected with one "
            f"line + exit 2, {accepted} legal values accepted, 0 tracebacks"
        )


# -- files that are not scenarios, and command-line misuse -------------------------------------


BAD_FILES = {
    "latin1": ('name = "café"'.encode("latin-1"), "UTF-8"),
    "utf16": ('name = "x"'.encode("utf-16"), "UTF-8"),
    "png": (b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR", "UTF-8"),
    "nul bytes": (b"name = 'a'\n\0\0\0", "TOML"),
    "deep nesting": (("a = " + "[" * 3000 + "]" * 3000).encode(), "nested"),
    "deep value": (("name = " + "[" * 400 + "]" * 400).encode(), "name"),
    "empty": (b"", "sets nothing"),
    "only comments": (b"# a comment\n\n# another\n", "sets nothing"),
    "bad toml": (b"[robot\nmass = 1", "TOML"),
    "equal waypoints": (b'[path]\ntype = "waypoints"\npoints = [[0, 0], [0, 0], [1, 1]]\n', "path.points"),
    "180 degree corner": (
        b'[path]\ntype = "waypoints"\nclosed = true\npoints = [[0, 0], [2, 0], [1, 0]]\n',
        "path.points",
    ),
    "repeated spline points": (
        b'[path]\ntype = "spline"\npoints = [[0, 0], [1, 1], [1, 1], [2, 0]]\n',
        "path.points",
    ),
    "head swing at gait frequency 0": (
        b'[controller]\ntype = "vhc-headswing"\n[gait]\nfrequency = 0.0\n',
        "gait.frequency",
    ),
    "head swing at amplitude 0": (
        b'[controller]\ntype = "vhc-headswing"\n[gait]\namplitude = 0.0\n',
        "gait.amplitude",
    ),
}


@pytest.mark.parametrize("command", ["run", "export-mjcf"])
def test_files_that_are_not_scenarios(tmp_path, capsys, command):
    for label, (content, needle) in BAD_FILES.items():
        path = tmp_path / "bad.toml"
        path.write_bytes(content)
        argv = [command, path] + (["--check", "--out", tmp_path / "o"] if command == "run" else [])
        code, _, err = run_cli(argv, capsys)
        assert_one_line_error(code, err, needle, what=f"{command} {label}")
    for target in ("/dev/null", tmp_path, tmp_path / "missing.toml"):
        code, _, err = run_cli([command, target], capsys)
        assert_one_line_error(code, err, what=f"{command} {target}")


def test_command_line_misuse(tmp_path, capsys):
    a_file = tmp_path / "a_file"
    dask_out = tmp_path / "d"
    a_file.write_text("x")
    blocked = tmp_path / "blocked"
    (blocked / "result.npz").mkdir(parents=True)
    cases = [
        (["run", "--check", "--out", ""], "--out"),
        (["run", "--check", "--out", "   "], "--out"),
        (["run", "--check", "--out", a_file], "not a folder"),
        (["run", "--check", "--out", a_file / "sub"], "--out"),
        (["run", "--check", "--out", blocked], "--force"),
        (["run", "--check", "--out", "/"], "--out"),
        (["run", "--t-final", "nan", "--check"], "--t-final"),
        (["run", "--t-final", "inf", "--check"], "--t-final"),
        (["run", "--t-final", "0", "--check"], "--t-final"),
        (["run", "--t-final", "abc"], "--t-final"),
        (["run", "--bogus"], "unrecognized"),
        (["sweep", "--out", tmp_path / "s"], "--set"),
        (["sweep", "--set", "gait.amplitude", "--out", tmp_path / "s"], "FIELD=VALUE"),
        (["sweep", "--set", "robot.mass=nan", "--out", tmp_path / "s"], "robot.mass"),
        (["sweep", "--set", "robot.mass.x=1", "--out", tmp_path / "s"], "robot.mass"),
        (["sweep", "--set", "robot.mass=1", "--workers", "0", "--out", tmp_path / "s"], "--workers"),
        (["sweep", "--set", "robot.mass=1", "--out", a_file], "not a folder"),
        (["sweep", "--set", "robot.mass=1", "--out", ""], "--out"),
        (
            ["sweep", "--set", "robot.mass=1", "--dask", "tcp://x", "--dask-timeout", "0", "--out", dask_out],
            "--dask-timeout",
        ),  # fmt: skip
        (["compare", "--workers", "0", "--out", tmp_path / "c"], "--workers"),
        (["compare", "--offsets", "nan", "--out", tmp_path / "c"], "--offsets"),
        (["compare", "--out", blocked], "--force"),
        (["plot", tmp_path / "missing.npz"], "no result file"),
        (["export-mjcf", "--out", ""], "--out"),
        (["export-mjcf", "--out", tmp_path], "not a folder"),
        (["export-mjcf", "--out", a_file / "robot.xml"], "cannot write"),
        (["frobnicate"], "invalid choice"),
    ]
    for argv, needle in cases:
        code, _, err = run_cli(argv, capsys)
        assert_one_line_error(code, err, needle, what=" ".join(map(str, argv)))
    with capsys.disabled():
        print(f"\ncommand-line misuse cases: {len(cases)}, all one line + exit 2")


def test_unreachable_dask_scheduler_is_one_line_after_the_timeout(tmp_path, capsys):
    pytest.importorskip("dask.distributed")
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    argv = ["sweep", "--set", "robot.mass=1", "--dask", f"tcp://127.0.0.1:{port}", "--dask-timeout", "1"]
    code, _, err = run_cli([*argv, "--out", tmp_path / "s", "--quiet"], capsys)
    assert_one_line_error(code, err, "cannot reach the Dask scheduler", what="unreachable scheduler")
    assert "--dask-timeout" in err


# -- damaged result files ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def good_npz(tmp_path_factory):
    from snakepath import simulate

    data = Scenario.paper().to_dict()
    data["simulation"]["t_final"] = 1.0
    path = tmp_path_factory.mktemp("good") / "result.npz"
    simulate(Scenario.from_dict(data)).save(path)
    return path


def _damaged(good: bytes, good_path, folder) -> dict:
    """``name -> file content`` of damaged, truncated, foreign and hand-made result files."""
    loaded = dict(np.load(good_path))
    meta = loaded.pop("meta")
    n_z = loaded["z"].shape[1]

    def npz(**arrays) -> bytes:
        import io

        buf = io.BytesIO()
        np.savez(buf, **arrays)
        return buf.getvalue()

    out = {
        "empty": b"",
        "truncated to half": good[: len(good) // 2],
        "truncated to 100 bytes": good[:100],
        "one byte flipped in the middle": good[: len(good) // 2] + b"\x00" + good[len(good) // 2 + 1 :],
        "text": b"hello, not a result\n",
        "png": b"\x89PNG\r\n\x1a\n" + bytes(64),
        "an empty npz": npz(),
        "no meta": npz(**loaded),
        "no x": npz(meta=meta, **{k: v for k, v in loaded.items() if k != "x"}),
        "meta not JSON": npz(meta=np.array("{not json"), **loaded),
        "meta a list": npz(meta=np.array("[1, 2]"), **loaded),
        "meta without status": npz(meta=np.array('{"message": ""}'), **loaded),
        "meta a number array": npz(meta=np.arange(3), **loaded),
        "x of wrong shape": npz(meta=meta, **{**loaded, "x": loaded["x"][:, :3]}),
        "x of wrong length": npz(meta=meta, **{**loaded, "x": loaded["x"][:-1]}),
        "tau of wrong shape": npz(meta=meta, **{**loaded, "tau": loaded["tau"][:, :1]}),
        "t two-dimensional": npz(meta=meta, **{**loaded, "t": loaded["t"][:, None]}),
        "t decreasing": npz(meta=meta, **{**loaded, "t": loaded["t"][::-1].copy()}),
        "string array": npz(meta=meta, **{**loaded, "y": np.array(["a"] * len(loaded["t"]))}),
        "renamed controller states": npz(
            meta=_meta(meta, state_names=[f"s{k}" for k in range(n_z)]), **loaded
        ),  # fmt: skip
        "values no figure can show": npz(meta=meta, **{**loaded, "x": np.full_like(loaded["x"], 1e308)}),
    }
    import io

    buf = io.BytesIO()
    np.savez(buf, meta=meta, **{**loaded, "z": np.array([object()] * 3, dtype=object)}, allow_pickle=True)
    out["object array"] = buf.getvalue()
    buf = io.BytesIO()
    np.save(buf, loaded["x"])
    out["a plain .npy"] = buf.getvalue()
    return out


#: files that load (they are well formed) but that ``plot`` cannot draw
PLOT_ONLY = ("renamed controller states", "values no figure can show")


def _meta(meta, **changes):
    import json

    return np.array(json.dumps({**json.loads(meta.item()), **changes}))


def test_damaged_result_files(good_npz, tmp_path, capsys):
    from snakepath.sim import ResultFileError

    cases = _damaged(good_npz.read_bytes(), good_npz, tmp_path)
    for label, content in cases.items():
        path = tmp_path / "damaged.npz"
        path.write_bytes(content)
        if label not in PLOT_ONLY:
            with pytest.raises(ResultFileError, match="damaged.npz"):
                Result.load(path)
        code, _, err = run_cli(["plot", path, "--out", tmp_path / "p"], capsys)
        assert_one_line_error(code, err, "damaged.npz", what=f"plot {label}")
    assert Result.load(good_npz).n_links == 4  # the intact file still loads
    with capsys.disabled():
        print(f"\ndamaged result-file cases: {len(cases)}, all one line + exit 2")
