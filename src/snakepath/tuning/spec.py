"""What a tuning study is: :class:`TuneSpec` (the base scenario, the controller, objectives,
space and constraints) and the runs of a trial (its scenario, plus one per friction scale for
``worst_case_friction``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..scenario import Scenario
from .defaults import DEFAULT_FRICTION_SCALES, SAMPLERS
from .objectives import METRICS, Constraint, TrialOutcome, evaluate
from .space import SearchSpace

__all__ = ["CONFIG_ATTR", "DEFAULT_FRICTION_SCALES", "SAMPLERS", "TuneError", "TuneSpec", "study_name_for"]

#: the study's configuration, stored with it; a resume must match it
CONFIG_ATTR = "snakepath_tune"


class TuneError(ValueError):
    """A study that cannot start or resume as asked; one line naming the option to change."""


def study_name_for(controller: str, prefix: str = "tune") -> str:
    """The storage name of a controller's study, ``tune-<controller>``.

    Parameters
    ----------
    controller : str
    prefix : str

    Returns
    -------
    str
    """
    return f"{prefix}-{controller}"


@dataclass(frozen=True)
class TuneSpec:
    """What one study searches and measures.

    Parameters
    ----------
    base : Scenario
        The scenario every trial starts from.
    controller : str
        ``controller.type`` of every trial.
    objectives : tuple of str
        Names of :data:`~snakepath.tuning.objectives.METRICS`.
    space : SearchSpace
    constraints : tuple of Constraint
    friction_scales : tuple of float
        For the ``worst_case_friction`` objective.
    sampler : str
        ``"nsga2"`` (default) or ``"tpe"``.
    population : int
        NSGA-II population size.
    seed : int
    """

    base: Scenario
    controller: str
    objectives: tuple[str, ...]
    space: SearchSpace
    constraints: tuple[Constraint, ...] = ()
    friction_scales: tuple[float, ...] = DEFAULT_FRICTION_SCALES
    sampler: str = "nsga2"
    population: int = 50
    seed: int = 0

    def __post_init__(self):
        if not self.objectives:
            raise TuneError("--objectives: name at least one objective")
        unknown = [o for o in self.objectives if o not in METRICS]
        if unknown:
            raise TuneError(f"--objectives: unknown {', '.join(unknown)} (choose from {', '.join(METRICS)})")
        if len(set(self.objectives)) != len(self.objectives):
            raise TuneError(f"--objectives: each objective once (got {', '.join(self.objectives)})")
        if self.sampler not in SAMPLERS:
            raise TuneError(f"--sampler must be one of {', '.join(SAMPLERS)} (got {self.sampler!r})")
        if self.population < 2:
            raise TuneError(f"--population must be >= 2 (got {self.population})")
        if self.uses_friction:
            if not self.friction_scales or any(
                not (s > 0 and math.isfinite(s)) for s in self.friction_scales
            ):
                raise TuneError(f"--friction-scales must be positive numbers (got {self.friction_scales})")
            fr = self.base.robot.friction
            if fr.viscous is None and fr.coulomb is None:
                raise TuneError("worst_case_friction: the robot has no friction to scale (robot.friction)")

    @property
    def uses_friction(self) -> bool:
        """Whether trials make one run per friction scale."""
        return "worst_case_friction" in self.objectives or any(
            c.metric == "worst_case_friction" for c in self.constraints
        )

    @property
    def directions(self) -> list[str]:
        """Optuna directions of the objectives."""
        return [METRICS[o].direction for o in self.objectives]

    def config(self) -> dict:
        """The settings a resumed study must share with the one in the storage.

        Returns
        -------
        dict
            JSON-ready.
        """
        base = {k: v for k, v in self.base.to_dict().items() if k not in ("name", "description")}
        return {
            "controller": self.controller,
            "objectives": list(self.objectives),
            "constraints": [c.text for c in self.constraints],
            "space": self.space.to_dict()["params"],
            "scenario": base,
            "friction_scales": list(self.friction_scales) if self.uses_friction else None,
            "sampler": self.sampler,
            "population": self.population if self.sampler == "nsga2" else None,
            "seed": self.seed,
        }

    def trial_scenario(self, params: dict, number: int | None = None) -> Scenario:
        """The scenario of a trial: the base with ``controller.type`` and the parameters set.

        Parameters
        ----------
        params : dict
            ``{dotted field: value}``.
        number : int, optional
            The trial number, for the scenario's name.

        Returns
        -------
        Scenario

        Raises
        ------
        ScenarioError
            The parameters do not make a valid scenario.
        """
        label = "" if number is None else f" trial {number}"
        values = {"controller.type": self.controller, **params}
        return self.space.apply(self.base, values, name=f"{self.base.name} {self.controller}{label}")

    def run_scenarios(self, scenario: Scenario) -> list[Scenario]:
        """The runs of a trial: the scenario itself, then (``worst_case_friction``) one per
        friction scale other than 1, with the plant's friction coefficients scaled and the
        controller's model keeping the nominal friction.

        Parameters
        ----------
        scenario : Scenario

        Returns
        -------
        list of Scenario
        """
        runs = [scenario]
        if not self.uses_friction:
            return runs
        nominal = scenario.to_dict()["robot"]["friction"]
        for scale in self.friction_scales:
            if scale == 1:
                continue
            d = scenario.to_dict()
            d["robot"]["friction"] = scenario.robot.friction.scaled(scale).model_dump(mode="json")
            model = dict(d["controller"].get("model") or {})
            if model.get("friction") is None:
                model["friction"] = nominal
            d["controller"]["model"] = model
            d["name"] = f"{scenario.name} friction x{scale:g}"
            runs.append(Scenario.from_dict(d, source=f"friction scale {scale:g}"))
        return runs

    def outcome(self, summaries: list[dict]) -> TrialOutcome:
        """:func:`~snakepath.tuning.objectives.evaluate` with this study's settings.

        Parameters
        ----------
        summaries : list of dict

        Returns
        -------
        TrialOutcome
        """
        scales = self.friction_scales if self.uses_friction else ()
        return evaluate(self.objectives, self.constraints, summaries, scales)
