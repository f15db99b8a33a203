"""snakepath: planar snake robots, exact dynamics, and VHC path following.

The layers, each importing only those below it, and each folder's job: docs/architecture.md.

Lazy imports: every package ``__init__`` of snakepath names its public attributes with
``lazy_loader.attach`` (scientific-python's SPEC 1) instead of importing them, so
``import snakepath`` costs a few milliseconds and an attribute (``snakepath.Scenario``) loads
its module, and only what that module needs, on first access. Numba, SciPy, Matplotlib and
the optional extras load when a run or a figure needs them. ``EAGER_IMPORT=1`` in the
environment imports everything at once (to find an import error early).
"""

import lazy_loader as _lazy

from ._version import __version__

_SUBPACKAGES = [
    "cli",
    "comparison",
    "control",
    "fast",
    "metrics",
    "model",
    "mujoco",
    "ode",
    "paths",
    "robustness",
    "runner",
    "scenario",
    "scenarios",
    "sim",
    "store",
    "sweep",
    "tuning",
    "viz",
]

__getattr__, _lazy_dir, _ = _lazy.attach(
    __name__,
    submodules=_SUBPACKAGES,
    submod_attrs={
        "control": ["Controller", "LOSGuidance", "ReferenceFilter", "Serpenoid", "VHCController", "VHCGains"],
        "model": [
            "CoulombFriction",
            "FrictionModel",
            "FrictionSum",
            "NoFriction",
            "PartialLinearization",
            "SnakeRobot",
            "ViscousFriction",
        ],
        "paths": ["Path", "StraightLine"],
        "runner": ["simulate"],
        "scenario": ["Scenario", "ScenarioError"],
        "sim": ["Result", "SolverOptions", "simulate_system"],
        "mujoco.export": ["export_mjcf"],  # numpy only; `import mujoco` waits for a MuJoCo run
    },
)

__all__ = [
    "Controller",
    "CoulombFriction",
    "FrictionModel",
    "FrictionSum",
    "LOSGuidance",
    "NoFriction",
    "PartialLinearization",
    "Path",
    "ReferenceFilter",
    "Result",
    "Scenario",
    "ScenarioError",
    "Serpenoid",
    "SnakeRobot",
    "SolverOptions",
    "StraightLine",
    "VHCController",
    "VHCGains",
    "ViscousFriction",
    "__version__",
    "export_mjcf",
    "simulate",
    "simulate_system",
]


def __dir__():
    return sorted({*globals(), *_lazy_dir()})
