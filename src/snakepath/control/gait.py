"""The serpenoid gait: joint constraint functions of eq. (43)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _finite(name, value, *, positive=False):
    value = float(value)
    if not math.isfinite(value) or (positive and value <= 0):
        raise ValueError(f"{name} must be finite{' and > 0' if positive else ''} (got {value})")
    return value


@dataclass(frozen=True)
class Serpenoid:
    """Lateral undulation ``S_i(eta) = alpha sin(eta + (i-1) delta)`` (eq. 43), ``eta_dot = omega``.

    Parameters
    ----------
    amplitude : float
        ``alpha``, rad.
    frequency : float
        ``omega = eta_dot``, rad/s (the paper's ``eta = 80 pi t / 180``, Section V: 80 deg/s).
    phase_shift : float
        ``delta``, rad.
    """

    amplitude: float = math.pi / 6
    frequency: float = 80 * math.pi / 180
    phase_shift: float = math.pi / 2

    def __post_init__(self):
        object.__setattr__(self, "amplitude", _finite("amplitude", self.amplitude))
        object.__setattr__(self, "frequency", _finite("frequency", self.frequency))
        object.__setattr__(self, "phase_shift", _finite("phase_shift", self.phase_shift))

    @property
    def period(self) -> float:
        """Gait period ``2 pi / |omega|``, s."""
        return 2 * math.pi / abs(self.frequency) if self.frequency else math.inf

    def phases(self, n_joints: int, eta: float) -> np.ndarray:
        """The joints' phases ``eta + (i-1) delta``, rad, shape (N-1,).

        Parameters
        ----------
        n_joints : int
            Number of joints N-1.
        eta : float
            Gait phase, rad.

        Returns
        -------
        ndarray, shape (n_joints,)
        """
        return eta + self.phase_shift * np.arange(n_joints)

    def value(self, n_joints: int, eta: float) -> np.ndarray:
        """``S_i``, rad, shape (N-1,).

        Parameters
        ----------
        n_joints : int
            Number of joints N-1.
        eta : float
            Gait phase, rad.

        Returns
        -------
        ndarray, shape (n_joints,)
            ``S_i(eta)`` of eq. (43) (without ``phi_0``), rad.
        """
        return self.amplitude * np.sin(self.phases(n_joints, eta))

    def d_eta(self, n_joints: int, eta: float) -> np.ndarray:
        """``dS_i / d eta``.

        Parameters
        ----------
        n_joints : int
            Number of joints N-1.
        eta : float
            Gait phase, rad.

        Returns
        -------
        ndarray, shape (n_joints,)
            ``alpha cos(eta + (i-1) delta)``, rad per rad of phase.
        """
        return self.amplitude * np.cos(self.phases(n_joints, eta))
