"""What a tuning study measures: objectives and constraints (:data:`METRICS`, the table of
docs/tuning.md) and the outcome of one trial (:func:`evaluate`).

A trial's metrics are its nominal run's summary (:func:`snakepath.metrics.summarize`);
``worst_case_friction`` adds one run per friction scale other than 1, and every constraint
must then hold in each run. Constraints go to the sampler as Optuna constraint values, the
violation relative to the limit (<= 0: feasible). An objective that needs convergence adds
the constraint ``converged``, ``(|e(t_final)| - band) / band`` over the runs it uses, and is
given ``t_final`` when a run does not converge. A trial whose run fails, or whose objective
is undefined, is a failed trial: it counts towards the budget and is on no front.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..metrics import CONVERGENCE_BAND_M

__all__ = [
    "CONVERGED",
    "METRICS",
    "Constraint",
    "Metric",
    "TrialOutcome",
    "evaluate",
]

#: the implicit constraint of objectives that need a converged run
CONVERGED = "converged"


@dataclass(frozen=True)
class Metric:
    """A quantity a study can optimise or constrain.

    Parameters
    ----------
    name : str
        Its name on the command line.
    column : str
        Key of the run summary (:func:`snakepath.metrics.summarize`) it reads.
    direction : str
        ``"minimize"`` or ``"maximize"``.
    unit : str
        Unit, for tables and axis labels.
    needs_convergence : bool
        Undefined for a run that does not converge.
    label : str
        Axis label.
    """

    name: str
    column: str
    direction: str
    unit: str
    needs_convergence: bool = False
    label: str = ""


METRICS = {
    m.name: m
    for m in (
        Metric("converge_time", "converged_at_s", "minimize", "s", True, "converge time"),
        Metric("speed", "mean_forward_speed_mps", "maximize", "m/s", False, "mean speed along the path"),
        Metric("energy_per_m", "energy_per_metre_J_per_m", "minimize", "J/m", False, "energy per metre"),
        Metric("energy", "energy_J", "minimize", "J", False, "actuator energy"),
        Metric("peak_torque", "peak_torque_Nm", "minimize", "N m", False, "peak joint torque"),
        Metric("joint_amplitude", "joint_amplitude_rad", "minimize", "rad", False, "max |q_i|"),
        Metric(
            "cross_track_rms",
            "cross_track_rms_after_convergence_m",
            "minimize",
            "m",
            True,
            "cross-track RMS after convergence",
        ),  # fmt: skip
        Metric(
            "worst_case_friction",
            "worst_case_friction_s",
            "minimize",
            "s",
            True,
            "worst converge time over the friction scales",
        ),  # fmt: skip
    )
}


@dataclass(frozen=True)
class Constraint:
    """``metric <= limit`` or ``metric >= limit``.

    Parameters
    ----------
    metric : str
        A name of :data:`METRICS`.
    op : str
        ``"<="`` or ``">="``.
    limit : float
    """

    metric: str
    op: str
    limit: float

    @property
    def text(self) -> str:
        """As written on the command line, e.g. ``peak_torque<=0.2``."""
        return f"{self.metric}{self.op}{self.limit:g}"

    @classmethod
    def parse(cls, text: str) -> Constraint:
        """Read ``NAME<=LIMIT`` or ``NAME>=LIMIT``.

        Parameters
        ----------
        text : str

        Returns
        -------
        Constraint

        Raises
        ------
        ValueError
            One line naming what is wrong.
        """
        match = re.fullmatch(r"\s*([a-z_]+)\s*(<=|>=)\s*(\S+)\s*", text)
        if not match:
            raise ValueError(f"{text!r}: write NAME<=LIMIT or NAME>=LIMIT, e.g. peak_torque<=0.2")
        name, op, limit = match.groups()
        if name not in METRICS:
            raise ValueError(f"{text!r}: unknown metric {name!r} (one of {', '.join(METRICS)})")
        try:
            value = float(limit)
        except ValueError:
            raise ValueError(f"{text!r}: the limit {limit!r} is not a number") from None
        if not math.isfinite(value):
            raise ValueError(f"{text!r}: the limit must be finite")
        return cls(name, op, value)

    def violation(self, value: float | None) -> float:
        """Relative violation (<= 0: satisfied); 1 when the metric is undefined.

        Parameters
        ----------
        value : float or None

        Returns
        -------
        float
        """
        if value is None or not math.isfinite(value):
            return 1.0
        scale = abs(self.limit) if self.limit != 0 else 1.0
        excess = value - self.limit if self.op == "<=" else self.limit - value
        return excess / scale


@dataclass(frozen=True)
class TrialOutcome:
    """The result of one trial.

    Parameters
    ----------
    values : tuple of float or None
        Objective values in study order; None for a failed trial.
    constraints : dict
        ``{name: relative violation}`` (<= 0: satisfied).
    metrics : dict
        The nominal run's summary, plus ``worst_case_friction_s`` and
        ``converged_at_s_friction_<scale>`` when friction runs were made.
    error : str or None
        Why the trial failed.
    """

    values: tuple[float, ...] | None
    constraints: dict
    metrics: dict
    error: str | None = None

    @property
    def feasible(self) -> bool:
        """Complete and every constraint satisfied."""
        return self.values is not None and all(v <= 0 for v in self.constraints.values())


def evaluate(objectives, constraints, summaries, friction_scales=()) -> TrialOutcome:
    """The outcome of a trial from its run summaries.

    Parameters
    ----------
    objectives : sequence of str
        Names of :data:`METRICS`.
    constraints : sequence of Constraint
    summaries : sequence of dict
        :func:`snakepath.metrics.summarize` of the nominal run, then of one run per friction
        scale other than 1 (in the order of ``friction_scales``).
    friction_scales : sequence of float
        The scales of ``worst_case_friction`` (1 is the nominal run).

    Returns
    -------
    TrialOutcome
    """
    nominal = dict(summaries[0])
    for s in summaries:
        if s.get("status") != "completed":
            reason = s.get("error") or s.get("status")
            return TrialOutcome(None, {}, nominal, f"run {s.get('status')}: {reason}")
    friction_runs = [summaries[0]]
    if len(summaries) > 1:
        others = iter(summaries[1:])
        friction_runs = [summaries[0] if scale == 1 else next(others) for scale in friction_scales]
        times = [s["converged_at_s"] for s in friction_runs]
        nominal["worst_case_friction_s"] = None if any(t is None for t in times) else max(times)
        for scale, t in zip(friction_scales, times, strict=True):
            nominal[f"converged_at_s_friction_{scale:g}"] = t
    values = []
    for name in objectives:
        metric = METRICS[name]
        value = nominal.get(metric.column)
        if value is None and metric.needs_convergence:
            value = nominal["t_final_s"]  # not converged: the constraint below makes it infeasible
        if value is None or not math.isfinite(value):
            return TrialOutcome(None, {}, nominal, f"{name} is undefined for this run")
        values.append(float(value))
    violations = {}
    for c in constraints:  # with friction runs: the worst of every run (the limit holds for each plant)
        column = METRICS[c.metric].column
        if c.metric == "worst_case_friction" or len(summaries) == 1:
            violations[c.text] = c.violation(nominal.get(column))
        else:
            violations[c.text] = max(c.violation(s.get(column)) for s in summaries)
    needing = [METRICS[n] for n in objectives if METRICS[n].needs_convergence]
    if needing:
        runs = [summaries[0]] + (
            friction_runs if any(m.name == "worst_case_friction" for m in needing) else []
        )
        finals = [s.get("cross_track_final_m") for s in runs]
        if any(f is None for f in finals):
            violations[CONVERGED] = 1.0
        else:
            violations[CONVERGED] = (max(finals) - CONVERGENCE_BAND_M) / CONVERGENCE_BAND_M
    return TrialOutcome(tuple(values), violations, nominal)
