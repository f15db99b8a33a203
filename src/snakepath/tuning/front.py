"""Fronts of a finished study: rows, Pareto sets, hypervolume and the figure.

The **front** of a study is the set of its feasible trials (complete, every constraint value
<= 0) that no other feasible trial dominates over all of the study's objectives. For a pair of
objectives (a panel of the figure, a row of the hypervolume table) the 2-D front of the same
feasible trials is used.

**Hypervolume** (2-D, exact): the area dominated by a front and bounded by a reference point,
both objectives turned into minimisation (``speed`` negated). The default reference point of a
pair, the same for every controller compared:

* ``converge_time``, ``worst_case_friction``: ``t_final`` (a converged run converges before);
* ``speed``: 0 m/s;
* any other objective: the worst value on the union of the compared controllers' 2-D fronts
  plus 10 % of that union's range, so that every front point adds area.

``reference=`` (``--reference energy_per_m=4`` on the command line) fixes a value instead.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from .objectives import METRICS

__all__ = [
    "front_figure",
    "hypervolume_2d",
    "hypervolume_table",
    "nondominated",
    "pareto_rows",
    "reference_point",
    "trial_rows",
]


def trial_rows(spec, study) -> list[dict]:
    """One row per finished trial of ``study`` (a :class:`~snakepath.tuning.TuneSpec`'s).

    Columns: ``controller``, ``trial``, ``state``, ``feasible``, ``origin`` (``scenario`` for
    the base scenario's own settings, else ``sampler``), the parameters by dotted field, the
    objectives by name, ``violation_<constraint>`` (relative, <= 0 satisfied), the nominal
    run's metrics (``converged_at_s``, ...), ``wall_time_s`` and ``error``.

    Parameters
    ----------
    spec : TuneSpec
    study : optuna.Study

    Returns
    -------
    list of dict
    """
    from optuna.trial import TrialState

    rows = []
    for t in study.get_trials(deepcopy=False):
        if not t.state.is_finished():
            continue
        result = t.user_attrs.get("result") or {}
        constraints = t.constraints
        feasible = t.state == TrialState.COMPLETE and all(v <= 0 for v in constraints.values())
        row = {
            "controller": spec.controller,
            "trial": t.number,
            "state": t.state.name.lower(),
            "feasible": feasible,
            "origin": t.user_attrs.get("origin", "sampler"),
        }
        row.update({f: t.params.get(f) for f in spec.space.fields})
        values = t.values if t.state == TrialState.COMPLETE else None
        for k, name in enumerate(spec.objectives):
            row[name] = values[k] if values is not None else None
        for name, value in constraints.items():
            row[f"violation_{name}"] = value
        row.update(result.get("metrics") or {})
        row["wall_time_s"] = result.get("wall_time_s")
        row["error"] = result.get("error")
        rows.append(row)
    return rows


def _minimized(rows: list[dict], names) -> np.ndarray:
    signs = np.array([-1.0 if METRICS[n].direction == "maximize" else 1.0 for n in names])
    if not rows:
        return np.zeros((0, len(names)))
    return np.array([[float(r[n]) for n in names] for r in rows]) * signs


def nondominated(points: np.ndarray) -> list[int]:
    """Indices of the points no other point dominates (all coordinates minimised; of equal
    points the first is kept).

    Parameters
    ----------
    points : (n, m) array

    Returns
    -------
    list of int
        In input order.
    """
    points = np.asarray(points, dtype=float)
    keep = []
    for i, p in enumerate(points):
        others = np.delete(points, i, axis=0)
        dominated = np.any(np.all(others <= p, axis=1) & np.any(others < p, axis=1))
        duplicate = any(np.array_equal(points[j], p) for j in keep)
        if not dominated and not duplicate:
            keep.append(i)
    return keep


def pareto_rows(rows: list[dict], objectives) -> list[dict]:
    """The feasible rows no other feasible row dominates over ``objectives``.

    Parameters
    ----------
    rows : list of dict
        :func:`trial_rows`.
    objectives : sequence of str

    Returns
    -------
    list of dict
        Sorted by the first objective (best first).
    """
    feasible = [r for r in rows if r["feasible"]]
    front = [feasible[i] for i in nondominated(_minimized(feasible, objectives))]
    first = objectives[0]
    sign = -1.0 if METRICS[first].direction == "maximize" else 1.0
    return sorted(front, key=lambda r: (sign * r[first], r["trial"]))


def hypervolume_2d(points: np.ndarray, reference) -> float:
    """Exact area dominated by ``points`` (both coordinates minimised) inside the box below
    ``reference``.

    Parameters
    ----------
    points : (n, 2) array
    reference : (2,) sequence

    Returns
    -------
    float
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    rx, ry = (float(v) for v in reference)
    inside = points[(points[:, 0] < rx) & (points[:, 1] < ry)]
    if len(inside) == 0:
        return 0.0
    front = inside[nondominated(inside)]
    front = front[np.argsort(front[:, 0], kind="stable")]
    area, previous_y = 0.0, ry
    for x, y in front:
        if y < previous_y:
            area += (rx - x) * (previous_y - y)
            previous_y = y
    return area


def reference_point(pair, fronts: list[np.ndarray], t_final: float, fixed: dict | None = None) -> tuple:
    """The reference point of an objective pair (module docstring), in minimised coordinates.

    Parameters
    ----------
    pair : (str, str)
    fronts : list of (n, 2) arrays
        Each controller's 2-D front, minimised coordinates.
    t_final : float
        Simulated time, s.
    fixed : dict, optional
        ``{objective: value}`` in the objective's own sign (``speed`` as a speed).

    Returns
    -------
    tuple of float
    """
    fixed = fixed or {}
    union = np.concatenate([f for f in fronts if len(f)]) if any(len(f) for f in fronts) else np.zeros((0, 2))
    out = []
    for k, name in enumerate(pair):
        sign = -1.0 if METRICS[name].direction == "maximize" else 1.0
        if name in fixed:
            out.append(sign * float(fixed[name]))
        elif name in ("converge_time", "worst_case_friction"):
            out.append(float(t_final))
        elif name == "speed":
            out.append(0.0)
        elif len(union):
            worst, best = float(union[:, k].max()), float(union[:, k].min())
            spread = worst - best if worst > best else abs(worst) or 1.0
            out.append(worst + 0.1 * spread)
        else:
            out.append(math.nan)
    return tuple(out)


def hypervolume_table(rows_by_controller: dict, objectives, t_final: float, fixed=None) -> list[dict]:
    """Hypervolume of each controller's front for each pair of objectives.

    Parameters
    ----------
    rows_by_controller : dict
        ``{controller: trial rows}``.
    objectives : sequence of str
    t_final : float
    fixed : dict, optional
        Reference values (:func:`reference_point`).

    Returns
    -------
    list of dict
        Keys ``objective_x``, ``objective_y``, ``reference_x``, ``reference_y`` (in each
        objective's own sign), ``controller``, ``front_points``, ``feasible_trials``,
        ``hypervolume``, then ``ratio_vs_<controller>`` for every controller compared.
    """
    table = []
    pairs = list(itertools.combinations(objectives, 2))
    for pair in pairs:
        fronts = {}
        counts = {}
        for controller, rows in rows_by_controller.items():
            feasible = [r for r in rows if r["feasible"]]
            pts = _minimized(feasible, pair)
            fronts[controller] = pts[nondominated(pts)] if len(pts) else pts
            counts[controller] = len(feasible)
        ref = reference_point(pair, list(fronts.values()), t_final, fixed)
        volumes = {
            c: hypervolume_2d(f, ref) if all(map(math.isfinite, ref)) else 0.0 for c, f in fronts.items()
        }
        signs = [-1.0 if METRICS[n].direction == "maximize" else 1.0 for n in pair]
        for controller in rows_by_controller:
            row = {
                "objective_x": pair[0],
                "objective_y": pair[1],
                "reference_x": signs[0] * ref[0],
                "reference_y": signs[1] * ref[1],
                "controller": controller,
                "front_points": len(fronts[controller]),
                "feasible_trials": counts[controller],
                "hypervolume": volumes[controller],
            }
            for other in rows_by_controller:
                v = volumes[other]
                row[f"ratio_vs_{other}"] = volumes[controller] / v if v > 0 else None
            table.append(row)
    return table


def front_figure(rows_by_controller: dict, objectives):
    """Every pair of objectives in one panel: each controller's feasible trials (dots), its
    2-D front (line and circles) and the base scenario's own settings (star).

    Parameters
    ----------
    rows_by_controller : dict
        ``{controller: trial rows}``.
    objectives : sequence of str

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    pairs = list(itertools.combinations(objectives, 2)) or [(objectives[0], None)]
    fig = Figure(figsize=(5.2 * len(pairs), 4.4), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(pairs), squeeze=False)[0]
    for ax, (x_name, y_name) in zip(axes, pairs, strict=True):
        for k, (controller, rows) in enumerate(rows_by_controller.items()):
            colour = f"C{k}"
            feasible = [r for r in rows if r["feasible"]]
            if y_name is None:  # one objective: its value per trial
                xs = [r["trial"] for r in feasible]
                ax.plot(xs, [r[x_name] for r in feasible], ".", color=colour, alpha=0.4, label=controller)
                continue
            if feasible:
                ax.plot([r[x_name] for r in feasible], [r[y_name] for r in feasible], ".", color=colour,
                        alpha=0.25, ms=4)  # fmt: skip
                pts = _minimized(feasible, (x_name, y_name))
                front = sorted((feasible[i] for i in nondominated(pts)), key=lambda r: r[x_name])
                ax.plot([r[x_name] for r in front], [r[y_name] for r in front], "o-", color=colour, ms=5,
                        drawstyle="steps-post", label=f"{controller} ({len(front)} on front)")  # fmt: skip
            for r in rows:
                if r.get("origin") == "scenario" and r[x_name] is not None and r[y_name] is not None:
                    face = colour if r["feasible"] else "none"
                    ax.plot(r[x_name], r[y_name], "*", ms=13, mfc=face, mec=colour,
                            label=f"{controller}, scenario's own settings"
                            + ("" if r["feasible"] else " (infeasible)"))  # fmt: skip
        ax.set_xlabel(_label(x_name) if y_name is not None else "trial")
        ax.set_ylabel(_label(y_name if y_name is not None else x_name))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("tuned fronts (feasible trials; circles: non-dominated)", fontsize=10)
    from ..viz.declutter import declutter

    return declutter(fig)  # the legends where no trial is


def _label(name: str) -> str:
    """``converge time [s], lower is better``: the direction in words (a bare "(min)" after
    a unit in seconds reads like minutes)."""
    m = METRICS[name]
    return f"{m.label} [{m.unit}], {'higher' if m.direction == 'maximize' else 'lower'} is better"
