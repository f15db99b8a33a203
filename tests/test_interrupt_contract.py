"""One interrupt contract on every engine: Ctrl-C or SIGTERM keeps what was computed as a result
with status ``interrupted`` and exits 130 (SIGINT) or 143 (SIGTERM); the losing writer of a
shared ``--out`` says it lost (docs/reliability.md)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from snakepath import Scenario, simulate
from snakepath.cli.common import OutputFolder, UserError

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def _scenario_file(tmp_path, engine: str) -> str:
    data = Scenario.paper().to_dict()
    data["simulation"].update(t_final=1e5, sample_dt=1.0, engine=engine)
    path = tmp_path / f"{engine}.toml"
    path.write_text(Scenario.from_dict(data).to_toml())
    return str(path)


@pytest.mark.parametrize("engine", ["reference", "fast"])
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_run_keeps_its_samples_and_exits_130_or_143(tmp_path, engine, sig, code):
    data = Scenario.paper().to_dict()
    data["simulation"].update(t_final=1.0, engine=engine)
    simulate(Scenario.from_dict(data))  # the compiled kernels in the cache the child reads
    out = tmp_path / "out"
    scenario = _scenario_file(tmp_path, engine)
    child = (  # warmed up (kernels loaded) before "ready": the signal then lands while the run steps
        "import sys; from snakepath import Scenario, simulate; from snakepath.cli import build_parser, main; "
        "build_parser(); "
        f"s = Scenario.from_toml({scenario!r}); d = s.to_dict(); d['simulation']['t_final'] = 2.0; "
        "simulate(Scenario.from_dict(d)); print('ready', flush=True); "
        f"sys.exit(main(['run', {scenario!r}, '--out', {str(out)!r}, '--quiet']))"
    )
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)  # fmt: skip
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(3.0)  # stepping by now (a 1e5 s run takes minutes)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    name = "SIGTERM" if sig == signal.SIGTERM else "Ctrl-C"
    assert f"interrupted ({name})" in err and "status interrupted" in err
    meta = json.loads(np.load(out / "result.npz")["meta"].item())
    assert meta["status"] == "interrupted"
    assert f"kept the {len(np.load(out / 'result.npz')['t'])} samples" in err  # at least the start


def test_the_losing_writer_of_a_shared_out_says_it_lost(tmp_path):
    target = tmp_path / "shared"
    first = OutputFolder(target, command="run")
    second = OutputFolder(target, command="run")  # both started before either finished
    with first as tmp:
        (tmp / "a.txt").write_text("first")
    with pytest.raises(UserError, match="lost the race and wrote nothing"):
        with second as tmp:
            (tmp / "a.txt").write_text("second")
    assert (target / "a.txt").read_text() == "first"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["shared"]  # no partial folder left
    with OutputFolder(target, command="run") as tmp:  # started after: replaces as before
        (tmp / "a.txt").write_text("third")
    assert (target / "a.txt").read_text() == "third"
