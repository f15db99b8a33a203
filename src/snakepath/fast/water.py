"""The compiled closed loop for a swimming plant (:mod:`snakepath.model.water_kernels`).

:func:`water_closed_loop_rhs` is :func:`snakepath.fast.loop.closed_loop_rhs` with the water
kernels in place of the ground ones: the partial linearization and eq. (24) of the controller's
model (a fluid model, or a ground model with viscous friction packed in the same layout), the
same shared control law (:func:`snakepath.control.kernels.control_law`), and the swimming plant.
:class:`WaterLoop` has the interface of :class:`snakepath.fast.CompiledLoop`, so
:func:`snakepath.sim.compiled.simulate_compiled` runs it unchanged.
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel, specialize
from ..control import kernels as K
from ..control.base import UnsupportedByKernels
from ..control.kernels import guidance_projection
from ..control.law import KernelController
from ..model.water import is_underwater
from ..model.water_kernels import (
    make_water_work,
    pack_water,
    supports_water,
    water_fd,
    water_fd_after_kin,
    water_lt_after,
    water_pl,
)
from ..model.water_packing import _VX, _VY
from ..paths import packable
from .driver import LoopDriver
from .loop import D_MAX_STATE, OK, guard, make_outputs_kernel


def why_not_water(plant, controller, options=None) -> str | None:
    """Why the compiled water loop cannot run this closed loop, or None when it can.

    Parameters
    ----------
    plant : SnakeRobot
        The simulated robot (normally an :class:`~snakepath.model.water.UnderwaterSnake`).
    controller : Controller
        A built-in controller whose model packs for the water kernels.
    options : SolverOptions, optional
        Only ``method`` matters (DOP853 only).

    Returns
    -------
    str or None
        One sentence naming the part that is not compiled.
    """
    method = getattr(options, "method", "DOP853")
    if method != "DOP853":
        return f"method {method!r}: the compiled engine integrates with DOP853 only"
    if not supports_water(plant):
        return "the plant's friction law has no packed water form (viscous friction or none only)"
    if (
        not isinstance(controller, KernelController)
        or type(controller).evaluate is not KernelController.evaluate
    ):
        return f"controller {type(controller).__name__} is written in Python (its own evaluate())"
    if not supports_water(controller.model):
        return "the controller model's friction law has no packed water form (viscous friction or none only)"
    if controller.model.n_links != plant.n_links:
        return "the controller model and the plant have different numbers of links"
    try:
        controller.packed  # noqa: B018 - packing is the check
    except UnsupportedByKernels as exc:
        return str(exc)
    if not packable(controller.guidance.path):
        return f"path {type(controller.guidance.path).__name__} is written in Python (no packed form)"
    return None


def uses_water(plant, controller) -> bool:
    """True when the plant or the controller's model swims.

    Parameters
    ----------
    plant : SnakeRobot
        The simulated robot.
    controller : Controller
        The controller (its ``model``, if any).

    Returns
    -------
    bool
    """
    return is_underwater(plant) or is_underwater(getattr(controller, "model", None))


@kernel
def water_closed_loop_rhs(t, s, pp, pc, C, P, W, D, out):
    """``out = s'`` of a swimming plant + controller; returns a status code (0 = fine).

    Parameters
    ----------
    t : float
        Time, s.
    s : ndarray, shape (2 (N+2) + n_z,)
        Closed-loop state ``[x, xdot, z]``.
    pp, pc : ndarray
        Packed water parameters of the plant and of the controller's model
        (:func:`~snakepath.model.water_kernels.pack_water`).
    C : ndarray
        Packed controller.
    P : ndarray
        Packed path.
    W : ndarray
        :func:`~snakepath.model.water_kernels.make_water_work`; overwritten.
    D : ndarray, shape (N_D,)
        Diagnostics, then ``D[D_MAX_STATE]`` (read).
    out : ndarray
        Receives ``s'``, all NaN on failure.

    Returns
    -------
    int
        A status code of :mod:`snakepath.fast.loop`.
    """
    nq = (s.shape[0] - K.n_states(C)) // 2
    n = nq - 2
    st = guard(s, nq, D[D_MAX_STATE])
    if st != OK:
        out[:] = np.nan
        return st
    hint = K.hint_index(C)
    z0 = 2 * nq
    tracked = hint >= 0
    proj = guidance_projection(P, C, s[n], s[n + 1], s[z0 + hint] if tracked else 0.0, tracked)
    io = K.observer_index(C)
    pm = pc
    if io >= 0:  # the current observer: the controller's model in the estimated current
        pm = pc.copy()
        pm[_VX] = s[z0 + io + 2]
        pm[_VY] = s[z0 + io + 3]
    f_theta, f_x, f_y = water_pl(s, 0, s, nq, n, pm, W)
    st = K.control_law(t, s, nq, C, proj, f_theta, f_x, f_y, W, D, out, z0)
    if st != OK:
        out[:] = np.nan
        return st
    _, ax, ay = water_lt_after(W, n, pm)
    if io >= 0:
        K.observer_rates(C, s, nq, z0 + io, ax, ay, D[K.D_HEAD_REF], out, z0 + io)
    for i in range(nq):
        out[i] = s[nq + i]
    water_fd_after_kin(s, nq, n, pp, W, out, nq)  # on water_pl's link angles: the same numbers
    return OK


#: the outputs of the water loop at every sample (:func:`~.loop.make_outputs_kernel`)
water_outputs_kernel = make_outputs_kernel(water_closed_loop_rhs, "water_outputs_kernel")

#: the ground kernels and the water kernels that :func:`for_water` puts in their place
WATER_KERNELS = {"closed_loop_rhs": water_closed_loop_rhs, "forward_dynamics_rows": water_fd}


def for_water(k):
    """``k`` with the ground loop and forward dynamics swapped for the water ones, down its calls
    (:func:`~snakepath._jit.specialize`): the held-torque plant and the sampled loop's ticks
    of :mod:`snakepath.fast.sampled`, for a swimming plant packed by
    :func:`~snakepath.model.water_kernels.pack_water`.

    Parameters
    ----------
    k : Kernel
        A kernel that calls :func:`~snakepath.fast.loop.closed_loop_rhs` or
        :func:`~snakepath.model.kernels.forward_dynamics_rows` (directly or further down).

    Returns
    -------
    Kernel
    """
    return specialize(k, WATER_KERNELS, "water")


class WaterLoop(LoopDriver):
    """Swimming plant + controller packed for :func:`water_closed_loop_rhs`; the interface of
    :class:`snakepath.fast.CompiledLoop` (the shared driver, :class:`~.driver.LoopDriver`).

    Parameters
    ----------
    plant : UnderwaterSnake
        The swimming plant.
    controller : KernelController
        :func:`why_not_water` must return None for the pair.
    max_state : float
        Divergence guard on the joint angles and velocities.
    checked : bool
        :func:`why_not_water` already returned None for the pair.
    """

    rhs_kernel = water_closed_loop_rhs
    outputs_kernel = water_outputs_kernel

    def __init__(self, plant, controller, max_state: float = 1e6, *, checked: bool = False):
        reason = None if checked else why_not_water(plant, controller)
        if reason is not None:
            raise TypeError(f"cannot compile this closed loop: {reason}")
        self._pack(plant, controller, max_state, pack_water, make_water_work)

    def integrate(self, s0, t_final, t_eval, *args, switches=(), **kwargs):
        """:meth:`~.driver.LoopDriver.integrate`, without changes of ground.

        Parameters
        ----------
        s0 : array_like, shape (n_states,)
            Initial closed-loop state.
        t_final : float
            End time, s.
        t_eval : array_like, shape (T,)
            Sample times, s.
        *args
            ``rtol, atol, max_step``.
        switches : sequence
            Must be empty (no change of ground in the water).
        **kwargs
            ``max_steps``, ``after_chunk``.

        Returns
        -------
        tuple
            As :meth:`~.driver.LoopDriver.integrate`.
        """
        if switches:
            raise TypeError(
                "a change of ground ([terrain] friction_steps) has no meaning for a swimming plant"
            )
        return super().integrate(s0, t_final, t_eval, *args, **kwargs)
