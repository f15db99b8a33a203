"""How a controller copes with a ground it does not know: ``snakepath robustness`` (docs/robust.md).

The controller keeps its own model of the robot at the scenario's values (``[controller.model]``
set to the nominal robot, so that the model-based cancellation of eq. (24) uses the friction
it was tuned for) while the *plant* changes:

* a grid of scales of the viscous coefficients, c_t and c_n independently, eq. (16):
  :data:`GRID_SCALES` squared, times the link-mass scales :data:`MASS_SCALES` (75 cells);
* ``samples`` random plants, c_t and c_n scales log-uniform in :data:`SAMPLE_SCALE_RANGE` and
  the mass scale uniform in :data:`SAMPLE_MASS_RANGE` (seeded: the same draws for every
  controller and every rerun);
* the nominal viscous ground plus smoothed Coulomb friction (:data:`COULOMB_MU`, eq. (15) with
  ``tanh(v / eps)``, ``eps`` = :data:`COULOMB_SMOOTHING`), which no shipped model cancels;
* the nominal ground whose friction forces are all multiplied by a factor at a time mid-run
  (:data:`FRICTION_STEP`; the ``[terrain]`` section of the scenario, ``friction_steps``);
* on a scenario with the sampled-data loop (``[control] rate_hz`` and ``[sensors]``), each
  plant with several sensor-noise seeds (``[sensors] seed``).

Each run is judged in its worker by :func:`judge` (no arrays travel back or are stored):

* ``bounded``: every joint angle ``|q_i| <`` :data:`BOUND_RAD` at every sample, and the run
  did not stop as diverged;
* ``converged``: the run completed and ``|e|`` stays inside the 5 cm band
  (:data:`snakepath.metrics.CONVERGENCE_BAND_M`) from ``converged_at_s`` to ``t_final``;
* ``outcome``: ``"diverged"`` (not bounded), ``"failed"`` (bounded, but the run stopped with a
  controller or solver error, or raised), ``"converged"`` or ``"bounded"`` (bounded, not
  converged);
* RMS cross-track error after convergence, mean speed along the path, actuator energy per
  metre (:func:`snakepath.metrics.summarize`);
* after a friction step, ``recovery_time_s``: from the step until ``|e|`` is back in the band
  for good, and ``recovered`` when that is at most :data:`RECOVERY_WITHIN_S`.

Runs go through :func:`snakepath.sweep.simulate_many` with a :class:`~snakepath.store.RunStore`,
so a study is resumable (a killed study recomputes nothing it had finished) and runs
unchanged on local processes or a Dask cluster.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass, replace

import numpy as np

from .comparison.compare import format_cell
from .metrics import CONVERGENCE_BAND_M, summarize
from .scenario import ControllerSpec, Scenario
from .store import json_safe

__all__ = [
    "BOUND_RAD",
    "COLUMNS",
    "COULOMB_MU",
    "FRICTION_STEP",
    "GRID_SCALES",
    "MASS_SCALES",
    "OUTCOMES",
    "RECOVERY_WITHIN_S",
    "RUNAWAY",
    "PlantCase",
    "case_scenario",
    "controller_types",
    "heatmap",
    "judge",
    "report_markdown",
    "row",
    "study_cases",
    "summarize_study",
    "terrain_supported",
]

#: scales of c_t and of c_n on the grid (each against the controller's own model)
GRID_SCALES = (0.3, 0.5, 1.0, 2.0, 3.0)
#: scales of the plant's link mass on the grid
MASS_SCALES = (0.8, 1.0, 1.2)
#: random draws: c_t and c_n scales log-uniform in this range, the mass scale uniform in the next
SAMPLE_SCALE_RANGE = (0.3, 3.0)
SAMPLE_MASS_RANGE = (0.8, 1.2)
#: (mu_t, mu_n) of the Coulomb friction added on top of the nominal viscous ground, eq. (15)
COULOMB_MU = (0.05, 0.15)
#: velocity scale eps of tanh(v / eps) in the added Coulomb law, m/s
COULOMB_SMOOTHING = 0.01
#: (time in s, factor): from that time on, the plant's friction forces are multiplied by factor
FRICTION_STEP = (150.0, 4.0)
#: a run is bounded while every |q_i| stays below this, rad
BOUND_RAD = 1.5
#: a run recovered from the friction step when it is back in the band within this, s
RECOVERY_WITHIN_S = 60.0
#: statuses of a run that stopped because its state ran away (docs/envelope.md)
RUNAWAY = ("diverged", "left_envelope")
#: run outcomes, in the order of the heatmap's legend
OUTCOMES = ("converged", "bounded", "diverged", "failed")
OUTCOME_LABELS = {
    "converged": "converged (colour: time)",
    "bounded": "bounded, not converged",
    "diverged": f"diverged (|q_i| ≥ {BOUND_RAD:g} rad)",
    "failed": "failed (controller or solver error)",
}
#: robustness.csv columns, in order
COLUMNS = (
    "controller",
    "case",
    "sample",
    "sensor_seed",
    "ct_scale",
    "cn_scale",
    "mass_scale",
    "coulomb_mu_t",
    "coulomb_mu_n",
    "step_time_s",
    "step_factor",
    "outcome",
    "bounded",
    "converged",
    "converged_at_s",
    "joint_angle_max_abs_rad",
    "cross_track_rms_after_convergence_m",
    "cross_track_final_m",
    "mean_forward_speed_mps",
    "energy_per_metre_J_per_m",
    "recovery_time_s",
    "recovered",
    "status",
    "engine",
    "wall_time_s",
    "error",
)
#: the judged quantities :func:`judge` returns (a subset of :data:`COLUMNS`)
JUDGED = (
    "outcome",
    "bounded",
    "converged",
    "converged_at_s",
    "joint_angle_max_abs_rad",
    "cross_track_rms_after_convergence_m",
    "cross_track_final_m",
    "mean_forward_speed_mps",
    "energy_per_metre_J_per_m",
    "recovery_time_s",
    "recovered",
)


def controller_types() -> tuple[str, ...]:
    """Every ``controller.type`` this version of the scenario schema accepts.

    Returns
    -------
    tuple of str
    """
    return typing.get_args(ControllerSpec.model_fields["type"].annotation)


def terrain_supported() -> bool:
    """Whether scenarios have the ``[terrain]`` section (``friction_steps``).

    Returns
    -------
    bool
    """
    return "terrain" in Scenario.model_fields


@dataclass(frozen=True)
class PlantCase:
    """One plant of the study.

    Parameters
    ----------
    kind : {"grid", "sample", "coulomb", "step"}
        A grid cell, a random draw, the nominal viscous ground plus Coulomb friction, or the
        nominal ground with a friction step.
    ct_scale, cn_scale : float
        Plant c_t and c_n over the controller model's, eq. (16).
    mass_scale : float
        Plant link mass over the model's.
    sample : int, optional
        Number of the random draw (``kind = "sample"``).
    coulomb : (float, float), optional
        ``(mu_t, mu_n)`` of the added Coulomb friction, eq. (15).
    step : (float, float), optional
        ``(time in s, factor)``: the plant's friction forces times ``factor`` from ``time`` on.
    sensor_seed : int, optional
        ``[sensors] seed`` of the run (None: the scenario's own).
    """

    kind: str
    ct_scale: float = 1.0
    cn_scale: float = 1.0
    mass_scale: float = 1.0
    sample: int | None = None
    coulomb: tuple[float, float] | None = None
    step: tuple[float, float] | None = None
    sensor_seed: int | None = None

    @property
    def label(self) -> str:
        """A short human-readable name of the plant, used in the run's scenario name."""
        text = f"ct x{self.ct_scale:.3g}, cn x{self.cn_scale:.3g}, mass x{self.mass_scale:.3g}"
        if self.kind == "sample":
            text = f"draw {self.sample}: {text}"
        if self.coulomb is not None:
            text += f", Coulomb mu_t={self.coulomb[0]:g} mu_n={self.coulomb[1]:g}"
        if self.step is not None:
            text += f", friction x{self.step[1]:g} at {self.step[0]:g} s"
        if self.sensor_seed is not None:
            text += f", sensor seed {self.sensor_seed}"
        return text


def study_cases(
    samples: int = 0,
    seed: int = 0,
    *,
    grid=GRID_SCALES,
    masses=MASS_SCALES,
    coulomb: tuple[float, float] | None = COULOMB_MU,
    step: tuple[float, float] | None = FRICTION_STEP,
    sensor_seeds=None,
) -> list[PlantCase]:
    """The study's plants, in this order: the grid, the random draws, Coulomb, the step.

    Parameters
    ----------
    samples : int
        Random plants: c_t and c_n scales log-uniform in :data:`SAMPLE_SCALE_RANGE`, mass scale
        uniform in :data:`SAMPLE_MASS_RANGE`; the first ``k`` draws do not depend on ``samples``.
    seed : int
        Seed of :func:`numpy.random.default_rng` for the draws.
    grid : sequence of float
        Scales of c_t and of c_n; the grid is every (c_t, c_n, mass) combination.
    masses : sequence of float
        Mass scales of the grid.
    coulomb : (float, float) or None
        ``(mu_t, mu_n)`` added to the nominal viscous ground; None leaves the case out.
    step : (float, float) or None
        ``(time in s, factor)`` of the friction step; None leaves the case out.
    sensor_seeds : sequence of int, optional
        Every plant once per sensor-noise seed, the seeds innermost (None: once, with the
        scenario's own seed).

    Returns
    -------
    list of PlantCase
    """
    if samples < 0:
        raise ValueError(f"samples must be >= 0 (got {samples})")
    cases = [PlantCase("grid", ct, cn, m) for m in masses for cn in grid for ct in grid]
    rng = np.random.default_rng(seed)
    lo, hi = np.log(SAMPLE_SCALE_RANGE[0]), np.log(SAMPLE_SCALE_RANGE[1])
    for k in range(samples):
        ct, cn = np.exp(rng.uniform(lo, hi, size=2))
        m = rng.uniform(*SAMPLE_MASS_RANGE)
        cases.append(PlantCase("sample", float(ct), float(cn), float(m), sample=k))
    if coulomb is not None:
        cases.append(PlantCase("coulomb", coulomb=(float(coulomb[0]), float(coulomb[1]))))
    if step is not None:
        cases.append(PlantCase("step", step=(float(step[0]), float(step[1]))))
    if sensor_seeds is not None:
        cases = [replace(c, sensor_seed=int(k)) for c in cases for k in sensor_seeds]
    return cases


def nominal_model(base: Scenario) -> dict:
    """The controller's model as a ``[controller.model]`` table.

    Parameters
    ----------
    base : Scenario
        Its ``[controller.model]`` fields where given, its ``[robot]`` for the rest.

    Returns
    -------
    dict
        ``mass``, ``half_length``, ``inertia`` and ``friction`` (as in the TOML file).
    """
    robot = base.robot.model_dump(mode="json")
    override = base.controller.model.model_dump(mode="json") if base.controller.model else {}
    return {
        key: override[key] if override.get(key) is not None else robot[key]
        for key in ("mass", "half_length", "inertia", "friction")
    }


def case_scenario(base: Scenario, controller: str, case: PlantCase) -> Scenario:
    """``base`` with another controller, its model pinned at the nominal robot, and the plant of ``case``.

    Parameters
    ----------
    base : Scenario
        The scenario whose robot is the nominal one (:func:`nominal_model`).
    controller : str
        ``controller.type`` of the run; every other ``[controller]`` field is kept.
    case : PlantCase
        The plant: viscous coefficients and link mass scaled, Coulomb friction or the
        friction step (``[terrain] friction_steps``) added.

    Returns
    -------
    Scenario

    Raises
    ------
    ValueError
        The scenario's robot has no viscous friction to scale, or the case needs the
        ``[terrain]`` section this version does not have, or a sensor seed and the
        scenario has no ``[sensors]``.
    """
    data = base.to_dict()
    model = nominal_model(base)
    data["controller"] = {**data["controller"], "type": controller, "model": model}
    robot = dict(data["robot"])
    friction = dict(robot["friction"] or {})
    viscous = friction.get("viscous")
    if viscous is None:
        raise ValueError(
            "robot.friction.viscous: the robustness study scales the viscous coefficients ct, cn; "
            "the scenario's robot has none"
        )
    friction["viscous"] = {"ct": viscous["ct"] * case.ct_scale, "cn": viscous["cn"] * case.cn_scale}
    if case.coulomb is not None:
        friction["coulomb"] = {
            "mu_t": case.coulomb[0], "mu_n": case.coulomb[1], "smoothing": COULOMB_SMOOTHING,
        }  # fmt: skip
    robot["friction"] = friction
    robot["mass"] = robot["mass"] * case.mass_scale
    data["robot"] = robot
    if case.step is not None:
        if not terrain_supported():
            raise ValueError("terrain.friction_steps: this version of snakepath has no [terrain] section")
        data["terrain"] = {**(data.get("terrain") or {}), "friction_steps": [list(case.step)]}
    if case.sensor_seed is not None:
        if data.get("sensors") is None:
            raise ValueError("sensors.seed: the scenario has no [sensors] section to seed")
        data["sensors"] = {**data["sensors"], "seed": case.sensor_seed}
    data["name"] = f"{base.name}[{controller}; {case.label}]"
    return Scenario.from_dict(data, source="robustness")


def _step_of(scenario: Scenario) -> tuple[float, float] | None:
    terrain = getattr(scenario, "terrain", None)
    steps = getattr(terrain, "friction_steps", None) if terrain is not None else None
    if not steps:
        return None
    t, factor = steps[0]
    return float(t), float(factor)


def judge(scenario: Scenario, result) -> dict:
    """The verdict on one run (module docstring), in its worker (``simulate_many(summarize=judge)``).

    Parameters
    ----------
    scenario : Scenario
        What was run (its ``[terrain]`` friction step, if any, starts the recovery clock).
    result : Result
        The run.

    Returns
    -------
    dict
        The keys of :data:`JUDGED`; JSON values (None for what does not apply).
    """
    n = result.n_links
    q = result.x[:, : n - 1]
    finite = bool(np.isfinite(q).all())
    q_max = float(np.nanmax(np.abs(q))) if np.isfinite(q).any() else None
    bounded = result.status not in RUNAWAY and finite and q_max is not None and q_max < BOUND_RAD
    converged_at = result.converged_at() if result.ok else None
    converged = converged_at is not None
    if not bounded:
        outcome = "diverged"
    elif not result.ok:
        outcome = "failed"
    else:
        outcome = "converged" if converged else "bounded"
    try:
        row = summarize(scenario, result, ("energy_per_metre_J_per_m",))
    except Exception:  # arrays a diverged run left NaN: the verdict stands, the extras are None
        row = result.metrics()
    out = {
        "outcome": outcome,
        "bounded": bool(bounded),
        "converged": bool(converged),
        "converged_at_s": converged_at,
        "joint_angle_max_abs_rad": q_max,
        "cross_track_rms_after_convergence_m": row.get("cross_track_rms_after_convergence_m")
        if converged
        else None,
        "cross_track_final_m": row.get("cross_track_final_m"),
        "mean_forward_speed_mps": row.get("mean_forward_speed_mps"),
        "energy_per_metre_J_per_m": row.get("energy_per_metre_J_per_m"),
        "recovery_time_s": None,
        "recovered": None,
    }
    step = _step_of(scenario)
    if step is not None:
        recovery = max(0.0, converged_at - step[0]) if converged else None
        out["recovery_time_s"] = recovery
        out["recovered"] = recovery is not None and recovery <= RECOVERY_WITHIN_S
    return json_safe(out)


def row(controller: str, case: PlantCase, result, seconds: float | None = None) -> dict:
    """One line of robustness.csv.

    Parameters
    ----------
    controller : str
        The run's controller type.
    case : PlantCase
        The run's plant.
    result : SummarizedRun, StoredRun or FailedRun
        What :func:`snakepath.sweep.simulate_many` put in the run's place.
    seconds : float, optional
        Wall time of a run computed by this call (a stored run keeps its own).

    Returns
    -------
    dict
        The keys of :data:`COLUMNS`.
    """
    out = dict.fromkeys(COLUMNS)
    out.update(
        controller=controller,
        case=case.kind,
        sample=case.sample,
        sensor_seed=case.sensor_seed,
        ct_scale=case.ct_scale,
        cn_scale=case.cn_scale,
        mass_scale=case.mass_scale,
        coulomb_mu_t=case.coulomb[0] if case.coulomb else None,
        coulomb_mu_n=case.coulomb[1] if case.coulomb else None,
        step_time_s=case.step[0] if case.step else None,
        step_factor=case.step[1] if case.step else None,
    )
    summary = getattr(result, "summary", None)
    record = getattr(result, "record", None)
    out["status"] = result.status
    if summary:
        out.update({k: summary.get(k) for k in JUDGED})
    else:  # the run raised (or its worker died): nothing to judge
        out.update(outcome="failed", bounded=None, converged=False)
    if record is not None:  # a run finished by an earlier invocation
        out["engine"] = record.get("engine_used")
        out["wall_time_s"] = record.get("wall_time_s")
        out["error"] = record.get("error")
    else:
        out["engine"] = getattr(result, "metadata", {}).get("engine")
        out["wall_time_s"] = seconds
        if hasattr(result, "error_type"):
            out["error"] = f"{result.error_type}: {result.message}"
        elif not result.ok:
            out["error"] = result.message
    return out


# -- the summary ------------------------------------------------------------------------------

_SEVERITY = {"converged": 0, "bounded": 1, "failed": 2, "diverged": 3}


def _worst(rows: list[dict]) -> dict | None:
    """The worst of the runs of one plant (several sensor seeds): the most severe outcome, and
    among converged runs the latest."""
    if not rows:
        return None
    return max(rows, key=lambda r: (_SEVERITY[r["outcome"]], r["converged_at_s"] or 0.0))


def _per_plant(rows: list[dict]) -> list[dict]:
    """One row per plant: the worst over its sensor seeds (:func:`_worst`), in first-seen order."""
    groups: dict = {}
    for r in rows:
        key = (r["case"], r["sample"], r["ct_scale"], r["cn_scale"], r["mass_scale"])
        groups.setdefault(key, []).append(r)
    return [_worst(g) for g in groups.values()]


def _pct(rows, key) -> float | None:
    return 100.0 * sum(1 for r in rows if r[key]) / len(rows) if rows else None


def _median(values) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else None


def summarize_study(rows: list[dict]) -> dict[str, dict]:
    """The per-controller summary of robustness.json and report.md.

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`row`.

    Returns
    -------
    dict
        Per controller: the grid's and the draws' % bounded and % converged, medians over the
        converged runs (time, RMS) and the bounded runs (speed, energy), the nominal cell, the
        Coulomb run and the friction step.
    """
    out = {}
    for controller in dict.fromkeys(r["controller"] for r in rows):
        mine = [r for r in rows if r["controller"] == controller]
        grid = [r for r in mine if r["case"] == "grid"]
        draws = [r for r in mine if r["case"] == "sample"]
        both = grid + draws
        converged = [r for r in both if r["converged"]]
        bounded = [r for r in both if r["bounded"]]
        nominal = _worst([r for r in grid if (r["ct_scale"], r["cn_scale"], r["mass_scale"]) == (1, 1, 1)])
        coulomb = _worst([r for r in mine if r["case"] == "coulomb"])
        step = _worst([r for r in mine if r["case"] == "step"])
        rms = [r["cross_track_rms_after_convergence_m"] for r in converged]
        out[controller] = {
            "grid_runs": len(grid),
            "grid_bounded_pct": _pct(grid, "bounded"),
            "grid_converged_pct": _pct(grid, "converged"),
            "sample_runs": len(draws),
            "sample_bounded_pct": _pct(draws, "bounded"),
            "sample_converged_pct": _pct(draws, "converged"),
            "converged_at_median_s": _median(r["converged_at_s"] for r in converged),
            "cross_track_rms_after_convergence_median_m": _median(rms),
            "cross_track_rms_after_convergence_max_m": max((v for v in rms if v is not None), default=None),
            "mean_forward_speed_median_mps": _median(r["mean_forward_speed_mps"] for r in bounded),
            "energy_per_metre_median_J_per_m": _median(r["energy_per_metre_J_per_m"] for r in bounded),
            "nominal_converged_at_s": nominal["converged_at_s"] if nominal else None,
            "coulomb_outcome": coulomb["outcome"] if coulomb else None,
            "coulomb_converged_at_s": coulomb["converged_at_s"] if coulomb else None,
            "step_outcome": step["outcome"] if step else None,
            "step_recovery_time_s": step["recovery_time_s"] if step else None,
            "step_recovered": step["recovered"] if step else None,
            "failed_runs": sum(1 for r in mine if r["outcome"] == "failed"),
        }
    return out


SUMMARY_COLUMNS = (
    ("grid_bounded_pct", "grid: bounded [%]"),
    ("grid_converged_pct", "grid: converged [%]"),
    ("sample_bounded_pct", "draws: bounded [%]"),
    ("sample_converged_pct", "draws: converged [%]"),
    ("nominal_converged_at_s", "nominal: converged at [s]"),
    ("converged_at_median_s", "median converged at [s]"),
    ("cross_track_rms_after_convergence_median_m", "median e RMS after conv. [m]"),
    ("cross_track_rms_after_convergence_max_m", "max e RMS after conv. [m]"),
    ("mean_forward_speed_median_mps", "median speed [m/s]"),
    ("energy_per_metre_median_J_per_m", "median energy [J/m]"),
    ("coulomb_converged_at_s", "Coulomb: converged at [s]"),
    ("step_recovery_time_s", "step: back in band after [s]"),
)


def _cell_text(r: dict | None) -> str:
    if r is None:
        return "—"
    if r["outcome"] == "converged":
        return f"{r['converged_at_s']:.0f} s"
    if r["outcome"] == "bounded":
        e = r["cross_track_final_m"]
        return f"bounded ({e:.2f} m)" if e is not None else "bounded"
    return r["outcome"]


def outcome_grid_table(rows: list[dict], controller: str, mass_scale: float) -> str:
    """A markdown table of one controller's grid at one mass scale.

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`row`.
    controller : str
        Whose grid.
    mass_scale : float
        Which mass scale.

    Returns
    -------
    str
        c_n scale down, c_t scale across; each cell the convergence time, or the outcome
        (with the final |e| when bounded); the worst over sensor seeds.
    """
    grid = [r for r in rows if r["controller"] == controller and r["case"] == "grid"]
    grid = _per_plant([r for r in grid if r["mass_scale"] == mass_scale])
    cts = sorted({r["ct_scale"] for r in grid})
    cns = sorted({r["cn_scale"] for r in grid})
    cell = {(r["ct_scale"], r["cn_scale"]): r for r in grid}
    head = "| c_n scale \\ c_t scale | " + " | ".join(f"x{c:g}" for c in cts) + " |"
    rule = "|---|" + "---|" * len(cts)
    body = [f"| x{cn:g} | " + " | ".join(_cell_text(cell.get((ct, cn))) for ct in cts) + " |" for cn in cns]
    return "\n".join([head, rule, *body])


def report_markdown(rows: list[dict], study: dict) -> str:
    """report.md: what was run, the per-controller table and each controller's grids.

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`row`.
    study : dict
        The ``study`` object of robustness.json (scales, draws, Coulomb, step, notes).

    Returns
    -------
    str
    """
    summary = summarize_study(rows)
    lines = [
        f"# Robustness to the ground: scenario `{study['scenario']}`, {study['t_final_s']:g} s per run",
        "",
        "The controller's model is the nominal robot "
        f"(c_t = {study['model_ct']:g}, c_n = {study['model_cn']:g}, "
        f"link mass {study['model_mass_kg']:g} kg); "
        "only the plant changes. "
        f"Grid: c_t, c_n scales {', '.join(f'{s:g}' for s in study['grid_scales'])} x mass scales "
        f"{', '.join(f'{s:g}' for s in study['mass_scales'])} ({study['grid_cells']} cells); "
        f"{study['samples']} random draws (seed {study['seed']}); "
        + (
            f"Coulomb mu_t = {study['coulomb_mu'][0]:g}, mu_n = {study['coulomb_mu'][1]:g} on the nominal "
            "viscous ground; "
            if study["coulomb_mu"]
            else ""
        )
        + (
            f"friction x{study['friction_step'][1]:g} at t = {study['friction_step'][0]:g} s."
            if study["friction_step"]
            else "no friction step."
        )
        + (
            f" Every plant with sensor-noise seeds {', '.join(map(str, study['sensor_seeds']))} "
            "(the grids show each plant's worst run)."
            if study.get("sensor_seeds")
            else ""
        ),
        "",
        f"Bounded: |q_i| < {BOUND_RAD:g} rad at every sample. Converged: inside the "
        f"{100 * CONVERGENCE_BAND_M:g} cm band from then to the end. Medians of time and RMS over the "
        "converged runs, of speed and energy over the bounded runs (grid and draws).",
        "",
    ]
    if study.get("notes"):
        lines += [f"Note: {note}" for note in study["notes"]] + [""]
    head = "| controller | " + " | ".join(title for _, title in SUMMARY_COLUMNS) + " |"
    lines += [head, "|---|" + "---|" * len(SUMMARY_COLUMNS)]
    for controller, s in summary.items():
        lines.append(f"| {controller} | " + " | ".join(format_cell(s[k]) for k, _ in SUMMARY_COLUMNS) + " |")
    for controller in summary:
        lines += ["", f"## {controller}", ""]
        for m in study["mass_scales"]:
            lines += [f"Mass x{m:g}:", "", outcome_grid_table(rows, controller, m), ""]
        special = _per_plant(
            [r for r in rows if r["controller"] == controller and r["case"] in ("coulomb", "step")]
        )
        for r in special:
            what = "Coulomb plant" if r["case"] == "coulomb" else "friction step"
            extra = ""
            if r["case"] == "step" and r["recovery_time_s"] is not None:
                extra = f"; back in the band {r['recovery_time_s']:.1f} s after the step"
            lines.append(f"- {what}: {_cell_text(r)}{extra}")
        if special:
            lines.append("")
    errors = [r for r in rows if r["error"] and r["outcome"] == "failed"]
    if errors:
        lines += ["## Failed runs", ""]
        lines += [f"- `{r['controller']}` {r['case']} ct x{r['ct_scale']:.3g} cn x{r['cn_scale']:.3g} "
                  f"mass x{r['mass_scale']:.3g}: {r['error']}" for r in errors]  # fmt: skip
        lines.append("")
    return "\n".join(lines)


# -- the heatmap ------------------------------------------------------------------------------

_COLOURS = {"bounded": "#f4a259", "diverged": "#c0392b", "failed": "#4d4d4d"}


def _edges(values: list[float]) -> np.ndarray:
    """Cell edges on a log axis: geometric midpoints, the outer cells as wide as their neighbour."""
    v = np.log(np.asarray(sorted(values), dtype=float))
    if len(v) == 1:
        return np.exp([v[0] - 0.3, v[0] + 0.3])
    mid = (v[1:] + v[:-1]) / 2
    return np.exp(np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]]))


def heatmap(rows: list[dict], controller: str, t_final: float, title: str = ""):
    """One controller's robustness map.

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`row` (other controllers' rows are ignored).
    controller : str
        Whose map.
    t_final : float
        End of the runs, s: the top of the colour scale of convergence times.
    title : str
        Title (default: the controller's name).

    Returns
    -------
    matplotlib.figure.Figure
        A panel per mass scale (c_t scale across, c_n scale up, both logarithmic), a cell per
        grid plant coloured by its outcome (converged: by the time), a panel of the random
        draws; the Coulomb and friction-step outcomes in the title. With several sensor
        seeds, each plant shows its worst run.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize
    from matplotlib.patches import Patch, Rectangle

    mine = _per_plant([r for r in rows if r["controller"] == controller])
    grid = [r for r in mine if r["case"] == "grid"]
    draws = [r for r in mine if r["case"] == "sample"]
    masses = sorted({r["mass_scale"] for r in grid})
    panels = max(len(masses) + (1 if draws else 0), 1)
    n_scales = max(len({r["ct_scale"] for r in grid}), len({r["cn_scale"] for r in grid}), 1)
    side = 3.4 if n_scales <= 6 else 0.45 * n_scales  # a cell wide enough for its label
    width = max(side * panels + 1.2, 7.5)
    height = max(4.0, side + 1.6)
    fig, axes = plt.subplots(1, panels, figsize=(width, height), squeeze=False)
    cell_font = 7 if n_scales <= 6 else 5.5
    axes = axes[0]
    cmap = plt.get_cmap("viridis")
    norm = Normalize(0.0, t_final)

    def colour(r):
        if r["outcome"] == "converged":
            return cmap(norm(r["converged_at_s"]))
        return _COLOURS[r["outcome"]]

    all_scales = sorted({r["ct_scale"] for r in grid} | {r["cn_scale"] for r in grid}) or [0.3, 3.0]
    for ax, m in zip(axes, masses, strict=False):
        cells = [r for r in grid if r["mass_scale"] == m]
        ct_edges = _edges(sorted({r["ct_scale"] for r in cells}))
        cn_edges = _edges(sorted({r["cn_scale"] for r in cells}))
        cts, cns = sorted({r["ct_scale"] for r in cells}), sorted({r["cn_scale"] for r in cells})
        for r in cells:
            i, j = cts.index(r["ct_scale"]), cns.index(r["cn_scale"])
            x0, x1, y0, y1 = ct_edges[i], ct_edges[i + 1], cn_edges[j], cn_edges[j + 1]
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=colour(r), edgecolor="white", lw=1))
            text = {"bounded": "B", "diverged": "×", "failed": "!"}.get(r["outcome"])
            if text is None:
                text = f"{r['converged_at_s']:.0f}"
            ax.text(
                r["ct_scale"], r["cn_scale"], text, ha="center", va="center", fontsize=cell_font,
                color="white" if r["outcome"] != "bounded" else "black",
            )  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(ct_edges[0], ct_edges[-1])
        ax.set_ylim(cn_edges[0], cn_edges[-1])
        ax.set_xticks(cts, [f"{c:g}" for c in cts], fontsize=8, rotation=90 if len(cts) > 6 else 0)
        ax.set_yticks(cns, [f"{c:g}" for c in cns], fontsize=8)
        ax.minorticks_off()
        ax.set_xlabel("plant c_t / model c_t")
        ax.set_title(f"mass x{m:g}", fontsize=10)
    if draws:
        ax = axes[len(masses)]
        ax.scatter(
            [r["ct_scale"] for r in draws], [r["cn_scale"] for r in draws], c=[colour(r) for r in draws],
            s=40, edgecolors="black", linewidths=0.4,
        )  # fmt: skip
        lo = min([*all_scales, *(r["ct_scale"] for r in draws), *(r["cn_scale"] for r in draws)]) / 1.2
        hi = max([*all_scales, *(r["ct_scale"] for r in draws), *(r["cn_scale"] for r in draws)]) * 1.2
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ticks = [s for s in all_scales if lo <= s <= hi]
        ax.set_xticks(ticks, [f"{c:g}" for c in ticks])
        ax.set_yticks(ticks, [f"{c:g}" for c in ticks])
        ax.minorticks_off()
        ax.set_xlabel("plant c_t / model c_t")
        plural = "s" if len(draws) > 1 else ""
        masses_text = f"mass x{SAMPLE_MASS_RANGE[0]:g}–{SAMPLE_MASS_RANGE[1]:g}"
        ax.set_title(f"{len(draws)} random draw{plural} ({masses_text})", fontsize=10)
    axes[0].set_ylabel("plant c_n / model c_n")
    left, right = 0.9 / width, 1 - 1.3 / width  # inches: room for the labels and the colour bar
    bottom, top = 1.0 / height, 1 - 0.65 / height
    fig.subplots_adjust(bottom=bottom, top=top, left=left, right=right, wspace=0.35)
    bar_axes = fig.add_axes((right + 0.25 / width, bottom, 0.12 / width, top - bottom))
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), cax=bar_axes, label="converged at [s]")
    handles = [Patch(color=_COLOURS[o], label=OUTCOME_LABELS[o]) for o in ("bounded", "diverged", "failed")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False)
    caption = []
    for r in mine:
        if r["case"] == "coulomb":
            caption.append(f"Coulomb plant: {_cell_text(r)}")
        if r["case"] == "step":
            rec = r["recovery_time_s"]
            caption.append(
                f"friction x{r['step_factor']:g} at {r['step_time_s']:g} s: "
                + (f"back in band after {rec:.0f} s" if rec is not None else _cell_text(r))
            )
    fig.suptitle(f"{title or controller}" + (f"  —  {'; '.join(caption)}" if caption else ""), fontsize=10)
    return fig
