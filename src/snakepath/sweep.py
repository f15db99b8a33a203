"""Many runs at once: ``simulate_many`` on local processes, or on a Dask cluster.

Results come back in input order; a run that raises holds a :class:`FailedRun` in its place.
With a :class:`~snakepath.store.RunStore` each run is recorded as it finishes and a stored run
is not computed again (:class:`StoredRun`); a worker that dies costs only its run, retried
once, then a :class:`FailedRun` (``"WorkerDied"``); no worker outlives its parent
(``PR_SET_PDEATHSIG`` on Linux, a 0.5 s parent check everywhere); Ctrl-C stops the workers
before returning (docs/reliability.md). Inside ``with reuse_workers():`` the worker processes
outlive each call and serve the next one, so a loop of many small calls (a tuning study's
batches) starts them, and loads the compiled kernels into them, once.
"""

from __future__ import annotations

import json
import multiprocessing
import re
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import wait

from ._workers import Worker, exit_reason, kept_workers, processors, retire, reuse_workers
from .metrics import METRIC_KEYS
from .runner import simulate
from .scenario import Scenario
from .sim import Result

__all__ = [
    "MAX_ATTEMPTS",
    "FailedRun",
    "StoredRun",
    "SummarizedRun",
    "assign_field",
    "default_workers",
    "flat_columns",
    "reuse_workers",
    "simulate_many",
]

#: attempts a run gets when its worker process dies under it (one retry)
MAX_ATTEMPTS = 2
WORKER_DIED = "WorkerDied"


@dataclass(frozen=True)
class FailedRun:
    """A run that raised instead of returning a :class:`~snakepath.sim.Result`.

    ``retryable`` is True when the run itself did not fail but the machinery around it did
    (its worker process died, the Dask cluster lost it): such a run is not stored, so the next
    resume computes it again.

    Parameters
    ----------
    index : int
        Position of the run in the input.
    scenario_name : str
        Its scenario's name.
    error_type : str
        The exception's class name.
    message : str
        The exception's message.
    traceback : str
        The formatted traceback (empty when a worker process died).
    attempts : int
        How many times it was tried.
    retryable : bool
        See above.
    """

    index: int
    scenario_name: str
    error_type: str
    message: str
    traceback: str = ""
    attempts: int = 1
    retryable: bool = False

    ok = False
    status = "error"

    def metrics(self) -> dict:
        """The row of a run that raised: ``status = "error"`` and the error.

        Returns
        -------
        dict
        """
        return {"status": self.status, "error": f"{self.error_type}: {self.message}"}


class _Finished:
    """``ok`` from ``status``, as a :class:`~snakepath.sim.Result` has it."""

    @property
    def ok(self) -> bool:
        return self.status == "completed"


@dataclass(frozen=True)
class StoredRun(_Finished):
    """A run finished by an earlier call, read back from a :class:`~snakepath.store.RunStore`:
    its stored record (status, metrics, error), no arrays.

    Parameters
    ----------
    index : int
        Position of the run in the input.
    record : dict
        Its record in the store (``status``, ``metrics``, ``error`` ...).

    Attributes
    ----------
    status : str
        The stored run's :class:`~snakepath.sim.Status` value.
    ok : bool
        True when it completed.
    """

    index: int
    record: dict

    @property
    def status(self) -> str:
        return self.record["status"]

    def metrics(self) -> dict:
        """The stored metrics with ``status`` (and ``error``, if any), in the order ``Result.metrics()``
        gives them (so a resumed table has the columns of a fresh one).

        Returns
        -------
        dict
        """
        stored = dict(self.record.get("metrics") or {})
        if stored:
            out = {k: (self.status if k == "status" else stored.pop(k, None)) for k in METRIC_KEYS}
            out.update(stored)
        else:  # a run that raised: its row is status and error, as FailedRun.metrics() gives it
            out = {"status": self.status}
        if self.record.get("error"):
            out["error"] = self.record["error"]
        return out

    @property
    def metadata(self) -> dict:
        """``engine`` (the engine that ran it) and ``wall_time_s`` of the stored run."""
        return {"engine": self.record.get("engine_used"), "wall_time_s": self.record.get("wall_time_s")}

    @property
    def summary(self) -> dict | None:
        """What ``summarize`` returned for the run when it was computed (None: not given)."""
        return self.record.get("summary")


@dataclass(frozen=True)
class SummarizedRun(_Finished):
    """A run reduced, in its worker, to what a study keeps: ``simulate_many(summarize=...)``.

    No arrays travel back from the worker.

    Parameters
    ----------
    index : int
        Position of the run in the input.
    status, message : str
        How the run ended (:class:`~snakepath.sim.Result`).
    run_metrics : dict
        The run's :meth:`~snakepath.sim.Result.metrics` (returned by :meth:`metrics`).
    summary : dict
        What ``summarize(scenario, result)`` returned (JSON values).
    metadata : dict
        ``engine``, ``engine_reason`` and ``wall_time_s`` of the run's metadata.
    """

    index: int
    status: str
    message: str
    run_metrics: dict
    summary: dict
    metadata: dict

    def metrics(self) -> dict:
        """The run's :meth:`~snakepath.sim.Result.metrics`, computed in its worker.

        Returns
        -------
        dict
        """
        return dict(self.run_metrics)


def _run_one(index: int, scenario: Scenario, engine: str | None, summarize: Callable | None = None):
    """``(result or FailedRun, wall time in s)``; never raises for a failing run."""
    start = time.perf_counter()
    try:
        result = simulate(scenario, engine=engine)
        result.metadata["wall_time_s"] = time.perf_counter() - start
        if summarize is not None:
            summary = summarize(scenario, result)
            keep = {
                k: result.metadata[k]
                for k in ("engine", "engine_reason", "wall_time_s")
                if k in result.metadata
            }
            result = SummarizedRun(index, result.status, result.message, result.metrics(), summary, keep)
    except Exception as exc:  # reported in the list, not raised: one bad run must not lose the rest
        result = FailedRun(index, scenario.name, type(exc).__name__, str(exc), traceback.format_exc())
    return result, time.perf_counter() - start


def assign_field(data: dict, field: str, value, option: str = "--set") -> None:
    """Set the dotted scenario field ``field`` (``"gait.amplitude"``, ``"controller.model.mass"``)
    to ``value`` in the scenario table ``data`` (as from ``Scenario.to_dict()``), creating the
    sections on the way; validation is left to ``Scenario.from_dict``.

    Parameters
    ----------
    data : dict
        A scenario table, changed in place.
    field : str
        Section names and the field name joined by dots.
    value : object
        Any TOML value.
    option : str
        The option or file named in the error message.

    Raises
    ------
    ScenarioError
        A name on the way is a value, not a section.
    """
    from .scenario import ScenarioError, retype_controller

    if field == "controller.type":  # a new type keeps only the fields it has
        data["controller"] = retype_controller(data.get("controller"), value)
        return
    keys = field.split(".")
    node = data
    for key in keys[:-1]:
        child = node.get(key)
        if child is None:
            child = node[key] = {}
        if not isinstance(child, dict):
            raise ScenarioError(f"{option} {field}: {key!r} is a value, not a section")
        node = child
    node[keys[-1]] = value


_PER_SEGMENT = re.compile(r"^(?P<name>.+)_per_segment(?P<unit>_[A-Za-z]+)?$")


def flat_columns(row: dict) -> dict:
    """``row`` for a CSV file: a per-segment metric spread over columns of its own, any other
    list (a swept vector such as ``initial.p``) one cell holding its JSON.

    A per-segment metric ``NAME_per_segment_UNIT`` (a list, one value per segment of a
    waypoint path) becomes ``NAME_seg1_UNIT``, ``NAME_seg2_UNIT``, ...; None where others hold
    lists stays one empty column (the CSV's header is the union of the rows' columns).

    Parameters
    ----------
    row : dict
        One run's swept values and metrics (``sweep.json``'s rows).

    Returns
    -------
    dict
        Scalars only, in the order of ``row`` (a metric's segment columns where it was).
    """
    out = {}
    for key, value in row.items():
        m = _PER_SEGMENT.match(key)
        if m and isinstance(value, list | tuple):
            for k, item in enumerate(value, start=1):
                out[f"{m['name']}_seg{k}{m['unit'] or ''}"] = item
        elif isinstance(value, list | tuple | dict):
            out[key] = json.dumps(value)
        else:
            out[key] = value
    return out


def default_workers() -> int:
    """Usable cores of this machine (respects CPU affinity).

    Returns
    -------
    int
    """
    return max(1, processors())


def simulate_many(
    scenarios: Iterable[Scenario],
    workers: int | None = None,
    *,
    engine: str | None = None,
    client=None,
    progress: bool = False,
    store=None,
    on_result: Callable | None = None,
    summarize: Callable | None = None,
) -> list[Result | FailedRun | StoredRun | SummarizedRun]:
    """Run every scenario; return results in input order.

    Parameters
    ----------
    scenarios : iterable of Scenario
    workers : int, optional
        Local processes (default: the usable cores). ``1`` runs in this process.
    engine : str, optional
        Passed to :func:`snakepath.simulate` (default: each scenario's ``simulation.engine``).
    client : dask.distributed.Client, optional
        Run on this Dask cluster instead of local processes (``pip install -e '.[dask]'``).
    progress : bool
        A progress bar over finished runs.
    store : snakepath.store.RunStore, optional
        Skip the runs already in it (their places hold a :class:`StoredRun`) and record each
        new run as soon as it finishes (key :func:`snakepath.store.run_key`). Runs whose worker
        died are not recorded.
    on_result : callable, optional
        ``on_result(index, result, wall_time_s)`` in this process as each new run finishes,
        in finishing order.
    summarize : callable, optional
        ``summarize(scenario, result) -> dict``, called in the worker right after each run
        (a module-level function, so that it pickles): the run's place then holds a
        :class:`SummarizedRun` instead of the :class:`~snakepath.sim.Result`, so a study of
        thousands of runs never holds their arrays, and the dict is kept in the store record
        under ``"summary"`` (a :class:`StoredRun` gives it back as ``.summary``). A
        ``summarize`` that raises makes the run a :class:`FailedRun`.

    Returns
    -------
    list of Result or FailedRun
        In input order.
    """
    from .store import run_key

    scenarios = list(scenarios)
    for i, sc in enumerate(scenarios):
        if not isinstance(sc, Scenario):
            raise TypeError(f"scenarios[{i}] must be a Scenario (got {type(sc).__name__})")
    if workers is not None and int(workers) < 1:
        raise ValueError(f"workers must be >= 1 (got {workers})")
    out: list = [None] * len(scenarios)
    keys = [run_key(sc, engine) for sc in scenarios] if store is not None else []
    todo, first = [], {}
    for i in range(len(scenarios)):
        if store is not None and keys[i] in store:
            out[i] = StoredRun(i, store.get(keys[i]))
        elif store is not None and keys[i] in first:  # the same run twice in one call: once
            continue
        else:
            first.setdefault(keys[i] if store is not None else i, i)
            todo.append(i)
    bar = _bar(len(todo)) if progress and todo else None

    def finished(i: int, result, seconds: float, attempts: int = 1) -> None:
        out[i] = result
        if store is not None and not getattr(result, "retryable", False):
            store.add(_record(keys[i], scenarios[i], engine, result, seconds, attempts))
        if on_result is not None:
            on_result(i, result, seconds)
        if bar is not None:
            bar.update()

    try:
        if client is not None:
            _on_dask(client, scenarios, todo, engine, finished, summarize)
        else:
            n = default_workers() if workers is None else int(workers)
            if n == 1 or len(todo) <= 1:
                for i in todo:
                    finished(i, *_run_one(i, scenarios[i], engine, summarize))
            else:
                _on_processes(scenarios, todo, min(n, len(todo)), engine, finished, summarize)
    finally:
        if bar is not None:
            bar.close()
    if store is not None:  # duplicates within the call share the one computed result
        for i, result in enumerate(out):
            if result is None:
                out[i] = out[first[keys[i]]]
    return out


def _record(key: str, scenario: Scenario, engine, result, seconds: float, attempts: int = 1) -> dict:
    from ._version import __version__

    error = None
    if isinstance(result, FailedRun):
        error = f"{result.error_type}: {result.message}"
    metrics = {k: v for k, v in result.metrics().items() if k not in ("status", "error")}
    if isinstance(result, Result | SummarizedRun) and result.message and not result.ok:
        error = result.message
    record = {
        "key": key,
        "name": scenario.name,
        "scenario": scenario.to_dict(),
        "engine": engine or scenario.simulation.engine,
        "engine_used": result.metadata.get("engine") if isinstance(result, Result | SummarizedRun) else None,
        "version": __version__,
        "status": result.status,
        "metrics": metrics,
        "error": error,
        "attempts": max(getattr(result, "attempts", 1), attempts),  # a worker died under the others
        # the run's own time, as the table of a fresh run shows it (seconds: also summarize)
        "wall_time_s": getattr(result, "metadata", {}).get("wall_time_s", seconds),
    }
    if isinstance(result, SummarizedRun):
        record["summary"] = result.summary
    return record


# -- local processes ------------------------------------------------------------------------


def _run_task(task):
    """In a worker: ``(index, (result, seconds))`` of the task ``(index, scenario, engine, summarize)``."""
    return task[0], _run_one(*task)


def _unpicklable(task, reply, exc):
    """In a worker: the reply for a result that does not pickle (a :class:`FailedRun`)."""
    i, scenario = task[0], task[1]
    return i, (FailedRun(i, scenario.name, type(exc).__name__, str(exc)), reply[1][1])


def _on_processes(scenarios, todo, n_workers, engine, finished, summarize=None) -> None:
    ctx = multiprocessing.get_context()
    pending = deque(todo)
    deaths = dict.fromkeys(todo, 0)
    pool: list[Worker] = []
    kept = kept_workers()

    def assign(worker: Worker) -> bool:
        while pending:
            i = pending.popleft()
            try:
                worker.conn.send((i, scenarios[i], engine, summarize))
            except OSError:  # the worker died before it got the task: it goes back in line
                pending.appendleft(i)
                return False
            worker.task = i
            return True
        return False

    def done_with(worker: Worker) -> None:
        pool.remove(worker)
        if kept is not None and worker.process.is_alive():
            kept.append(worker)  # idle, for the next call inside reuse_workers()
        else:
            retire(worker)

    try:
        while kept and len(pool) < n_workers:
            worker = kept.pop()
            if worker.process.is_alive():
                pool.append(worker)
            else:
                worker.process.join()
                worker.conn.close()
        pool.extend(Worker(ctx, _run_task, _unpicklable) for _ in range(n_workers - len(pool)))
        for worker in list(pool):
            if not assign(worker):
                done_with(worker)
        while pool:
            ready = set(wait([w.conn for w in pool] + [w.process.sentinel for w in pool]))
            for worker in list(pool):
                message = None
                if worker.conn in ready or worker.conn.poll():
                    try:
                        message = worker.conn.recv()
                    except (EOFError, OSError):
                        message = None
                if message is not None:
                    i, (result, seconds) = message
                    worker.task = None
                    if deaths[i]:
                        result = _with_attempts(result, deaths[i] + 1)
                    finished(i, result, seconds, deaths[i] + 1)
                    if not assign(worker):
                        done_with(worker)
                    continue
                if worker.process.sentinel not in ready and worker.process.is_alive():
                    continue
                # the worker died without sending its result
                worker.process.join()
                pool.remove(worker)
                worker.conn.close()
                i = worker.task
                if i is not None:
                    deaths[i] += 1
                    if deaths[i] < MAX_ATTEMPTS:
                        pending.appendleft(i)
                    else:
                        code = worker.process.exitcode
                        finished(i, FailedRun(
                            i, scenarios[i].name, WORKER_DIED,
                            f"the worker process died while computing this run "
                            f"({exit_reason(code)}) on each of {deaths[i]} attempts",
                            attempts=deaths[i], retryable=True,
                        ), 0.0)  # fmt: skip
                if pending:
                    fresh = Worker(ctx, _run_task, _unpicklable)
                    pool.append(fresh)
                    if not assign(fresh):
                        done_with(fresh)
    finally:
        for worker in pool:  # interrupted: stop every worker before returning
            worker.process.kill()
        for worker in pool:
            worker.process.join()
            worker.conn.close()


def _with_attempts(result, attempts: int):
    if isinstance(result, FailedRun):
        from dataclasses import replace

        return replace(result, attempts=attempts)
    return result


# -- Dask -----------------------------------------------------------------------------------


def _on_dask(client, scenarios: Sequence[Scenario], todo, engine, finished, summarize=None) -> None:
    from dask.distributed import as_completed

    futures = {client.submit(_run_one, i, scenarios[i], engine, summarize, pure=False): i for i in todo}
    for fut in as_completed(list(futures)):
        i = futures[fut]
        try:
            result, seconds = fut.result()
        except Exception as exc:  # the cluster lost the run (e.g. KilledWorker): not the run's fault
            name, kind = scenarios[i].name, type(exc).__name__
            result, seconds = FailedRun(i, name, kind, str(exc), retryable=True), 0.0
        finished(i, result, seconds)


def _bar(total):
    from tqdm.auto import tqdm

    return tqdm(total=total, unit="run")
