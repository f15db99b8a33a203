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

This class holds the validated, frozen parameters and packs them; the law itself is
:func:`snakepath.control.kernels.control_law`, which both engines run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import SnakeRobot
from . import kernels as K
from .base import check_packed, positive_floats
from .gait import Serpenoid
from .guidance import LOSGuidance, ReferenceFilter
from .law import KernelController, check_shape_limit, pack_parts
from .speed import SpeedRegulator

HEAD_REFERENCES = ("filtered", "exact")


@dataclass(frozen=True)
class VHCGains:
    """``k_p, k_d`` of the joint law (52) and ``k_{p,theta_N}, k_{d,theta_N}`` of (58)-(59).

    Parameters
    ----------
    kp : float
        ``k_p`` > 0, 1/s^2.
    kd : float
        ``k_d`` > 0, 1/s.
    kp_head : float
        ``k_{p,theta_N}`` > 0, 1/s^2.
    kd_head : float
        ``k_{d,theta_N}`` > 0, 1/s.
    """

    kp: float = 5.0
    kd: float = 4.0
    kp_head: float = 5.0
    kd_head: float = 5.0

    def __post_init__(self):
        positive_floats(self, ("kp", "kd", "kp_head", "kd_head"))


@dataclass(frozen=True)
class VHCController(KernelController):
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
        Look-ahead distance and path (44), or integral LOS.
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
    shape_limit : float, optional
        Bound ``q_max`` (rad) on the commanded joint angles ``Phi_i = S_i + phi_0``: a
        second-order barrier on ``phi_0`` keeps ``|phi_0| <= q_max - alpha``
        (:func:`snakepath.control.kernels.offset_barrier`). None (the paper): no bound.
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
    shape_limit: float | None = None

    base_state_names = ("phi_0", "dphi_0", "eta", "Omega_1", "Omega_2")
    name = "vhc"

    #: fields packed for the kernels; every other field must be declared in ``not_packed``
    packed_fields = ("model", "gait", "gains", "guidance", "reference_filter", "head_reference",
                     "beta_tolerance", "speed", "path_tracking_gain", "shape_limit")  # fmt: skip
    not_packed = ()

    def __post_init__(self):
        if not isinstance(self.model, SnakeRobot):
            raise TypeError(f"model must be a SnakeRobot (got {self.model!r})")
        if self.head_reference not in K.HEAD_MODES:
            raise ValueError(
                f"head_reference must be one of {tuple(K.HEAD_MODES)} (got {self.head_reference!r})"
            )
        if self.speed is not None and not isinstance(self.speed, SpeedRegulator):
            raise TypeError(f"speed must be a SpeedRegulator or None (got {self.speed!r})")
        if not isinstance(self.guidance, LOSGuidance):
            raise TypeError(f"guidance must be an LOSGuidance (got {self.guidance!r})")
        for name in ("beta_tolerance", "path_tracking_gain"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and >= 0 (got {v})")
        object.__setattr__(self, "shape_limit", check_shape_limit(self.shape_limit, self.gait))

    def _swing(self):
        """The head swing ``H`` packed with the law (none for the paper's controller)."""
        return None

    def _observer(self) -> float:
        """Bandwidth of the disturbance observer packed with the law (0: none, the paper's)."""
        return 0.0

    def speed_loop_used(self) -> SpeedRegulator | None:
        """The speed loop packed with the law: ``speed`` (None: constant ``omega``, the paper's).

        Returns
        -------
        SpeedRegulator or None
        """
        return self.speed

    def pack(self) -> np.ndarray:
        check_packed(self, self.packed_fields, self.not_packed)
        check_packed(self.gains, ("kp", "kd", "kp_head", "kd_head"))
        k = self.gains
        return pack_parts(
            K.VHC, self.gait, k.kp, k.kd, self.guidance, self.speed_loop_used(), self.path_tracking_gain,
            kp_head=k.kp_head, kd_head=k.kd_head, reference_filter=self.reference_filter,
            head_mode=K.HEAD_MODES[self.head_reference], beta_tolerance=self.beta_tolerance,
            swing=self._swing(), dob_gain=self._observer(), n_links=self.model.n_links,
            shape_limit=self.shape_limit,
        )  # fmt: skip
