"""The metrics of one run, as functions of its arrays and the path it followed.

:func:`run_metrics` is what :meth:`snakepath.sim.Result.metrics` and ``snakepath run --json``
return (the keys are a contract, :data:`METRIC_KEYS`; definitions in docs/metrics.md). A
*run* here is anything with the arrays of a :class:`~snakepath.sim.Result` (``t``, ``x``,
``xdot``, ``z``, ``tau``, ``y``, ``cross_track``, ``path_s``, ``v_ref``) and its
``state_names``, ``status``, ``path_length`` and ``metadata``.
"""

from __future__ import annotations

import math

import numpy as np

from ..paths import build_path
from .segments import segment_of, segment_starts

#: the convergence band of the cross-track error, m: ``converged_at_s``, ``first_entry_s``, the
#: robustness verdict, the tuning constraint ``converged`` and the band the figures draw
CONVERGENCE_BAND_M = 0.05
#: ``joint_error_rms_after_20s_rad`` counts the samples from this time on, s
JOINT_ERROR_AFTER_S = 20.0
#: after each change of v_ref (and t = 0) the speed loop is given this long to settle before
#: ``speed_error_rel_after_settling`` counts gait periods (docs/paths-and-speed.md)
SPEED_SETTLING_S = 40.0
#: keys of :func:`run_metrics`, in order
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


def finite(value) -> float | None:
    """``value`` as a float, or None when it is None, NaN or infinite (JSON has neither).

    Parameters
    ----------
    value : float, NumPy scalar or None

    Returns
    -------
    float or None
    """
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def converged_at(t, cross_track, band: float = CONVERGENCE_BAND_M) -> float | None:
    """First time after which ``|e|`` stays below ``band`` (the LAST entry into the band);
    None if it never does.

    Parameters
    ----------
    t : ndarray, shape (T,)
        Sample times, s.
    cross_track : ndarray, shape (T,)
        Cross-track error, m.
    band : float
        Convergence band, m.

    Returns
    -------
    float or None
        s.
    """
    if len(t) == 0:
        return None
    outside = np.flatnonzero(~(np.abs(cross_track) < band))
    if len(outside) == 0:
        return float(t[0])
    last = outside[-1]
    return None if last + 1 >= len(t) else float(t[last + 1])


def first_entry(t, cross_track, band: float = CONVERGENCE_BAND_M) -> float | None:
    """First time ``|e|`` is below ``band`` (the FIRST entry into the band); None if never.

    Parameters
    ----------
    t : ndarray, shape (T,)
        Sample times, s.
    cross_track : ndarray, shape (T,)
        Cross-track error, m.
    band : float
        Convergence band, m.

    Returns
    -------
    float or None
        s.
    """
    inside = np.flatnonzero(np.abs(cross_track) < band)
    return float(t[inside[0]]) if len(inside) else None


def actuator_power(tau, xdot) -> np.ndarray:
    """Actuator power ``sum_i |tau_i dq_i/dt|`` at every sample, W (the integrand of
    ``energy_J``; NaN samples count as zero).

    Parameters
    ----------
    tau : ndarray, shape (T, N-1)
        Joint torques, N m.
    xdot : ndarray, shape (T, N+2)
        Plant velocities in the paper's layout (the joint rates first).

    Returns
    -------
    ndarray, shape (T,)
    """
    qdot = xdot[:, : tau.shape[1]]
    return np.nansum(np.abs(tau * qdot), axis=1)


def time_past_joint_limit(t, x, limit) -> float | None:
    """Time (s, on the sample grid) during which some ``|q_i|`` was at or past ``limit``;
    None without a (finite) limit or with fewer than two samples.

    Parameters
    ----------
    t : ndarray, shape (T,)
        Sample times, s.
    x : ndarray, shape (T, N+2)
        Plant coordinates (the joint angles first).
    limit : float or None
        The actuators' joint limit, rad.

    Returns
    -------
    float or None
    """
    if limit is None or not math.isfinite(limit) or len(t) < 2:
        return None
    past = (np.abs(x[:, : x.shape[1] - 3]) >= limit).any(axis=1)
    dt = np.diff(t, append=t[-1])
    return finite(float(dt[past].sum()))


def gait_periods(t, eta) -> np.ndarray:
    """Start times of whole gait periods (``eta`` crossing multiples of ``2 pi``), s.

    Parameters
    ----------
    t : ndarray, shape (T,)
        Sample times, s.
    eta : ndarray, shape (T,) or None
        The gait phase; None for a controller without one.

    Returns
    -------
    ndarray
        s.
    """
    if eta is None or len(t) < 2:
        return np.zeros(0)
    cycles = np.floor(eta / (2 * math.pi))
    idx = np.flatnonzero(np.diff(cycles) > 0)
    # interpolate the crossing time inside each sample interval
    target = (cycles[idx] + 1) * 2 * math.pi
    frac = (target - eta[idx]) / (eta[idx + 1] - eta[idx])
    return t[idx] + frac * (t[idx + 1] - t[idx])


def speed_per_period(t, eta, path_s, v_ref=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t_start, v, v_ref)`` over each whole gait period: ``v = delta s / delta t`` of the
    projection along the path; ``v_ref`` the command (NaN where it changed within the period
    or without a speed loop).

    Parameters
    ----------
    t : ndarray, shape (T,)
        Sample times, s.
    eta : ndarray, shape (T,) or None
        The gait phase.
    path_s : ndarray, shape (T,)
        Arc length of the CM's projection, m.
    v_ref : ndarray, shape (T,), optional
        Commanded speed, m/s.

    Returns
    -------
    t_start, v, v_ref : ndarray
        s, m/s, m/s.
    """
    edges = gait_periods(t, eta)
    if len(edges) < 2:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    ok = np.isfinite(path_s)
    s = np.interp(edges, t[ok], path_s[ok])
    v = np.diff(s) / np.diff(edges)
    ref = np.full(len(v), np.nan)
    if v_ref is not None:
        for i, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
            sel = (t >= a) & (t <= b) & np.isfinite(v_ref)
            if sel.any() and np.ptp(v_ref[sel]) == 0:
                ref[i] = v_ref[sel][0]
    return edges[:-1], v, ref


def speed_error_after_settling(t, eta, path_s, v_ref, settling: float = SPEED_SETTLING_S) -> float | None:
    """Mean ``|v - v_ref| / v_ref`` over whole gait periods that start at least ``settling``
    seconds after the last change of ``v_ref``; None without a speed loop or such periods.

    Parameters
    ----------
    t : ndarray, shape (T,)
        Sample times, s.
    eta : ndarray, shape (T,) or None
        The gait phase.
    path_s : ndarray, shape (T,)
        Arc length of the CM's projection, m.
    v_ref : ndarray, shape (T,) or None
        Commanded speed, m/s.
    settling : float
        Settling time after each change of ``v_ref``, s.

    Returns
    -------
    float or None
    """
    if v_ref is None or not np.isfinite(v_ref).any():
        return None
    start, v, ref = speed_per_period(t, eta, path_s, v_ref)
    ok = np.isfinite(v_ref)
    change_times = np.concatenate([[t[0]], t[ok][1:][np.diff(v_ref[ok]) != 0]])
    last_change = change_times[np.searchsorted(change_times, start, side="right") - 1]
    keep = np.isfinite(ref) & (start >= last_change + settling)
    if not keep.any():
        return None
    return finite(np.mean(np.abs(v[keep] - ref[keep]) / ref[keep]))


def max_per_segment(cross_track, path_s, path, selected) -> list[float | None]:
    """``max |e|`` of the ``selected`` samples in each segment (None: no such sample there).

    Parameters
    ----------
    cross_track : array_like, shape (T,)
        Cross-track error of each sample, m.
    path_s : array_like, shape (T,)
        Arc length of each sample's projection, m.
    path : Path
        The path the run followed.
    selected : ndarray of bool, shape (T,)
        The samples that count (e.g. after the first entry).

    Returns
    -------
    list of float or None
        One entry per segment, in the order of :func:`~snakepath.metrics.segment_starts`, m.
    """
    e = np.abs(np.asarray(cross_track, dtype=float))
    index = segment_of(path_s, path)
    out: list[float | None] = []
    for k in range(len(segment_starts(path))):
        sel = selected & (index == k) & np.isfinite(e)
        out.append(finite(e[sel].max()) if sel.any() else None)
    return out


def stored_path(metadata):
    """The path of the scenario stored in a run's ``metadata`` (``metadata["scenario"]["path"]``),
    or None: no scenario, or a path table that no longer builds.

    Parameters
    ----------
    metadata : dict
        A run's metadata.

    Returns
    -------
    Path or None
    """
    spec = metadata.get("scenario", {}).get("path") if isinstance(metadata, dict) else None
    if not isinstance(spec, dict):
        return None
    try:
        return build_path(spec)
    except (ValueError, TypeError):
        return None


def _state(run, name):
    return run.z[:, run.state_names.index(name)] if name in run.state_names else None


def run_metrics(run, path=None) -> dict:
    """The metrics of ``snakepath run --json`` (keys :data:`METRIC_KEYS`; docs/metrics.md).

    Parameters
    ----------
    run : Result
        The run (anything with a Result's arrays and fields).
    path : Path, optional
        The path the run followed, for ``cross_track_max_per_segment_m``; by default
        :func:`stored_path` of its metadata. A run without samples gives None for every metric.

    Returns
    -------
    dict
        Metric name -> value (None where undefined); docs/results.md, docs/metrics.md.
    """
    t, e, s = run.t, run.cross_track, run.path_s
    if len(t) == 0:
        return {**dict.fromkeys(METRIC_KEYS), "status": run.status}
    nj = run.x.shape[1] - 3  # joints
    conv = converged_at(t, e)
    after = t >= conv if conv is not None else np.zeros_like(t, dtype=bool)
    first = first_entry(t, e)
    after_first = (t >= first) & np.isfinite(e) if first is not None else np.zeros_like(t, dtype=bool)
    path = path if path is not None else stored_path(run.metadata)
    duration = t[-1] - t[0] if len(t) > 1 else 0.0
    joint_window = t >= JOINT_ERROR_AFTER_S
    phi0 = _state(run, "phi_0")
    eta = _state(run, "eta")
    return {
        "converged_at_s": conv,
        "first_entry_s": first,
        "cross_track_final_m": finite(abs(e[-1])),
        "cross_track_rms_after_convergence_m": finite(np.sqrt(np.mean(e[after] ** 2)))
        if after.any()
        else None,
        "cross_track_max_after_convergence_m": finite(np.abs(e[after]).max()) if after.any() else None,
        "cross_track_rms_after_first_entry_m": finite(np.sqrt(np.mean(e[after_first] ** 2)))
        if after_first.any()
        else None,
        "cross_track_max_after_first_entry_m": finite(np.abs(e[after_first]).max())
        if after_first.any()
        else None,
        "cross_track_max_per_segment_m": max_per_segment(e, s, path, after_first)
        if path is not None and after_first.any()
        else None,
        "mean_forward_speed_mps": finite((s[-1] - s[0]) / duration) if duration else None,
        "phi0_max_abs_rad": finite(np.abs(phi0).max()) if phi0 is not None else None,
        "joint_max_abs_rad": finite(np.nanmax(np.abs(run.x[:, :nj]))) if nj > 0 else None,
        "joint_limit_time_s": time_past_joint_limit(t, run.x, run.metadata.get("joint_limit_rad")),
        "joint_error_rms_after_20s_rad": (
            finite(np.sqrt(np.nanmean(run.y[joint_window, :-1] ** 2))) if joint_window.any() else None
        ),
        "peak_torque_Nm": finite(np.nanmax(np.abs(run.tau))) if np.isfinite(run.tau).any() else None,
        "energy_J": finite(np.trapezoid(actuator_power(run.tau, run.xdot), t)) if len(t) > 1 else 0.0,
        "status": run.status,
        "speed_error_rel_after_settling": speed_error_after_settling(t, eta, s, run.v_ref),
        "path_fraction_completed": finite((s[-1] - s[0]) / run.path_length)
        if run.path_length and len(t) > 1
        else None,
    }


__all__ = [
    "CONVERGENCE_BAND_M",
    "JOINT_ERROR_AFTER_S",
    "METRIC_KEYS",
    "SPEED_SETTLING_S",
    "actuator_power",
    "converged_at",
    "finite",
    "first_entry",
    "gait_periods",
    "max_per_segment",
    "run_metrics",
    "speed_error_after_settling",
    "speed_per_period",
    "stored_path",
    "time_past_joint_limit",
]
