"""Many runs at once: ``simulate_many`` on local processes, or on a Dask cluster.

Results come back in input order. A run that raises does not take the others down: its
place in the list holds a :class:`FailedRun` with the error, and ``ok`` is False.
"""

from __future__ import annotations

import os
import time
import traceback
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

from .runner import simulate
from .scenario import Scenario
from .sim import Result


@dataclass(frozen=True)
class FailedRun:
    """A run that raised instead of returning a :class:`~snakepath.sim.Result`.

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
    """

    index: int
    scenario_name: str
    error_type: str
    message: str
    traceback: str = ""

    ok = False
    status = "error"

    def metrics(self) -> dict:
        """The row of a run that raised: ``status = "error"`` and the error.

        Returns
        -------
        dict
        """
        return {"status": self.status, "error": f"{self.error_type}: {self.message}"}


def _run_one(index: int, scenario: Scenario, engine: str | None) -> Result | FailedRun:
    try:
        start = time.perf_counter()
        result = simulate(scenario, engine=engine)
        result.metadata["wall_time_s"] = time.perf_counter() - start
        return result
    except Exception as exc:  # reported in the list, not raised: one bad run must not lose the rest
        return FailedRun(index, scenario.name, type(exc).__name__, str(exc), traceback.format_exc())


def default_workers() -> int:
    """Usable cores of this machine (respects CPU affinity).

    Returns
    -------
    int
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def simulate_many(
    scenarios: Iterable[Scenario],
    workers: int | None = None,
    *,
    engine: str | None = None,
    client=None,
    progress: bool = False,
) -> list[Result | FailedRun]:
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

    Returns
    -------
    list of Result or FailedRun
        In input order.
    """
    scenarios = list(scenarios)
    for i, sc in enumerate(scenarios):
        if not isinstance(sc, Scenario):
            raise TypeError(f"scenarios[{i}] must be a Scenario (got {type(sc).__name__})")
    if client is not None:
        return _on_dask(client, scenarios, engine, progress)
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"workers must be >= 1 (got {workers})")
    bar = _bar(len(scenarios)) if progress else None
    out: list[Result | FailedRun | None] = [None] * len(scenarios)
    try:
        if workers == 1 or len(scenarios) <= 1:
            for i, sc in enumerate(scenarios):
                out[i] = _run_one(i, sc, engine)
                if bar is not None:
                    bar.update()
        else:
            with ProcessPoolExecutor(max_workers=min(workers, len(scenarios))) as pool:
                futures = {pool.submit(_run_one, i, sc, engine): i for i, sc in enumerate(scenarios)}
                for fut in as_completed(futures):
                    i = futures[fut]
                    try:
                        out[i] = fut.result()
                    except Exception as exc:  # a worker process died
                        out[i] = FailedRun(i, scenarios[i].name, type(exc).__name__, str(exc))
                    if bar is not None:
                        bar.update()
    finally:
        if bar is not None:
            bar.close()
    return out  # type: ignore[return-value]


def _on_dask(client, scenarios: Sequence[Scenario], engine: str | None, progress: bool):
    futures = [client.submit(_run_one, i, sc, engine, pure=False) for i, sc in enumerate(scenarios)]
    if progress:
        from dask.distributed import progress as dask_progress

        dask_progress(futures)
    return client.gather(futures)


def _bar(total):
    from tqdm.auto import tqdm

    return tqdm(total=total, unit="run")
