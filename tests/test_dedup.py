"""``simulate_many`` with a store computes each distinct run once, even when the same run
(same :func:`~snakepath.store.run_key`) appears several times in one call."""

import pytest

from snakepath import Scenario
from snakepath.store import RunStore, run_key
from snakepath.sweep import simulate_many


def _short(y=1.0, name=None) -> Scenario:
    data = Scenario.paper().to_dict()
    data["simulation"]["t_final"] = 2.0
    data["initial"]["p"] = [0.0, y]
    if name is not None:
        data["name"] = name
    return Scenario.from_dict(data)


@pytest.mark.parametrize("workers", [1, 2])
def test_identical_runs_in_one_call_are_computed_once(tmp_path, workers):
    a, renamed, b = _short(1.0), _short(1.0, name="the same run, another name"), _short(0.5)
    assert run_key(a) == run_key(renamed) != run_key(b)
    computed = []
    store = RunStore.in_folder(tmp_path)
    runs = simulate_many(
        [a, renamed, b, a], workers=workers, store=store, on_result=lambda i, r, s: computed.append(i)
    )
    assert sorted(computed) == [0, 2]  # the first of each key, once
    assert store.lines() == 2
    assert runs[1] is runs[0] and runs[3] is runs[0]  # the duplicates share the one result
    assert all(r.ok for r in runs) and runs[2] is not runs[0]
    assert runs[2].cross_track[0] == pytest.approx(0.5) and runs[0].cross_track[0] == pytest.approx(1.0)


def test_without_a_store_every_run_is_computed():
    computed = []
    runs = simulate_many([_short(), _short()], workers=1, on_result=lambda i, r, s: computed.append(i))
    assert sorted(computed) == [0, 1] and runs[0] is not runs[1]
