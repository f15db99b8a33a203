"""Packing for the compiled underwater kernels (:mod:`snakepath.model.water_kernels`): the
parameter layout, :func:`pack_water` and the work array."""

from __future__ import annotations

import numpy as np

from .friction import NoFriction, ViscousFriction
from .kernels import N_WORK
from .water import UnderwaterSnake

#: length of the packed parameters
N_WATER_PARAMS = 15
_M, _L, _J, _MUT, _MUN, _LAM1, _CT, _CN, _CT2, _CN2, _LAM2, _LAM3, _VX, _VY, _MUNK = range(N_WATER_PARAMS)
#: first row of the controller model's dense matrix in the work array (the plant's follows)
M_CONTROLLER = N_WORK


def supports_water(robot) -> bool:
    """True when ``robot`` packs for these kernels: an :class:`~snakepath.model.water.UnderwaterSnake`,
    or a ground robot with viscous friction or none.

    Parameters
    ----------
    robot : SnakeRobot
        Any robot.

    Returns
    -------
    bool
    """
    if isinstance(robot, UnderwaterSnake):
        return True
    return type(getattr(robot, "friction", None)) in (NoFriction, ViscousFriction)


def pack_water(robot) -> np.ndarray:
    """Parameters of ``robot`` as the float array of the water kernels.

    Parameters
    ----------
    robot : UnderwaterSnake or SnakeRobot
        A ground robot must have viscous friction or none (:func:`supports_water`).

    Returns
    -------
    ndarray, shape (N_WATER_PARAMS,)
        ``[m, l, J, mu_t, mu_n, lambda_1, c_t, c_n, c_t2, c_n2, lambda_2, lambda_3, V_x, V_y, munk]``.

    Raises
    ------
    TypeError
        For a ground robot with another friction law.
    """
    p = np.zeros(N_WATER_PARAMS)
    p[_M], p[_L], p[_J] = robot.mass, robot.half_length, robot.inertia
    if isinstance(robot, UnderwaterSnake):
        f = robot.fluid
        p[_MUT], p[_MUN], p[_LAM1] = f.added_mass_t, f.added_mass_n, f.added_inertia
        p[_CT], p[_CN], p[_CT2], p[_CN2] = f.ct, f.cn, f.ct_quad, f.cn_quad
        p[_LAM2], p[_LAM3] = f.rot_linear, f.rot_quad
        p[_VX], p[_VY] = f.current
        p[_MUNK] = 1.0 if f.munk_moment else 0.0
        return p
    friction = getattr(robot, "friction", None)
    if type(friction) is ViscousFriction:
        p[_CT], p[_CN] = friction.ct, friction.cn
    elif type(friction) is not NoFriction:
        raise TypeError(f"friction {friction!r} has no packed water form (viscous friction or none only)")
    return p


def make_water_work(n_links: int) -> np.ndarray:
    """Scratch array of the water kernels, shape ``(N_WORK + 2 (N+2), N+2)``.

    Parameters
    ----------
    n_links : int
        Number of links N.

    Returns
    -------
    ndarray
        Uninitialized float64.
    """
    return np.empty((N_WORK + 2 * (n_links + 2), n_links + 2))
