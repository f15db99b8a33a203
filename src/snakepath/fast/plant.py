"""Compiled (Numba) snake dynamics, eq. (9)-(30), equal to :mod:`snakepath.model.dynamics`.

Everything but the dense mass matrix costs O(N):

* ``K w`` and ``K^T f`` (link-centre offsets from the CM, eq. 2-8) are prefix sums, since
  ``K = L - 1 c^T`` with ``L`` lower triangular (2 below the diagonal, 1 on it) and
  ``c_j = (2N - 2j - 1) / N`` (0-based ``j``); hence ``V w = K^T (K w)`` is O(N) too.
* ``(V o cos(theta_i - theta_j)) w = c o V (c o w) + s o V (s o w)`` and the same with
  ``sin`` (Coriolis, eq. 11) need no N x N matrix.
* Forward dynamics does not factor ``M``: it solves for the N-1 joint reaction forces of the
  Newton-Euler equations of the links, a block-tridiagonal (2 x 2 blocks) symmetric positive
  definite system, then reads off the angular accelerations. This is the same motion as
  ``M x_ddot + h = B tau`` (eq. 11) to round-off; the CM block is ``N m p_ddot = -sum f_i``.
* ``beta`` and ``f_theta`` (eq. 26) need only the last row of ``M_a``: ``(A 1)`` summed
  (``m22`` is ``diag(M_a[N-1, N-1], N m, N m)``).

Model parameters are packed in one float array (see :func:`pack_robot`)::

    p = [m, l, J, c_t, c_n, n_c, (mu_t, mu_n, eps, g) * n_c]

a viscous part plus ``n_c`` Coulomb terms, each ``m g mu sgn(v)`` (``eps = 0``) or
``m g mu tanh(v / eps)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.dynamics import PartialLinearization
from ..model.friction import CoulombFriction, FrictionSum, NoFriction, ViscousFriction

#: Rows of the work array used by the kernels (each of length N).
N_WORK = 20

# Work rows (each a length-N vector).
_TH, _DTH, _C, _S, _VT, _VN, _FX, _FY = 0, 1, 2, 3, 4, 5, 6, 7
_T1, _T2, _T3, _T4, _T5, _T6 = 8, 9, 10, 11, 12, 13
_ROW = 14  # row N-1 of M_a
_TV, _AV, _V, _MV = 16, 17, 18, 19


# ---------------------------------------------------------------------------------------
# Packing
# ---------------------------------------------------------------------------------------
def _friction_terms(friction, viscous, coulomb) -> bool:
    if type(friction) is NoFriction:
        return True
    if type(friction) is ViscousFriction:
        viscous[0] += friction.ct
        viscous[1] += friction.cn
        return True
    if type(friction) is CoulombFriction:
        coulomb.append((friction.mu_t, friction.mu_n, friction.smoothing, friction.g))
        return True
    if type(friction) is FrictionSum:
        return all(_friction_terms(part, viscous, coulomb) for part in friction.models)
    return False


def supports(robot) -> bool:
    """True when ``robot``'s friction is built from the built-in laws only.

    Custom :class:`~snakepath.model.FrictionModel` subclasses cannot be compiled; callers
    then fall back to the reference model.
    """
    return _friction_terms(getattr(robot, "friction", None), [0.0, 0.0], [])


def pack_robot(robot) -> np.ndarray:
    """Model parameters of ``robot`` as the float array the kernels take.

    Raises
    ------
    TypeError
        If the friction law is not a combination of the built-in ones (see :func:`supports`).
    """
    viscous, coulomb = [0.0, 0.0], []
    if not _friction_terms(robot.friction, viscous, coulomb):
        raise TypeError(
            f"friction model {robot.friction!r} cannot be compiled: use the reference model "
            "(snakepath.fast.supports(robot) is False)"
        )
    head = [robot.mass, robot.half_length, robot.inertia, viscous[0], viscous[1], float(len(coulomb))]
    return np.array(head + [v for term in coulomb for v in term], dtype=np.float64)


# ---------------------------------------------------------------------------------------
# O(N) building blocks
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def _sgn(v, eps):
    if eps == 0.0:
        if v > 0.0:
            return 1.0
        if v < 0.0:
            return -1.0
        return 0.0 * v  # 0, or nan for nan
    return math.tanh(v / eps)


@njit(cache=True)
def k_apply(w, out):
    """``out = K w`` with ``K`` the centre-offset matrix of eq. (2)-(8); O(N)."""
    n = w.shape[0]
    cw = 0.0
    for j in range(n):
        cw += (2 * n - 2 * j - 1) * w[j]
    cw /= n
    run = 0.0
    for i in range(n):
        out[i] = w[i] + 2.0 * run - cw
        run += w[i]


@njit(cache=True)
def kt_apply(f, out):
    """``out = K^T f``; O(N)."""
    n = f.shape[0]
    tot = 0.0
    for i in range(n):
        tot += f[i]
    run = 0.0
    for j in range(n - 1, -1, -1):
        out[j] = f[j] + 2.0 * run - (2 * n - 2 * j - 1) / n * tot
        run += f[j]


@njit(cache=True)
def v_apply(w, tmp, out):
    """``out = V w = K^T K w``; ``tmp`` is scratch of length N."""
    k_apply(w, tmp)
    kt_apply(tmp, out)


@njit(cache=True)
def _angles(x, n, th):
    """``theta = T x[:N]`` (eq. 1): reverse cumulative sum."""
    acc = 0.0
    for i in range(n - 1, -1, -1):
        acc += x[i]
        th[i] = acc


@njit(cache=True)
def _kinematics(x, xdot, n, work):
    th, dth, c, s = work[_TH], work[_DTH], work[_C], work[_S]
    _angles(x, n, th)
    _angles(xdot, n, dth)
    for i in range(n):
        c[i] = math.cos(th[i])
        s[i] = math.sin(th[i])


@njit(cache=True)
def _friction_vectors(xdot, n, p, work):
    """Global friction vectors ``R_i f^{link,i}`` of every link (eq. 12-17) into rows FX, FY.

    Needs the kinematics rows filled. They point along the velocity they resist.
    """
    l = p[1]
    m = p[0]
    ct, cn = p[3], p[4]
    nc = int(p[5])
    dth, c, s = work[_DTH], work[_C], work[_S]
    a, b = work[_T1], work[_T2]
    ka, kb = work[_T3], work[_T4]
    fx, fy = work[_FX], work[_FY]
    for i in range(n):
        a[i] = s[i] * dth[i]
        b[i] = c[i] * dth[i]
    k_apply(a, ka)
    k_apply(b, kb)
    pxd, pyd = xdot[n], xdot[n + 1]
    for i in range(n):
        vx = pxd - l * ka[i]
        vy = pyd + l * kb[i]
        vt = c[i] * vx + s[i] * vy
        vn = -s[i] * vx + c[i] * vy
        ft = ct * vt
        fn = cn * vn
        for k in range(nc):
            base = 6 + 4 * k
            w = m * p[base + 3]
            ft += w * p[base] * _sgn(vt, p[base + 2])
            fn += w * p[base + 1] * _sgn(vn, p[base + 2])
        fx[i] = c[i] * ft - s[i] * fn
        fy[i] = s[i] * ft + c[i] * fn


@njit(cache=True)
def _bias(x, xdot, n, p, work, h):
    """``h = C(x, xdot) xdot + tau_f`` (eq. 11, 18) into ``h`` (N+2); O(N).

    Fills the kinematics and friction rows of ``work`` on the way.
    """
    m, l = p[0], p[1]
    _kinematics(x, xdot, n, work)
    _friction_vectors(xdot, n, p, work)
    dth, c, s = work[_DTH], work[_C], work[_S]
    fx, fy = work[_FX], work[_FY]
    a, b, va, vb, tmp = work[_T1], work[_T2], work[_T3], work[_T4], work[_T5]
    ml2 = m * l * l
    # Coriolis: m l^2 (V o sin(theta_i - theta_j)) dtheta^2 = m l^2 (s o V(c w) - c o V(s w)).
    for i in range(n):
        w = dth[i] * dth[i]
        a[i] = c[i] * w
        b[i] = s[i] * w
    v_apply(a, tmp, va)
    v_apply(b, tmp, vb)
    # Friction, angular part: l (-s o K^T f_x + c o K^T f_y) (eq. 18).
    kt_apply(fx, a)
    kt_apply(fy, b)
    acc = 0.0
    for i in range(n):
        acc += ml2 * (s[i] * va[i] - c[i] * vb[i]) + l * (-s[i] * a[i] + c[i] * b[i])
        h[i] = acc  # T^T: cumulative sum
    sx = 0.0
    sy = 0.0
    for i in range(n):
        sx += fx[i]
        sy += fy[i]
    h[n] = sx
    h[n + 1] = sy


@njit(cache=True)
def _a_apply(w, n, p, work, out):
    """``out = A w``, ``A = J I + m l^2 V o cos(theta_i - theta_j)``; needs kinematics rows."""
    m, l, J = p[0], p[1], p[2]
    c, s = work[_C], work[_S]
    a, b, va, vb, tmp = work[_T1], work[_T2], work[_T3], work[_T4], work[_T5]
    for i in range(n):
        a[i] = c[i] * w[i]
        b[i] = s[i] * w[i]
    v_apply(a, tmp, va)
    v_apply(b, tmp, vb)
    ml2 = m * l * l
    for i in range(n):
        out[i] = J * w[i] + ml2 * (c[i] * va[i] + s[i] * vb[i])


@njit(cache=True)
def _ma_apply(v, n, p, work, out):
    """``out = M_a v = T^T A T v`` for the angular block (eq. 11); O(N)."""
    tv, av = work[_TV], work[_AV]
    _angles(v, n, tv)
    _a_apply(tv, n, p, work, av)
    acc = 0.0
    for i in range(n):
        acc += av[i]
        out[i] = acc


@njit(cache=True)
def _last_row(n, p, work, row):
    """Row N-1 of ``M_a`` (= its last column): cumulative sum of ``A 1``; O(N)."""
    ones, a1 = work[_TV], work[_AV]
    for i in range(n):
        ones[i] = 1.0
    _a_apply(ones, n, p, work, a1)
    acc = 0.0
    for i in range(n):
        acc += a1[i]
        row[i] = acc


# ---------------------------------------------------------------------------------------
# Model functions (kernels)
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def mass_matrix_kernel(x, p, out):
    """Dense ``M(q_a) = blockdiag(T^T A T, N m I2)`` (eq. 11) into ``out`` (N+2, N+2); O(N^2)."""
    n = x.shape[0] - 2
    m, l, J = p[0], p[1], p[2]
    th = np.empty(n)
    _angles(x, n, th)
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


@njit(cache=True)
def bias_kernel(x, xdot, p, work, h):
    """``h = C(x, xdot) xdot + tau_f`` (eq. 11, 18) into ``h`` (N+2,)."""
    _bias(x, xdot, x.shape[0] - 2, p, work, h)


@njit(cache=True)
def forward_dynamics_kernel(x, xdot, tau, p, work, xddot):
    """``x_ddot = M^{-1}(B tau - h)`` (eq. 11) into ``xddot`` (N+2,); O(N).

    Newton-Euler per link with joint reaction forces ``F_k`` (force of link k+1 on link k):
    ``m a_i = F_i - F_{i-1} + E_i``, ``J theta_ddot_i = l u_i . (F_i + F_{i-1}) + Q_i`` with
    ``E_i`` minus the friction vector, ``u_i = (-sin theta_i, cos theta_i)`` and
    ``Q_i = tau_i - tau_{i-1}``; the joint constraint ``a_{k+1} - a_k = l(eps_k + eps_{k+1})``
    gives a block-tridiagonal system in ``F``, solved by block elimination.
    """
    n = x.shape[0] - 2
    m, l, J = p[0], p[1], p[2]
    _kinematics(x, xdot, n, work)
    _friction_vectors(xdot, n, p, work)
    dth, c, s = work[_DTH], work[_C], work[_S]
    fx, fy = work[_FX], work[_FY]
    q = work[_T1]  # generalized torques on the absolute angles, Q = T^{-T} [tau, 0]
    for i in range(n):
        q[i] = (tau[i] if i < n - 1 else 0.0) - (tau[i - 1] if i > 0 else 0.0)
    nj = n - 1
    # Per joint k: inverse of the eliminated diagonal block (3 entries) and the reduced rhs (2).
    d11, d12, d22 = work[_T2], work[_T3], work[_T4]
    r1, r2 = work[_T5], work[_T6]
    F1, F2 = work[_VT], work[_VN]
    ia = 1.0 / m
    b = l * l / J
    lj = l / J
    p11 = 0.0
    p12 = 0.0
    p22 = 0.0
    for k in range(nj):
        ux0, uy0 = -s[k], c[k]
        ux1, uy1 = -s[k + 1], c[k + 1]
        D11 = 2.0 * ia + b * (ux0 * ux0 + ux1 * ux1)
        D12 = b * (ux0 * uy0 + ux1 * uy1)
        D22 = 2.0 * ia + b * (uy0 * uy0 + uy1 * uy1)
        w0 = dth[k] * dth[k]
        w1 = dth[k + 1] * dth[k + 1]
        R1 = -lj * (q[k] * ux0 + q[k + 1] * ux1) + l * (w0 * c[k] + w1 * c[k + 1]) - ia * (fx[k + 1] - fx[k])
        R2 = -lj * (q[k] * uy0 + q[k + 1] * uy1) + l * (w0 * s[k] + w1 * s[k + 1]) - ia * (fy[k + 1] - fy[k])
        if k > 0:
            # Off-diagonal block between joints k-1 and k: -I/m + b u_k u_k^T (symmetric).
            B11 = -ia + b * ux0 * ux0
            B12 = b * ux0 * uy0
            B22 = -ia + b * uy0 * uy0
            # W = B Dinv_{k-1};  D -= W B;  R -= W r_{k-1}
            W11 = B11 * p11 + B12 * p12
            W12 = B11 * p12 + B12 * p22
            W21 = B12 * p11 + B22 * p12
            W22 = B12 * p12 + B22 * p22
            D11 -= W11 * B11 + W12 * B12
            D12 -= W11 * B12 + W12 * B22
            D22 -= W21 * B12 + W22 * B22
            R1 -= W11 * r1[k - 1] + W12 * r2[k - 1]
            R2 -= W21 * r1[k - 1] + W22 * r2[k - 1]
        det = D11 * D22 - D12 * D12
        p11 = D22 / det
        p12 = -D12 / det
        p22 = D11 / det
        d11[k], d12[k], d22[k] = p11, p12, p22
        r1[k], r2[k] = R1, R2
    for k in range(nj - 1, -1, -1):
        R1, R2 = r1[k], r2[k]
        if k < nj - 1:
            ux1, uy1 = -s[k + 1], c[k + 1]
            B11 = -ia + b * ux1 * ux1
            B12 = b * ux1 * uy1
            B22 = -ia + b * uy1 * uy1
            R1 -= B11 * F1[k + 1] + B12 * F2[k + 1]
            R2 -= B12 * F1[k + 1] + B22 * F2[k + 1]
        F1[k] = d11[k] * R1 + d12[k] * R2
        F2[k] = d12[k] * R1 + d22[k] * R2
    thdd = work[_T2]
    for i in range(n):
        gx = (F1[i] if i < nj else 0.0) + (F1[i - 1] if i > 0 else 0.0)
        gy = (F2[i] if i < nj else 0.0) + (F2[i - 1] if i > 0 else 0.0)
        thdd[i] = (l * (-s[i] * gx + c[i] * gy) + q[i]) / J
    for i in range(n - 1):
        xddot[i] = thdd[i] - thdd[i + 1]
    xddot[n - 1] = thdd[n - 1]
    sx = 0.0
    sy = 0.0
    for i in range(n):
        sx += fx[i]
        sy += fy[i]
    xddot[n] = -sx / (n * m)
    xddot[n + 1] = -sy / (n * m)


@njit(cache=True)
def partial_linearization_kernel(x, xdot, p, work, h, beta):
    """``(f_theta, f_x, f_y)`` (returned) and ``beta`` (into ``beta``, N-1) of eq. (26)-(30).

    ``m22 = diag(M_a[N-1, N-1], N m, N m)``, so ``beta = -M_a[N-1, :N-1] / M_a[N-1, N-1]``,
    ``f_theta = -h[N-1] / M_a[N-1, N-1]``, ``f_x, f_y = -h[N:] / (N m)``. ``h`` (N+2) and the
    row ``work[_ROW]`` are left filled for :func:`linearizing_torque_kernel`.
    """
    n = x.shape[0] - 2
    m = p[0]
    _bias(x, xdot, n, p, work, h)
    row = work[_ROW]
    _last_row(n, p, work, row)
    mnn = row[n - 1]
    for i in range(n - 1):
        beta[i] = -row[i] / mnn
    return -h[n - 1] / mnn, -h[n] / (n * m), -h[n + 1] / (n * m)


@njit(cache=True)
def linearizing_torque_after(n, p, work, h, vartheta, tau):
    """Torques of eq. (24) once :func:`partial_linearization_kernel` has filled ``h``, the row.

    ``tau = m11 vartheta - m12 m22^{-1} (m21 vartheta + h2) + h1`` with ``m12`` zero but
    for its first column ``M_a[:N-1, N-1]``.
    """
    row = work[_ROW]
    v = work[_V]
    mv = work[_MV]
    for i in range(n - 1):
        v[i] = vartheta[i]
    v[n - 1] = 0.0
    _ma_apply(v, n, p, work, mv)
    coupling = h[n - 1]
    for i in range(n - 1):
        coupling += row[i] * vartheta[i]
    coupling /= row[n - 1]
    for i in range(n - 1):
        tau[i] = mv[i] - row[i] * coupling + h[i]


@njit(cache=True)
def linearizing_torque_kernel(x, xdot, vartheta, p, work, h, beta, tau):
    """Joint torques of eq. (24) giving ``q_a_ddot = vartheta`` into ``tau`` (N-1,)."""
    n = x.shape[0] - 2
    partial_linearization_kernel(x, xdot, p, work, h, beta)
    linearizing_torque_after(n, p, work, h, vartheta, tau)


# ---------------------------------------------------------------------------------------
# Python facade
# ---------------------------------------------------------------------------------------
class FastModel:
    """The compiled model of ``robot`` with the signatures of :class:`~snakepath.SnakeRobot`.

    Parameters
    ----------
    robot : SnakeRobot
        Must satisfy :func:`supports`.
    """

    def __init__(self, robot):
        self.robot = robot
        self.n_links = robot.n_links
        self.params = pack_robot(robot)
        self._work = np.empty((N_WORK, robot.n_links))

    def _state(self, x, name="x"):
        return np.ascontiguousarray(self.robot.check_state(x, name), dtype=np.float64)

    def mass_matrix(self, x) -> np.ndarray:
        """``M(q_a)`` (eq. 11), shape (N+2, N+2)."""
        n = self.n_links
        out = np.empty((n + 2, n + 2))
        mass_matrix_kernel(self._state(x), self.params, out)
        return out

    def bias_forces(self, x, xdot) -> np.ndarray:
        """``h = C xdot + tau_f`` (eq. 11, 18), shape (N+2,)."""
        h = np.empty(self.n_links + 2)
        bias_kernel(self._state(x), self._state(xdot, "xdot"), self.params, self._work, h)
        return h

    def forward_dynamics(self, x, xdot, tau) -> np.ndarray:
        """``xddot`` for joint torques ``tau`` (N-1,) (eq. 11), shape (N+2,)."""
        n = self.n_links
        tau = np.ascontiguousarray(tau, dtype=np.float64)
        if tau.shape != (n - 1,):
            raise ValueError(f"tau must have shape ({n - 1},) for {n} links (got {tau.shape})")
        out = np.empty(n + 2)
        forward_dynamics_kernel(self._state(x), self._state(xdot, "xdot"), tau, self.params, self._work, out)
        return out

    def partial_linearization(self, x, xdot) -> PartialLinearization:
        """``(f_theta, f_x, f_y, beta)`` of eq. (26)-(30)."""
        n = self.n_links
        h = np.empty(n + 2)
        beta = np.empty(n - 1)
        ft, fx, fy = partial_linearization_kernel(
            self._state(x), self._state(xdot, "xdot"), self.params, self._work, h, beta
        )
        return PartialLinearization(float(ft), float(fx), float(fy), beta)

    def linearizing_torque(self, x, xdot, vartheta) -> np.ndarray:
        """Joint torques of eq. (24) giving ``q_a_ddot = vartheta``, shape (N-1,)."""
        n = self.n_links
        vartheta = np.ascontiguousarray(vartheta, dtype=np.float64)
        if vartheta.shape != (n - 1,):
            raise ValueError(f"vartheta must have shape ({n - 1},) (got {vartheta.shape})")
        h = np.empty(n + 2)
        beta = np.empty(n - 1)
        tau = np.empty(n - 1)
        linearizing_torque_kernel(
            self._state(x), self._state(xdot, "xdot"), vartheta, self.params, self._work, h, beta, tau
        )
        return tau
