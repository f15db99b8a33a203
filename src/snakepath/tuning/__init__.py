"""Tuning: the best gait and gains a controller reaches on a robot, under limits, and a fair
comparison of controllers each at its best (``snakepath tune``; docs/tuning.md).

A study searches a :class:`SearchSpace` (bounds over dotted scenario fields) for the Pareto
front of several objectives (:data:`METRICS`: ``converge_time``, ``speed``, ``energy_per_m``,
``peak_torque``, ``worst_case_friction``, ...) under constraints (``peak_torque<=0.2``) with
Optuna (NSGA-II by default); every trial is a scenario variant run on the compiled engine
through :func:`snakepath.sweep.simulate_many`. The Optuna study lives in an RDB storage
(SQLite by default), so a killed study resumes with the same command::

    from snakepath import Scenario
    from snakepath.tuning import Constraint, TuneSpec, default_space, optimize, trial_rows, pareto_rows

    base = Scenario.paper()
    spec = TuneSpec(base, "vhc-headswing", ("converge_time", "energy_per_m"),
                    default_space("vhc-headswing", base), (Constraint.parse("peak_torque<=0.2"),))
    study = optimize(spec, 200, storage="sqlite:///study.db", study_name="tune-vhc-headswing")
    front = pareto_rows(trial_rows(spec, study), spec.objectives)

Needs the ``tune`` extra (``pip install -e '.[tune]'``: Optuna).
"""

import lazy_loader as _lazy

__getattr__, __dir__, _ = _lazy.attach(
    __name__,
    submod_attrs={
        "front": [
            "front_figure",
            "hypervolume_2d",
            "hypervolume_table",
            "nondominated",
            "pareto_rows",
            "reference_point",
            "trial_rows",
        ],
        "objectives": ["CONVERGED", "Constraint", "METRICS", "Metric", "TrialOutcome", "evaluate"],
        "space": ["Param", "SearchSpace", "default_space", "default_space_text"],
        "study": [
            "DEFAULT_FRICTION_SCALES",
            "SAMPLERS",
            "TuneError",
            "TuneSpec",
            "open_storage",
            "optimize",
            "study_name_for",
        ],
    },
)

__all__ = [
    "CONVERGED",
    "DEFAULT_FRICTION_SCALES",
    "METRICS",
    "SAMPLERS",
    "Constraint",
    "Metric",
    "Param",
    "SearchSpace",
    "TrialOutcome",
    "TuneError",
    "TuneSpec",
    "default_space",
    "default_space_text",
    "evaluate",
    "front_figure",
    "hypervolume_2d",
    "hypervolume_table",
    "nondominated",
    "open_storage",
    "optimize",
    "pareto_rows",
    "reference_point",
    "study_name_for",
    "trial_rows",
]
