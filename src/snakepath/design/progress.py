"""No silent no-progress: a run whose robot does not advance along the path is ``stalled``."""

from __future__ import annotations

import math

import numpy as np

from . import rules

__all__ = ["STALL_FRACTION", "stall_reason", "startup_time"]

#: a run slower than this fraction of the gait's design speed after the start-up is stalled
STALL_FRACTION = 0.05


def startup_time(t_final: float, omega: float) -> float:
    """The start-up left out of the progress test: the larger of 2 gait periods and 20 % of
    the run, at most half of it.

    Parameters
    ----------
    t_final : float
        s.
    omega : float
        Gait frequency, rad/s.

    Returns
    -------
    float
        s.
    """
    periods = 4 * math.pi / abs(omega) if omega else math.inf
    return min(max(periods, 0.2 * t_final), 0.5 * t_final)


def stall_reason(result, scenario) -> str | None:
    """Why ``result`` counts as stalled, or None: after :func:`startup_time` both its progress
    along the path and the net displacement of its centre of mass, per second, are below 5 % of
    the design speed
    (``speed.v_ref`` when given, else 0.2 robot lengths per gait period,
    :func:`~snakepath.design.rules.design_speed`). Runs shorter than four gait periods are not
    judged.

    Parameters
    ----------
    result : Result
        A finished run (``t``, ``path_s``).
    scenario : Scenario
        What it ran.

    Returns
    -------
    str or None
        One line with the speeds and how far the robot got.
    """
    t, s = np.asarray(result.t), np.asarray(result.path_s)
    if len(t) < 3 or not np.all(np.isfinite(s)):
        return None
    r, g = scenario.robot, scenario.gait
    if scenario.speed is not None:
        v_design = (
            scenario.speed.v_ref
            if scenario.speed.v_ref is not None
            else min(v for _, v in scenario.speed.steps)
        )
    else:
        v_design = rules.design_speed(r.n_links, r.half_length, g.frequency)
    duration = float(t[-1] - t[0])
    if not g.frequency or duration < 4 * (2 * math.pi / abs(g.frequency)):
        return None  # shorter than four gait periods: too short to judge
    t0 = startup_time(duration, g.frequency) + t[0]
    k = int(np.searchsorted(t, t0))
    if k >= len(t) - 1 or not v_design > 0:
        return None
    # moving means progress along the path OR net displacement of the CM: a robot turning round
    # toward the path moves backwards along it, and one lapping a closed path ends near its
    # start, and neither is stuck
    span = t[-1] - t[k]
    along = abs(float(s[-1] - s[k])) / span
    v = along
    x = getattr(result, "x", None)
    if x is not None:
        n = scenario.robot.n_links
        x = np.asarray(x)
        moved = float(np.hypot(x[-1, n] - x[k, n], x[-1, n + 1] - x[k, n + 1]))
        if np.isfinite(moved):
            v = max(along, moved / span)
    if v >= STALL_FRACTION * v_design:
        return None
    return (
        f"stalled: mean speed {v:.3g} m/s (along the path or of the CM) after the first "
        f"{t[k] - t[0]:.3g} s is below 5 % of the "
        f"gait's design speed {v_design:.3g} m/s; the robot advanced {s[-1] - s[0]:.3g} m along the path "
        f"in {t[-1] - t[0]:.3g} s (try `snakepath design`, docs/design.md)"
    )
