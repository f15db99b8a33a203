"""The controllers a comparison runs, importable without the simulation or Matplotlib (the
``snakepath compare`` parser offers them as choices)."""

#: ``controller`` column name -> ``controller.type`` of the scenario
CONTROLLERS = ("vhc", "vhc-headswing", "vhc-robust", "classic-los", "open-loop")

__all__ = ["CONTROLLERS"]
