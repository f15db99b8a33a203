"""The kernels under the fixed-step loops of :mod:`.moreau`: the chain's accelerations for
per-link translational masses (O(N)), link-centre velocities, the ground's forces and their
derivatives, and projected Gauss-Seidel for the box friction problem."""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from ..model.chain_steps import _back, _eliminate, _inverse2, _times2
from ..model.kernels import _C, _DTH, _S, _T1, _T2, _T3, _T4, _k2, _kin

__all__ = ["N_L", "PGS_SWEEPS", "PGS_TOL", "POLISH_ROUNDS", "box_residual", "centre_velocities",
           "chain_accelerations", "ground_forces", "solve_box_lcp"]  # fmt: skip

#: projected Gauss-Seidel: sweeps at most, and the velocity change (m/s) that ends them
#: (:func:`solve_box_lcp`)
PGS_SWEEPS = 500
PGS_TOL = 1e-13
#: sweeps before the first subspace step, and subspace steps at most (:func:`solve_box_lcp`)
PGS_FIRST = 50
POLISH_ROUNDS = 8

# Rows of the link array L (shape (N_L, N+2)): per link, the inverse translational mass
# (symmetric 2 x 2), the external force (world frame), the torque Q_i = tau_i - tau_{i-1};
# scratch of the recursion; the link-centre accelerations; link-frame velocities.
_Y11, _Y12, _Y22, _EX, _EY, _Q = 0, 1, 2, 3, 4, 5
_P11, _P12, _P22, _R1, _R2, _F1, _F2, _TDD = 6, 7, 8, 9, 10, 11, 12, 13
_AX, _AY, _VX, _VY = 14, 15, 16, 17
_K11, _K12, _K22 = 18, 19, 20
N_L = 21


@kernel
def chain_accelerations(n, p, W, L, coriolis, out):
    """The chain's accelerations for per-link masses, forces and torques; O(N).

    Newton-Euler with joint forces ``F_k`` (of link k+1 on link k):
    ``a_i = Y_i (F_i - F_{i-1} + E_i)``, ``J theta_ddot_i = l u_i . (F_i + F_{i-1}) + Q_i``;
    the joint constraints ``a_{k+1} - a_k = l (theta_ddot_k u_k + theta_ddot_{k+1} u_{k+1})
    - l (theta_dot_k^2 e_k + theta_dot_{k+1}^2 e_{k+1})`` leave a symmetric positive definite
    block-tridiagonal system in ``F`` (as :func:`~snakepath.model.kernels.forward_dynamics_rows`,
    which is the case ``Y_i = I / m``).

    Parameters
    ----------
    n : int
        Number of links N.
    p : ndarray
        Packed model (:func:`~snakepath.model.kernels.pack_robot`; ``l`` and ``J`` are used).
    W : ndarray, shape (N_WORK, N+2)
        Work array after :func:`~snakepath.model.kernels._kin` (cosines, sines, angle rates).
    L : ndarray, shape (N_L, N+2)
        Rows ``Y11, Y12, Y22`` (inverse translational masses, 1/kg), ``EX, EY`` (forces on the
        link centres, N), ``Q`` (link torques, N m); receives the link-centre accelerations in
        rows ``AX, AY`` (m/s^2) and scratch.
    coriolis : bool
        Include the centripetal terms ``theta_dot^2`` (False: the response to forces alone).
    out : ndarray, shape (N+2,)
        Receives ``x_ddot``, rad/s^2 and m/s^2.
    """
    l, J = p[1], p[2]
    nj = n - 1
    b = l * l / J
    lj = l / J
    p11 = 0.0
    p12 = 0.0
    p22 = 0.0
    for k in range(nj):
        ux0, uy0 = -W[_S, k], W[_C, k]
        ux1, uy1 = -W[_S, k + 1], W[_C, k + 1]
        D11 = L[_Y11, k] + L[_Y11, k + 1] + b * (ux0 * ux0 + ux1 * ux1)
        D12 = L[_Y12, k] + L[_Y12, k + 1] + b * (ux0 * uy0 + ux1 * uy1)
        D22 = L[_Y22, k] + L[_Y22, k + 1] + b * (uy0 * uy0 + uy1 * uy1)
        q0, q1 = L[_Q, k], L[_Q, k + 1]
        R1 = -lj * (q0 * ux0 + q1 * ux1)
        R2 = -lj * (q0 * uy0 + q1 * uy1)
        if coriolis:
            w0 = W[_DTH, k] * W[_DTH, k]
            w1 = W[_DTH, k + 1] * W[_DTH, k + 1]
            R1 += l * (w0 * uy0 + w1 * uy1)
            R2 -= l * (w0 * ux0 + w1 * ux1)
        # - Y_k E_k + Y_{k+1} E_{k+1}
        R1 += L[_Y11, k + 1] * L[_EX, k + 1] + L[_Y12, k + 1] * L[_EY, k + 1]
        R2 += L[_Y12, k + 1] * L[_EX, k + 1] + L[_Y22, k + 1] * L[_EY, k + 1]
        R1 -= L[_Y11, k] * L[_EX, k] + L[_Y12, k] * L[_EY, k]
        R2 -= L[_Y12, k] * L[_EX, k] + L[_Y22, k] * L[_EY, k]
        if k > 0:  # block (k, k-1) = -Y_k + b u_k u_k^T
            B11 = -L[_Y11, k] + b * ux0 * ux0
            B12 = -L[_Y12, k] + b * ux0 * uy0
            B22 = -L[_Y22, k] + b * uy0 * uy0
            D11, D12, D22, R1, R2 = _eliminate(
                B11, B12, B22, p11, p12, p22, D11, D12, D22, R1, R2, L[_R1, k - 1], L[_R2, k - 1]
            )
        p11, p12, p22 = _inverse2(D11, D12, D22)
        L[_P11, k], L[_P12, k], L[_P22, k] = p11, p12, p22
        L[_R1, k], L[_R2, k] = R1, R2
    for k in range(nj - 1, -1, -1):
        R1, R2 = L[_R1, k], L[_R2, k]
        if k < nj - 1:  # block (k, k+1) = -Y_{k+1} + b u_{k+1} u_{k+1}^T
            ux1, uy1 = -W[_S, k + 1], W[_C, k + 1]
            B11 = -L[_Y11, k + 1] + b * ux1 * ux1
            B12 = -L[_Y12, k + 1] + b * ux1 * uy1
            B22 = -L[_Y22, k + 1] + b * uy1 * uy1
            R1, R2 = _back(B11, B12, B22, L[_F1, k + 1], L[_F2, k + 1], R1, R2)
        L[_F1, k], L[_F2, k] = _times2(L[_P11, k], L[_P12, k], L[_P22, k], R1, R2)
    ax = 0.0
    ay = 0.0
    for i in range(n):
        f1 = L[_F1, i] if i < nj else 0.0
        f2 = L[_F2, i] if i < nj else 0.0
        g1 = L[_F1, i - 1] if i > 0 else 0.0
        g2 = L[_F2, i - 1] if i > 0 else 0.0
        L[_TDD, i] = (l * (-W[_S, i] * (f1 + g1) + W[_C, i] * (f2 + g2)) + L[_Q, i]) / J
        d1 = f1 - g1 + L[_EX, i]
        d2 = f2 - g2 + L[_EY, i]
        L[_AX, i] = L[_Y11, i] * d1 + L[_Y12, i] * d2
        L[_AY, i] = L[_Y12, i] * d1 + L[_Y22, i] * d2
        ax += L[_AX, i]
        ay += L[_AY, i]
    for i in range(n - 1):
        out[i] = L[_TDD, i] - L[_TDD, i + 1]
    out[n - 1] = L[_TDD, n - 1]
    out[n] = ax / n
    out[n + 1] = ay / n


@kernel
def centre_velocities(x, v, n, p, W, L):
    """Angles, rates (into ``W``) and the link-centre velocities (rows ``VX, VY`` of ``L``) at ``(x, v)``.

    Parameters
    ----------
    x, v : ndarray, shape (N+2,)
        State and velocity, rad, m and rad/s, m/s.
    n : int
        Number of links N.
    p : ndarray
        Packed model (``l`` is used).
    W : ndarray, shape (N_WORK, N+2)
        Work array; receives the rows of :func:`~snakepath.model.kernels._kin`.
    L : ndarray, shape (N_L, N+2)
        Receives the link-centre velocities (eq. 4-5), m/s.
    """
    l = p[1]
    _kin(x, 0, v, 0, n, W)
    for i in range(n):
        W[_T1, i] = W[_S, i] * W[_DTH, i]
        W[_T2, i] = W[_C, i] * W[_DTH, i]
    _k2(W, _T1, _T2, _T3, _T4, n)
    for i in range(n):
        L[_VX, i] = v[n] - l * W[_T3, i]
        L[_VY, i] = v[n + 1] + l * W[_T4, i]


@kernel
def ground_forces(n, p, h, W, L, coulomb):
    """Per link: the friction force as an external force (rows ``EX, EY``) and the inverse mass
    ``(m I + h K)^{-1}`` (rows ``Y``), ``K`` the derivative of the friction force in the link
    velocity; after :func:`centre_velocities`.

    Parameters
    ----------
    n : int
        Number of links N.
    p : ndarray
        Packed model (:func:`~snakepath.model.kernels.pack_robot`).
    h : float
        Step, s (0: the friction explicit, ``Y = I / m``).
    W : ndarray, shape (N_WORK, N+2)
        Work array (cosines and sines of the link angles).
    L : ndarray, shape (N_L, N+2)
        Link rows (velocities read, forces and masses written).
    coulomb : bool
        Include the Coulomb terms (False: the viscous part only, for the exact scheme).
    """
    m = p[0]
    ct, cn = p[3], p[4]
    nc = int(p[5])
    for i in range(n):
        c, s = W[_C, i], W[_S, i]
        vt = c * L[_VX, i] + s * L[_VY, i]
        vn = -s * L[_VX, i] + c * L[_VY, i]
        ft = ct * vt
        fn = cn * vn
        kt = ct
        kn = cn
        if coulomb:
            for k in range(nc):
                base = 6 + 4 * k
                w = m * p[base + 3]
                eps = p[base + 2]
                if eps > 0.0:
                    tt = math.tanh(vt / eps)
                    tn = math.tanh(vn / eps)
                    ft += w * p[base] * tt
                    fn += w * p[base + 1] * tn
                    kt += w * p[base] * (1.0 - tt * tt) / eps
                    kn += w * p[base + 1] * (1.0 - tn * tn) / eps
                else:
                    ft += w * p[base] * (1.0 if vt > 0.0 else (-1.0 if vt < 0.0 else 0.0))
                    fn += w * p[base + 1] * (1.0 if vn > 0.0 else (-1.0 if vn < 0.0 else 0.0))
        L[_EX, i] = -(c * ft - s * fn)
        L[_EY, i] = -(s * ft + c * fn)
        L[_K11, i] = c * c * kt + s * s * kn
        L[_K12, i] = c * s * (kt - kn)
        L[_K22, i] = s * s * kt + c * c * kn
        a11 = m + h * L[_K11, i]
        a12 = h * L[_K12, i]
        a22 = m + h * L[_K22, i]
        det = a11 * a22 - a12 * a12
        L[_Y11, i] = a22 / det
        L[_Y12, i] = -a12 / det
        L[_Y22, i] = a11 / det


@kernel
def _pgs(W, bound, P, u, sweeps, tol, start):
    """Projected Gauss-Seidel sweeps on ``P`` with ``u = b - W P`` kept up to date; the stopping
    tests of :func:`solve_box_lcp`. Returns the sweeps done."""
    m = u.shape[0]
    for sweep in range(sweeps):
        change = 0.0
        for c in range(m):
            start[c] = u[c]
        for c in range(m):
            wcc = W[c, c]
            if bound[c] == 0.0 or wcc <= 0.0:
                continue
            new = P[c] + u[c] / wcc
            if new > bound[c]:
                new = bound[c]
            elif new < -bound[c]:
                new = -bound[c]
            step = new - P[c]
            if step == 0.0:
                continue
            if abs(step) * wcc > change:
                change = abs(step) * wcc
            P[c] = new
            for r in range(m):
                u[r] -= W[r, c] * step
        if change <= tol:
            return sweep + 1
        drift = 0.0
        for c in range(m):
            if abs(u[c] - start[c]) > drift:
                drift = abs(u[c] - start[c])
        if drift <= tol:
            return sweep + 1
    return sweeps


@kernel
def box_residual(W, bound, P, u):
    """The largest velocity by which ``P`` misses the box problem of :func:`solve_box_lcp`:
    ``max_c W_cc |clip(P_c + u_c / W_cc) - P_c|``, m/s (0 at the solution).

    Parameters
    ----------
    W : ndarray, shape (m, m)
        Delassus operator, s/kg.
    bound : ndarray, shape (m,)
        Largest impulse of each component, N s.
    P : ndarray, shape (m,)
        Impulses, N s.
    u : ndarray, shape (m,)
        ``b - W P``, m/s.

    Returns
    -------
    float
        m/s.
    """
    worst = 0.0
    for c in range(u.shape[0]):
        wcc = W[c, c]
        if bound[c] == 0.0 or wcc <= 0.0:
            continue
        new = min(max(P[c] + u[c] / wcc, -bound[c]), bound[c])
        worst = max(worst, abs(new - P[c]) * wcc)
    return worst


@kernel
def _subspace_step(W, bound, P, u):
    """Move the impulses strictly inside their bounds towards ``u = 0`` on those components:
    the least-norm ``d`` with ``W_SS d = u_S`` (eigen-decomposition; ``W_SS`` may be singular),
    cut at the first bound it reaches. Returns True when the whole step was taken."""
    m = u.shape[0]
    idx = np.empty(m, dtype=np.int64)
    k = 0
    for c in range(m):
        if bound[c] > 0.0 and W[c, c] > 0.0 and abs(P[c]) < bound[c]:
            idx[k] = c
            k += 1
    if k == 0:
        return True
    A = np.empty((k, k))
    for i in range(k):
        for j in range(k):
            A[i, j] = 0.5 * (W[idx[i], idx[j]] + W[idx[j], idx[i]])
    lam, V = np.linalg.eigh(A)
    cut = 1e-12 * max(lam[k - 1], 0.0)
    d = np.zeros(k)
    for e in range(k):
        if lam[e] > cut:
            proj = 0.0
            for i in range(k):
                proj += V[i, e] * u[idx[i]]
            proj /= lam[e]
            for i in range(k):
                d[i] += proj * V[i, e]
    alpha = 1.0
    for i in range(k):
        c = idx[i]
        if d[i] > 0.0 and P[c] + d[i] > bound[c]:
            alpha = min(alpha, (bound[c] - P[c]) / d[i])
        elif d[i] < 0.0 and P[c] + d[i] < -bound[c]:
            alpha = min(alpha, (-bound[c] - P[c]) / d[i])
    for i in range(k):
        c = idx[i]
        step = alpha * d[i]
        P[c] = min(max(P[c] + step, -bound[c]), bound[c])
        for r in range(m):
            u[r] -= W[r, c] * step
    return alpha >= 1.0


@kernel
def solve_box_lcp(W, b, bound, P, sweeps, tol):
    """Projected Gauss-Seidel for ``u = b - W P``, ``P_c in bound_c Sgn(u_c)``, then subspace
    steps; ``P`` in place.

    Each sweep sets every component to the value that makes its ``u_c`` zero, clipped to
    ``[-bound_c, bound_c]``; it converges for a positive semi-definite ``W`` (the impulses
    minimize the convex ``1/2 P.W P - b.P`` over the box). ``u`` is kept up to date as the
    impulses change (one column of ``W`` per change), so a sweep costs what it did when each
    ``u_c`` was recomputed.

    The sweeps stop after the first one in which either no component's velocity changes by more
    than ``tol`` when it is updated (converged), or the velocities ``u`` at the sweep's end
    differ from those at its start by at most ``tol`` everywhere. The second test ends the
    sweeps of a degenerate problem: the chain's friction has 2N components on N + 2 degrees of
    freedom, so ``W = G M^-1 G^T`` is singular, and while several links stick the impulses can
    drift along its null space (``G^T dP = 0``: no velocity changes) for thousands of sweeps
    before a bound stops them, with the sticking links still up to about 1e-7 m/s from rest.
    So, while :func:`box_residual` is above ``tol``, a subspace step follows (the components
    strictly inside their bounds moved by the least-norm solution of ``W_SS d = u_S``, cut at
    the first bound: the projected Gauss-Seidel subspace minimization of Silcowitz, Niebe and
    Erleben, GRAPP 2010) and more sweeps, at most ``POLISH_ROUNDS`` times.

    Parameters
    ----------
    W : ndarray, shape (m, m)
        Delassus operator ``G M^{-1} G^T``, symmetric positive semi-definite, s/kg.
    b : ndarray, shape (m,)
        Link-frame velocities without the friction impulses, ``G v_f``, m/s.
    bound : ndarray, shape (m,)
        Largest impulse of each component, ``h m g mu``, N s (>= 0).
    P : ndarray, shape (m,)
        Start (the previous step's impulses), overwritten with the solution, N s.
    sweeps : int
        Most sweeps in all.
    tol : float
        The velocity change that ends the sweeps (either test) and the residual the subspace
        steps aim for, m/s.

    Returns
    -------
    int
        Sweeps done.
    """
    m = b.shape[0]
    u = np.empty(m)
    start = np.empty(m)
    for k in range(m):
        if P[k] > bound[k]:
            P[k] = bound[k]
        elif P[k] < -bound[k]:
            P[k] = -bound[k]
        if bound[k] == 0.0 or W[k, k] <= 0.0:
            P[k] = 0.0
    for c in range(m):
        acc = b[c]
        for d in range(m):
            acc -= W[c, d] * P[d]
        u[c] = acc
    done = _pgs(W, bound, P, u, min(sweeps, PGS_FIRST), tol, start)  # the rest between subspace steps
    for r in range(POLISH_ROUNDS):
        if box_residual(W, bound, P, u) <= tol:
            break
        _subspace_step(W, bound, P, u)
        if box_residual(W, bound, P, u) <= tol:
            break
        done += _pgs(W, bound, P, u, max(1, (sweeps - done) // (POLISH_ROUNDS - r)), tol, start)
    return done


@kernel
def _exact_velocity(xm, v, vnew, n, pp, h, W, L, acc, Wd, bound, imp, b, stats):
    """``vnew``: Moreau-Jean with the Coulomb terms set-valued (module docstring); the torques in
    ``L[Q]``. Adds the impulses' dissipated work to ``stats[8]``, the sweeps' maximum to ``stats[9]``."""
    nq = n + 2
    m2 = 2 * n
    centre_velocities(xm, v, n, pp, W, L)
    ground_forces(n, pp, 0.0, W, L, False)  # the smooth part explicit, Y = I / m
    chain_accelerations(n, pp, W, L, True, acc)
    for j in range(nq):
        vnew[j] = v[j] + h * acc[j]
    centre_velocities(xm, vnew, n, pp, W, L)  # G v_f (the angles are the same)
    for i in range(n):
        c, s = W[_C, i], W[_S, i]
        b[2 * i] = c * L[_VX, i] + s * L[_VY, i]
        b[2 * i + 1] = -s * L[_VX, i] + c * L[_VY, i]
    for i in range(n):
        L[_Q, i] = 0.0
    for col in range(m2):  # column col of the Delassus operator: a unit force on one link
        for i in range(n):
            L[_EX, i] = 0.0
            L[_EY, i] = 0.0
        j = col // 2
        c, s = W[_C, j], W[_S, j]
        if col % 2 == 0:
            L[_EX, j], L[_EY, j] = c, s
        else:
            L[_EX, j], L[_EY, j] = -s, c
        chain_accelerations(n, pp, W, L, False, acc)
        for i in range(n):
            ci, si = W[_C, i], W[_S, i]
            Wd[2 * i, col] = ci * L[_AX, i] + si * L[_AY, i]
            Wd[2 * i + 1, col] = -si * L[_AX, i] + ci * L[_AY, i]
    sweeps = solve_box_lcp(Wd, b, bound, imp, PGS_SWEEPS, PGS_TOL)
    if sweeps > stats[9]:
        stats[9] = sweeps
    for i in range(n):  # the impulses -P as forces over a unit time: the velocity change
        c, s = W[_C, i], W[_S, i]
        L[_EX, i] = -(c * imp[2 * i] - s * imp[2 * i + 1])
        L[_EY, i] = -(s * imp[2 * i] + c * imp[2 * i + 1])
    chain_accelerations(n, pp, W, L, False, acc)
    for j in range(nq):
        vnew[j] += acc[j]
    work = 0.0
    for c in range(m2):
        u = b[c]
        for d in range(m2):
            u -= Wd[c, d] * imp[d]
        work += imp[c] * u
    stats[8] += work
