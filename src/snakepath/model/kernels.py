"""Compiled (Numba) snake dynamics, eq. (9)-(30), equal to :mod:`snakepath.model.dynamics`.

The model's second formulation: O(N) kernels beside the readable matrix form (all but the
dense mass matrix; how, in docs/model.md, "The compiled O(N) model"), held to it to round-off
by ``tests/test_fast.py``. The kernels work on the rows of one work array ``W``
(:func:`make_work`); the ``ROW_*`` constants and the ``*_rows`` kernels are what the closed
loop, the sampled loop and the controllers build on.

Model parameters come packed in one float array (:func:`~snakepath.model.packing.pack_robot`).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from .chain_steps import _back, _eliminate, _inverse2, _times2
from .packing import pack_robot, same_model, supports

__all__ = [
    "N_WORK",
    "ROW_BETA",
    "ROW_FREE",
    "ROW_TAU",
    "ROW_VARTHETA",
    "bias_kernel",
    "forward_dynamics_kernel",
    "forward_dynamics_rows",
    "linearizing_torque_kernel",
    "linearizing_torques_rows",
    "make_work",
    "mass_matrix_kernel",
    "pack_robot",
    "partial_linearization_kernel",
    "partial_linearization_rows",
    "plant_after_model_rows",
    "supports",
]

#: Rows of the work array ``W`` (shape ``(N_WORK, N + 2)``) used by the kernels.
N_WORK = 32

# Rows of W. Kernels index W[row, i] directly: passing row *views* between compiled functions
# costs reference counting that was 10x the arithmetic at N = 4.
_TH, _DTH, _C, _S, _F1, _F2, _FX, _FY = 0, 1, 2, 3, 4, 5, 6, 7
_T1, _T2, _T3, _T4, _T5, _T6 = 8, 9, 10, 11, 12, 13
_ROW, _TV, _AV, _V, _MV = 14, 15, 16, 17, 18  # row N-1 of M_a; scratch of the M_a products
_H, _Q = 19, 23  # h (N+2); Q (N)
#: rows of ``W`` the callers read or write: ``beta`` (eq. 26, written by
#: :func:`partial_linearization_rows`), ``vartheta`` (eq. 25, read by
#: :func:`linearizing_torques_rows`), the joint torques ``tau`` (written by it, read by
#: :func:`forward_dynamics_rows`), each ``N-1`` long
ROW_BETA, ROW_VARTHETA, ROW_TAU = 20, 21, 22
#: the first row free for callers (the closed loop uses 24..31)
ROW_FREE = 24


# ---------------------------------------------------------------------------------------
# O(N) building blocks, inlined into the kernels; vectors are rows of W
# ---------------------------------------------------------------------------------------
_inline = kernel(inline="always")  # small leaves, inlined in Numba IR
_jit = kernel()


@_inline
def _sgn(v, eps):
    if eps == 0.0:
        if v > 0.0:
            return 1.0
        if v < 0.0:
            return -1.0
        return 0.0 * v  # 0, or nan for nan
    return math.tanh(v / eps)


@_inline
def _k2(W, a, b, o, r, n):
    """``W[o] = K W[a]`` and ``W[r] = K W[b]``, ``K`` the centre offsets of eq. (2)-(8):
    ``(L w)_i - c . w``; two vectors in the same loops, each in its own order."""
    ca = 0.0
    cb = 0.0
    for j in range(n):
        ca += (2 * n - 2 * j - 1) * W[a, j]
        cb += (2 * n - 2 * j - 1) * W[b, j]
    ca /= n
    cb /= n
    run_a = 0.0
    run_b = 0.0
    for i in range(n):
        wa = W[a, i]
        wb = W[b, i]
        W[o, i] = wa + 2.0 * run_a - ca
        W[r, i] = wb + 2.0 * run_b - cb
        run_a += wa
        run_b += wb


@_inline
def _kt2(W, a, b, o, r, n):
    """``W[o] = K^T W[a]`` and ``W[r] = K^T W[b]``: ``f_j + 2 sum_{i>j} f_i - c_j sum f``."""
    tot_a = 0.0
    tot_b = 0.0
    for i in range(n):
        tot_a += W[a, i]
        tot_b += W[b, i]
    run_a = 0.0
    run_b = 0.0
    for j in range(n - 1, -1, -1):
        fa = W[a, j]
        fb = W[b, j]
        W[o, j] = fa + 2.0 * run_a - (2 * n - 2 * j - 1) / n * tot_a
        W[r, j] = fb + 2.0 * run_b - (2 * n - 2 * j - 1) / n * tot_b
        run_a += fa
        run_b += fb


@_inline
def _kin(x, xo, xd, xdo, n, W):
    """Angles ``theta = T x[:N]`` (eq. 1), their rates, cosines and sines into rows of W."""
    acc = 0.0
    accd = 0.0
    for i in range(n - 1, -1, -1):
        acc += x[xo + i]
        accd += xd[xdo + i]
        W[_TH, i] = acc
        W[_DTH, i] = accd
    for i in range(n):
        W[_C, i] = math.cos(W[_TH, i])
        W[_S, i] = math.sin(W[_TH, i])


@_jit
def _fric(xd, xdo, n, p, W):
    """Global friction vectors ``R_i f^{link,i}`` (eq. 12-17) into rows FX, FY (after _kin).

    They point along the velocity they resist.
    """
    m, l = p[0], p[1]
    ct, cn = p[3], p[4]
    nc = int(p[5])
    for i in range(n):
        W[_T1, i] = W[_S, i] * W[_DTH, i]
        W[_T2, i] = W[_C, i] * W[_DTH, i]
    _k2(W, _T1, _T2, _T3, _T4, n)
    pxd, pyd = xd[xdo + n], xd[xdo + n + 1]
    for i in range(n):
        c, s = W[_C, i], W[_S, i]
        vx = pxd - l * W[_T3, i]  # link centre velocity (eq. 4-5)
        vy = pyd + l * W[_T4, i]
        vt = c * vx + s * vy  # in the link frame (eq. 13)
        vn = -s * vx + c * vy
        ft = ct * vt
        fn = cn * vn
        for k in range(nc):
            base = 6 + 4 * k
            w = m * p[base + 3]
            ft += w * p[base] * _sgn(vt, p[base + 2])
            fn += w * p[base + 1] * _sgn(vn, p[base + 2])
        W[_FX, i] = c * ft - s * fn
        W[_FY, i] = s * ft + c * fn


@_inline
def _bias(x, xo, xd, xdo, n, p, W):
    """``W[H, :N+2] = h = C(x, xdot) xdot + tau_f`` (eq. 11, 18)."""
    m, l = p[0], p[1]
    _kin(x, xo, xd, xdo, n, W)
    _fric(xd, xdo, n, p, W)
    ml2 = m * l * l
    # Coriolis: m l^2 (V o sin(theta_i - theta_j)) dtheta^2 = m l^2 (s o V(c w) - c o V(s w)).
    for i in range(n):
        w = W[_DTH, i] * W[_DTH, i]
        W[_T1, i] = W[_C, i] * w
        W[_T2, i] = W[_S, i] * w
    _k2(W, _T1, _T2, _T5, _T6, n)  # V = K^T K
    _kt2(W, _T5, _T6, _T3, _T4, n)
    # Friction, angular part: l (-s o K^T f_x + c o K^T f_y) (eq. 18).
    _kt2(W, _FX, _FY, _T1, _T2, n)
    acc = 0.0
    sx = 0.0
    sy = 0.0
    for i in range(n):
        c, s = W[_C, i], W[_S, i]
        acc += ml2 * (s * W[_T3, i] - c * W[_T4, i]) + l * (-s * W[_T1, i] + c * W[_T2, i])
        W[_H, i] = acc  # T^T: cumulative sum
        sx += W[_FX, i]
        sy += W[_FY, i]
    W[_H, n] = sx
    W[_H, n + 1] = sy


@_jit
def _ma_apply(W, n, p):
    """``W[MV] = M_a W[V] = T^T A T W[V]``, the angular block of eq. (11) (fixed rows: one
    compiled function for every caller), with ``A = J I + m l^2 V o cos(theta_i - theta_j)``
    (after _kin)."""
    m, l, J = p[0], p[1], p[2]
    acc = 0.0
    for i in range(n - 1, -1, -1):
        acc += W[_V, i]
        W[_TV, i] = acc
        W[_T1, i] = W[_C, i] * acc
        W[_T2, i] = W[_S, i] * acc
    _k2(W, _T1, _T2, _T5, _T6, n)  # V = K^T K
    _kt2(W, _T5, _T6, _T3, _T4, n)
    ml2 = m * l * l
    for i in range(n):
        W[_AV, i] = J * W[_TV, i] + ml2 * (W[_C, i] * W[_T3, i] + W[_S, i] * W[_T4, i])
    acc = 0.0
    for i in range(n):
        acc += W[_AV, i]
        W[_MV, i] = acc


@_jit
def partial_linearization_rows(x, xo, xd, xdo, n, p, W):
    """Partial linearization (eq. 26-30): ``f_theta, f_x, f_y``; ``beta`` into ``W[ROW_BETA]``.

    ``m22 = diag(M_a[N-1, N-1], N m, N m)``, so ``beta = -M_a[N-1, :N-1] / M_a[N-1, N-1]``,
    ``f_theta = -h[N-1] / M_a[N-1, N-1]``, ``(f_x, f_y) = -h[N:] / (N m)``. Leaves ``h`` and
    the last row of ``M_a`` in ``W`` for :func:`linearizing_torques_rows`.

    Parameters
    ----------
    x, xo : ndarray, int
        Holds the state ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]`` from index ``xo``.
    xd, xdo : ndarray, int
        Holds its time derivative from index ``xdo``.
    n : int
        Number of links N.
    p : ndarray
        Packed model (:func:`pack_robot`).
    W : ndarray, shape (N_WORK, N+2)
        Work array (:func:`make_work`).

    Returns
    -------
    f_theta, f_x, f_y : float
        rad/s^2 and m/s^2.
    """
    m = p[0]
    _bias(x, xo, xd, xdo, n, p, W)
    # row N-1 of M_a (= its last column): M_a e_{N-1}, whose T e_{N-1} is exactly 1 everywhere
    for i in range(n - 1):
        W[_V, i] = 0.0
    W[_V, n - 1] = 1.0
    _ma_apply(W, n, p)
    for i in range(n):
        W[_ROW, i] = W[_MV, i]
    mnn = W[_ROW, n - 1]
    for i in range(n - 1):
        W[ROW_BETA, i] = -W[_ROW, i] / mnn
    return -W[_H, n - 1] / mnn, -W[_H, n] / (n * m), -W[_H, n + 1] / (n * m)


@_jit
def linearizing_torques_rows(W, n, p):
    """Torques of eq. (24) for ``vartheta = W[ROW_VARTHETA]`` into ``W[ROW_TAU]``, right after
    :func:`partial_linearization_rows` at the same state.

    ``tau = m11 vartheta - m12 m22^{-1} (m21 vartheta + h2) + h1`` with ``m12`` zero but for
    its first column ``M_a[:N-1, N-1]``.

    Parameters
    ----------
    W : ndarray, shape (N_WORK, N+2)
        Work array left by :func:`partial_linearization_rows`.
    n : int
        Number of links N.
    p : ndarray
        Packed model (:func:`pack_robot`).
    """
    for i in range(n - 1):
        W[_V, i] = W[ROW_VARTHETA, i]
    W[_V, n - 1] = 0.0
    _ma_apply(W, n, p)
    coupling = W[_H, n - 1]
    for i in range(n - 1):
        coupling += W[_ROW, i] * W[ROW_VARTHETA, i]
    coupling /= W[_ROW, n - 1]
    for i in range(n - 1):
        W[ROW_TAU, i] = W[_MV, i] - W[_ROW, i] * coupling + W[_H, i]


@_jit
def forward_dynamics_rows(x, xo, xd, xdo, n, p, W, out, oo):
    """``out[oo : oo+N+2] = x_ddot`` (eq. 11) for the torques in ``W[ROW_TAU]``; O(N).

    Newton-Euler per link with joint reaction forces ``F_k`` (force of link k+1 on link k):
    ``m a_i = F_i - F_{i-1} + E_i``, ``J theta_ddot_i = l u_i . (F_i + F_{i-1}) + Q_i`` with
    ``E_i`` minus the friction vector, ``u_i = (-sin theta_i, cos theta_i)`` and
    ``Q = T^{-T} [tau, 0]``, i.e. ``Q_i = tau_i - tau_{i-1}``. Eliminating the link
    accelerations with the joint constraints ``a_{k+1} - a_k = l (eps_k + eps_{k+1})``
    leaves a symmetric positive definite block-tridiagonal (2 x 2) system in ``F``, solved
    by block elimination.

    Parameters
    ----------
    x, xo, xd, xdo : ndarray, int, ndarray, int
        State and velocity and their offsets (as :func:`partial_linearization_rows`).
    n : int
        Number of links N.
    p : ndarray
        Packed model (:func:`pack_robot`).
    W : ndarray, shape (N_WORK, N+2)
        Work array (:func:`make_work`).
    out, oo : ndarray, int
        Receives ``x_ddot`` from index ``oo``, rad/s^2 and m/s^2.
    """
    _kin(x, xo, xd, xdo, n, W)
    _fric(xd, xdo, n, p, W)
    _chain(n, p, W, out, oo)


@_inline
def plant_after_model_rows(xd, xdo, n, pp, pc, W, out, oo):
    """:func:`forward_dynamics_rows` of the plant ``pp`` right after
    :func:`partial_linearization_rows` of the model ``pc`` at the same state (then any kernel
    that leaves rows 0-7 of ``W`` alone): it reuses the angles, rates, cosines and sines, and the
    friction vectors (eq. 12-17) too when :func:`same_model` holds. The same arithmetic in the
    same order, so the same ``x_ddot`` to the bit.

    Parameters
    ----------
    xd, xdo, n : ndarray, int, int
        The velocity from index ``xdo``; the number of links N.
    pp, pc : ndarray
        Packed plant and packed model of the partial linearization (:func:`pack_robot`).
    W, out, oo : ndarray, ndarray, int
        The work array as :func:`partial_linearization_rows` left it, the torques in
        ``W[ROW_TAU]``; ``x_ddot`` goes to ``out[oo:]`` (rad/s^2, m/s^2).
    """
    if not same_model(pp, pc):
        _fric(xd, xdo, n, pp, W)
    _chain(n, pp, W, out, oo)


@_jit
def _chain(n, p, W, out, oo):
    """The joint-force elimination of :func:`forward_dynamics_rows` (after _kin and _fric)."""
    m, l, J = p[0], p[1], p[2]
    for i in range(n):
        W[_Q, i] = (W[ROW_TAU, i] if i < n - 1 else 0.0) - (W[ROW_TAU, i - 1] if i > 0 else 0.0)
    nj = n - 1
    ia = 1.0 / m
    b = l * l / J
    lj = l / J
    p11 = 0.0
    p12 = 0.0
    p22 = 0.0
    for k in range(nj):
        ux0, uy0 = -W[_S, k], W[_C, k]
        ux1, uy1 = -W[_S, k + 1], W[_C, k + 1]
        D11 = 2.0 * ia + b * (ux0 * ux0 + ux1 * ux1)
        D12 = b * (ux0 * uy0 + ux1 * uy1)
        D22 = 2.0 * ia + b * (uy0 * uy0 + uy1 * uy1)
        w0 = W[_DTH, k] * W[_DTH, k]
        w1 = W[_DTH, k + 1] * W[_DTH, k + 1]
        q0, q1 = W[_Q, k], W[_Q, k + 1]
        R1 = -lj * (q0 * ux0 + q1 * ux1) + l * (w0 * uy0 + w1 * uy1) - ia * (W[_FX, k + 1] - W[_FX, k])
        R2 = -lj * (q0 * uy0 + q1 * uy1) - l * (w0 * ux0 + w1 * ux1) - ia * (W[_FY, k + 1] - W[_FY, k])
        if k > 0:
            # Block between joints k-1 and k: -I/m + b u_k u_k^T (symmetric).
            B11 = -ia + b * ux0 * ux0
            B12 = b * ux0 * uy0
            B22 = -ia + b * uy0 * uy0
            # X = B Dinv_{k-1};  D -= X B;  R -= X r_{k-1}
            D11, D12, D22, R1, R2 = _eliminate(
                B11, B12, B22, p11, p12, p22, D11, D12, D22, R1, R2, W[_T5, k - 1], W[_T6, k - 1]
            )
        p11, p12, p22 = _inverse2(D11, D12, D22)
        W[_T2, k], W[_T3, k], W[_T4, k] = p11, p12, p22
        W[_T5, k], W[_T6, k] = R1, R2
    for k in range(nj - 1, -1, -1):
        R1, R2 = W[_T5, k], W[_T6, k]
        if k < nj - 1:
            ux1, uy1 = -W[_S, k + 1], W[_C, k + 1]
            B11 = -ia + b * ux1 * ux1
            B12 = b * ux1 * uy1
            B22 = -ia + b * uy1 * uy1
            R1, R2 = _back(B11, B12, B22, W[_F1, k + 1], W[_F2, k + 1], R1, R2)
        W[_F1, k], W[_F2, k] = _times2(W[_T2, k], W[_T3, k], W[_T4, k], R1, R2)
    sx = 0.0
    sy = 0.0
    for i in range(n):
        gx = (W[_F1, i] if i < nj else 0.0) + (W[_F1, i - 1] if i > 0 else 0.0)
        gy = (W[_F2, i] if i < nj else 0.0) + (W[_F2, i - 1] if i > 0 else 0.0)
        W[_T1, i] = (l * (-W[_S, i] * gx + W[_C, i] * gy) + W[_Q, i]) / J  # theta_ddot_i
        sx += W[_FX, i]
        sy += W[_FY, i]
    for i in range(n - 1):
        out[oo + i] = W[_T1, i] - W[_T1, i + 1]
    out[oo + n - 1] = W[_T1, n - 1]
    out[oo + n] = -sx / (n * m)
    out[oo + n + 1] = -sy / (n * m)


# ---------------------------------------------------------------------------------------
# Model functions (kernels callable from Python)
# ---------------------------------------------------------------------------------------
def make_work(n_links: int) -> np.ndarray:
    """Scratch array ``W`` for the kernels, shape ``(N_WORK, N + 2)``.

    Parameters
    ----------
    n_links : int
        Number of links N.

    Returns
    -------
    ndarray, shape (N_WORK, N+2)
        Uninitialized float64.
    """
    return np.empty((N_WORK, n_links + 2))


@kernel
def mass_matrix_kernel(x, p, out):
    """Dense ``M(q_a) = blockdiag(T^T A T, N m I2)`` (eq. 11) into ``out`` (N+2, N+2); O(N^2).

    Parameters
    ----------
    x : ndarray, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m (only ``q_a`` is used) (float64, contiguous).
    p : ndarray, shape (6 + 4 n_c,)
        Model parameters, :func:`pack_robot`.
    out : ndarray, shape (N+2, N+2)
        Receives ``M``: kg m^2 in the angular block, kg in the CM block.
    """
    n = x.shape[0] - 2
    m, l, J = p[0], p[1], p[2]
    th = np.empty(n)
    acc = 0.0
    for i in range(n - 1, -1, -1):
        acc += x[i]
        th[i] = acc
    c = np.cos(th)
    s = np.sin(th)
    ml2 = m * l * l
    out[:, :] = 0.0
    for i in range(n):
        for j in range(n):
            # V = K^T K = G - I - s s^T / N, G_ij = 4 (N - 1 - max(i, j)) + 2, s_i = 2N - 2i - 1.
            g = 4.0 * (n - 1 - max(i, j)) + 2.0 - (1.0 if i == j else 0.0)
            g -= (2 * n - 2 * i - 1) * (2 * n - 2 * j - 1) / n
            out[i, j] = ml2 * g * (c[i] * c[j] + s[i] * s[j])
        out[i, i] += J
    # T^T A T: cumulative sums down the rows, then along the columns.
    for i in range(1, n):
        for j in range(n):
            out[i, j] += out[i - 1, j]
    for i in range(n):
        for j in range(1, n):
            out[i, j] += out[i, j - 1]
    out[n, n] = n * m
    out[n + 1, n + 1] = n * m


@kernel
def bias_kernel(x, xdot, p, W, h):
    """``h = C(x, xdot) xdot + tau_f`` (eq. 11, 18) into ``h`` (N+2,).

    Parameters
    ----------
    x : ndarray, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m (float64, contiguous).
    xdot : ndarray, shape (N+2,)
        Its time derivative, rad/s and m/s.
    p : ndarray, shape (6 + 4 n_c,)
        Model parameters, :func:`pack_robot`.
    W : ndarray, shape (N_WORK, N+2)
        Scratch, :func:`make_work`; overwritten.
    h : ndarray, shape (N+2,)
        Receives ``h``: N m for the N angular entries, N for ``p_x``, ``p_y``.
    """
    n = x.shape[0] - 2
    _bias(x, 0, xdot, 0, n, p, W)
    for i in range(n + 2):
        h[i] = W[_H, i]


@kernel
def forward_dynamics_kernel(x, xdot, tau, p, W, xddot):
    """``x_ddot = M^{-1}(B tau - h)`` (eq. 11) into ``xddot`` (N+2,); O(N), see :func:`forward_dynamics_rows`.

    Parameters
    ----------
    x : ndarray, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m (float64, contiguous).
    xdot : ndarray, shape (N+2,)
        Its time derivative, rad/s and m/s.
    tau : ndarray, shape (N-1,)
        Joint torques, N m.
    p : ndarray, shape (6 + 4 n_c,)
        Model parameters, :func:`pack_robot`.
    W : ndarray, shape (N_WORK, N+2)
        Scratch, :func:`make_work`; overwritten.
    xddot : ndarray, shape (N+2,)
        Receives ``x_ddot``, rad/s^2 and m/s^2.
    """
    n = x.shape[0] - 2
    for i in range(n - 1):
        W[ROW_TAU, i] = tau[i]
    forward_dynamics_rows(x, 0, xdot, 0, n, p, W, xddot, 0)


@kernel
def partial_linearization_kernel(x, xdot, p, W, beta):
    """``(f_theta, f_x, f_y)`` (returned) and ``beta`` (into ``beta``, N-1) of eq. (26)-(30).

    Parameters
    ----------
    x : ndarray, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m (float64, contiguous).
    xdot : ndarray, shape (N+2,)
        Its time derivative, rad/s and m/s.
    p : ndarray, shape (6 + 4 n_c,)
        Model parameters, :func:`pack_robot`.
    W : ndarray, shape (N_WORK, N+2)
        Scratch, :func:`make_work`; overwritten.
    beta : ndarray, shape (N-1,)
        Receives ``beta_i(q_a)`` of eq. (28), dimensionless (negative).

    Returns
    -------
    f_theta : float
        Head-angle drift of eq. (28), rad/s^2.
    f_x, f_y : float
        CM accelerations of eq. (29)-(30), m/s^2.
    """
    n = x.shape[0] - 2
    f_theta, f_x, f_y = partial_linearization_rows(x, 0, xdot, 0, n, p, W)
    for i in range(n - 1):
        beta[i] = W[ROW_BETA, i]
    return f_theta, f_x, f_y


@kernel
def linearizing_torque_kernel(x, xdot, vartheta, p, W, tau):
    """Joint torques of eq. (24) giving ``q_a_ddot = vartheta`` into ``tau`` (N-1,).

    Parameters
    ----------
    x : ndarray, shape (N+2,)
        State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m (float64, contiguous).
    xdot : ndarray, shape (N+2,)
        Its time derivative, rad/s and m/s.
    vartheta : ndarray, shape (N-1,)
        Commanded joint accelerations (eq. 25), rad/s^2.
    p : ndarray, shape (6 + 4 n_c,)
        Model parameters, :func:`pack_robot`.
    W : ndarray, shape (N_WORK, N+2)
        Scratch, :func:`make_work`; overwritten.
    tau : ndarray, shape (N-1,)
        Receives the joint torques, N m.
    """
    n = x.shape[0] - 2
    partial_linearization_rows(x, 0, xdot, 0, n, p, W)
    for i in range(n - 1):
        W[ROW_VARTHETA, i] = vartheta[i]
    linearizing_torques_rows(W, n, p)
    for i in range(n - 1):
        tau[i] = W[ROW_TAU, i]
