"""Compiled (Numba) underwater dynamics, equal to :mod:`snakepath.model.water` to round-off.

The fluid model has no block-diagonal mass matrix (the anisotropic added mass couples the CM to
the angles), but each link stays a rigid body with its own inertia (``m I + R_i A R_i^T`` and
``J + lambda_1``), so everything the loops call is O(N):

* the forward dynamics :func:`water_fd`, Newton-Euler per link with the joint reaction forces
  and the block-tridiagonal elimination of :func:`~snakepath.model.kernels.forward_dynamics_rows`;
* the bias ``h_w``: every link's inertial and fluid force
  ``F_i = (m I + A_i) c_i + R_i (gyroscopic + drag)`` generalized by ``l u_j . (K^T F)_j``
  (the prefix sums of :mod:`snakepath.model.kernels`), since the body's own Coriolis terms are
  ``sum_i J_i^T m c_i`` too;
* the partial linearization :func:`water_pl` and the torques of eq. (24)
  :func:`water_lt_after`, from products ``M_w v`` (:func:`_wmv`): three for the last rows of
  ``M_w``, one for the torques.

:func:`water_mass_bias_kernel` gives ``M_w`` column by column from the same products (O(N^2)).
The dense build of ``M_w`` and the Cholesky solve remain in :mod:`snakepath.model.water_dense`,
the references the recursions are tested and timed against.

Parameters are packed in one float array (:func:`pack_water`)::

    p = [m, l, J, mu_t, mu_n, lambda_1, c_t, c_n, c_t2, c_n2, lambda_2, lambda_3, V_x, V_y, munk]

A ground robot with viscous friction (or none) packs to the same layout with zero added mass
(the reduction the tests check), so a controller may carry the ground model on a swimming plant.

The work array is :func:`make_water_work`: the ``N_WORK`` rows of the ground kernels (the
closed loop's rows keep their meaning: ``h`` in ``_H``, ``beta`` in ``_BETA``, ``vartheta`` in
``_VAR``, torques in ``_TAU``) plus ``2 (N+2)`` rows: the last three rows of the controller
model's ``M_w`` (:func:`water_pl`), or the dense matrices of the reference kernels
(:mod:`snakepath.model.water_dense`).
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel
from .chain_steps import _back, _eliminate, _inverse2, _times2
from .compiled import FastModel
from .kernels import (
    _C,
    _DTH,
    _F1,
    _F2,
    _FX,
    _FY,
    _H,
    _MV,
    _Q,
    _S,
    _T1,
    _T2,
    _T3,
    _T4,
    _T5,
    _T6,
    _TV,
    _V,
    _k2,
    _kin,
    _kt2,
)
from .kernels import ROW_BETA as _BETA
from .kernels import ROW_TAU as _TAU
from .kernels import ROW_VARTHETA as _VAR
from .water_packing import (
    _CN,
    _CN2,
    _CT,
    _CT2,
    _J,
    _L,
    _LAM1,
    _LAM2,
    _LAM3,
    _M,
    _MUN,
    _MUNK,
    _MUT,
    _VX,
    _VY,
    M_CONTROLLER,
    make_water_work,
    pack_water,
)
from .water_packing import N_WATER_PARAMS as N_WATER_PARAMS
from .water_packing import supports_water as supports_water

_jit = kernel()


@kernel(inline="always")
def _fluid_terms(c, s, wx, wy, dth, p):
    """The fluid's force on a link less its added-mass term, in the link frame, and its torque.

    ``(g_t, g_n) = theta_dot (mu_t - mu_n) (u_n, u_t) + f`` (the turning of the fluid impulse
    plus the drag :func:`~snakepath.model.water.link_drag`; the force on the link is
    ``-R_i (g_t, g_n)``) and the torque ``lambda_2 theta_dot + lambda_3 theta_dot |theta_dot|``
    less the Munk moment (the torque on the link is minus it), for the link at angle ``(c, s)``
    moving at ``(w_x, w_y)`` relative to the current and turning at ``dth``.
    """
    ut = c * wx + s * wy
    un = -s * wx + c * wy
    dm = p[_MUT] - p[_MUN]
    gt = dth * dm * un + p[_CT] * ut + p[_CT2] * ut * abs(ut)
    gn = dth * dm * ut + p[_CN] * un + p[_CN2] * un * abs(un)
    tq = p[_LAM2] * dth + p[_LAM3] * dth * abs(dth)
    if p[_MUNK] != 0.0:
        tq -= dm * ut * un
    return gt, gn, tq


@_jit
def _wbias(xd, xdo, n, p, W):
    """``h_w`` into ``W[_H]``, after :func:`_kin`."""
    m, l = p[_M], p[_L]
    mut, mun = p[_MUT], p[_MUN]
    # -- bias: link forces F_i, generalized by l u_j . (K^T F)_j and sum F_i -----------------
    for i in range(n):
        w = W[_DTH, i] * W[_DTH, i]
        W[_T1, i] = W[_C, i] * w
        W[_T2, i] = W[_S, i] * w
        W[_T3, i] = W[_S, i] * W[_DTH, i]
        W[_T4, i] = W[_C, i] * W[_DTH, i]
    _k2(W, _T1, _T2, _FX, _FY, n)  # scratch: K (c w), K (s w)
    for i in range(n):
        W[_T1, i] = -l * W[_FX, i]  # centripetal c_i
        W[_T2, i] = -l * W[_FY, i]
    _k2(W, _T3, _T4, _FX, _FY, n)
    pxd, pyd = xd[xdo + n], xd[xdo + n + 1]
    vx_c, vy_c = p[_VX], p[_VY]
    for i in range(n):
        c, s = W[_C, i], W[_S, i]
        wx = pxd - l * W[_FX, i] - vx_c  # velocity relative to the current (eq. 4-5)
        wy = pyd + l * W[_FY, i] - vy_c
        cx, cy = W[_T1, i], W[_T2, i]
        cpt = c * cx + s * cy  # centripetal acceleration in the link frame
        cpn = -s * cx + c * cy
        gt, gn, tq = _fluid_terms(c, s, wx, wy, W[_DTH, i], p)
        ft = (m + mut) * cpt + gt
        fn = (m + mun) * cpn + gn
        W[_T3, i] = c * ft - s * fn
        W[_T4, i] = s * ft + c * fn
        W[_T1, i] = tq
    _kt2(W, _T3, _T4, _FX, _FY, n)
    acc = 0.0
    sx = 0.0
    sy = 0.0
    for i in range(n):
        acc += l * (-W[_S, i] * W[_FX, i] + W[_C, i] * W[_FY, i]) + W[_T1, i]
        W[_H, i] = acc  # T^T: cumulative sum
        sx += W[_T3, i]
        sy += W[_T4, i]
    W[_H, n] = sx
    W[_H, n + 1] = sy


@_jit
def _inv3(W, r, c):
    """The inverse of the symmetric 3 x 3 block ``W[r : r+3, c : c+3]`` (m22), as 6 floats."""
    a = W[r, c]
    b = W[r, c + 1]
    cc = W[r, c + 2]
    d = W[r + 1, c + 1]
    e = W[r + 1, c + 2]
    f = W[r + 2, c + 2]
    A = d * f - e * e
    B = cc * e - b * f
    C = b * e - cc * d
    det = a * A + b * B + cc * C
    return A / det, B / det, C / det, (a * f - cc * cc) / det, (b * cc - a * e) / det, (a * d - b * b) / det


@_jit
def _wmv(W, n, p):
    """``W[_MV, :N+2] = M_w W[_V, :N+2]`` in O(N), after :func:`_kin` (rows ``C``, ``S``).

    ``M_w v = sum_i J_i^T (m I + A_i) J_i v + T^T (J + lambda_1) T v``: the link rates
    ``omega = T v``, the link velocities ``J_i v`` (eq. 4-5), their momenta, generalized as in
    :func:`_wbias`. Uses rows ``F1, F2, T5, T6, TV``.
    """
    m, l = p[_M], p[_L]
    mt, mn = m + p[_MUT], m + p[_MUN]
    jw = p[_J] + p[_LAM1]
    acc = 0.0
    for i in range(n - 1, -1, -1):
        acc += W[_V, i]
        W[_TV, i] = acc
        W[_F1, i] = W[_S, i] * acc
        W[_F2, i] = W[_C, i] * acc
    _k2(W, _F1, _F2, _T5, _T6, n)
    vx, vy = W[_V, n], W[_V, n + 1]
    sx = 0.0
    sy = 0.0
    for i in range(n):
        c, s = W[_C, i], W[_S, i]
        wx = vx - l * W[_T5, i]
        wy = vy + l * W[_T6, i]
        ft = mt * (c * wx + s * wy)
        fn = mn * (-s * wx + c * wy)
        fx = c * ft - s * fn
        fy = s * ft + c * fn
        W[_F1, i] = fx
        W[_F2, i] = fy
        sx += fx
        sy += fy
    _kt2(W, _F1, _F2, _T5, _T6, n)
    acc = 0.0
    for i in range(n):
        acc += l * (-W[_S, i] * W[_T5, i] + W[_C, i] * W[_T6, i]) + jw * W[_TV, i]
        W[_MV, i] = acc  # T^T: cumulative sum
    W[_MV, n] = sx
    W[_MV, n + 1] = sy


@_jit
def water_pl(x, xo, xd, xdo, n, p, W):
    """Partial linearization (eq. 26-30) of the water model in O(N): returns ``f_theta, f_x,
    f_y``; ``beta`` into ``W[_BETA]``; leaves the last three rows of ``M_w`` (``[m21, m22]``,
    three products ``M_w e_k`` by symmetry) in the controller rows and ``h_w`` in ``W[_H]``.

    Parameters
    ----------
    x, xd : ndarray
        Arrays holding the state at ``xo`` and its derivative at ``xdo``.
    xo, xdo : int
        Offsets.
    n : int
        Number of links.
    p : ndarray
        :func:`pack_water`.
    W : ndarray
        :func:`make_water_work`.

    Returns
    -------
    f_theta, f_x, f_y : float
        ``-m22^{-1} h2``.
    """
    base = M_CONTROLLER
    _kin(x, xo, xd, xdo, n, W)
    _wbias(xd, xdo, n, p, W)
    o = n - 1
    for r in range(3):
        for i in range(n + 2):
            W[_V, i] = 0.0
        W[_V, o + r] = 1.0
        _wmv(W, n, p)
        for i in range(n + 2):
            W[base + r, i] = W[_MV, i]
    i00, i01, i02, i11, i12, i22 = _inv3(W, base, o)
    for j in range(n - 1):
        r0, r1, r2 = W[base, j], W[base + 1, j], W[base + 2, j]
        W[_BETA, j] = -(i00 * r0 + i01 * r1 + i02 * r2)
    h0, h1, h2 = W[_H, o], W[_H, o + 1], W[_H, o + 2]
    return (
        -(i00 * h0 + i01 * h1 + i02 * h2),
        -(i01 * h0 + i11 * h1 + i12 * h2),
        -(i02 * h0 + i12 * h1 + i22 * h2),
    )


@_jit
def water_lt_after(W, n, p):
    """Torques of eq. (24) for ``vartheta = W[_VAR]`` into ``W[_TAU]``, after :func:`water_pl`:
    ``tau = m11 vartheta - m12 m22^{-1} (m21 vartheta + h2) + h1``, i.e. the first ``N-1``
    entries of ``M_w [vartheta, -y] + h_w`` with ``y = m22^{-1} (m21 vartheta + h2)``; O(N).

    Parameters
    ----------
    W : ndarray
        :func:`make_water_work`, as :func:`water_pl` left it.
    n : int
        Number of links.
    p : ndarray
        :func:`pack_water`.

    Returns
    -------
    acc_theta, acc_x, acc_y : float
        The model's ``theta_N''`` and CM acceleration under these joint accelerations.
    """
    base = M_CONTROLLER
    o = n - 1
    i00, i01, i02, i11, i12, i22 = _inv3(W, base, o)
    r0, r1, r2 = W[_H, o], W[_H, o + 1], W[_H, o + 2]
    for j in range(n - 1):
        v = W[_VAR, j]
        r0 += W[base, j] * v
        r1 += W[base + 1, j] * v
        r2 += W[base + 2, j] * v
    y0 = i00 * r0 + i01 * r1 + i02 * r2
    y1 = i01 * r0 + i11 * r1 + i12 * r2
    y2 = i02 * r0 + i12 * r1 + i22 * r2
    for j in range(n - 1):
        W[_V, j] = W[_VAR, j]
    W[_V, o], W[_V, o + 1], W[_V, o + 2] = -y0, -y1, -y2
    _wmv(W, n, p)
    for a in range(n - 1):
        W[_TAU, a] = W[_MV, a] + W[_H, a]
    return -y0, -y1, -y2


@_jit
def _loads(xd, xdo, n, p, W):
    """Per link, after :func:`_kin`: ``E_i`` into rows ``FX, FY`` and ``Q_i`` into row ``Q``
    (:func:`water_fd`), for the joint torques in ``W[_TAU]``."""
    l = p[_L]
    for i in range(n):
        W[_T1, i] = W[_S, i] * W[_DTH, i]
        W[_T2, i] = W[_C, i] * W[_DTH, i]
    _k2(W, _T1, _T2, _T3, _T4, n)
    pxd, pyd = xd[xdo + n] - p[_VX], xd[xdo + n + 1] - p[_VY]
    for i in range(n):
        c, s = W[_C, i], W[_S, i]
        gt, gn, tq = _fluid_terms(c, s, pxd - l * W[_T3, i], pyd + l * W[_T4, i], W[_DTH, i], p)
        W[_FX, i] = -(c * gt - s * gn)  # E_i, the fluid force but its added-mass term
        W[_FY, i] = -(s * gt + c * gn)
        W[_Q, i] = (W[_TAU, i] if i < n - 1 else 0.0) - (W[_TAU, i - 1] if i > 0 else 0.0) - tq


@_jit
def water_fd(x, xo, xd, xdo, n, p, W, out, oo):
    """``out[oo : oo+N+2] = M_w^{-1} (B tau - h_w)`` for the torques in ``W[_TAU]``; O(N).

    The recursion of :func:`~snakepath.model.kernels.forward_dynamics_rows` with each link's
    added mass and inertia: Newton-Euler per link with the joint reaction forces ``F_k`` (force
    of link k+1 on link k), ``M_i a_i = F_i - F_{i-1} + E_i`` and
    ``(J + lambda_1) theta_ddot_i = l u_i . (F_i + F_{i-1}) + Q_i`` with
    ``M_i = m I + R_i diag(mu_t, mu_n) R_i^T``, ``E_i = -R_i (g_t, g_n)`` and
    ``Q_i = tau_i - tau_{i-1} - (lambda_2 theta_dot_i + ...)`` (:func:`_fluid_terms`). The
    joint constraints ``a_{k+1} - a_k = l (eps_k + eps_{k+1})`` leave a symmetric positive
    definite block-tridiagonal (2 x 2) system in ``F`` (off-diagonal blocks
    ``-M_k^{-1} + l^2/(J + lambda_1) u_k u_k^T``), solved by block elimination; the CM
    acceleration is the mean of the ``a_i``. Equal to the dense solve
    (:func:`~snakepath.model.water_dense.water_dense_kernel`) to round-off.

    Parameters
    ----------
    x, xd : ndarray
        Arrays holding the state at ``xo`` and its derivative at ``xdo``.
    xo, xdo : int
        Offsets.
    n : int
        Number of links.
    p : ndarray
        :func:`pack_water`.
    W : ndarray
        :func:`make_water_work` (only its first ``N_WORK`` rows are used).
    out : ndarray
        Receives the accelerations.
    oo : int
        Offset in ``out``.
    """
    _kin(x, xo, xd, xdo, n, W)
    water_fd_after_kin(xd, xdo, n, p, W, out, oo)


@_jit
def water_fd_after_kin(xd, xdo, n, p, W, out, oo):
    """:func:`water_fd` on the link angles, rates, cosines and sines already in ``W`` (rows 0-3,
    as :func:`water_pl` at the same state leaves them): the same accelerations to the bit.

    Parameters
    ----------
    xd : ndarray
        Holds the velocity from index ``xdo``.
    xdo : int
        Offset.
    n : int
        Number of links.
    p : ndarray
        :func:`pack_water`.
    W : ndarray
        :func:`make_water_work`, the torques in its row ``ROW_TAU``.
    out : ndarray
        Receives the accelerations from index ``oo``.
    oo : int
        Offset in ``out``.
    """
    m, l = p[_M], p[_L]
    jw = p[_J] + p[_LAM1]
    it = 1.0 / (m + p[_MUT])  # inverse link mass along and across the link
    inn = 1.0 / (m + p[_MUN])
    _loads(xd, xdo, n, p, W)
    nj = n - 1
    b = l * l / jw
    lj = l / jw
    dinv = it - inn
    p11 = 0.0
    p12 = 0.0
    p22 = 0.0
    for k in range(nj):
        c0, s0, c1, s1 = W[_C, k], W[_S, k], W[_C, k + 1], W[_S, k + 1]
        # M_k^{-1} and M_{k+1}^{-1} in the world frame (xx, xy, yy)
        a11, a12, a22 = it * c0 * c0 + inn * s0 * s0, dinv * c0 * s0, it * s0 * s0 + inn * c0 * c0
        e11, e12, e22 = it * c1 * c1 + inn * s1 * s1, dinv * c1 * s1, it * s1 * s1 + inn * c1 * c1
        D11 = a11 + e11 + b * (s0 * s0 + s1 * s1)  # u = (-s, c)
        D12 = a12 + e12 - b * (s0 * c0 + s1 * c1)
        D22 = a22 + e22 + b * (c0 * c0 + c1 * c1)
        w0 = W[_DTH, k] * W[_DTH, k]
        w1 = W[_DTH, k + 1] * W[_DTH, k + 1]
        q0, q1 = W[_Q, k], W[_Q, k + 1]
        ex0, ey0, ex1, ey1 = W[_FX, k], W[_FY, k], W[_FX, k + 1], W[_FY, k + 1]
        R1 = (
            lj * (q0 * s0 + q1 * s1) + l * (w0 * c0 + w1 * c1) + e11 * ex1 + e12 * ey1 - a11 * ex0 - a12 * ey0
        )
        R2 = (
            -lj * (q0 * c0 + q1 * c1)
            + l * (w0 * s0 + w1 * s1)
            + e12 * ex1
            + e22 * ey1
            - a12 * ex0
            - a22 * ey0
        )
        if k > 0:
            # block between joints k-1 and k: -M_k^{-1} + b u_k u_k^T (symmetric)
            B11 = -a11 + b * s0 * s0
            B12 = -a12 - b * s0 * c0
            B22 = -a22 + b * c0 * c0
            D11, D12, D22, R1, R2 = _eliminate(
                B11, B12, B22, p11, p12, p22, D11, D12, D22, R1, R2, W[_T5, k - 1], W[_T6, k - 1]
            )
        p11, p12, p22 = _inverse2(D11, D12, D22)
        W[_T2, k], W[_T3, k], W[_T4, k] = p11, p12, p22
        W[_T5, k], W[_T6, k] = R1, R2
    for k in range(nj - 1, -1, -1):
        R1, R2 = W[_T5, k], W[_T6, k]
        if k < nj - 1:
            c1, s1 = W[_C, k + 1], W[_S, k + 1]
            B11 = -(it * c1 * c1 + inn * s1 * s1) + b * s1 * s1
            B12 = -dinv * c1 * s1 - b * s1 * c1
            B22 = -(it * s1 * s1 + inn * c1 * c1) + b * c1 * c1
            R1, R2 = _back(B11, B12, B22, W[_F1, k + 1], W[_F2, k + 1], R1, R2)
        W[_F1, k], W[_F2, k] = _times2(W[_T2, k], W[_T3, k], W[_T4, k], R1, R2)
    ax = 0.0
    ay = 0.0
    for i in range(n):
        c, s = W[_C, i], W[_S, i]
        f1 = W[_F1, i] if i < nj else 0.0
        f2 = W[_F2, i] if i < nj else 0.0
        g1 = W[_F1, i - 1] if i > 0 else 0.0
        g2 = W[_F2, i - 1] if i > 0 else 0.0
        W[_T1, i] = (l * (-s * (f1 + g1) + c * (f2 + g2)) + W[_Q, i]) / jw  # theta_ddot_i
        # a_i = M_i^{-1} (F_i - F_{i-1} + E_i), in the link frame and back
        rx, ry = f1 - g1 + W[_FX, i], f2 - g2 + W[_FY, i]
        rt = it * (c * rx + s * ry)
        rn = inn * (-s * rx + c * ry)
        ax += c * rt - s * rn
        ay += s * rt + c * rn
    for i in range(n - 1):
        out[oo + i] = W[_T1, i] - W[_T1, i + 1]
    out[oo + n - 1] = W[_T1, n - 1]
    out[oo + n] = ax / n
    out[oo + n + 1] = ay / n


# ---------------------------------------------------------------------------------------
# Kernels callable from Python, and a facade with the robot's signatures
# ---------------------------------------------------------------------------------------
@kernel
def water_forward_dynamics_kernel(x, xdot, tau, p, W, xddot):
    """``xddot = M_w^{-1}(B tau - h_w)`` into ``xddot`` (N+2,).

    Parameters
    ----------
    x : ndarray, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : ndarray, shape (N+2,)
        Its time derivative, rad/s and m/s.
    tau : ndarray, shape (N-1,)
        Joint torques, N m.
    p : ndarray
        :func:`pack_water`.
    W : ndarray
        :func:`make_water_work`; overwritten.
    xddot : ndarray, shape (N+2,)
        Receives the accelerations.
    """
    n = x.shape[0] - 2
    for i in range(n - 1):
        W[_TAU, i] = tau[i]
    water_fd(x, 0, xdot, 0, n, p, W, xddot, 0)


@kernel
def water_mass_bias_kernel(x, xdot, p, W, M, h):
    """``M_w`` into ``M`` (N+2, N+2), column by column from :func:`_wmv` (O(N^2)), and ``h_w``
    into ``h`` (N+2,) (O(N)).

    Parameters
    ----------
    x : ndarray, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : ndarray, shape (N+2,)
        Its time derivative, rad/s and m/s.
    p : ndarray
        :func:`pack_water`.
    W : ndarray
        :func:`make_water_work`; overwritten.
    M : ndarray, shape (N+2, N+2)
        Receives ``M_w``.
    h : ndarray, shape (N+2,)
        Receives ``h_w``.
    """
    n = x.shape[0] - 2
    _kin(x, 0, xdot, 0, n, W)
    _wbias(xdot, 0, n, p, W)
    for a in range(n + 2):
        h[a] = W[_H, a]
    for b in range(n + 2):
        for a in range(n + 2):
            W[_V, a] = 0.0
        W[_V, b] = 1.0
        _wmv(W, n, p)
        for a in range(n + 2):
            M[a, b] = W[_MV, a]


@kernel
def water_pl_kernel(x, xdot, vartheta, p, W, beta, tau):
    """Partial linearization (returned, ``beta`` into ``beta``) and the torques of eq. (24) for
    ``vartheta`` (into ``tau``) of the water model.

    Parameters
    ----------
    x : ndarray, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
    xdot : ndarray, shape (N+2,)
        Its time derivative, rad/s and m/s.
    vartheta : ndarray, shape (N-1,)
        Commanded joint accelerations, rad/s^2.
    p : ndarray
        :func:`pack_water`.
    W : ndarray
        :func:`make_water_work`; overwritten.
    beta : ndarray, shape (N-1,)
        Receives ``beta``.
    tau : ndarray, shape (N-1,)
        Receives the joint torques, N m.

    Returns
    -------
    f_theta, f_x, f_y : float
        The drift of eq. (26).
    """
    n = x.shape[0] - 2
    ft, fx, fy = water_pl(x, 0, xdot, 0, n, p, W)
    for i in range(n - 1):
        beta[i] = W[_BETA, i]
        W[_VAR, i] = vartheta[i]
    water_lt_after(W, n, p)
    for i in range(n - 1):
        tau[i] = W[_TAU, i]
    return ft, fx, fy


class FastWaterModel(FastModel):
    """The compiled water model of ``robot`` with the signatures of the robot's methods
    (:class:`~snakepath.model.compiled.FastModel`'s, on the water kernels: ``M_w``, ``h_w``).

    Parameters
    ----------
    robot : UnderwaterSnake or SnakeRobot
        :func:`supports_water` must hold.
    """

    def _pack(self, robot):
        return pack_water(robot), make_water_work(robot.n_links)

    def _mass_into(self, x, out):
        water_mass_bias_kernel(x, np.zeros_like(x), self.params, self._work, out, np.empty(self.n_links + 2))

    def _bias_into(self, x, xdot, h):
        n = self.n_links
        water_mass_bias_kernel(x, xdot, self.params, self._work, np.empty((n + 2, n + 2)), h)

    def _forward_into(self, x, xdot, tau, out):
        water_forward_dynamics_kernel(x, xdot, tau, self.params, self._work, out)

    def _pl_into(self, x, xdot, beta):
        n = self.n_links
        return water_pl_kernel(x, xdot, np.zeros(n - 1), self.params, self._work, beta, np.empty(n - 1))

    def _torque_into(self, x, xdot, vartheta, tau):
        water_pl_kernel(x, xdot, vartheta, self.params, self._work, np.empty(self.n_links - 1), tau)
