"""The study settings the ``snakepath tune`` parser offers, importable without the scenario
schema, the runner or Optuna."""

#: plant friction scales of ``worst_case_friction`` (the controller keeps the nominal model)
DEFAULT_FRICTION_SCALES = (0.7, 1.0, 1.4)
#: Optuna samplers a study may use
SAMPLERS = ("nsga2", "tpe")

__all__ = ["DEFAULT_FRICTION_SCALES", "SAMPLERS"]
