"""The compiled closed loop: plant kernels + path kernels + the shared control law, fused.

:func:`closed_loop_rhs` is the right-hand side ``s' = f(t, s)`` for ``s = [x, xdot, z]`` of
any built-in controller on any built-in path: it projects the CM on the path
(:func:`snakepath.control.kernels.guidance_projection`, from the tracked arc length when the
path needs one), takes the partial linearization of the controller's model (eq. 26-30,
:mod:`snakepath.model.kernels`), runs :func:`snakepath.control.kernels.control_law` - the same
function the readable engine runs - turns its ``vartheta`` into torques through eq. (24) of the
controller's model and the torques into accelerations through the plant (eq. 11). Nothing of
the control law is written here. The plant's accelerations reuse the link angles of the partial
linearization, and its friction forces too when the plant's packed parameters equal the model's
(the default; :func:`~snakepath.model.kernels.plant_after_model_rows`): Coulomb ground's
``tanh`` terms are evaluated once per call, not twice.

Arguments: the plant's packed parameters ``pp`` and the controller model's ``pc``
(:func:`~snakepath.model.kernels.pack_robot`), the packed controller ``C``
(``controller.pack()``), the packed path ``P`` (``path.pack()``), a work array ``W``
(:func:`~snakepath.model.kernels.make_work`) and ``D`` of :data:`N_D` entries: the
control law's diagnostics, then ``D[D_MAX_STATE]`` (the divergence guard, set by the caller).

Divergence guard (on entry, like the readable engine): every entry of ``s`` finite, and the
quantities that can diverge - the joint angles and every velocity - below ``D[D_MAX_STATE]``
in magnitude. The gait phase, the arc length, the head angle and the absolute position are
never counted (they grow or wrap legitimately).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import Direct, copy_function, kernel
from ..control import kernels as K
from ..control.kernels import guidance_projection
from ..model.kernels import (
    ROW_TAU,
    linearizing_torques_rows,
    partial_linearization_rows,
    plant_after_model_rows,
)
from ..ode.dop853 import bind_rhs

#: status codes of the closed loop (0 = fine; the control law's codes pass through)
OK, NOT_FINITE, TOO_LARGE, BETA_VANISHED, STEP_TOO_SMALL, OFFSET_SINGULAR = 0, 1, 2, 3, 4, 5
D_MAX_STATE = K.N_DIAG
#: ``D[D_FN + FN_*]``: the addresses of the kernels :func:`native_rhs` calls by address
D_FN = K.N_DIAG + 4
FN_LINEARIZE, FN_LAW, FN_TORQUES, FN_PLANT = range(4)
N_D = D_FN + 4


# The calls of closed_loop_rhs, each given an address first: closed_loop_rhs calls the kernels
# themselves (Direct: the address unused), native_rhs the compiled code at the address.
_linearize = Direct(partial_linearization_rows)
_law = Direct(K.control_law)
_torques = Direct(linearizing_torques_rows)
_plant = Direct(plant_after_model_rows)


@kernel
def guard(s, nq, limit):
    """0, ``NOT_FINITE`` or ``TOO_LARGE`` (joint angles and velocities only; see module).

    Parameters
    ----------
    s : ndarray, shape (2 (N+2) + n_z,)
        Closed-loop state ``[x, xdot, z]``.
    nq : int
        ``N + 2``, the length of ``x``.
    limit : float
        Bound on the joint angles (rad) and on every velocity (rad/s, m/s).

    Returns
    -------
    int
        ``OK`` (0), ``NOT_FINITE`` or ``TOO_LARGE``.
    """
    n = nq - 2
    for i in range(s.shape[0]):
        if not abs(s[i]) < math.inf:
            return NOT_FINITE
    for i in range(n - 1):
        if abs(s[i]) > limit:
            return TOO_LARGE
    for i in range(nq, 2 * nq):
        if abs(s[i]) > limit:
            return TOO_LARGE
    return OK


@kernel
def closed_loop_rhs(t, s, pp, pc, C, P, W, D, out):
    """``out = s'`` of plant + controller; returns a status code (0 = fine; NaN on failure).

    Parameters
    ----------
    t : float
        Time, s.
    s : ndarray, shape (2 (N+2) + n_z,)
        Closed-loop state ``[x, xdot, z]``: ``x = [q_1 .. q_{N-1}, theta_N, p_x, p_y]`` (rad,
        m), ``xdot`` (rad/s, m/s), ``n_z`` controller states
        (:func:`snakepath.control.kernels.n_states`).
    pp, pc : ndarray
        Packed parameters of the plant and of the controller's model
        (:func:`~snakepath.model.kernels.pack_robot`).
    C : ndarray
        Packed controller (``controller.pack()``, layout in :mod:`snakepath.control.kernels`).
    P : ndarray
        Packed path (``path.pack()``, :mod:`snakepath.paths.kernels`).
    W : ndarray, shape (N_WORK, N+2)
        Scratch (:func:`~snakepath.model.kernels.make_work`); overwritten.
    D : ndarray, shape (N_D,)
        The control law's diagnostics (written), then ``D[D_MAX_STATE]`` (read).
    out : ndarray, shape (2 (N+2) + n_z,)
        Receives ``s' = [xdot, xddot (eq. 11), zdot]``, all NaN on failure.

    Returns
    -------
    int
        ``OK``, ``NOT_FINITE``, ``TOO_LARGE``, ``BETA_VANISHED`` (eq. 58 undefined) or
        ``OFFSET_SINGULAR``.
    """
    nq = (s.shape[0] - K.n_states(C)) // 2
    n = nq - 2
    st = guard(s, nq, D[D_MAX_STATE])
    if st != OK:
        out[:] = np.nan
        return st
    hint = K.hint_index(C)
    z0 = 2 * nq
    tracked = hint >= 0  # a run-time flag: one compiled projection for both cases
    proj = guidance_projection(P, C, s[n], s[n + 1], s[z0 + hint] if tracked else 0.0, tracked)
    f_theta, f_x, f_y = _linearize(int(D[D_FN + FN_LINEARIZE]), s, 0, s, nq, n, pc, W)
    st = _law(int(D[D_FN + FN_LAW]), t, s, nq, C, proj, f_theta, f_x, f_y, W, D, out, z0)
    if st != OK:
        out[:] = np.nan
        return st
    _torques(
        int(D[D_FN + FN_TORQUES]), W, n, pc
    )  # torques of eq. (24) of the controller's model into W[ROW_TAU]
    for i in range(nq):
        out[i] = s[nq + i]
    # the plant, eq. (11), on the kinematics (and, when the plant is the model, the friction) of the
    # partial linearization above: to the bit what forward_dynamics_rows(s, 0, s, nq, n, pp, ...) gives
    _plant(int(D[D_FN + FN_PLANT]), s, nq, n, pp, pc, W, out, nq)
    return OK


#: return types of the kernels native_rhs calls by address
_RESTYPES = {"_linearize": "UniTuple(float64, 3)", "_law": "int64", "_torques": "none", "_plant": "none"}
_NATIVE: list = []


def native_rhs():
    """:func:`closed_loop_rhs` calling the partial linearization, the control law, the
    linearizing torques and the plant through the addresses in ``D[D_FN:]``
    (:func:`snakepath._jit.call_native`, :func:`native_calls`): it compiles without their
    code, and they compile once each, on their own.

    Returns
    -------
    Kernel
        ``rhs(t, s, pp, pc, C, P, W, D, out) -> status``, as :func:`closed_loop_rhs`.
    """
    if not _NATIVE:
        from .._jit import call_native

        f = closed_loop_rhs.py_func
        glob = {**f.__globals__, **{name: call_native(r) for name, r in _RESTYPES.items()}}
        _NATIVE.append(kernel(copy_function(f, glob, "closed_loop_rhs_native")))
    return _NATIVE[0]


def native_calls(s, pp, pc, C, P, W, D) -> list:
    """The kernels :func:`native_rhs` calls by address, each with example arguments of its call
    and its return type, in the order of the ``FN_*`` indices.

    Parameters
    ----------
    s : ndarray
        A closed-loop state (its type only).
    pp, pc, C, P : ndarray
        The loop's packed plant, model, controller and path.
    W, D : ndarray
        Its work and diagnostics arrays.

    Returns
    -------
    list of (Kernel, tuple, str)
    """
    from .._jit import _numba

    zero, i = _numba().types.literal(0), 0
    proj = (0.0,) * 7
    return [
        (partial_linearization_rows, (s, zero, s, i, i, pc, W), _RESTYPES["_linearize"]),
        (K.control_law, (0.0, s, i, C, proj, 0.0, 0.0, 0.0, W, D, s, i), _RESTYPES["_law"]),
        (linearizing_torques_rows, (W, i, pc), _RESTYPES["_torques"]),
        (plant_after_model_rows, (s, i, i, pp, pc, W, s, i), _RESTYPES["_plant"]),
    ]


_OUTPUTS: dict = {}


def _outputs_template(
    t, S, pp, pc, C, P, W, tau, y, ydot, e, los, path_s, v_ref, fn=0, D0=None
):  # pragma: no cover
    """Controller outputs at every sample ``S[k]`` (the arrays of :class:`snakepath.sim.Result`),
    NaN where the controller is undefined or the state not finite.

    Parameters
    ----------
    t : ndarray, shape (T,)
        Sample times, s.
    S : ndarray, shape (T, 2 (N+2) + n_z)
        Closed-loop states ``[x, xdot, z]`` at ``t``.
    pp, pc : ndarray
        Packed parameters of the plant and of the controller's model.
    C : ndarray
        Packed controller (``controller.pack()``, layout in :mod:`snakepath.control.kernels`).
    P : ndarray
        Packed path (``path.pack()``, :mod:`snakepath.paths.kernels`).
    W : ndarray
        Scratch of the loop's kernels; overwritten.
    tau : ndarray, shape (T, N-1)
        Receives the joint torques, N m.
    y, ydot : ndarray, shape (T, N)
        Receive the constraint errors (eq. 47) and their rates (eq. 49), rad and rad/s.
    e : ndarray, shape (T,)
        Receives the cross-track error, m.
    los : ndarray, shape (T,)
        Receives the guidance angle (eq. 44 or integral LOS), rad.
    path_s : ndarray, shape (T,)
        Receives the arc length of the CM's projection, m.
    v_ref : ndarray, shape (T,)
        Receives the commanded speed, m/s.
    fn : int
        Address of the compiled right-hand side (:func:`make_outputs_kernel` with ``rhs=None``).
    D0 : ndarray, optional
        The loop's diagnostics array: its addresses ``D0[D_FN:]`` are passed on to the
        right-hand side (:func:`native_rhs`).
    """
    T, nc = S.shape
    nq = (nc - K.n_states(C)) // 2
    n = nq - 2
    out = np.empty(nc)
    D = np.zeros(N_D)
    if D0 is not None:  # the addresses of the kernels the right-hand side calls (native_rhs)
        for i in range(D_FN, N_D):
            D[i] = D0[i]
    D[D_MAX_STATE] = np.inf
    for k in range(T):
        st = rhs(fn, t[k], S[k], pp, pc, C, P, W, D, out)  # noqa: F821 - bound by make_outputs_kernel
        if st != OK:
            tau[k, :] = np.nan
            y[k, :] = np.nan
            ydot[k, :] = np.nan
            e[k] = np.nan
            los[k] = np.nan
            path_s[k] = np.nan
            v_ref[k] = np.nan
            continue
        for i in range(n - 1):
            tau[k, i] = W[ROW_TAU, i]
        for i in range(n):
            y[k, i] = W[K.ROW_Y, i]
            ydot[k, i] = W[K.ROW_YD, i]
        e[k] = D[K.D_CROSS_TRACK]
        los[k] = D[K.D_LOS_ANGLE]
        path_s[k] = D[K.D_PATH_S]
        v_ref[k] = D[K.D_V_REF]


def make_outputs_kernel(rhs, name: str):
    """The outputs kernel of a closed loop: ``outputs(t, S, pp, pc, C, P, W, tau, y, ydot, e,
    los, path_s, v_ref)`` evaluates ``rhs`` at every sample ``S[k]`` and writes the controller's
    outputs (torques, constraint errors and rates, cross-track error, guidance angle, arc
    length, commanded speed), NaN where the controller is undefined or the state not finite.

    Parameters
    ----------
    rhs : numba dispatcher or None
        ``rhs(t, s, pp, pc, C, P, W, D, out) -> status`` (:func:`snakepath.fast.loop.closed_loop_rhs`);
        None: the kernel takes the address of the compiled right-hand side as a last argument
        ``fn`` (:func:`snakepath._jit.native_address`), one kernel for every right-hand side
        that does not contain its code (:func:`snakepath._jit.call_native`).
    name : str
        Name of the compiled kernel (one per ``rhs``, cached on disk).

    Returns
    -------
    numba dispatcher
    """
    if name not in _OUTPUTS:
        _OUTPUTS[name] = kernel(bind_rhs(_outputs_template, globals(), rhs, name))
    return _OUTPUTS[name]


#: the outputs of the ground loop at every sample (:func:`make_outputs_kernel`)
outputs_kernel = make_outputs_kernel(closed_loop_rhs, "outputs_kernel")
