"""The file layout of a result: the ``.npz`` archive and its checks, the run's statuses, and the
units and meanings of every array and ``trajectory.csv`` column (docs/results.md).

File format (``Result.save`` / ``Result.load``): a NumPy ``.npz`` archive holding every array
attribute under its own name (``t``, ``x``, ``xdot``, ``z``, ``tau``, ``y``, ``ydot``,
``cross_track``, ``los_angle``, ``path_s``; ``v_ref`` only for runs with a commanded speed)
and ``meta``, a JSON string with ``status``, ``message``, ``state_names``, ``n_links``,
``controller``, ``path_length`` (absent in older files), the scenario that produced the run
and the package version. Arrays are stored bit for bit; files without ``v_ref`` still load.
The same result gives the same bytes (members carry a fixed date). Reading checks every
array and metadata field and raises :class:`ResultFileError` for any file it cannot read
(docs/reliability.md).
"""

from __future__ import annotations

import json
import math
import re
import zipfile
from enum import StrEnum
from pathlib import Path as FilePath

import numpy as np

ARRAYS = ("t", "x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s")
OPTIONAL_ARRAYS = ("v_ref",)


class Status(StrEnum):
    """How a run ended (``Result.status``; docs/envelope.md)."""

    COMPLETED = "completed"
    #: a state that is not finite, or a joint angle or velocity past ``max_state``
    DIVERGED = "diverged"
    CONTROLLER_ERROR = "controller_error"
    SOLVER_FAILED = "solver_failed"
    INTERRUPTED = "interrupted"
    #: joints, rates, speed, torque or kinetic energy past the thresholds of ``sim.Envelope``
    LEFT_ENVELOPE = "left_envelope"
    #: a numerical failure (singular matrix, overflow, division by zero) inside the model
    NUMERICAL_ERROR = "numerical_error"
    #: reached t_final without advancing along the path (below 5 % of the gait's design speed
    #: after the start-up; docs/design.md)
    STALLED = "stalled"


def write_npz(path: FilePath, arrays: dict) -> None:
    """``np.savez_compressed`` with every zip member dated 1980-01-01: the same arrays give the
    same bytes (NumPy stamps members with the current time; docs/reliability.md).

    Parameters
    ----------
    path : pathlib.Path
        The file to write.
    arrays : dict
        Member name -> array.
    """

    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=False)


class ResultFileError(ValueError):
    """A result file that cannot be read: the message names the file and what is wrong."""


#: ``meta`` keys every result file has, and their JSON types
_META_TYPES = {
    "status": str,
    "message": str,
    "state_names": list,
    "controller": str,
    "metadata": dict,
}


def read_result_file(path: FilePath) -> tuple[dict, dict]:
    """The arrays and ``meta`` of a result file, each checked; else :class:`ResultFileError`.

    Parameters
    ----------
    path : pathlib.Path
        An ``.npz`` file written by ``Result.save``.

    Returns
    -------
    arrays : dict
        Name -> float array.
    meta : dict
        The decoded ``meta`` member.
    """

    def bad(what: str) -> ResultFileError:
        return ResultFileError(f"{path}: {what}; it is not a complete snakepath result file (write one with "
                               "snakepath run, or Result.save)")  # fmt: skip

    if not path.is_file():
        raise ResultFileError(f"{path}: no such result file")
    kind = _file_kind(path)
    if kind is not None:  # NumPy would guess a pickle and advise allow_pickle: say what it is
        raise bad(f"not an .npz archive ({kind})")
    try:
        archive = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        reason = "it holds Python objects, not arrays" if "pickle" in str(exc) else _short(exc)
        raise bad(f"not a readable .npz archive ({reason})") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise bad("holds a single array (.npy), not an .npz archive of named arrays")
    try:
        with archive as data:
            missing = [k for k in ("meta", *ARRAYS) if k not in data.files]
            if missing:
                raise bad(f"misses the array(s) {', '.join(missing)}")
            try:
                raw = data["meta"]
                arrays = {k: data[k] for k in ARRAYS}
                arrays.update({k: data[k] for k in OPTIONAL_ARRAYS if k in data.files})
            except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
                raise bad(f"has a damaged array ({_short(exc)})") from None
    except ResultFileError:
        raise
    except Exception as exc:  # zlib / zipfile errors from a truncated member
        raise bad(f"is damaged ({_short(exc)})") from None
    if raw.dtype.kind != "U" or raw.shape != ():
        raise bad("has a 'meta' entry that is not one JSON string")
    try:
        meta = json.loads(str(raw))
    except ValueError as exc:
        raise bad(f"has metadata that is not valid JSON ({_short(exc)})") from None
    if not isinstance(meta, dict):
        raise bad("has metadata that is not a JSON object")
    for key, kind in _META_TYPES.items():
        if not isinstance(meta.get(key), kind):
            raise bad(f"has no metadata field {key!r} of type {kind.__name__}")
    if not all(isinstance(n, str) for n in meta["state_names"]):
        raise bad("has metadata.state_names that are not all strings")
    if meta["status"] not in {s.value for s in Status}:
        raise bad(f"has an unknown status {meta['status']!r}")
    length = meta.get("path_length")
    if length is not None and not (isinstance(length, int | float) and math.isfinite(length) and length > 0):
        raise bad(f"has a path_length that is not a positive number ({length!r})")
    _check_shapes(arrays, meta, bad)
    return arrays, meta


def _check_shapes(arrays: dict, meta: dict, bad) -> None:
    for name, a in arrays.items():
        if a.dtype.kind not in "fiu":
            raise bad(f"has a non-numeric array {name!r} (dtype {a.dtype})")
    t = arrays["t"]
    if t.ndim != 1 or len(t) < 1:
        raise bad(f"has an array 't' of shape {t.shape}; expected (T,) with T >= 1")
    if not np.isfinite(t).all() or np.any(np.diff(t) <= 0):
        raise bad("has sample times 't' that are not finite and increasing")
    x = arrays["x"]
    if x.ndim != 2 or x.shape[1] < 4:
        raise bad(f"has an array 'x' of shape {x.shape}; expected (T, N+2) with N >= 2")
    T, n = len(t), x.shape[1] - 2
    if "n_links" in meta and meta["n_links"] != n:
        raise bad(f"has metadata.n_links = {meta['n_links']!r} but x holds {n} links")
    expected = {
        "x": (T, n + 2),
        "xdot": (T, n + 2),
        "z": (T, len(meta["state_names"])),
        "tau": (T, n - 1),
        "y": (T, n),
        "ydot": (T, n),
        "cross_track": (T,),
        "los_angle": (T,),
        "path_s": (T,),
        "v_ref": (T,),
    }
    for name, shape in expected.items():
        if name in arrays and arrays[name].shape != shape:
            raise bad(f"has an array {name!r} of shape {arrays[name].shape}; expected {shape}")
    for name in arrays:  # float64 as every saved array; a file of ints is not ours but readable
        arrays[name] = arrays[name].astype(float, copy=False)


def _file_kind(path) -> str | None:
    """What a file that is neither an .npz nor an .npy archive looks like; None for those."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
    except OSError:
        return None
    if head.startswith((b"PK\x03\x04", b"PK\x05\x06", b"\x93NUMPY")):
        return None
    if not head:
        return "an empty file"
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError:
        return "a binary file of another format"
    first = text.splitlines()[0] if text.splitlines() else ""
    if "," in first:
        return "a CSV text file, e.g. trajectory.csv; give the result.npz the run wrote"
    return "a text file; give the result.npz the run wrote"


def _short(exc: Exception) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 120 else text[:117] + "..."


#: unit and long name of every array of a result (``to_xarray`` attributes)
VARIABLES = {
    "t": ("s", "time"),
    "x": ("rad, rad, m", "plant coordinates [q_1..q_{N-1}, theta_N, p_x, p_y] (eq. 1, 7-8)"),
    "xdot": ("rad/s, rad/s, m/s", "time derivative of x"),
    "z": ("1", "controller states, named by the state coordinate"),
    "tau": ("N m", "joint torques tau = psi (eq. 24)"),
    "y": ("rad", "controller outputs: joint errors y_1..y_{N-1} and head-angle error y_N (eq. 47)"),
    "ydot": ("rad/s", "time derivative of the outputs (eq. 49)"),
    "cross_track": ("m", "signed cross-track error e of the CM, left of the path positive"),
    "los_angle": ("rad", "LOS angle Phi_N (eq. 44)"),
    "path_s": ("m", "arc length s* of the CM's projection onto the path"),
    "v_ref": ("m/s", "commanded speed along the path"),
}

#: column (digits replaced by ``i``) -> (unit, meaning); the same table is docs/results.md
COLUMNS = {
    "t": ("s", "time"),
    "q_i": ("rad", "joint angle i, theta_i - theta_{i+1} (eq. 1)"),
    "theta_N": ("rad", "absolute angle of the head link N (eq. 1)"),
    "p_x": ("m", "x of the centre of mass (eq. 7)"),
    "p_y": ("m", "y of the centre of mass (eq. 8)"),
    "dq_i": ("rad/s", "joint angular velocity"),
    "dtheta_N": ("rad/s", "head angular velocity"),
    "dp_x": ("m/s", "CM velocity, x"),
    "dp_y": ("m/s", "CM velocity, y"),
    "phi_0": ("rad", "joint offset phi_0, state of the dynamic compensator (eq. 58)"),
    "dphi_0": ("rad/s", "its rate (eq. 58)"),
    "eta": ("rad", "gait phase eta of the serpenoid (43), eta_dot = omega"),
    "Omega_1": ("rad", "reference-filter state Omega_1, the filtered LOS angle (eq. 62)"),
    "Omega_2": ("rad/s", "reference-filter state Omega_2, the rate of Omega_1 (eq. 62)"),
    "path_s_state": ("m", "arc length tracked by the controller on a curved path (its state)"),
    "los_integral": ("m s", "integral-LOS state"),
    "speed_lp1": ("m/s", "speed along the path after the first low-pass filter"),
    "speed_lp2": ("m/s", "speed along the path after the second low-pass filter"),
    "speed_integral": ("m", "integral of the speed error v_ref - v"),
    "omega": ("rad/s", "gait frequency omega = eta_dot (speed loop)"),
    "tau_i": ("N m", "torque of joint i, tau = psi of eq. (24)"),
    "y_i": (
        "rad",
        "output i: joint error y_i = q_i - Phi_i (i < N, eq. 33) or head-angle error y_N (eq. 34, 47)",
    ),
    "cross_track": ("m", "signed cross-track error e, left of the path positive"),
    "los_angle": ("rad", "LOS angle Phi_N (eq. 44)"),
    "path_s": ("m", "arc length s* of the CM's projection onto the path"),
    "dy_i": ("rad/s", "output rate y_dot_i (eq. 49)"),
    "v_ref": ("m/s", "commanded speed along the path (NaN without a speed loop)"),
    "head_x": ("m", "x of the head tip, front end of link N (eq. 2 with 7)"),
    "head_y": ("m", "y of the head tip (eq. 3 with 8)"),
    "link_i_x": ("m", "x of the centre of link i (eq. 2 with 7)"),
    "link_i_y": ("m", "y of the centre of link i (eq. 3 with 8)"),
}


def column_info(name: str) -> tuple[str, str]:
    """Unit and meaning of a ``trajectory.csv`` column.

    Parameters
    ----------
    name : str
        A column name, e.g. ``"tau_2"``.

    Returns
    -------
    unit : str
        ``"1"`` for a controller state this table does not know.
    meaning : str
    """
    if name in COLUMNS:
        return COLUMNS[name]
    key = re.sub(r"_\d+", "_i", name)
    return COLUMNS.get(key, ("1", "controller state"))


def state_column(name: str) -> str:
    """The ``trajectory.csv`` column of a controller state: the controller's own arc-length
    state must not clash with the ``path_s`` column.

    Parameters
    ----------
    name : str
        A name of ``Result.state_names``.

    Returns
    -------
    str
    """
    return {"path_s": "path_s_state"}.get(name, name)


__all__ = [
    "ARRAYS",
    "COLUMNS",
    "OPTIONAL_ARRAYS",
    "VARIABLES",
    "ResultFileError",
    "Status",
    "column_info",
    "read_result_file",
    "state_column",
    "write_npz",
]
