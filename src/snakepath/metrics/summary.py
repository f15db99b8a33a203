"""What a study keeps of one run: its metrics plus the columns it asks for (:func:`summarize`).

``snakepath compare``, ``snakepath tune`` and ``snakepath robustness`` reduce every run to
this one summary, each naming its extra columns (:data:`EXTRA_KEYS`). The scenario is read
only through its public fields (``path``, ``gait``, ``simulation.t_final``), so scoring needs
nothing above the simulation layer.
"""

from __future__ import annotations

import numpy as np

from .run import finite, run_metrics

#: the extra columns a study takes (the tuning study's, ``snakepath tune``)
STUDY_EXTRAS = (
    "t_final_s",
    "energy_per_metre_J_per_m",
    "distance_along_path_m",
    "joint_amplitude_rad",
    "error",
)


def distance_along_path(run) -> float:
    """Arc length the CM's projection travelled along the path, m (``s*(t_end) - s*(0)``).

    Parameters
    ----------
    run : Result
        A run.

    Returns
    -------
    float
        Negative when the robot went backwards; 0 for a run of one sample.
    """
    return float(run.path_s[-1] - run.path_s[0]) if len(run.t) > 1 else 0.0


def energy_per_metre(run, metrics: dict | None = None) -> float | None:
    """Actuator work ``int sum |tau_i q_i'| dt`` (``energy_J`` of the metrics) per metre
    travelled along the path, J/m.

    Parameters
    ----------
    run : Result
        A run.
    metrics : dict, optional
        ``run.metrics()`` if already computed.

    Returns
    -------
    float or None
        None when the robot did not advance along the path or the energy is undefined.
    """
    energy = (metrics if metrics is not None else run.metrics())["energy_J"]
    distance = distance_along_path(run)
    return finite(energy / distance) if energy is not None and distance > 0 else None


def joint_offset(run, gait) -> np.ndarray:
    """``phi_0(t)`` as recorded by any controller: the mean over joints of ``q - y - S(eta)``
    (zeros without a gait phase).

    Parameters
    ----------
    run : Result
        A run.
    gait : Serpenoid
        The run's gait (``scenario.gait.build()``).

    Returns
    -------
    ndarray, shape (T,)
        rad.
    """
    n = run.x.shape[1] - 2
    if "eta" not in run.state_names:
        return np.zeros(len(run.t))
    eta = run.z[:, run.state_names.index("eta")]
    S = np.array([gait.value(n - 1, e) for e in eta])
    return np.nanmean(run.x[:, : n - 1] - run.y[:, : n - 1] - S, axis=1)


def _t_final(scenario, run, metrics):
    return float(scenario.simulation.t_final)


def _p_x_final(scenario, run, metrics):
    return finite(run.x[-1, run.x.shape[1] - 2]) if len(run.t) else None


def _distance(scenario, run, metrics):
    return finite(distance_along_path(run))


def _torque_rms(scenario, run, metrics):
    tau = run.tau
    return finite(np.sqrt(np.nanmean(tau**2))) if np.isfinite(tau).any() else None


def _energy_per_metre(scenario, run, metrics):
    return energy_per_metre(run, metrics)


def _joint_offset_max(scenario, run, metrics):
    phi0 = joint_offset(run, scenario.gait.build())
    return finite(np.nanmax(np.abs(phi0))) if np.isfinite(phi0).any() else None


def _joint_amplitude(scenario, run, metrics):
    joints = np.abs(run.x[:, : run.x.shape[1] - 3])
    return finite(np.nanmax(joints)) if np.isfinite(joints).any() else None


def _error(scenario, run, metrics):
    return run.message if not run.ok and run.message else None


#: extra column -> ``f(scenario, run, metrics)``; ``error`` (a failed run's message) is left
#: out when None, every other column is None where undefined
_EXTRAS = {
    "t_final_s": _t_final,
    "p_x_final_m": _p_x_final,
    "distance_along_path_m": _distance,
    "torque_rms_Nm": _torque_rms,
    "energy_per_metre_J_per_m": _energy_per_metre,
    "joint_offset_max_abs_rad": _joint_offset_max,
    "joint_amplitude_rad": _joint_amplitude,
    "error": _error,
}
#: every extra column :func:`summarize` can add
EXTRA_KEYS = tuple(_EXTRAS)
#: the extras that need the scenario only (a run that raised still gets them)
_SCENARIO_ONLY = ("t_final_s",)


def summarize(scenario, run, extras=STUDY_EXTRAS) -> dict:
    """The summary of one run: its metrics on the scenario's path, then the ``extras`` in the
    order given. Its argument order is that of ``simulate_many(summarize=...)``, so a study's
    workers reduce each run to its summary and no arrays travel back.

    ======================================  ==========================================================
    column                                  value
    ======================================  ==========================================================
    ``t_final_s``                           the scenario's ``simulation.t_final``, s
    ``p_x_final_m``                         where the CM ended up along the x-axis, m
    ``distance_along_path_m``               :func:`distance_along_path`, m
    ``torque_rms_Nm``                       RMS over time and joints of the joint torques, N m
    ``energy_per_metre_J_per_m``            :func:`energy_per_metre`, J/m
    ``joint_offset_max_abs_rad``            largest ``|phi_0|`` (:func:`joint_offset`), rad
    ``joint_amplitude_rad``                 ``max |q_i(t)|`` over joints and time, rad
    ``error``                               the message of a run that did not complete (if any)
    ======================================  ==========================================================

    Parameters
    ----------
    scenario : Scenario
        What was run.
    run : Result or FailedRun
        The finished run; a run without arrays (:class:`~snakepath.sweep.FailedRun`) gives its
        own ``metrics()`` and the scenario-only extras.
    extras : sequence of str
        Names of :data:`EXTRA_KEYS`; default: the tuning study's.

    Returns
    -------
    dict
        JSON-ready (None for undefined values).
    """
    if not hasattr(run, "x"):  # a run that raised
        out = dict(run.metrics())
        out.update({k: _EXTRAS[k](scenario, run, None) for k in extras if k in _SCENARIO_ONLY})
        return out
    metrics = run_metrics(run, scenario.path.build())
    out = dict(metrics)
    for key in extras:
        value = _EXTRAS[key](scenario, run, metrics)
        if value is not None or key != "error":
            out[key] = value
    return out


__all__ = [
    "EXTRA_KEYS",
    "STUDY_EXTRAS",
    "distance_along_path",
    "energy_per_metre",
    "joint_offset",
    "summarize",
]
