"""The result of a closed-loop run: arrays in the paper's layout, metrics, CSV and a lossless
``.npz`` file.

File format (``Result.save`` / ``Result.load``): a NumPy ``.npz`` archive holding every array
attribute under its own name (``t``, ``x``, ``xdot``, ``z``, ``tau``, ``y``, ``ydot``,
``cross_track``, ``los_angle``, ``path_s``; ``v_ref`` only for runs with a commanded speed)
and ``meta``, a JSON string with ``status``, ``message``, ``state_names``, ``n_links``,
``controller``, ``path_length`` (absent in older files), the scenario that produced the run
and the package version. Arrays are stored bit for bit; files without ``v_ref`` still load.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path as FilePath

import numpy as np

from .segments import max_per_segment

CONVERGENCE_BAND_M = 0.05
JOINT_ERROR_AFTER_S = 20.0
ARRAYS = ("t", "x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s")
OPTIONAL_ARRAYS = ("v_ref",)
#: after each change of v_ref (and t = 0) the speed loop is given this long to settle before
#: ``speed_error_rel_after_settling`` counts gait periods (docs/paths-and-speed.md)
SPEED_SETTLING_S = 40.0
#: keys of :meth:`Result.metrics`, in order
METRIC_KEYS = (
    "converged_at_s",
    "first_entry_s",
    "cross_track_final_m",
    "cross_track_rms_after_convergence_m",
    "cross_track_max_after_convergence_m",
    "cross_track_rms_after_first_entry_m",
    "cross_track_max_after_first_entry_m",
    "cross_track_max_per_segment_m",
    "mean_forward_speed_mps",
    "phi0_max_abs_rad",
    "joint_error_rms_after_20s_rad",
    "peak_torque_Nm",
    "energy_J",
    "status",
    "speed_error_rel_after_settling",
    "path_fraction_completed",
)


class Status(StrEnum):
    """How a run ended (``Result.status``; docs/envelope.md)."""

    COMPLETED = "completed"
    #: a state that is not finite, or a joint angle or velocity past ``max_state``
    DIVERGED = "diverged"
    CONTROLLER_ERROR = "controller_error"
    SOLVER_FAILED = "solver_failed"
    #: joints, rates, speed, torque or kinetic energy past the thresholds of ``sim.Envelope``
    LEFT_ENVELOPE = "left_envelope"
    #: a numerical failure (singular matrix, overflow, division by zero) inside the model
    NUMERICAL_ERROR = "numerical_error"


@dataclass
class Result:
    """A simulated run, sampled on a uniform grid.

    Attributes
    ----------
    t : (T,) s
    x, xdot : (T, N+2) plant state in the paper's layout
    z : (T, n_z) controller states, named by ``state_names``
    tau : (T, N-1) joint torques, N m
    y, ydot : (T, N) controller outputs (eq. 47, 49)
    cross_track : (T,) signed cross-track error, m
    los_angle : (T,) LOS angle Phi_N(x), rad
    path_s : (T,) arc length of the CM's projection, m
    status, message : how the run ended
    v_ref : (T,) commanded speed along the path, m/s, or None without a speed loop
    path_length : length of the path, m, or None for unbounded paths
    """

    t: np.ndarray
    x: np.ndarray
    xdot: np.ndarray
    z: np.ndarray
    tau: np.ndarray
    y: np.ndarray
    ydot: np.ndarray
    cross_track: np.ndarray
    los_angle: np.ndarray
    path_s: np.ndarray
    status: str = Status.COMPLETED.value
    message: str = ""
    state_names: tuple[str, ...] = ()
    controller: str = ""
    metadata: dict = field(default_factory=dict)
    v_ref: np.ndarray | None = None
    path_length: float | None = None

    @classmethod
    def from_samples(cls, plant, controller, t, S, status, message, metadata):
        n = plant.n_coordinates
        T = len(t)
        x, xdot, z = S[:, :n], S[:, n : 2 * n], S[:, 2 * n :]
        nj = plant.n_links - 1
        tau = np.full((T, nj), np.nan)
        y = np.full((T, plant.n_links), np.nan)
        ydot = np.full_like(y, np.nan)
        e, los, s = np.full(T, np.nan), np.full(T, np.nan), np.full(T, np.nan)
        v_ref = np.full(T, np.nan) if getattr(controller, "speed", None) is not None else None
        for k in range(T):
            try:
                out = controller.evaluate(t[k], x[k], xdot[k], z[k])
            except Exception:  # the sample at a failure point may be undefined: keep NaN
                continue
            tau[k], y[k], ydot[k] = out.tau, out.y, out.ydot
            e[k], los[k], s[k] = out.cross_track, out.los_angle, out.path_s
            if v_ref is not None:
                v_ref[k] = out.extras.get("v_ref", np.nan)
        path = getattr(getattr(controller, "guidance", None), "path", None)
        length = getattr(path, "length", math.inf)
        if getattr(path, "closed", False) and math.isfinite(length) and np.isfinite(s).all():
            # a controller without a tracked arc length reports s* in [0, L): count the laps
            s = np.unwrap(s, period=length)
        return cls(
            t=np.asarray(t),
            x=x,
            xdot=xdot,
            z=z,
            tau=tau,
            y=y,
            ydot=ydot,
            cross_track=e,
            los_angle=los,
            path_s=s,
            status=Status(status).value,
            message=message,
            state_names=tuple(controller.state_names),
            controller=controller.name,
            metadata=dict(metadata),
            v_ref=v_ref,
            path_length=float(length) if math.isfinite(length) else None,
        )

    # -- convenience ------------------------------------------------------------------------
    @property
    def n_links(self) -> int:
        return self.x.shape[1] - 2

    @property
    def ok(self) -> bool:
        return self.status == Status.COMPLETED.value

    def state(self, name: str) -> np.ndarray:
        """A controller state by name, e.g. ``result.state("phi_0")``."""
        return self.z[:, self.state_names.index(name)]

    def __iter__(self):
        """Unpacks as ``t, x = result`` (python-control style)."""
        return iter((self.t, self.x))

    # -- metrics ----------------------------------------------------------------------------
    def converged_at(self, band: float = CONVERGENCE_BAND_M) -> float | None:
        """First time after which ``|e|`` stays below ``band`` (the LAST entry into the band);
        None if it never does."""
        if len(self.t) == 0:
            return None
        e = np.abs(self.cross_track)
        outside = np.flatnonzero(~(e < band))
        if len(outside) == 0:
            return float(self.t[0])
        last = outside[-1]
        return None if last + 1 >= len(self.t) else float(self.t[last + 1])

    def first_entry(self, band: float = CONVERGENCE_BAND_M) -> float | None:
        """First time ``|e|`` is below ``band`` (the FIRST entry into the band); None if never."""
        inside = np.flatnonzero(np.abs(self.cross_track) < band)
        return float(self.t[inside[0]]) if len(inside) else None

    def metrics(self, path=None) -> dict:
        """The metrics of ``snakepath run --json`` (keys are a contract; docs/metrics.md).

        ``path`` (a :class:`~snakepath.paths.Path`) is the path the run followed, for
        ``cross_track_max_per_segment_m``; by default it is rebuilt from the scenario in
        ``metadata`` (None without one). A run without samples gives None for every metric.
        """
        t, e = self.t, self.cross_track
        if len(t) == 0:
            return {**dict.fromkeys(METRIC_KEYS), "status": self.status}
        conv = self.converged_at()
        after = t >= conv if conv is not None else np.zeros_like(t, dtype=bool)
        first = self.first_entry()
        after_first = (t >= first) & np.isfinite(e) if first is not None else np.zeros_like(t, dtype=bool)
        path = path if path is not None else self._scenario_path()
        duration = t[-1] - t[0] if len(t) > 1 else 0.0
        joint_window = t >= JOINT_ERROR_AFTER_S
        qdot = self.xdot[:, : self.n_links - 1]
        power = np.nansum(np.abs(self.tau * qdot), axis=1)
        phi0 = self.state("phi_0") if "phi_0" in self.state_names else None
        return {
            "converged_at_s": conv,
            "first_entry_s": first,
            "cross_track_final_m": _num(abs(e[-1])),
            "cross_track_rms_after_convergence_m": _num(np.sqrt(np.mean(e[after] ** 2)))
            if after.any()
            else None,
            "cross_track_max_after_convergence_m": _num(np.abs(e[after]).max()) if after.any() else None,
            "cross_track_rms_after_first_entry_m": _num(np.sqrt(np.mean(e[after_first] ** 2)))
            if after_first.any()
            else None,
            "cross_track_max_after_first_entry_m": _num(np.abs(e[after_first]).max())
            if after_first.any()
            else None,
            "cross_track_max_per_segment_m": max_per_segment(e, self.path_s, path, after_first)
            if path is not None and after_first.any()
            else None,
            "mean_forward_speed_mps": _num((self.path_s[-1] - self.path_s[0]) / duration)
            if duration
            else None,
            "phi0_max_abs_rad": _num(np.abs(phi0).max()) if phi0 is not None else None,
            "joint_error_rms_after_20s_rad": (
                _num(np.sqrt(np.nanmean(self.y[joint_window, :-1] ** 2))) if joint_window.any() else None
            ),
            "peak_torque_Nm": _num(np.nanmax(np.abs(self.tau))) if np.isfinite(self.tau).any() else None,
            "energy_J": _num(np.trapezoid(power, t)) if len(t) > 1 else 0.0,
            "status": self.status,
            "speed_error_rel_after_settling": self.speed_error_after_settling(),
            "path_fraction_completed": _num((self.path_s[-1] - self.path_s[0]) / self.path_length)
            if self.path_length and len(t) > 1
            else None,
        }

    def _scenario_path(self):
        """The path of the scenario in ``metadata``, or None (no scenario, or one that no longer
        validates)."""
        spec = self.metadata.get("scenario", {}).get("path") if isinstance(self.metadata, dict) else None
        if not isinstance(spec, dict):
            return None
        from ..scenario import PathSpec  # the scenario schema lives above sim; only read here

        try:
            return PathSpec.model_validate(spec).build()
        except ValueError:
            return None

    def gait_periods(self) -> np.ndarray:
        """Start times of whole gait periods (``eta`` crossing multiples of ``2 pi``), s."""
        if "eta" not in self.state_names or len(self.t) < 2:
            return np.zeros(0)
        cycles = np.floor(self.state("eta") / (2 * math.pi))
        idx = np.flatnonzero(np.diff(cycles) > 0)
        eta = self.state("eta")
        # interpolate the crossing time inside each sample interval
        target = (cycles[idx] + 1) * 2 * math.pi
        frac = (target - eta[idx]) / (eta[idx + 1] - eta[idx])
        return self.t[idx] + frac * (self.t[idx + 1] - self.t[idx])

    def speed_per_period(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(t_start, v, v_ref)`` over each whole gait period: ``v = delta s / delta t`` of the
        projection along the path; ``v_ref`` the command (NaN where it changed within the period
        or without a speed loop)."""
        edges = self.gait_periods()
        if len(edges) < 2:
            return np.zeros(0), np.zeros(0), np.zeros(0)
        ok = np.isfinite(self.path_s)
        s = np.interp(edges, self.t[ok], self.path_s[ok])
        v = np.diff(s) / np.diff(edges)
        ref = np.full(len(v), np.nan)
        if self.v_ref is not None:
            for i, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
                sel = (self.t >= a) & (self.t <= b) & np.isfinite(self.v_ref)
                if sel.any() and np.ptp(self.v_ref[sel]) == 0:
                    ref[i] = self.v_ref[sel][0]
        return edges[:-1], v, ref

    def speed_error_after_settling(self, settling: float = SPEED_SETTLING_S) -> float | None:
        """Mean ``|v - v_ref| / v_ref`` over whole gait periods that start at least ``settling``
        seconds after the last change of ``v_ref``; None without a speed loop or such periods."""
        if self.v_ref is None or not np.isfinite(self.v_ref).any():
            return None
        start, v, ref = self.speed_per_period()
        ok = np.isfinite(self.v_ref)
        change_times = np.concatenate([[self.t[0]], self.t[ok][1:][np.diff(self.v_ref[ok]) != 0]])
        last_change = change_times[np.searchsorted(change_times, start, side="right") - 1]
        keep = np.isfinite(ref) & (start >= last_change + settling)
        if not keep.any():
            return None
        return _num(np.mean(np.abs(v[keep] - ref[keep]) / ref[keep]))

    # -- files ------------------------------------------------------------------------------
    def column_names(self) -> list[str]:
        n = self.n_links
        q = [f"q_{i}" for i in range(1, n)]
        dq = [f"dq_{i}" for i in range(1, n)]
        names = ["t", *q, "theta_N", "p_x", "p_y", *dq, "dtheta_N", "dp_x", "dp_y"]
        names += [_state_column(s) for s in self.state_names]
        names += [f"tau_{i}" for i in range(1, n)]
        names += [f"y_{i}" for i in range(1, n + 1)]
        names += ["cross_track", "los_angle", "path_s"]
        return names

    def table(self) -> np.ndarray:
        return np.column_stack(
            [
                self.t,
                self.x,
                self.xdot,
                self.z,
                self.tau,
                self.y,
                self.cross_track,
                self.los_angle,
                self.path_s,
            ]
        )

    def to_csv(self, path) -> FilePath:
        """One header row, one row per sample (columns: :meth:`column_names`)."""
        path = FilePath(path)
        with path.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(self.column_names())
            writer.writerows(self.table().tolist())
        return path

    def to_pandas(self):
        import pandas as pd  # optional

        return pd.DataFrame(self.table(), columns=self.column_names())

    def save(self, path) -> FilePath:
        """Lossless ``.npz`` (see the module docstring for the layout)."""
        from .. import __version__

        path = FilePath(path)
        meta = {
            "status": self.status,
            "message": self.message,
            "state_names": list(self.state_names),
            "controller": self.controller,
            "n_links": self.n_links,
            "metadata": self.metadata,
            "version": __version__,
        }
        if self.path_length is not None:
            meta["path_length"] = self.path_length
        arrays = {k: getattr(self, k) for k in ARRAYS}
        arrays.update({k: getattr(self, k) for k in OPTIONAL_ARRAYS if getattr(self, k) is not None})
        with path.open("wb") as fh:
            np.savez_compressed(fh, meta=np.array(json.dumps(meta)), **arrays)
        return path

    @classmethod
    def load(cls, path) -> Result:
        with np.load(FilePath(path), allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {k: data[k] for k in ARRAYS}
            arrays.update({k: data[k] for k in OPTIONAL_ARRAYS if k in data.files})
        return cls(
            **arrays,
            status=meta["status"],
            message=meta["message"],
            state_names=tuple(meta["state_names"]),
            controller=meta["controller"],
            metadata=meta["metadata"],
            path_length=meta.get("path_length"),
        )


def _state_column(name: str) -> str:
    return {"phi_0": "phi_0", "dphi_0": "dphi_0", "eta": "eta"}.get(name, name)


def _num(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None
