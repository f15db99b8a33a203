"""What a run store trusts in a record it reads back: its schema, finite values and a checksum.

Every record :class:`~snakepath.store.RunStore` writes carries ``"checksum"``: a SHA-256 over
the rest of the record in canonical JSON (sorted keys, no spaces). On reading, a record is
used only when

* it is a JSON object with a non-empty string ``key`` (:func:`~snakepath.store.run_key`), a
  non-empty string ``status`` (a :class:`~snakepath.sim.Status` value, ``"error"`` for a run
  that raised; :data:`RUN_STATUSES`), an object as
  ``metrics``, a whole number >= 1 as ``attempts`` and a number >= 0 (or null) as
  ``wall_time_s``;
* no number in it is NaN or infinite (JSON has neither; the store writes them as null);
* its checksum matches, so a value edited by hand (a metric set to 999) is caught.

Any other line is named (file, line number, what is wrong) and its run is computed again.
"""

from __future__ import annotations

import hashlib
import json
import math

__all__ = ["CHECKSUM_FIELD", "RUN_STATUSES", "checksum", "parse_line", "record_problem", "seal"]

#: the record field holding the checksum
CHECKSUM_FIELD = "checksum"
#: the ``status`` values of the runs snakepath writes (a study may keep its own)
RUN_STATUSES = (
    "completed", "diverged", "controller_error", "solver_failed", "interrupted", "left_envelope",
    "numerical_error", "error",
)  # fmt: skip


def checksum(record: dict) -> str:
    """SHA-256 hex digest of ``record`` without its checksum field, in canonical JSON.

    Parameters
    ----------
    record : dict
        A JSON-safe record (finite numbers only).

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    body = {k: v for k, v in record.items() if k != CHECKSUM_FIELD}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def seal(record: dict) -> dict:
    """``record`` with its checksum added (a new dict).

    Parameters
    ----------
    record : dict
        A JSON-safe record.

    Returns
    -------
    dict
    """
    out = {k: v for k, v in record.items() if k != CHECKSUM_FIELD}
    out[CHECKSUM_FIELD] = checksum(out)
    return out


def _non_finite(value) -> bool:
    if isinstance(value, float):
        return not math.isfinite(value)
    if isinstance(value, dict):
        return any(_non_finite(v) for v in value.values())
    if isinstance(value, list):
        return any(_non_finite(v) for v in value)
    return False


def record_problem(record) -> str | None:
    """What is wrong with a record read back, or None when it can be trusted.

    Parameters
    ----------
    record : object
        The parsed JSON value of one line.

    Returns
    -------
    str or None
        A few words (no line break), e.g. ``"altered after it was written (checksum mismatch)"``.
    """
    if not isinstance(record, dict):
        return f"not a JSON object (a {type(record).__name__})"
    key = record.get("key")
    if not isinstance(key, str) or not key:
        return "no run key"
    status = record.get("status")
    if not isinstance(status, str) or not status:
        return f"status {status!r} is not a run status" if "status" in record else "no status"
    if not isinstance(record.get("metrics", {}), dict):
        return f"metrics is not an object (a {type(record['metrics']).__name__})"
    attempts = record.get("attempts", 1)
    if isinstance(attempts, bool) or not isinstance(attempts, int) or attempts < 1:
        return f"attempts {attempts!r} is not a whole number >= 1"
    wall = record.get("wall_time_s")
    if wall is not None and (isinstance(wall, bool) or not isinstance(wall, int | float) or not wall >= 0):
        return f"wall_time_s {wall!r} is not a number >= 0"
    if _non_finite(record):
        return "holds a number that is not finite (NaN or infinity)"
    stored = record.get(CHECKSUM_FIELD)
    if not isinstance(stored, str):
        return "no checksum (written by hand or by an older snakepath)"
    if stored != checksum(record):
        return "altered after it was written (checksum mismatch)"
    return None


def parse_line(line: bytes) -> tuple[dict | None, str | None]:
    """``(record, None)`` for a line that can be trusted, ``(None, problem)`` otherwise.

    Parameters
    ----------
    line : bytes
        One line of a store file, without its newline.

    Returns
    -------
    record : dict or None
    problem : str or None
        See :func:`record_problem`; ``"not JSON (cut short or damaged)"`` for a line that does
        not parse.
    """
    try:
        record = json.loads(line, parse_constant=lambda name: math.nan)
    except (ValueError, RecursionError):
        return None, "not JSON (cut short or damaged)"
    problem = record_problem(record)
    return (None, problem) if problem else (record, None)
