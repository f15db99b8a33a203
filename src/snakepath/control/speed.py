"""Forward-speed regulation by adapting the gait frequency (after Mohammadi, Rezapour,
Maggiore, Pettersen, "Maneuvering control of planar snake robots using virtual holonomic
constraints", IEEE TCST 2016, where the gait phase ``eta`` becomes a controlled state).

Here ``eta_dot = omega`` with ``omega`` a controller state driven by a slow outer PI loop on
the speed along the path, ``v = s_dot = t.p_dot / (1 - kappa e)``:

- ``v`` is averaged by two cascaded first-order filters (time constant ``filter_time`` each),
  which remove most of the ripple at the gait frequency (the speed of an undulating body
  oscillates at ``omega`` and ``2 omega``);
- ``omega_cmd = clip(omega_ff(v_ref) + kp (v_ref - v_f) + ki I, omega_min, omega_max)`` with the
  feed-forward ``omega_ff = v_ref / speed_per_omega`` from the measured speed map (the speed of
  the paper's robot is close to proportional to ``omega``; docs/paths-and-speed.md);
- anti-windup: ``I`` stops integrating while ``omega_cmd`` is clipped and the error pushes
  further out;
- ``omega_dot = (omega_cmd - omega) / omega_time``, so ``omega`` is smooth and its derivative
  is a function of the states, which the joint law (52) needs in ``d2Phi_i = omega_dot dS_i -
  omega^2 S_i + phi0_ddot``.

Controller states (appended to the VHC states): ``speed_lp1, speed_lp2, speed_integral, omega``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import kernels as K


@dataclass(frozen=True)
class SpeedRegulator:
    """Outer PI loop on the gait frequency so that the mean speed along the path tracks ``v_ref``.

    Parameters
    ----------
    v_ref : float or sequence of (t, v_ref)
        Commanded mean speed along the path, m/s: a constant, or steps ``[(t0, v0), (t1, v1), ...]``
        (``v0`` holds from ``t = 0``; each value holds from its time on).
    kp : float
        Proportional gain, (rad/s) / (m/s).
    ki : float
        Integral gain, (rad/s) / m.
    omega_min, omega_max : float
        Bounds of the gait frequency, rad/s, ``0 < omega_min < omega_max``.
    speed_per_omega : float
        Feed-forward slope ``v / omega`` of the speed map, m/rad (> 0).
    filter_time : float
        Time constant of each of the two speed filters, s.
    omega_time : float
        Time constant of ``omega`` following its command, s.
    """

    v_ref: float | tuple = 0.02
    kp: float = 20.0
    ki: float = 4.0
    omega_min: float = 10 * math.pi / 180
    omega_max: float = 180 * math.pi / 180
    speed_per_omega: float = 0.02
    filter_time: float = 2.0
    omega_time: float = 1.0

    state_names = ("speed_lp1", "speed_lp2", "speed_integral", "omega")

    def __post_init__(self):
        steps = self.v_ref
        if isinstance(steps, int | float):
            steps = ((0.0, float(steps)),)
        else:
            steps = tuple((float(t), float(v)) for t, v in steps)
            if not steps:
                raise ValueError("v_ref steps must not be empty")
        times = [t for t, _ in steps]
        if any(b <= a for a, b in zip(times, times[1:], strict=False)):
            raise ValueError(f"v_ref step times must increase (got {times})")
        for t, v in steps:
            if not (math.isfinite(t) and math.isfinite(v) and v > 0):
                raise ValueError(f"v_ref must be finite and > 0 (got {v} at t = {t})")
        object.__setattr__(self, "v_ref", steps)
        for name in ("kp", "ki", "speed_per_omega", "filter_time", "omega_time", "omega_min", "omega_max"):
            v = float(getattr(self, name))
            positive = name not in ("kp", "ki")
            if not math.isfinite(v) or v < 0 or (positive and v == 0):
                raise ValueError(f"{name} must be finite and {'> 0' if positive else '>= 0'} (got {v})")
            object.__setattr__(self, name, v)
        if not self.omega_min < self.omega_max:
            raise ValueError(f"omega_min must be < omega_max (got {self.omega_min}, {self.omega_max})")

    def pack_into(self, C) -> list[float]:
        """Write this loop's header entries into the controller array ``C`` (layout in
        :mod:`snakepath.control.kernels`) and return its tail, the ``(t_i, v_ref_i)`` steps.

        Parameters
        ----------
        C : ndarray, shape (HEADER,)
            The header being packed.

        Returns
        -------
        list of float
        """
        C[K.SPEED] = 1.0
        C[K.V_KP], C[K.V_KI] = self.kp, self.ki
        C[K.OMEGA_MIN], C[K.OMEGA_MAX] = self.omega_min, self.omega_max
        C[K.SPEED_PER_OMEGA], C[K.FILTER_TIME], C[K.OMEGA_TIME] = (
            self.speed_per_omega, self.filter_time, self.omega_time,
        )  # fmt: skip
        C[K.N_STEPS] = len(self.v_ref)
        return [v for step in self.v_ref for v in step]

    def _packed(self) -> np.ndarray:
        """A controller array holding only this loop (for the thin methods below)."""
        C = np.zeros(K.HEADER)
        return np.concatenate([C, self.pack_into(C)])

    def reference(self, t: float) -> float:
        """``v_ref(t)``, m/s.

        Parameters
        ----------
        t : float
            Time, s.

        Returns
        -------
        float
            m/s.
        """
        return float(K.speed_reference(float(t), self._packed()))

    def initial_state(self, t0: float = 0.0) -> np.ndarray:
        """Filters at rest (the robot starts at rest), no integral, ``omega`` at its command.

        Parameters
        ----------
        t0 : float
            Start time, s (``omega`` starts at the command for ``t0``).

        Returns
        -------
        ndarray, shape (4,)
            ``[speed_lp1, speed_lp2, speed_integral, omega]``.
        """
        return np.array([0.0, 0.0, 0.0, K.speed_command(float(t0), self._packed(), 0.0, 0.0)[3]])

    def frequency(self, t: float, state) -> tuple[float, float]:
        """``(omega, omega_dot)`` from the speed states alone (no measurement needed).

        Parameters
        ----------
        t : float
            Time, s.
        state : array_like, shape (4,)
            ``[speed_lp1, speed_lp2, speed_integral, omega]`` (m/s, m/s, m, rad/s).

        Returns
        -------
        omega : float
            Gait frequency, rad/s.
        omega_dot : float
            Its rate, rad/s^2.
        """
        omega_dot, *_ = self._terms(t, state, 0.0)
        return float(state[3]), omega_dot

    def derivative(self, t: float, state, speed: float) -> tuple[np.ndarray, float, float]:
        """``(state_dot, omega_dot, v_ref)`` given the measured speed along the path ``speed``.

        Parameters
        ----------
        t : float
            Time, s.
        state : array_like, shape (4,)
            ``[speed_lp1, speed_lp2, speed_integral, omega]`` (m/s, m/s, m, rad/s).
        speed : float
            Speed along the path ``s_dot``, m/s.

        Returns
        -------
        state_dot : ndarray, shape (4,)
            Derivative of ``state``.
        omega_dot : float
            rad/s^2.
        v_ref : float
            The command at ``t``, m/s.
        """
        omega_dot, v_ref, d1, d2, di = self._terms(t, state, speed)
        return np.array([d1, d2, di, omega_dot]), omega_dot, v_ref

    def _terms(self, t, state, speed):
        lp1, lp2, integral, omega = (float(v) for v in state)
        return K.speed_terms(float(t), self._packed(), lp1, lp2, integral, omega, float(speed))
