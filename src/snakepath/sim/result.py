"""The result of a closed-loop run: arrays in the paper's layout, metrics, CSV and a lossless
``.npz`` file.

File format (``Result.save`` / ``Result.load``): a NumPy ``.npz`` archive holding every array
attribute under its own name (``t``, ``x``, ``xdot``, ``z``, ``tau``, ``y``, ``ydot``,
``cross_track``, ``los_angle``, ``path_s``) and ``meta``, a JSON string with ``status``,
``message``, ``state_names``, ``n_links``, ``controller``, the scenario that produced the run
and the package version. Arrays are stored bit for bit.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path as FilePath

import numpy as np

CONVERGENCE_BAND_M = 0.05
JOINT_ERROR_AFTER_S = 20.0
ARRAYS = ("t", "x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s")


class Status(StrEnum):
    COMPLETED = "completed"
    DIVERGED = "diverged"
    CONTROLLER_ERROR = "controller_error"
    SOLVER_FAILED = "solver_failed"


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
        for k in range(T):
            try:
                out = controller.evaluate(t[k], x[k], xdot[k], z[k])
            except Exception:  # the sample at a failure point may be undefined: keep NaN
                continue
            tau[k], y[k], ydot[k] = out.tau, out.y, out.ydot
            e[k], los[k], s[k] = out.cross_track, out.los_angle, out.path_s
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
        """First time after which ``|e|`` stays below ``band``; None if it never does."""
        e = np.abs(self.cross_track)
        outside = np.flatnonzero(~(e < band))
        if len(outside) == 0:
            return float(self.t[0])
        last = outside[-1]
        return None if last + 1 >= len(self.t) else float(self.t[last + 1])

    def metrics(self) -> dict:
        """The metrics of ``snakepath run --json`` (keys are a contract)."""
        t, e = self.t, self.cross_track
        conv = self.converged_at()
        after = t >= conv if conv is not None else np.zeros_like(t, dtype=bool)
        duration = t[-1] - t[0] if len(t) > 1 else 0.0
        joint_window = t >= JOINT_ERROR_AFTER_S
        qdot = self.xdot[:, : self.n_links - 1]
        power = np.nansum(np.abs(self.tau * qdot), axis=1)
        phi0 = self.state("phi_0") if "phi_0" in self.state_names else None
        return {
            "converged_at_s": conv,
            "cross_track_final_m": _num(abs(e[-1])),
            "cross_track_rms_after_convergence_m": _num(np.sqrt(np.mean(e[after] ** 2)))
            if after.any()
            else None,
            "cross_track_max_after_convergence_m": _num(np.abs(e[after]).max()) if after.any() else None,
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
        }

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
        with path.open("wb") as fh:
            np.savez_compressed(fh, meta=np.array(json.dumps(meta)), **{k: getattr(self, k) for k in ARRAYS})
        return path

    @classmethod
    def load(cls, path) -> Result:
        with np.load(FilePath(path), allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {k: data[k] for k in ARRAYS}
        return cls(
            **arrays,
            status=meta["status"],
            message=meta["message"],
            state_names=tuple(meta["state_names"]),
            controller=meta["controller"],
            metadata=meta["metadata"],
        )


def _state_column(name: str) -> str:
    return {"phi_0": "phi_0", "dphi_0": "dphi_0", "eta": "eta"}.get(name, name)


def _num(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None
