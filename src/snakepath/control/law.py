"""The thin Python side of the compiled control laws: packing and evaluation.

:class:`KernelController` is the base of every built-in controller. Its subclasses are frozen,
validated parameter objects; :meth:`KernelController.pack` writes them into the float array
of :mod:`snakepath.control.kernels`, and :meth:`KernelController.evaluate` runs
:func:`~snakepath.control.kernels.control_law` with the partial linearization of the
controller's own (readable NumPy) model, so the readable engine and the compiled engine run
the same control law.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from .._jit import interpreted
from ..model.kernels import ROW_BETA, ROW_VARTHETA, make_work
from . import kernels as K
from .base import Controller, ControllerError, ControlOutput, UnsupportedByKernels, check_packed
from .current_observer import CurrentObserverGuidance, observer_initial_state
from .gait import PROFILES, Serpenoid
from .guidance import LOSGuidance, ReferenceFilter
from .integral_los import IntegralLOSGuidance
from .speed import SpeedRegulator

STATUS_MESSAGES = {
    K.BETA_VANISHED: "sum of beta vanished ({:.3e}): eq. (58) is undefined",
    K.OFFSET_SINGULAR: "1 - k_theta sum(c) vanished ({:.3e}): phi_0'' is undefined",
}


def pack_parts(kind, gait, kp, kd, guidance, speed, path_tracking_gain, *, kp_head=0.0, kd_head=0.0,
               reference_filter=None, head_mode=0.0, beta_tolerance=0.0, heading_gain=0.0,
               swing=None, dob_gain=0.0, n_links=0, shape_limit=None) -> np.ndarray:  # fmt: skip
    """The array ``C`` (layout in :mod:`snakepath.control.kernels`) from validated parts.

    Raises :class:`~snakepath.control.base.UnsupportedByKernels` for a part the kernels cannot
    represent (a subclass with behaviour of its own), and ``TypeError`` for a field that is
    neither packed nor declared as not affecting the dynamics.

    Parameters
    ----------
    kind : int
        ``VHC``, ``CLASSIC_LOS`` or ``OPEN_LOOP`` of :mod:`.kernels`.
    gait : Serpenoid
        Joint constraints (43).
    kp, kd : float
        Joint gains of (52), 1/s^2 and 1/s.
    guidance : LOSGuidance
        LOS (44) or integral LOS, with its path.
    speed : SpeedRegulator or None
        Speed loop on the gait frequency (None: constant ``omega``).
    path_tracking_gain : float
        ``k_s`` of the tracked arc length, 1/s.
    kp_head, kd_head : float
        Head gains ``k_{p,theta_N}``, ``k_{d,theta_N}`` of (58), 1/s^2 and 1/s (VHC only).
    reference_filter : ReferenceFilter, optional
        Filter (62) (VHC only).
    head_mode : float
        0 filtered head reference (the paper), 1 exact.
    beta_tolerance : float
        ``|sum beta|`` below which (58) is undefined.
    heading_gain : float
        ``k_theta`` of the classic LOS baseline.
    swing : HeadSwing, optional
        Fourier series ``H(eta)`` added to the head reference (head-swing VHC).
    dob_gain : float
        Bandwidth ``L`` of the disturbance observer, 1/s (0: none; robust VHC).
    n_links : int
        N, the observer's number of states (with ``dob_gain > 0``).
    shape_limit : float, optional
        Bound ``q_max`` on the commanded joint angles ``|Phi_i|``, rad (None: no bound); must
        exceed the gait amplitude.

    Returns
    -------
    ndarray, shape (HEADER + 2 n_harmonics + 2 n_steps,)
        float64, finite.
    """
    for part, cls in ((gait, Serpenoid), (speed, SpeedRegulator), (reference_filter, ReferenceFilter)):
        if part is not None and type(part) is not cls:
            raise UnsupportedByKernels(f"{type(part).__name__} is not a built-in {cls.__name__}")
    if type(guidance) not in (LOSGuidance, IntegralLOSGuidance, CurrentObserverGuidance):
        raise UnsupportedByKernels(f"guidance {type(guidance).__name__} is not a built-in guidance law")
    check_packed(gait, ("amplitude", "frequency", "phase_shift", "profile"))
    observer = ("velocity_gain", "current_gain", "speed_time", "speed_guess")
    check_packed(
        guidance, ("look_ahead", "path", "integral_gain", "curvature_lead", "curvature_preview", *observer)
    )
    C = np.zeros(K.HEADER)
    C[K.KIND] = kind
    C[K.ALPHA], C[K.OMEGA], C[K.DELTA] = gait.amplitude, gait.frequency, gait.phase_shift
    C[K.GAIT_PROFILE] = PROFILES[gait.profile]
    C[K.KP], C[K.KD], C[K.KP_HEAD], C[K.KD_HEAD] = kp, kd, kp_head, kd_head
    guidance.pack_into(C)
    if reference_filter is not None:
        check_packed(reference_filter, ("natural_frequency", "damping"))
        C[K.FILTER_WN], C[K.FILTER_PSI] = reference_filter.natural_frequency, reference_filter.damping
    C[K.HEAD_MODE] = head_mode
    C[K.BETA_TOL] = beta_tolerance
    C[K.HEADING_GAIN] = heading_gain
    C[K.TRACKED] = 1.0 if getattr(guidance.path, "tracked", False) else 0.0
    C[K.K_S] = path_tracking_gain
    steps = []
    if speed is not None:
        check_packed(speed, ("v_ref", "kp", "ki", "omega_min", "omega_max", "speed_per_omega",
                             "filter_time", "omega_time"))  # fmt: skip
        steps = speed.pack_into(C)
    if dob_gain > 0:
        C[K.DOB_GAIN], C[K.N_DOB] = dob_gain, n_links
    if shape_limit is not None:
        C[K.SHAPE_LIMIT] = shape_limit
    harmonics = []
    if swing is not None:
        harmonics = swing.pack_into(C)
    out = np.concatenate([C, harmonics, steps]).astype(np.float64)
    if not np.isfinite(out).all():
        raise ValueError("controller parameters must be finite")
    return out


def _z_index(index, C) -> int:
    """``index(C)`` (:func:`~.kernels.hint_index`, :func:`~.kernels.observer_index`) run as
    Python: integer arithmetic on ``C``, the same answer without compiling a kernel for it."""
    with interpreted():
        return int(index(C))


class KernelController(Controller):
    """A built-in controller: frozen parameters, :meth:`pack`, and the shared control law.

    Subclasses are frozen dataclasses with a ``model`` and a ``guidance`` field and implement
    :meth:`pack`; they may not override :meth:`evaluate` (a controller with a law of its own
    derives from :class:`~snakepath.control.Controller` directly and runs on the readable
    engine).
    """

    def pack(self) -> np.ndarray:  # pragma: no cover - abstract
        """The parameters as the float array ``C`` of :mod:`snakepath.control.kernels`.

        Returns
        -------
        ndarray
            A new float64 array (:func:`pack_parts`); :attr:`packed` is the cached, read-only
            one.

        Raises
        ------
        UnsupportedByKernels
            For a part the kernels cannot represent.
        """
        raise NotImplementedError

    @functools.cached_property
    def packed(self) -> np.ndarray:
        """:meth:`pack`, computed once (the object is frozen)."""
        C = self.pack()
        C.setflags(write=False)
        return C

    @functools.cached_property
    def _kernel_C(self) -> np.ndarray:
        """A writable copy of :attr:`packed` for the kernels called from Python: Numba types a
        read-only array apart, so passing :attr:`packed` itself would compile every kernel a
        second time beside the compiled loop's (which gets a writable copy)."""
        return np.array(self.packed)

    def replace(self, **changes):
        """A copy with ``changes``; every design step (e.g. a head swing, a designed filter) is
        re-derived from the new parameters.

        Parameters
        ----------
        **changes
            New values of dataclass fields, by name.

        Returns
        -------
        KernelController
            Of the same class.
        """
        return dataclasses.replace(self, **changes)

    # -- state layout ---------------------------------------------------------------------
    base_state_names: tuple[str, ...] = ()

    @property
    def state_names(self) -> tuple[str, ...]:  # type: ignore[override]
        C = self.packed
        names = self.base_state_names
        names += ("path_s",) if C[K.TRACKED] else ()
        names += ("los_integral",) if C[K.GUIDE] == 1.0 else ()
        names += CurrentObserverGuidance.state_names if C[K.GUIDE] == 2.0 else ()
        names += tuple(SpeedRegulator.state_names) if C[K.SPEED] else ()
        n_dob = int(C[K.N_DOB])
        names += tuple(f"dob_{i}" for i in range(1, n_dob)) + (("dob_head",) if n_dob else ())
        return names

    @property
    def speed_loop(self) -> bool:
        return bool(self.packed[K.SPEED])

    # -- evaluation -----------------------------------------------------------------------
    def _run(self, t, x, xdot, z, proj, pl):
        n = self.model.n_links
        nq = n + 2
        s = np.concatenate([x, xdot, z]).astype(np.float64)
        W = make_work(n)
        W[ROW_BETA, : n - 1] = pl[3]
        D = np.zeros(K.N_DIAG)
        out = np.zeros(len(z))
        proj = self.guidance.previewed(proj)
        status = K.control_law(float(t), s, nq, self._kernel_C, proj, float(pl[0]), float(pl[1]),
                               float(pl[2]), W, D, out, 0)  # fmt: skip
        return status, W, D, out

    def initial_state(self, x0, xdot0):
        """Controller states at ``t = 0``: offset and gait phase zero, the reference filter at
        rest on the initial LOS angle (taken on the branch nearest the head angle), the arc
        length from a global projection, the speed loop at rest at its first command.

        Parameters
        ----------
        x0 : array_like, shape (N+2,)
            Initial plant state ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot0 : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (n_states,)
            ``z0``, in the order of :attr:`state_names`.
        """
        x0 = np.asarray(x0, dtype=float)
        xdot0 = np.asarray(xdot0, dtype=float)
        n = self.model.n_links
        C = self._kernel_C
        z = np.zeros(len(self.state_names))
        proj = self.guidance.path.project(x0[n : n + 2])  # global: the start picks the branch
        if C[K.TRACKED]:
            z[_z_index(K.hint_index, C)] = proj.s
        if C[K.SPEED]:  # filters at rest, no integral, omega at its command (the observer follows)
            z[self.state_names.index("omega")] = K.speed_command(0.0, C, 0.0, 0.0)[3]
        if C[K.KIND] == K.VHC:
            z[3] = x0[n - 1]  # anchor: the LOS angle's branch nearest the head angle
        pl = (0.0, 0.0, 0.0, np.ones(n - 1))  # angles only: no model needed
        _, _, D, _ = self._run(0.0, x0, np.zeros_like(xdot0), z, proj, pl)
        if C[K.KIND] == K.VHC:
            z[3] = D[K.D_LOS_ANGLE]
            z[4] = 0.0
        io = _z_index(K.observer_index, C)
        if io >= 0:
            z[io : io + K.N_OBSERVER] = observer_initial_state(self.guidance, xdot0, n)
        n_dob = int(C[K.N_DOB])
        if n_dob:  # the observer starts with no disturbance estimated: zeta = -L * velocity
            z[len(z) - n_dob :] = -C[K.DOB_GAIN] * np.append(xdot0[: n - 1], xdot0[n - 1])
        return z

    def project(self, x, z):
        """Projection of the CM of ``x`` on the path, from the tracked arc length in ``z``.

        Parameters
        ----------
        x : array_like, shape (N+2,)
            Plant state; ``x[N:N+2]`` is the CM, m.
        z : array_like, shape (n_states,)
            Controller states (the hint ``path_s`` when the path is tracked).

        Returns
        -------
        Projection
        """
        n = self.model.n_links
        i = _z_index(K.hint_index, self._kernel_C)
        return self.guidance.path.project(
            np.asarray(x, dtype=float)[n : n + 2], None if i < 0 else float(z[i])
        )

    def evaluate(self, t, x, xdot, z, *, model=None):
        """Torques, state derivatives and outputs at one instant.

        ``model`` (default: the controller's own :class:`~snakepath.model.SnakeRobot`) supplies
        the partial linearization and eq. (24): pass its compiled twin
        (:class:`~snakepath.model.kernels.FastModel`) for speed; the law is the same.

        Parameters
        ----------
        t : float
            Time, s.
        x : array_like, shape (N+2,)
            Plant state ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        z : array_like, shape (n_states,)
            Controller states, in the order of :attr:`state_names`.
        model : SnakeRobot or FastModel, optional
            The model whose partial linearization (25-26) and linearizing torque (24) the law
            uses (default: :attr:`model`).

        Returns
        -------
        ControlOutput
            ``tau`` (shape (N-1,), N m): eq. (24) for the law's joint inputs ``vartheta`` (52);
            ``zdot`` (shape (n_states,)); the outputs ``y``, ``ydot`` (shape (N,)) of (47) and
            (49); ``cross_track`` (m), ``los_angle`` (rad, eq. 44) and ``path_s`` (m); and
            ``extras`` (``phi0_ddot`` of (58), ``beta_sum`` for the VHC laws, ``v_ref`` with a
            speed loop, ...).

        Raises
        ------
        ControllerError
            Where the law is undefined: ``sum(beta) = 0`` in eq. (58), or a singular offset
            equation.
        """
        if self.packed[K.GUIDE] == K.GUIDES["current_observer"]:
            raise ControllerError(
                "the current observer runs in the compiled water loop only (it needs the fluid model's "
                "CM acceleration in the estimated current)"
            )
        x = np.asarray(x, dtype=float)
        xdot = np.asarray(xdot, dtype=float)
        z = np.asarray(z, dtype=float)
        n = self.model.n_links
        model = self.model if model is None else model
        pl = model.partial_linearization(x, xdot)
        status, W, D, zdot = self._run(t, x, xdot, z, self.project(x, z), pl)
        if status != K.OK:
            value = D[K.D_BETA_SUM] if status == K.BETA_VANISHED else D[K.D_DENOM]
            raise ControllerError(STATUS_MESSAGES[status].format(value))
        tau = model.linearizing_torque(x, xdot, W[ROW_VARTHETA, : n - 1].copy())
        extras = {
            "phi0_ddot": D[K.D_PHI0_DDOT], "phi_0": D[K.D_PHI0], "dphi_0": D[K.D_DPHI0],
            "head_reference": D[K.D_HEAD_REF], "path_rate": D[K.D_PATH_RATE], "omega": D[K.D_OMEGA],
            "shape_saturated": D[K.D_SHAPE_SATURATED],
        }  # fmt: skip
        if self.packed[K.KIND] == K.VHC:
            extras["beta_sum"] = D[K.D_BETA_SUM]
        if self.packed[K.SPEED]:
            extras["v_ref"] = D[K.D_V_REF]
        return ControlOutput(
            tau=tau, zdot=zdot, y=W[K.ROW_Y, :n].copy(), ydot=W[K.ROW_YD, :n].copy(),
            cross_track=float(D[K.D_CROSS_TRACK]), los_angle=float(D[K.D_LOS_ANGLE]),
            path_s=float(D[K.D_PATH_S]), extras=extras,
        )  # fmt: skip


def check_shape_limit(shape_limit, gait):
    """``shape_limit`` as a float (or None), or ``ValueError`` when it cannot hold the gait.

    Parameters
    ----------
    shape_limit : float or None
        Bound on the commanded joint angles, rad, in ``(alpha, pi]``.
    gait : Serpenoid
        The gait whose amplitude ``alpha`` the bound must exceed.

    Returns
    -------
    float or None
    """
    if shape_limit is None:
        return None
    v = float(shape_limit)
    if not (math.isfinite(v) and abs(gait.amplitude) < v <= math.pi):
        raise ValueError(
            f"shape_limit must be in (|gait amplitude|, pi] = ({abs(gait.amplitude):.6g}, {math.pi:.6g}] rad "
            f"(got {v}): the commanded joint angles S_i + phi_0 must fit inside it"
        )
    return v
