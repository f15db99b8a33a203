"""What every drawing of a run needs besides the arrays of a :class:`~snakepath.sim.Result`:
the path, the link half-length and the LOS look-ahead distance, read back from the scenario
stored in the result, and the body, LOS target and path points computed from them.

Nothing here draws; :mod:`snakepath.viz.animation` and :mod:`snakepath.viz.viewer` share it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..model import kinematics
from ..paths import Path
from ..scenario import Scenario


@dataclass(frozen=True)
class Scene:
    """The geometry a run is drawn in.

    Parameters
    ----------
    path : Path
        The desired path.
    half_length : float
        Half the link length ``l``, m.
    look_ahead : float
        LOS look-ahead distance ``Delta`` of eq. (44), m.
    """

    path: Path
    half_length: float
    look_ahead: float

    @classmethod
    def of(cls, result, scenario: Scenario | None = None) -> Scene:
        """The scene of ``result``: from ``scenario`` if given, else from the scenario stored in
        the result's metadata (the paper's when there is none).

        Parameters
        ----------
        result : Result
            A run.
        scenario : Scenario, optional
            Overrides the stored scenario.

        Returns
        -------
        Scene
        """
        if scenario is None:
            stored = result.metadata.get("scenario")
            scenario = Scenario.from_dict(stored) if stored else Scenario.paper()
        return cls(scenario.path.build(), scenario.robot.half_length, scenario.controller.look_ahead)


def runs_and_labels(results, labels, what: str) -> tuple[list, list[str]]:
    """One result or several as a list, with one label each (the controller's name by default).

    Parameters
    ----------
    results : Result or sequence of Result
        The runs to draw.
    labels : sequence of str, optional
        One per run.
    what : str
        The verb of the error for no runs (``"nothing to animate: no results"``).

    Returns
    -------
    results, labels : list
    """
    results = [results] if not isinstance(results, Sequence) else list(results)
    if not results:
        raise ValueError(f"nothing to {what}: no results")
    if labels is None:
        labels = [r.controller or f"run {i + 1}" for i, r in enumerate(results)]
    if len(labels) != len(results):
        raise ValueError(f"labels: need one per result ({len(results)}), got {len(labels)}")
    return results, list(labels)


def body_points(result, half_length: float) -> np.ndarray:
    """The N+1 joint and end points of the body at every sample, tail first, head last.

    Parameters
    ----------
    result : Result
        A run.
    half_length : float
        Link half-length ``l``, m.

    Returns
    -------
    ndarray, shape (T, N+1, 2)
        Positions, m (eq. 2-3 with 7-8).
    """
    return kinematics.joint_positions(result.x, half_length)


def target_points(result, path: Path, look_ahead: float) -> np.ndarray:
    """The LOS target at every sample: ``Delta`` ahead of the CM's projection along the path's
    tangent, the point the LOS angle of eq. (44) aims the head at.

    Parameters
    ----------
    result : Result
        A run.
    path : Path
        The desired path.
    look_ahead : float
        ``Delta``, m.

    Returns
    -------
    ndarray, shape (T, 2)
        Positions, m; NaN where the projection is undefined.
    """
    out = np.full((len(result.t), 2), np.nan)
    for k, s in enumerate(result.path_s):
        if math.isfinite(s):
            g = path.tangent_angle(s)
            out[k] = path.point(s) + look_ahead * np.array([math.cos(g), math.sin(g)])
    return out


def path_points(results, path: Path, n: int = 600, margin: float = 1.0) -> np.ndarray:
    """Points along the part of ``path`` the runs cover (the whole path when it is finite).

    Parameters
    ----------
    results : sequence of Result
        The runs drawn on the path.
    path : Path
        The desired path.
    n : int
        Number of points.
    margin : float
        Drawn past either end of the covered part, beyond 5 % of its length, m.

    Returns
    -------
    ndarray, shape (n, 2)
        Positions, m.
    """
    s = np.concatenate([r.path_s[np.isfinite(r.path_s)] for r in results])
    lo, hi = (float(s.min()), float(s.max())) if len(s) else (0.0, 1.0)
    length = getattr(path, "length", math.inf)
    if math.isfinite(length) and getattr(path, "closed", False):  # once around, not overdrawn
        return np.array([path.point(v) for v in np.linspace(0.0, length, n)])
    if math.isfinite(length):
        lo, hi = min(lo, 0.0), max(hi, length)
    pad = 0.05 * max(hi - lo, 1.0) + margin
    return np.array([path.point(v) for v in np.linspace(lo - pad, hi + pad, n)])
