"""The layout of the packed controller array ``C`` (what each controller's ``pack()`` fills and
:func:`snakepath.control.kernels.control_law` reads), the rows of the work array ``W`` and
the diagnostics ``D`` the law writes, and its status codes.

Layout of ``C`` (indices are the module constants)::

    KIND            0 vhc (Section IV, also the head-swing VHC), 1 classic LOS, 2 open loop
    ALPHA OMEGA DELTA            serpenoid (43)
    KP KD KP_HEAD KD_HEAD        joint law (52), compensator (58)
    LOOK_AHEAD                   Delta of (44)
    FILTER_WN FILTER_PSI         reference filter (62)
    HEAD_MODE       0 filtered (Omega_1, the paper), 1 exact Phi_N(x)
    BETA_TOL                     |sum beta| below which (58) is undefined
    HEADING_GAIN                 k_theta of the classic LOS baseline
    GUIDE           0 LOS (44), 1 integral LOS (Kelasidi et al. 2017), 2 LOS with a current
                                 observer (after Kohl et al. 2016)
    SIGMA LEAD                   integral gain, curvature lead d
    TRACKED K_S                  arc-length state s_hat and its gain
    SPEED           0 constant omega, 1 speed loop on omega
    V_KP V_KI OMEGA_MIN OMEGA_MAX SPEED_PER_OMEGA FILTER_TIME OMEGA_TIME N_STEPS
    N_HARM C0                    head swing H(eta) = c_0 + sum a_k cos k eta + b_k sin k eta
    DOB_GAIN N_DOB               disturbance observer of the robust VHC: bandwidth L (1/s) and
                                 its number of states (N, or 0 without one)
    SHAPE_LIMIT                  bound q_max on the commanded joint angles |Phi_i| (0: none)
    PREVIEW                      curvature preview window p of integral LOS, m (0: kappa(s*))
    OBS_K1 OBS_K2 OBS_TIME OBS_SPEED0   current observer (GUIDE 2): velocity and current gains
                                 (1/s, 1/s), the relative-speed filter's time constant (s) and
                                 its initial value (m/s)
    GAIT_PROFILE    0 lateral undulation (43), 1 eel-like: joint i's amplitude alpha (N-i)/(N+1)
    then a_1..a_K, b_1..b_K, then N_STEPS pairs (t_i, v_ref_i)

Controller states ``z``: ``[phi_0, phi_0', eta, Omega_1, Omega_2]`` for the VHC, ``[eta]``
for the baselines, then ``path_s`` (tracked paths), ``los_integral`` (integral LOS) or the current observer's
``observer_vx, observer_vy, current_x, current_y, observer_speed``, and
``speed_lp1, speed_lp2, speed_integral, omega`` (speed loop) and the disturbance observer's
``dob_1 .. dob_{N-1}, dob_head`` (robust VHC), each only when used.
"""

from __future__ import annotations

import math

from ..model.kernels import ROW_FREE

# -- layout of C ----------------------------------------------------------------------------
KIND, ALPHA, OMEGA, DELTA = 0, 1, 2, 3
KP, KD, KP_HEAD, KD_HEAD = 4, 5, 6, 7
LOOK_AHEAD, FILTER_WN, FILTER_PSI, HEAD_MODE, BETA_TOL, HEADING_GAIN = 8, 9, 10, 11, 12, 13
GUIDE, SIGMA, LEAD, TRACKED, K_S = 14, 15, 16, 17, 18
SPEED, V_KP, V_KI, OMEGA_MIN, OMEGA_MAX, SPEED_PER_OMEGA, FILTER_TIME, OMEGA_TIME, N_STEPS = (
    19, 20, 21, 22, 23, 24, 25, 26, 27,
)  # fmt: skip
N_HARM, C0 = 28, 29
DOB_GAIN, N_DOB = 30, 31
SHAPE_LIMIT = 32
PREVIEW = 33
OBS_K1, OBS_K2, OBS_TIME, OBS_SPEED0 = 34, 35, 36, 37
GAIT_PROFILE = 38
HEADER = 39  # a_k start here
#: states of the current observer (GUIDE 2): CM velocity estimate, current estimate, relative speed
N_OBSERVER = 5
#: the smallest relative speed (m/s) the crab angle is computed with
OBS_SPEED_MIN = 0.01

#: ``lambda`` (1/s) of the joint-limit barrier on ``phi_0`` (see :func:`offset_barrier`)
SHAPE_RATE = 10.0

VHC, CLASSIC_LOS, OPEN_LOOP = 0, 1, 2
KINDS = {"vhc": VHC, "classic-los": CLASSIC_LOS, "open-loop": OPEN_LOOP}
HEAD_MODES = {"filtered": 0.0, "exact": 1.0}
GUIDES = {"los": 0.0, "integral_los": 1.0, "current_observer": 2.0}

# -- rows of W used here (beyond the plant kernels' rows) -----------------------------------
ROW_S, ROW_Y, ROW_YD, ROW_DQ = ROW_FREE, ROW_FREE + 1, ROW_FREE + 2, ROW_FREE + 3
#: each joint's gait amplitude (:func:`snakepath.control.kernels.gait_amplitude`), rad
ROW_AMP = ROW_FREE + 4

# -- diagnostics in D -------------------------------------------------------------------------
D_CROSS_TRACK, D_LOS_ANGLE, D_PATH_S, D_PHI0_DDOT, D_BETA_SUM, D_HEAD_REF = 0, 1, 2, 3, 4, 5
D_PATH_RATE, D_V_REF, D_OMEGA, D_PHI0, D_DPHI0, D_DENOM = 6, 7, 8, 9, 10, 11
D_SHAPE_SATURATED = 12  # 1 while the joint-limit saturation acts on phi_0, else 0
N_DIAG = 13

# -- status codes (0 = fine); the engines add their own above these -------------------------
OK, BETA_VANISHED, OFFSET_SINGULAR = 0, 3, 5

TWO_PI = 2.0 * math.pi
