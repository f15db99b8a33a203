"""How many samples and how much memory a run will need, checked before it starts.

A run keeps every sample of its uniform grid: the integrator's states ``[x, xdot, z]``, the
outputs computed per sample (``tau``, ``y``, ``ydot``, cross-track error, LOS angle, arc
length, commanded speed, time) — ``8 (9 N + 2 n_z + 15)`` bytes — and ``snakepath run`` then
holds more per sample while it writes: the metrics' temporaries, the text of
``trajectory.csv`` and the figures' copies of every curve. The estimate is the measured peak
of ``snakepath run`` per sample,

    8 * (PER_LINK N + 2 n_z + PER_SAMPLE) bytes a sample,  PER_LINK = 32, PER_SAMPLE = 190,

for ``N`` links and ``n_z`` controller states (about 2.5 kB for the paper's robot). Measured
(peak resident memory over the same command's on a 3-sample run, Linux, NumPy 2): N = 4,
``sample_dt = 1e-4`` over 20 s, 2.41 kB a sample (estimate 2.55 kB); N = 200, 71.7 kB
(estimate 51.4 kB); N = 1000, 199 kB (estimate 257 kB): within 1.5x either way.
:func:`check_budget` refuses a run whose total passes ``max_memory_gb`` GiB (default 2) in one
line, before any memory is taken: ``sample_dt = 1e-9`` over 300 s (3e11 samples) or
``t_final = 1e6 s`` at ``sample_dt = 0.05 s`` (2e7 samples, 50 GiB).
"""

from __future__ import annotations

import math
from typing import NamedTuple

#: default of ``[simulation] max_memory_gb``, GiB
DEFAULT_MAX_MEMORY_GB = 2.0
#: controller states assumed when the controller is not built yet (the most any built-in
#: controller carries: VHC 5 + integral LOS 1 + speed loop 4)
MAX_CONTROLLER_STATES = 10
GIB = 2**30
#: 8-byte values a sample holds per link and per sample beyond the controller states (module docstring)
PER_LINK = 32
PER_SAMPLE = 190


class BudgetError(ValueError):
    """A run that would need more samples or memory than allowed; the message is one line."""


class RunBudget(NamedTuple):
    """Samples and bytes a run will hold.

    Parameters
    ----------
    n_samples : int
        Samples of the uniform grid.
    bytes : int
        Memory of the samples (module docstring).

    Attributes
    ----------
    gib : float
        ``bytes`` in GiB.
    """

    n_samples: int
    bytes: int

    @property
    def gib(self) -> float:
        return self.bytes / GIB


def sample_count(t_final: float, sample_dt: float) -> int:
    """Samples on the grid ``0, sample_dt, 2 sample_dt, ...`` up to and including ``t_final``
    (``t_final`` is added when it is not on the grid), as :func:`snakepath.sim.integrate`.

    Parameters
    ----------
    t_final : float
        End time, s.
    sample_dt : float
        Sample spacing, s.

    Returns
    -------
    int
    """
    k = math.floor(t_final / sample_dt + 1e-9)
    on_grid = k * sample_dt >= t_final - 1e-12
    return int(k) + 1 + (0 if on_grid else 1)


def run_budget(t_final: float, sample_dt: float, n_links: int, n_controller_states: int) -> RunBudget:
    """Samples and bytes of a run (module docstring for what is counted).

    Parameters
    ----------
    t_final : float
        End time, s.
    sample_dt : float
        Sample spacing, s.
    n_links : int
        Number of links N.
    n_controller_states : int
        Number of controller states ``n_z``.

    Returns
    -------
    RunBudget
    """
    n = sample_count(t_final, sample_dt)
    per_sample = 8 * (PER_LINK * n_links + 2 * n_controller_states + PER_SAMPLE)
    return RunBudget(n, n * per_sample)


def check_budget(
    t_final: float,
    sample_dt: float,
    n_links: int,
    n_controller_states: int = MAX_CONTROLLER_STATES,
    max_memory_gb: float = DEFAULT_MAX_MEMORY_GB,
    *,
    prefix: str = "",
) -> RunBudget:
    """:func:`run_budget`, or :class:`BudgetError` when it passes ``max_memory_gb`` GiB.

    ``prefix`` goes before the option names in the message (``"simulation."`` for a scenario).

    Parameters
    ----------
    t_final : float
        End time, s.
    sample_dt : float
        Sample spacing, s.
    n_links : int
        Number of links N.
    n_controller_states : int
        Number of controller states ``n_z`` (default: the most a built-in controller has).
    max_memory_gb : float
        Largest memory allowed, GiB.
    prefix : str
        Put before the option names in the message.

    Returns
    -------
    RunBudget

    Raises
    ------
    BudgetError
        For a ``t_final`` or ``sample_dt`` that is not finite and > 0, or a run past
        ``max_memory_gb``.
    """
    if not (math.isfinite(t_final) and t_final > 0):
        raise BudgetError(f"t_final must be finite and > 0 (got {t_final})")
    if not (math.isfinite(sample_dt) and sample_dt > 0):
        raise BudgetError(f"sample_dt must be finite and > 0 (got {sample_dt})")
    budget = run_budget(t_final, sample_dt, n_links, n_controller_states)
    if budget.bytes > max_memory_gb * GIB:
        raise BudgetError(
            f"{prefix}sample_dt: t_final = {t_final:g} s sampled every {sample_dt:g} s is "
            f"{budget.n_samples:.4g} samples, about {budget.gib:.3g} GiB, past {prefix}max_memory_gb = "
            f"{max_memory_gb:g} GiB; raise {prefix}sample_dt (or {prefix}max_memory_gb)"
        )
    return budget


__all__ = [
    "DEFAULT_MAX_MEMORY_GB",
    "BudgetError",
    "RunBudget",
    "check_budget",
    "run_budget",
    "sample_count",
]
