"""A run store: one JSON line per finished run, keyed by a digest of what the run computes.

Any study made of many runs (``snakepath sweep`` today; a robustness study or a tuning loop
can use the same store) appends a record the moment a run finishes, and on a rerun skips every
run whose key is already stored. A study killed at any moment therefore loses no finished run
and, run again with the same command, recomputes none.

File format (``runs.jsonl`` in the study's output folder): UTF-8, one JSON object per line::

    {"key": "<sha256 hex>", "scenario": {...}, "engine": "auto", "version": "0.1.0",
     "status": "completed", "metrics": {...}, "error": null, "attempts": 1,
     "wall_time_s": 0.41, ...}

``key`` is :func:`run_key`: a SHA-256 over the scenario's fields (its ``name`` and
``description`` left out: they do not change the result), the engine asked for and the
package version. A record may carry any further JSON fields a study wants to keep. Every line
is written with one ``write`` call, flushed and ``fsync``-ed, under an exclusive ``flock``; a
line cut short by a kill is ignored when the file is read back, so the worst a kill can do is
lose the run that was being written (which is then computed again).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator
from pathlib import Path as FilePath

import numpy as np

from .metrics import finite

__all__ = ["STORE_FILE", "RunStore", "json_safe", "run_key"]

#: the store's file name inside a study's output folder
STORE_FILE = "runs.jsonl"
#: scenario fields that label a run without changing what it computes
_LABELS = ("name", "description")


def run_key(scenario, engine: str | None = None) -> str:
    """SHA-256 hex digest of what a run computes: the scenario minus its labels, the engine
    asked for (None: the scenario's own ``simulation.engine``) and the package version.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario; its ``name`` and ``description`` do not enter the key.
    engine : str, optional
        The engine asked for (``"auto"``, ``"fast"``, ``"reference"``).

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    from ._version import __version__

    data = {k: v for k, v in scenario.to_dict().items() if k not in _LABELS}
    payload = {"scenario": data, "engine": engine or data["simulation"]["engine"], "version": __version__}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


class RunStore:
    """The append-only record of finished runs in ``path`` (created on the first record).

    ``store.get(key)`` is the latest record of a key, ``key in store`` says whether it is
    stored, ``store.add(record)`` appends one (``record["key"]`` required), ``len(store)`` counts
    distinct keys and :meth:`lines` counts every record written (a key written twice shows up
    there: the kill/resume tests use it to prove no run was computed twice).

    Parameters
    ----------
    path : str or os.PathLike
        The JSON-lines file; read at once if it exists, created on the first :meth:`add`.
    """

    def __init__(self, path):
        self.path = FilePath(path)
        self._records: dict[str, dict] = {}
        self._lines = 0
        for record in self._read():
            self._records[record["key"]] = record
            self._lines += 1

    @classmethod
    def in_folder(cls, folder) -> RunStore:
        """The store of a study's output folder, ``folder / STORE_FILE``.

        Parameters
        ----------
        folder : str or os.PathLike
            The study's output folder.

        Returns
        -------
        RunStore
        """
        return cls(FilePath(folder) / STORE_FILE)

    def _read(self) -> Iterator[dict]:
        try:
            raw = self.path.read_bytes()
        except FileNotFoundError:
            return
        for line in raw.split(b"\n"):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except ValueError:  # a line cut short by a kill, or damage: that run is recomputed
                continue
            if isinstance(record, dict) and isinstance(record.get("key"), str):
                yield record

    def __contains__(self, key: str) -> bool:
        return key in self._records

    def __len__(self) -> int:
        return len(self._records)

    def get(self, key: str) -> dict | None:
        """The latest record stored under ``key``.

        Parameters
        ----------
        key : str
            A :func:`run_key`.

        Returns
        -------
        dict or None
            None when ``key`` is not stored.
        """
        return self._records.get(key)

    def lines(self) -> int:
        """Records written so far (every line, duplicates included).

        Returns
        -------
        int
        """
        return self._lines

    def records(self) -> list[dict]:
        """The latest record of every stored key, in the order the keys were first written.

        Returns
        -------
        list of dict
        """
        return list(self._records.values())

    def add(self, record: dict) -> None:
        """Append ``record`` (a JSON object with a string ``key``) and make it durable.

        Parameters
        ----------
        record : dict
            JSON-serializable; NaN and infinities are written as null.
        """
        if not isinstance(record.get("key"), str):
            raise ValueError("a store record needs a string 'key'")
        line = json.dumps(json_safe(record), allow_nan=False, separators=(",", ":")) + "\n"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            _lock(fd)
            # a previous writer killed mid-line left no newline: start on a fresh line
            if os.fstat(fd).st_size and _last_byte(self.path) != b"\n":
                line = "\n" + line
            os.write(fd, line.encode())
            os.fsync(fd)
        finally:
            os.close(fd)
        self._records[record["key"]] = record
        self._lines += 1


def json_safe(value):
    """``value`` with every NaN or infinity replaced by None (JSON has neither,
    :func:`snakepath.metrics.finite`) and NumPy scalars made Python ones, recursively through
    dicts (keys made strings), lists and tuples.

    Parameters
    ----------
    value : object
        A float, dict, list, tuple or anything else (returned as it is).

    Returns
    -------
    object
    """
    if isinstance(value, float | np.floating):
        return finite(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def _lock(fd: int) -> None:
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: one writer per folder is assumed
        return
    fcntl.flock(fd, fcntl.LOCK_EX)  # released when fd is closed


def _last_byte(path: FilePath) -> bytes:
    with path.open("rb") as fh:
        fh.seek(-1, os.SEEK_END)
        return fh.read(1)
