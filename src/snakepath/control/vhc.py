"""The paper's path-following controller with virtual holonomic constraints, eq. (45)-(62).

Constraint functions (45): ``Phi_i = alpha sin(eta + (i-1) delta) + phi_0`` for the joints
(43) and ``Phi_N = gamma - atan(e / Delta)`` for the head (44). Outputs (47)
``y = [q_i - Phi_i, theta_N - Phi_N]``. The joint law (52) and the dynamic compensator (58)
make every output obey ``y'' + k_d y' + k_p y = 0`` (53, 59); the joint torques come from the
partial feedback linearization (24) of the controller's *own* model of the robot.

Controller states ``z = [phi_0, phi_0_dot, eta, Omega_1, Omega_2]``: the offset and its rate,
the gait phase (``eta_dot = omega``), and the reference filter (62).

Extensions for any path and a commanded speed (docs/paths-and-speed.md) append states after
these five, only when used, so the paper's controller is unchanged:

- ``path_s`` when the path needs a tracked projection (every path but the straight line): the
  arc length ``s_hat``, integrated as ``s_hat_dot = s_dot + k_s (s* - s_hat)`` with ``s*`` the
  local projection started at ``s_hat`` (the hint that keeps it on one branch);
- the guidance's own states (``los_integral`` for integral LOS);
- the speed loop's states (``speed_lp1, speed_lp2, speed_integral, omega``) when ``speed`` is
  given; ``omega`` then replaces the constant gait frequency and ``d2Phi_i`` gains
  ``omega_dot dS_i/deta``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import SnakeRobot
from .base import Controller, ControllerError, ControlOutput
from .gait import Serpenoid
from .guidance import LOSGuidance, ReferenceFilter
from .speed import SpeedRegulator

HEAD_REFERENCES = ("filtered", "exact")


@dataclass(frozen=True)
class VHCGains:
    """``k_p, k_d`` of the joint law (52) and ``k_{p,theta_N}, k_{d,theta_N}`` of (58)-(59)."""

    kp: float = 5.0
    kd: float = 4.0
    kp_head: float = 5.0
    kd_head: float = 5.0

    def __post_init__(self):
        for name in ("kp", "kd", "kp_head", "kd_head"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0 (got {v})")
            object.__setattr__(self, name, v)


@dataclass
class VHCController(Controller):
    """The controller of Section IV.

    Parameters
    ----------
    model : SnakeRobot
        The controller's copy of the robot (may differ from the plant on purpose).
    gait : Serpenoid
        Joint constraint parameters (43).
    gains : VHCGains
        Output-regulation gains (52), (58).
    guidance : LOSGuidance
        Look-ahead distance and path (44).
    reference_filter : ReferenceFilter
        Filter (62) supplying the head reference and its derivatives.
    head_reference : {"filtered", "exact"}
        ``"filtered"`` (the paper): ``Phi_N^ref = Omega_1``, derivatives ``Omega_2`` and
        ``Omega_2_dot``. ``"exact"``: ``Phi_N(x)`` with derivatives from the model, using
        ``p_ddot = (f_x, f_y)`` (eq. 29-30), which does not depend on the torques.
    beta_tolerance : float
        ``|sum(beta)|`` below this stops the run (eq. 58 is undefined).
    speed : SpeedRegulator, optional
        Outer loop on the gait frequency tracking a commanded speed along the path; without
        it ``omega`` is the gait's constant frequency (the paper).
    path_tracking_gain : float
        ``k_s`` of the arc-length state, 1/s (only used on paths that need tracking).
    """

    model: SnakeRobot
    gait: Serpenoid = field(default_factory=Serpenoid)
    gains: VHCGains = field(default_factory=VHCGains)
    guidance: LOSGuidance = field(default_factory=LOSGuidance)
    reference_filter: ReferenceFilter = field(default_factory=ReferenceFilter)
    head_reference: str = "filtered"
    beta_tolerance: float = 1e-9
    speed: SpeedRegulator | None = None
    path_tracking_gain: float = 1.0

    state_names = ("phi_0", "dphi_0", "eta", "Omega_1", "Omega_2")
    name = "vhc"

    def __post_init__(self):
        if not isinstance(self.model, SnakeRobot):
            raise TypeError(f"model must be a SnakeRobot (got {self.model!r})")
        if self.head_reference not in HEAD_REFERENCES:
            raise ValueError(f"head_reference must be one of {HEAD_REFERENCES} (got {self.head_reference!r})")
        if self.speed is not None and not isinstance(self.speed, SpeedRegulator):
            raise TypeError(f"speed must be a SpeedRegulator or None (got {self.speed!r})")
        self._layout()

    def _layout(self):
        """Which optional states exist (recomputed at :meth:`initial_state`, so replacing
        ``guidance`` or ``speed`` after construction is honoured)."""
        self._tracked = bool(getattr(self.guidance.path, "tracked", False))
        self._n_guidance = len(getattr(self.guidance, "state_names", ()))
        self._extended = self._tracked or self._n_guidance > 0 or self.speed is not None
        if self._extended:  # instance-level names; the class attribute stays the paper's five
            self.state_names = (
                type(self).state_names
                + (("path_s",) if self._tracked else ())
                + tuple(self.guidance.state_names)
                + (tuple(self.speed.state_names) if self.speed is not None else ())
            )
        elif "state_names" in self.__dict__:
            del self.state_names

    def _split_extra(self, z):
        """``(s_hat, guidance_states, speed_states)`` from the states after the first five."""
        extra = z[5:]
        i = 0
        s_hat = None
        if self._tracked:
            s_hat, i = float(extra[0]), 1
        w = extra[i : i + self._n_guidance]
        return s_hat, w, extra[i + self._n_guidance :]

    # -- pieces ---------------------------------------------------------------------------
    def head_swing(self, eta: float) -> tuple[float, float, float]:
        """Extra periodic head constraint ``H(eta)`` and its first two eta-derivatives.

        Zero for the paper's controller; the head-swing variant overrides this.
        """
        return 0.0, 0.0, 0.0

    def initial_state(self, x0, xdot0):
        n = self.model.n_links
        p = np.asarray(x0, dtype=float)[n : n + 2]
        self._layout()
        if not self._extended:
            phi_n, _ = self.guidance.angle(p)
            return np.array([0.0, 0.0, 0.0, phi_n, 0.0])
        proj = self.guidance.path.project(p)  # global: the start picks the branch
        w0 = self.guidance.initial_state(p, proj)
        hint = proj.s if self._tracked else None
        phi_n = self.guidance.reference(p, np.zeros(2), np.zeros(2), s_hint=hint, state=w0).angle
        parts = [np.array([0.0, 0.0, 0.0, phi_n, 0.0])]
        if self._tracked:
            parts.append(np.array([proj.s]))
        parts.append(w0)
        if self.speed is not None:
            parts.append(self.speed.initial_state(0.0))
        return np.concatenate(parts)

    def evaluate(self, t, x, xdot, z):
        model, gait, k = self.model, self.gait, self.gains
        n = model.n_links
        x = np.asarray(x, dtype=float)
        xdot = np.asarray(xdot, dtype=float)
        phi0, dphi0, eta, om1, om2 = z[:5]
        if not hasattr(self, "_extended"):
            self._layout()
        if self._extended:
            s_hat, w_guide, w_speed = self._split_extra(z)
        if self.speed is None:
            omega, domega = gait.frequency, 0.0
        else:
            omega, domega = self.speed.frequency(t, w_speed)

        # Joint constraints (43) and outputs (47), (49).
        S = gait.value(n - 1, eta)
        dS = gait.d_eta(n - 1, eta)
        y_joint = x[: n - 1] - (S + phi0)
        ydot_joint = xdot[: n - 1] - (omega * dS + dphi0)

        # Partial feedback linearization of the controller's model (26)-(30).
        f_theta, f_x, f_y, beta = model.partial_linearization(x, xdot)
        beta_sum = float(beta.sum())
        if not abs(beta_sum) > self.beta_tolerance:
            raise ControllerError(f"sum of beta vanished ({beta_sum:.3e}): eq. (58) is undefined")

        # Head constraint (44) and its derivatives: filtered (62) or exact.
        p, pdot = x[n : n + 2], xdot[n : n + 2]
        if self._extended:
            los = self.guidance.reference(p, pdot, np.array([f_x, f_y]), s_hint=s_hat, state=w_guide)
        else:
            los = self.guidance.reference(p, pdot, np.array([f_x, f_y]))
        omega_dot = self.reference_filter.derivative(np.array([om1, om2]), los.angle)
        if self.head_reference == "filtered":
            ref, dref, ddref = om1, om2, omega_dot[1]
        else:
            ref, dref, ddref = los.angle, los.rate, los.acceleration
        H, dH, ddH = self.head_swing(eta)
        if self.speed is None:
            ref, dref, ddref = ref + H, dref + omega * dH, ddref + omega**2 * ddH
        else:  # d2H/dt2 = omega^2 H'' + omega_dot H'
            ref, dref, ddref = ref + H, dref + omega * dH, ddref + omega**2 * ddH + domega * dH
        y_head = x[n - 1] - ref
        ydot_head = xdot[n - 1] - dref

        # Dynamic compensator (58) and the joint law (52) with d2Phi_i = -omega^2 S_i + phi0_ddot (57)
        # (plus omega_dot dS_i when the speed loop varies omega).
        gait_term = omega**2 * S if self.speed is None else omega**2 * S - domega * dS
        phi0_ddot = (
            beta @ (gait_term + k.kp * y_joint + k.kd * ydot_joint)
            + ddref
            - f_theta
            - k.kp_head * y_head
            - k.kd_head * ydot_head
        ) / beta_sum
        vartheta = -gait_term + phi0_ddot - k.kp * y_joint - k.kd * ydot_joint
        tau = model.linearizing_torque(x, xdot, vartheta)

        zdot = np.array([dphi0, phi0_ddot, omega, omega_dot[0], omega_dot[1]])
        extras = {"phi0_ddot": phi0_ddot, "beta_sum": beta_sum, "head_reference": ref}
        if self._extended:
            parts = [zdot]
            if self._tracked:
                parts.append([los.path_rate + self.path_tracking_gain * (los.projection.s - s_hat)])
            parts.append(np.asarray(los.state_rate, dtype=float))
            if self.speed is not None:
                speed_dot, _, v_ref = self.speed.derivative(t, w_speed, los.path_rate)
                parts.append(speed_dot)
                extras.update(v_ref=v_ref, omega=omega)
            zdot = np.concatenate(parts)
            extras["path_rate"] = los.path_rate
        return ControlOutput(
            tau=tau,
            zdot=zdot,
            y=np.append(y_joint, y_head),
            ydot=np.append(ydot_joint, ydot_head),
            cross_track=los.projection.cross_track,
            los_angle=los.angle,
            path_s=los.projection.s,
            extras=extras,
        )
