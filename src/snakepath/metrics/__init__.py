"""Scoring runs: every metric, the convergence band, and the one run summary the studies share.

The metrics are functions of a run's arrays and the path it followed (:mod:`.run`; the
pieces of a path for the per-segment maximum in :mod:`.segments`); :func:`summarize` adds
the columns ``compare``, ``tune`` and ``robustness`` report. This layer sits below
:mod:`snakepath.sim`, so that :meth:`snakepath.sim.Result.metrics` and every study score a
run the same way (definitions: docs/metrics.md).
"""

import lazy_loader as _lazy

__getattr__, __dir__, _ = _lazy.attach(
    __name__,
    submod_attrs={
        "run": [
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
        ],
        "segments": ["segment_of", "segment_starts"],
        "summary": [
            "EXTRA_KEYS",
            "STUDY_EXTRAS",
            "distance_along_path",
            "energy_per_metre",
            "joint_offset",
            "summarize",
        ],
    },
)

__all__ = [
    "CONVERGENCE_BAND_M",
    "EXTRA_KEYS",
    "JOINT_ERROR_AFTER_S",
    "METRIC_KEYS",
    "SPEED_SETTLING_S",
    "STUDY_EXTRAS",
    "actuator_power",
    "converged_at",
    "distance_along_path",
    "energy_per_metre",
    "finite",
    "first_entry",
    "gait_periods",
    "joint_offset",
    "max_per_segment",
    "run_metrics",
    "segment_of",
    "segment_starts",
    "speed_error_after_settling",
    "speed_per_period",
    "stored_path",
    "summarize",
    "time_past_joint_limit",
]
