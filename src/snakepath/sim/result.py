"""The result of a closed-loop run: arrays in the paper's layout, metrics, CSV and a lossless
``.npz`` file.

File format (``Result.save`` / ``Result.load``): a NumPy ``.npz`` archive holding every array
attribute under its own name (``t``, ``x``, ``xdot``, ``z``, ``tau``, ``y``, ``ydot``,
``cross_track``, ``los_angle``, ``path_s``; ``v_ref`` only for runs with a commanded speed)
and ``meta``, a JSON string with ``status``, ``message``, ``state_names``, ``n_links``,
``controller``, ``path_length`` (absent in older files), the scenario that produced the run
and the package version. Arrays are stored bit for bit; files without ``v_ref`` still load.
The same result gives the same bytes (members carry a fixed date). ``Result.load`` checks
every array and metadata field and raises :class:`ResultFileError` for any file it cannot
read (docs/reliability.md).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path as FilePath

import numpy as np

from ..control.base import ControllerError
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
    "joint_max_abs_rad",
    "joint_limit_time_s",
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
    INTERRUPTED = "interrupted"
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
    state_names : names of the columns of ``z``
    controller : name of the controller
    metadata : the scenario, the engine and anything else stored with the run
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
        """A Result from the sampled closed-loop state, re-evaluating the controller at every sample
        for torques, outputs and guidance values (NaN where it fails).

        Parameters
        ----------
        plant : SnakeRobot
            The plant.
        controller : Controller
            The controller of the run.
        t : ndarray, shape (T,)
            Sample times, s.
        S : ndarray, shape (T, 2(N+2) + n_z)
            ``[x, xdot, z]`` at each sample.
        status : str
            A :class:`Status` value.
        message : str
            How the run ended.
        metadata : dict
            Stored with the result (scenario, engine, ...).

        Returns
        -------
        Result
        """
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
            except ControllerError:  # the sample at a failure point may be undefined: keep NaN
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
        """A controller state by name, e.g. ``result.state("phi_0")``.

        Parameters
        ----------
        name : str
            One of ``state_names``.

        Returns
        -------
        ndarray, shape (T,)
        """
        return self.z[:, self.state_names.index(name)]

    def __iter__(self):
        """Unpacks as ``t, x = result`` (python-control style)."""
        return iter((self.t, self.x))

    # -- metrics ----------------------------------------------------------------------------
    def converged_at(self, band: float = CONVERGENCE_BAND_M) -> float | None:
        """First time after which ``|e|`` stays below ``band`` (the LAST entry into the band);
        None if it never does.

        Parameters
        ----------
        band : float
            Convergence band, m.

        Returns
        -------
        float or None
            s.
        """
        if len(self.t) == 0:
            return None
        e = np.abs(self.cross_track)
        outside = np.flatnonzero(~(e < band))
        if len(outside) == 0:
            return float(self.t[0])
        last = outside[-1]
        return None if last + 1 >= len(self.t) else float(self.t[last + 1])

    def first_entry(self, band: float = CONVERGENCE_BAND_M) -> float | None:
        """First time ``|e|`` is below ``band`` (the FIRST entry into the band); None if never.

        Parameters
        ----------
        band : float
            Convergence band, m.

        Returns
        -------
        float or None
            s.
        """
        inside = np.flatnonzero(np.abs(self.cross_track) < band)
        return float(self.t[inside[0]]) if len(inside) else None

    def metrics(self, path=None) -> dict:
        """The metrics of ``snakepath run --json`` (keys are a contract; docs/metrics.md).

        ``path`` (a :class:`~snakepath.paths.Path`) is the path the run followed, for
        ``cross_track_max_per_segment_m``; by default it is rebuilt from the scenario in
        ``metadata`` (None without one). A run without samples gives None for every metric.

        Parameters
        ----------
        path : Path, optional
            The path the run followed.

        Returns
        -------
        dict
            Metric name -> value (None where undefined); docs/results.md, docs/metrics.md.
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
            "joint_max_abs_rad": _num(np.nanmax(np.abs(self.x[:, : self.n_links - 1])))
            if self.n_links > 1
            else None,
            "joint_limit_time_s": self._time_past_joint_limit(),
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

    def _time_past_joint_limit(self) -> float | None:
        """Time (s, on the sample grid) during which some ``|q_i|`` was at or past the actuators'
        joint limit (``metadata["joint_limit_rad"]``, the sampled loop's); None without a limit."""
        limit = self.metadata.get("joint_limit_rad")
        if limit is None or not math.isfinite(limit) or len(self.t) < 2:
            return None
        past = (np.abs(self.x[:, : self.n_links - 1]) >= limit).any(axis=1)
        dt = np.diff(self.t, append=self.t[-1])
        return _num(float(dt[past].sum()))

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
        """Start times of whole gait periods (``eta`` crossing multiples of ``2 pi``), s.

        Returns
        -------
        ndarray
            s.
        """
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
        or without a speed loop).

        Returns
        -------
        t_start, v, v_ref : ndarray
            s, m/s, m/s.
        """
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
        seconds after the last change of ``v_ref``; None without a speed loop or such periods.

        Parameters
        ----------
        settling : float
            Settling time after each change of ``v_ref``, s.

        Returns
        -------
        float or None
        """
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
    def column_names(self, half_length: float | None = None) -> list[str]:
        """Names of the columns of :meth:`table` and ``trajectory.csv`` (docs/results.md).

        Parameters
        ----------
        half_length : float, optional
            Link half-length ``l``, m; default: the stored scenario's. Without either, the
            position columns (``head_x`` ... ``link_N_y``) are left out.

        Returns
        -------
        list of str
        """
        n = self.n_links
        q = [f"q_{i}" for i in range(1, n)]
        dq = [f"dq_{i}" for i in range(1, n)]
        names = ["t", *q, "theta_N", "p_x", "p_y", *dq, "dtheta_N", "dp_x", "dp_y"]
        names += [_state_column(s) for s in self.state_names]
        names += [f"tau_{i}" for i in range(1, n)]
        names += [f"y_{i}" for i in range(1, n + 1)]
        names += ["cross_track", "los_angle", "path_s"]
        names += [f"dy_{i}" for i in range(1, n + 1)] + ["v_ref"]
        if self._half_length(half_length) is not None:
            names += ["head_x", "head_y"]
            names += [f"link_{i}_{c}" for i in range(1, n + 1) for c in "xy"]
        return names

    def _half_length(self, half_length: float | None = None) -> float | None:
        if half_length is not None:
            return float(half_length)
        robot = self.metadata.get("scenario", {}).get("robot", {})
        return float(robot["half_length"]) if "half_length" in robot else None

    def table(self, half_length: float | None = None) -> np.ndarray:
        """One row per sample, the columns of :meth:`column_names`, shape (T, columns).

        Parameters
        ----------
        half_length : float, optional
            Link half-length ``l``, m (default: the stored scenario's).

        Returns
        -------
        ndarray
        """
        from ..model import kinematics

        T = len(self.t)
        v_ref = self.v_ref if self.v_ref is not None else np.full(T, np.nan)
        extra = [self.ydot, v_ref]
        l_half = self._half_length(half_length)
        if l_half is not None:
            head = kinematics.head_position(self.x, l_half)
            links = kinematics.link_positions(self.x, l_half).reshape(T, -1)
            extra += [head, links]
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
                *extra,
            ]
        )

    def to_csv(self, path, half_length: float | None = None) -> FilePath:
        """One header row, one row per sample (columns: :meth:`column_names`, their units and
        equations in docs/results.md).

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write.
        half_length : float, optional
            Link half-length ``l``, m (default: the stored scenario's).

        Returns
        -------
        pathlib.Path
        """
        path = FilePath(path)
        with path.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(self.column_names(half_length))
            writer.writerows(self.table(half_length).tolist())
        return path

    def to_pandas(self, half_length: float | None = None):
        """The table as a :class:`pandas.DataFrame` indexed by time ``t`` (the ``pandas`` extra).

        Parameters
        ----------
        half_length : float, optional
            Link half-length ``l``, m (default: the stored scenario's).

        Returns
        -------
        pandas.DataFrame
            Columns as in ``trajectory.csv`` but ``t``, which is the index; ``df.attrs["units"]``
            maps each column to its unit.
        """
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Result.to_pandas needs pandas: pip install 'snakepath[pandas]'") from None
        names = self.column_names(half_length)
        df = pd.DataFrame(self.table(half_length)[:, 1:], columns=names[1:], index=pd.Index(self.t, name="t"))
        df.attrs["units"] = {name: column_info(name)[0] for name in names}
        df.attrs["controller"] = self.controller
        df.attrs["status"] = self.status
        return df

    # -- xarray / NetCDF ----------------------------------------------------------------------
    def to_xarray(self):
        """The run as an :class:`xarray.Dataset` with dimension ``t`` (the ``xarray`` extra).

        Variables are the arrays of the ``.npz`` layout (``x``, ``xdot``, ``z``, ``tau``, ``y``,
        ``ydot``, ``cross_track``, ``los_angle``, ``path_s``, ``v_ref`` when present), with
        named coordinates (``coordinate``: ``q_1 ... p_y``; ``state``; ``joint``; ``output``)
        and ``units`` and ``long_name`` attributes; the dataset's attributes hold ``status``,
        ``message``, ``controller``, ``path_length`` and the stored metadata as JSON.

        Returns
        -------
        xarray.Dataset
        """
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("Result.to_xarray needs xarray: pip install 'snakepath[xarray]'") from None
        from .._version import __version__

        n = self.n_links
        coords = {
            "t": ("t", self.t, {"units": "s", "long_name": "time"}),
            "coordinate": [f"q_{i}" for i in range(1, n)] + ["theta_N", "p_x", "p_y"],
            "state": list(self.state_names),
            "joint": np.arange(1, n),
            "output": np.arange(1, n + 1),
        }
        dims = {"x": ("t", "coordinate"), "xdot": ("t", "coordinate"), "z": ("t", "state"),
                "tau": ("t", "joint"), "y": ("t", "output"), "ydot": ("t", "output")}  # fmt: skip
        data = {}
        for name in ARRAYS[1:] + OPTIONAL_ARRAYS:
            value = getattr(self, name)
            if value is None:
                continue
            unit, long_name = _VARIABLES[name]
            data[name] = (dims.get(name, ("t",)), value, {"units": unit, "long_name": long_name})
        attrs = {
            "status": self.status,
            "message": self.message,
            "controller": self.controller,
            "state_names": json.dumps(list(self.state_names)),
            "metadata": json.dumps(self.metadata),
            "snakepath_version": __version__,
            "title": f"snakepath run ({self.controller})",
        }
        if self.path_length is not None:
            attrs["path_length"] = float(self.path_length)
        return xr.Dataset(data, coords=coords, attrs=attrs)

    @classmethod
    def from_xarray(cls, ds) -> Result:
        """The inverse of :meth:`to_xarray`.

        Parameters
        ----------
        ds : xarray.Dataset
            A dataset written by :meth:`to_xarray` (or read back from NetCDF).

        Returns
        -------
        Result
        """
        arrays = {name: np.asarray(ds[name].values) for name in ARRAYS if name != "t"}
        arrays["t"] = np.asarray(ds["t"].values)
        state_names = tuple(json.loads(ds.attrs["state_names"]))
        if arrays["z"].ndim == 1 or not state_names:  # no controller states: keep the shape
            arrays["z"] = arrays["z"].reshape(len(arrays["t"]), len(state_names))
        return cls(
            **arrays,
            v_ref=np.asarray(ds["v_ref"].values) if "v_ref" in ds else None,
            status=str(ds.attrs["status"]),
            message=str(ds.attrs.get("message", "")),
            state_names=state_names,
            controller=str(ds.attrs.get("controller", "")),
            metadata=json.loads(ds.attrs.get("metadata", "{}")),
            path_length=float(ds.attrs["path_length"]) if "path_length" in ds.attrs else None,
        )

    def to_netcdf(self, path) -> FilePath:
        """Write :meth:`to_xarray` as a NetCDF file (lossless; units and long names as attributes).

        Uses the netCDF4 or h5netcdf engine when one is installed (NetCDF-4), else SciPy's
        (NetCDF-3, 64-bit offset), which needs nothing beyond the ``xarray`` extra.

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write (``.nc``).

        Returns
        -------
        pathlib.Path
        """
        path = FilePath(path)
        self.to_xarray().to_netcdf(path)
        return path

    @classmethod
    def load_netcdf(cls, path) -> Result:
        """Read a file written by :meth:`to_netcdf`.

        Parameters
        ----------
        path : str or pathlib.Path
            A ``.nc`` file.

        Returns
        -------
        Result
        """
        import xarray as xr

        with xr.open_dataset(FilePath(path)) as ds:
            return cls.from_xarray(ds.load())

    def plot(self, kind: str = "summary", **kwargs):
        """A figure of this run, drawn by :mod:`snakepath.viz.figures` (the path and robot
        are read from the stored scenario).

        Parameters
        ----------
        kind : str
            ``"summary"`` (default), ``"fig2_compensator"``, ``"fig3_joints"``,
            ``"fig4_head_angle"``, ``"fig5_path"``, ``"phase_portrait"`` or ``"torque_power"``.
        **kwargs
            Passed to the figure function.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..viz.figures import plot_result  # viz sits above sim: imported only when drawing

        return plot_result(self, kind, **kwargs)

    def save(self, path) -> FilePath:
        """Lossless ``.npz`` (see the module docstring for the layout).

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write (``.npz``).

        Returns
        -------
        pathlib.Path
        """
        from .._version import __version__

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
        _write_npz(path, {"meta": np.array(json.dumps(meta)), **arrays})
        return path

    @classmethod
    def load(cls, path) -> Result:
        """Read a file written by :meth:`save`; anything else (damaged, truncated, foreign, a
        plain ``.npy``, wrong shapes) raises :class:`ResultFileError` naming the problem.

        Parameters
        ----------
        path : str or pathlib.Path
            An ``.npz`` file.

        Returns
        -------
        Result
        """
        arrays, meta = _read_result_file(FilePath(path))
        return cls(
            **arrays,
            status=meta["status"],
            message=meta["message"],
            state_names=tuple(meta["state_names"]),
            controller=meta["controller"],
            metadata=meta["metadata"],
            path_length=meta.get("path_length"),
        )


def _write_npz(path: FilePath, arrays: dict) -> None:
    """``np.savez_compressed`` with every zip member dated 1980-01-01: the same arrays give the
    same bytes (NumPy stamps members with the current time; docs/reliability.md)."""
    import zipfile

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


def _read_result_file(path: FilePath) -> tuple[dict, dict]:
    """The arrays and ``meta`` of a result file, each checked; else :class:`ResultFileError`."""
    import zipfile

    def bad(what: str) -> ResultFileError:
        return ResultFileError(f"{path}: {what}; it is not a complete snakepath result file (write one with "
                               "snakepath run, or Result.save)")  # fmt: skip

    if not path.is_file():
        raise ResultFileError(f"{path}: no such result file")
    try:
        archive = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise bad(f"not a readable .npz archive ({_short(exc)})") from None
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


def _short(exc: Exception) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 120 else text[:117] + "..."


#: unit and long name of every array of a result (``to_xarray`` attributes)
_VARIABLES = {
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
    import re

    if name in COLUMNS:
        return COLUMNS[name]
    key = re.sub(r"_\d+", "_i", name)
    return COLUMNS.get(key, ("1", "controller state"))


def _state_column(name: str) -> str:
    # the controller's own arc-length state must not clash with the path_s column
    return {"path_s": "path_s_state"}.get(name, name)


def _num(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None
