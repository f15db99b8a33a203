"""The result of a closed-loop run (:class:`Result`): its arrays in the paper's layout and their
file formats (a lossless ``.npz`` file, CSV, pandas, xarray and NetCDF; the layout is in
:mod:`.result_io`). Its metrics are computed by :mod:`snakepath.metrics`, its figures drawn by
:func:`snakepath.viz.plot`.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path as FilePath

import numpy as np

from .. import metrics as _metrics
from .._version import __version__
from ..control.base import ControllerError
from ..metrics import CONVERGENCE_BAND_M, SPEED_SETTLING_S
from ..model import kinematics
from .result_io import (
    ARRAYS,
    COLUMNS,
    OPTIONAL_ARRAYS,
    VARIABLES,
    ResultFileError,
    Status,
    column_info,
    read_result_file,
    state_column,
    write_npz,
)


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

    # -- metrics (snakepath.metrics) ----------------------------------------------------------
    def _eta(self):
        return self.state("eta") if "eta" in self.state_names else None

    def converged_at(self, band: float = CONVERGENCE_BAND_M) -> float | None:
        """First time after which ``|e|`` stays below ``band`` (:func:`snakepath.metrics.converged_at`).

        Parameters
        ----------
        band : float
            Convergence band, m.

        Returns
        -------
        float or None
            s.
        """
        return _metrics.converged_at(self.t, self.cross_track, band)

    def first_entry(self, band: float = CONVERGENCE_BAND_M) -> float | None:
        """First time ``|e|`` is below ``band`` (:func:`snakepath.metrics.first_entry`).

        Parameters
        ----------
        band : float
            Convergence band, m.

        Returns
        -------
        float or None
            s.
        """
        return _metrics.first_entry(self.t, self.cross_track, band)

    def metrics(self, path=None) -> dict:
        """The metrics of ``snakepath run --json`` (:func:`snakepath.metrics.run_metrics`; the keys
        are a contract, docs/metrics.md).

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
        return _metrics.run_metrics(self, path)

    def gait_periods(self) -> np.ndarray:
        """Start times of whole gait periods (:func:`snakepath.metrics.gait_periods`).

        Returns
        -------
        ndarray
            s.
        """
        return _metrics.gait_periods(self.t, self._eta())

    def speed_per_period(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(t_start, v, v_ref)`` over each whole gait period (:func:`snakepath.metrics.speed_per_period`).

        Returns
        -------
        t_start, v, v_ref : ndarray
            s, m/s, m/s.
        """
        return _metrics.speed_per_period(self.t, self._eta(), self.path_s, self.v_ref)

    def speed_error_after_settling(self, settling: float = SPEED_SETTLING_S) -> float | None:
        """Mean ``|v - v_ref| / v_ref`` after settling (:func:`snakepath.metrics.speed_error_after_settling`).

        Parameters
        ----------
        settling : float
            Settling time after each change of ``v_ref``, s.

        Returns
        -------
        float or None
        """
        return _metrics.speed_error_after_settling(self.t, self._eta(), self.path_s, self.v_ref, settling)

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
        names += [state_column(s) for s in self.state_names]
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
        rows = self.table(half_length).tolist()
        with path.open("w", newline="") as fh:
            csv.writer(fh).writerow(self.column_names(half_length))
            # a row of floats as the csv module writes it (each number's repr, comma-separated,
            # CRLF): its list's repr without the brackets, a fifth faster for a long run
            fh.writelines(repr(row)[1:-1].replace(", ", ",") + "\r\n" for row in rows)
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
            from .._extras import needs_extra

            raise ImportError(needs_extra("Result.to_pandas", "pandas", "pandas")) from None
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
            from .._extras import needs_extra

            raise ImportError(needs_extra("Result.to_xarray", "xarray", "xarray")) from None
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
            unit, long_name = VARIABLES[name]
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
        write_npz(path, {"meta": np.array(json.dumps(meta)), **arrays})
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
        arrays, meta = read_result_file(FilePath(path))
        return cls(
            **arrays,
            status=meta["status"],
            message=meta["message"],
            state_names=tuple(meta["state_names"]),
            controller=meta["controller"],
            metadata=meta["metadata"],
            path_length=meta.get("path_length"),
        )


__all__ = ["ARRAYS", "COLUMNS", "OPTIONAL_ARRAYS", "Result", "ResultFileError", "Status", "column_info"]
