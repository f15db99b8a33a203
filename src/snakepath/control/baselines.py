"""Baselines for the paper's VHC on the same plant interface.

* :class:`OpenLoopGait` — the serpenoid gait (43) with ``phi_0 = 0`` and no steering: the floor
  every path-following controller must beat.
* :class:`ClassicLOSController` — line-of-sight steering of the *mean link angle* through a
  joint offset, after Liljebäck, Haugstuen and Pettersen, "Path following control of planar
  snake robots using a cascaded approach", IEEE TCST 20 (2012): ``phi_0 = k_theta (theta_bar
  - theta_ref)`` with ``theta_bar = (1/N) sum_i theta_i`` and ``theta_ref`` the LOS angle (44).

Both track their joint references ``q_ref = S(eta) + phi_0`` by computed-torque PD through the
partial feedback linearization (24) of the controller's *own* model, ``vartheta = q_ref'' -
k_p (q - q_ref) - k_d (q' - q_ref')``, so the joint errors obey ``y'' + k_d y' + k_p y = 0``
exactly when the model is the plant, just as in (53).

Sign convention (checked by ``tests/test_comparison.py::test_positive_offset_turns_clockwise``):
with ``q_i = theta_i - theta_{i+1}`` (link N the head) a positive joint offset bends the body
so that the head points clockwise of the tail, and the gait then turns the robot *clockwise*
(``theta_bar`` decreases). To turn a robot whose mean heading is too far counter-clockwise
(``theta_bar > theta_ref``) back, ``phi_0`` must be positive: ``k_theta > 0`` steers towards
the path in ``phi_0 = k_theta (theta_bar - theta_ref)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import SnakeRobot
from .base import Controller, ControllerError, ControlOutput
from .gait import Serpenoid
from .guidance import LOSGuidance


@dataclass(frozen=True)
class JointPDGains:
    """Computed-torque PD gains ``k_p``, ``k_d`` of the joint tracking (as (52))."""

    kp: float = 5.0
    kd: float = 4.0

    def __post_init__(self):
        for name in ("kp", "kd"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0 (got {v})")
            object.__setattr__(self, name, v)


@dataclass
class OpenLoopGait(Controller):
    """The serpenoid gait with no steering (``phi_0 = 0``), joints by computed-torque PD.

    Parameters
    ----------
    model : SnakeRobot
        The controller's copy of the robot, used for the linearizing torque (24).
    gait : Serpenoid
        Joint references (43).
    gains : JointPDGains
        Joint tracking gains.
    guidance : LOSGuidance
        Only for diagnostics: cross-track error and the LOS angle that ``y_N`` is measured from.

    Controller state ``z = [eta]``.
    """

    model: SnakeRobot
    gait: Serpenoid = field(default_factory=Serpenoid)
    gains: JointPDGains = field(default_factory=JointPDGains)
    guidance: LOSGuidance = field(default_factory=LOSGuidance)

    state_names = ("eta",)
    name = "open-loop"

    def __post_init__(self):
        if not isinstance(self.model, SnakeRobot):
            raise TypeError(f"model must be a SnakeRobot (got {self.model!r})")

    def initial_state(self, x0, xdot0):
        return np.array([0.0])

    def _offset(self, x, xdot, eta, pl, los):
        """Joint offset ``phi_0`` and its first derivative; second derivative as ``a + b phi0_ddot``."""
        return 0.0, 0.0, None

    def evaluate(self, t, x, xdot, z):
        model, gait, k = self.model, self.gait, self.gains
        n = model.n_links
        x = np.asarray(x, dtype=float)
        xdot = np.asarray(xdot, dtype=float)
        eta = z[-1]
        omega = gait.frequency
        pl = model.partial_linearization(x, xdot)
        p, pdot = x[n : n + 2], xdot[n : n + 2]
        los = self.guidance.reference(p, pdot, np.array([pl.f_x, pl.f_y]))
        # On a closed path the tangent angle of the nearest point jumps by 2 pi a lap: take the
        # LOS angle on the branch nearest the body's mean heading, so theta_ref is continuous.
        theta_bar = float(model.link_angles(x).mean())
        los = los._replace(angle=los.angle + 2 * math.pi * round((theta_bar - los.angle) / (2 * math.pi)))

        S = gait.value(n - 1, eta)
        dS = gait.d_eta(n - 1, eta)
        phi0, dphi0, solve_ddphi0 = self._offset(x, xdot, eta, pl, los)
        y_joint = x[: n - 1] - (S + phi0)
        ydot_joint = xdot[: n - 1] - (omega * dS + dphi0)
        # vartheta = base + phi0_ddot: the offset's second derivative may depend on vartheta itself.
        base = -(omega**2) * S - k.kp * y_joint - k.kd * ydot_joint
        phi0_ddot = solve_ddphi0(base) if solve_ddphi0 is not None else 0.0
        vartheta = base + phi0_ddot
        tau = model.linearizing_torque(x, xdot, vartheta)

        y_head = x[n - 1] - los.angle
        ydot_head = xdot[n - 1] - los.rate
        return ControlOutput(
            tau=tau,
            zdot=self._zdot(omega),
            y=np.append(y_joint, y_head),
            ydot=np.append(ydot_joint, ydot_head),
            cross_track=los.projection.cross_track,
            los_angle=los.angle,
            path_s=los.projection.s,
            extras={"phi_0": phi0, "dphi_0": dphi0, "phi0_ddot": phi0_ddot},
        )

    def _zdot(self, omega):
        return np.array([omega])


@dataclass
class ClassicLOSController(OpenLoopGait):
    """LOS steering of the mean link angle by a joint offset (Liljebäck et al. 2012).

    ``phi_0 = k_theta (theta_bar - theta_ref)``, ``theta_bar = mean(theta_i)``, ``theta_ref`` the
    LOS angle (44) on the controller's path, joints ``q_ref = S(eta) + phi_0`` by computed-torque PD.

    The reference's derivatives are exact, not filtered: ``phi_0' = k_theta (theta_bar' -
    theta_ref')`` from the measured velocities and the exact LOS rate, and ``phi_0''`` solves the
    linear equation ``phi_0'' = k_theta (theta_bar'' - theta_ref'')`` in which ``theta_bar'' =
    c . vartheta + f_theta`` (eq. 27-28 with eq. 1: ``c_j = j/N + beta_j``) and ``vartheta =
    base + phi_0''``. Hence the joint errors decay exactly as ``y'' + k_d y' + k_p y = 0``.

    Parameters
    ----------
    heading_gain : float
        ``k_theta`` (dimensionless, rad of offset per rad of heading error); positive steers
        towards the path (see the module docstring). Default 0.2.
    """

    heading_gain: float = 0.2

    name = "classic-los"

    def __post_init__(self):
        super().__post_init__()
        if not math.isfinite(self.heading_gain):
            raise ValueError(f"heading_gain must be finite (got {self.heading_gain})")

    def _offset(self, x, xdot, eta, pl, los):
        n = self.model.n_links
        kt = self.heading_gain
        theta_bar = float(self.model.link_angles(x).mean())
        theta_bar_dot = float(self.model.link_angles(xdot).mean())  # the map (1) is linear
        phi0 = kt * (theta_bar - los.angle)
        dphi0 = kt * (theta_bar_dot - los.rate)
        # theta_bar'' = (1/N) sum_i sum_{j>=i} q_j'' + theta_N'' = c . vartheta + f_theta
        c = np.arange(1, n) / n + pl.beta
        c_sum = float(c.sum())
        denom = 1.0 - kt * c_sum
        if not abs(denom) > 1e-9:
            raise ControllerError(f"1 - k_theta sum(c) vanished ({denom:.3e}): phi_0'' is undefined")

        def solve(base):
            return kt * (float(c @ base) + pl.f_theta - los.acceleration) / denom

        return phi0, dphi0, solve
