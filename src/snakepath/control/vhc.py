"""The paper's path-following controller with virtual holonomic constraints, eq. (45)-(62).

Constraint functions (45): ``Phi_i = alpha sin(eta + (i-1) delta) + phi_0`` for the joints
(43) and ``Phi_N = gamma - atan(e / Delta)`` for the head (44). Outputs (47)
``y = [q_i - Phi_i, theta_N - Phi_N]``. The joint law (52) and the dynamic compensator (58)
make every output obey ``y'' + k_d y' + k_p y = 0`` (53, 59); the joint torques come from the
partial feedback linearization (24) of the controller's *own* model of the robot.

Controller states ``z = [phi_0, phi_0_dot, eta, Omega_1, Omega_2]``: the offset and its rate,
the gait phase (``eta_dot = omega``), and the reference filter (62).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import SnakeRobot
from .base import Controller, ControllerError, ControlOutput
from .gait import Serpenoid
from .guidance import LOSGuidance, ReferenceFilter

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
    """

    model: SnakeRobot
    gait: Serpenoid = field(default_factory=Serpenoid)
    gains: VHCGains = field(default_factory=VHCGains)
    guidance: LOSGuidance = field(default_factory=LOSGuidance)
    reference_filter: ReferenceFilter = field(default_factory=ReferenceFilter)
    head_reference: str = "filtered"
    beta_tolerance: float = 1e-9

    state_names = ("phi_0", "dphi_0", "eta", "Omega_1", "Omega_2")
    name = "vhc"

    def __post_init__(self):
        if not isinstance(self.model, SnakeRobot):
            raise TypeError(f"model must be a SnakeRobot (got {self.model!r})")
        if self.head_reference not in HEAD_REFERENCES:
            raise ValueError(f"head_reference must be one of {HEAD_REFERENCES} (got {self.head_reference!r})")

    # -- pieces ---------------------------------------------------------------------------
    def head_swing(self, eta: float) -> tuple[float, float, float]:
        """Extra periodic head constraint ``H(eta)`` and its first two eta-derivatives.

        Zero for the paper's controller; the head-swing variant overrides this.
        """
        return 0.0, 0.0, 0.0

    def initial_state(self, x0, xdot0):
        n = self.model.n_links
        p = np.asarray(x0, dtype=float)[n : n + 2]
        phi_n, _ = self.guidance.angle(p)
        return np.array([0.0, 0.0, 0.0, phi_n, 0.0])

    def evaluate(self, t, x, xdot, z):
        model, gait, k = self.model, self.gait, self.gains
        n = model.n_links
        x = np.asarray(x, dtype=float)
        xdot = np.asarray(xdot, dtype=float)
        phi0, dphi0, eta, om1, om2 = z
        omega = gait.frequency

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
        los = self.guidance.reference(p, pdot, np.array([f_x, f_y]))
        omega_dot = self.reference_filter.derivative(np.array([om1, om2]), los.angle)
        if self.head_reference == "filtered":
            ref, dref, ddref = om1, om2, omega_dot[1]
        else:
            ref, dref, ddref = los.angle, los.rate, los.acceleration
        H, dH, ddH = self.head_swing(eta)
        ref, dref, ddref = ref + H, dref + omega * dH, ddref + omega**2 * ddH
        y_head = x[n - 1] - ref
        ydot_head = xdot[n - 1] - dref

        # Dynamic compensator (58) and the joint law (52) with d2Phi_i = -omega^2 S_i + phi0_ddot (57).
        phi0_ddot = (
            beta @ (omega**2 * S + k.kp * y_joint + k.kd * ydot_joint)
            + ddref
            - f_theta
            - k.kp_head * y_head
            - k.kd_head * ydot_head
        ) / beta_sum
        vartheta = -(omega**2) * S + phi0_ddot - k.kp * y_joint - k.kd * ydot_joint
        tau = model.linearizing_torque(x, xdot, vartheta)

        zdot = np.array([dphi0, phi0_ddot, omega, omega_dot[0], omega_dot[1]])
        return ControlOutput(
            tau=tau,
            zdot=zdot,
            y=np.append(y_joint, y_head),
            ydot=np.append(ydot_joint, ydot_head),
            cross_track=los.projection.cross_track,
            los_angle=los.angle,
            path_s=los.projection.s,
            extras={"phi0_ddot": phi0_ddot, "beta_sum": beta_sum, "head_reference": ref},
        )
