"""The robot's parameters packed as the float array the compiled kernels take::

    p = [m, l, J, c_t, c_n, n_c, (mu_t, mu_n, eps, g) * n_c]

a viscous part plus ``n_c`` Coulomb terms, each ``m g mu sgn(v)`` (``eps = 0``) or
``m g mu tanh(v / eps)`` (eq. 14-17); :func:`supports` says whether a friction law packs,
:func:`same_model` whether two packed models are the same.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from .friction import CoulombFriction, FrictionSum, NoFriction, ViscousFriction

__all__ = ["pack_robot", "same_model", "supports"]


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

    Parameters
    ----------
    robot : SnakeRobot
        The robot whose friction law is asked about.

    Returns
    -------
    bool
    """
    return _friction_terms(getattr(robot, "friction", None), [0.0, 0.0], [])


def pack_robot(robot) -> np.ndarray:
    """Model parameters of ``robot`` as the float array the kernels take.

    Parameters
    ----------
    robot : SnakeRobot
        Its friction must satisfy :func:`supports`.

    Returns
    -------
    ndarray, shape (6 + 4 n_c,)
        ``[m, l, J, c_t, c_n, n_c, (mu_t, mu_n, eps, g) * n_c]`` (kg, m, kg m^2, N s/m, N s/m,
        -, then -, -, m/s, m/s^2), ``n_c`` the number of Coulomb terms.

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


@kernel(inline="always")
def same_model(pp, pc):
    """True when the packed models ``pp`` and ``pc`` are equal entry for entry (sign of zero
    included; a NaN never equals), so that a kernel of ``pc`` gives what the same kernel of
    ``pp`` would, to the bit.

    Parameters
    ----------
    pp, pc : ndarray
        Packed models (:func:`pack_robot`).

    Returns
    -------
    bool
    """
    if pp.shape[0] != pc.shape[0]:
        return False
    for i in range(pp.shape[0]):
        if not (pp[i] == pc[i] and math.copysign(1.0, pp[i]) == math.copysign(1.0, pc[i])):
            return False
    return True
