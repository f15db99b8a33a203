"""The controller interface shared by the paper's VHC and the baselines.

A controller is separate from the plant (STYLE: dm_control's physics/task split). It owns
its internal states ``z`` and is a pure function of ``(t, x, xdot, z)``: the simulator
integrates ``z`` beside the plant and can re-evaluate every output afterwards.
"""

from __future__ import annotations

import dataclasses
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np


@dataclass
class ControlOutput:
    """What a controller computes at one instant.

    Attributes
    ----------
    tau : (N-1,) joint torques, N m.
    zdot : time derivative of the controller states.
    y, ydot : (N,) outputs of eq. (47) and (49) (joint errors, then the head-angle error).
    cross_track : signed cross-track error e, m.
    los_angle : LOS head-angle reference Phi_N(x) of eq. (44), rad.
    path_s : arc length of the CM's projection on the path, m.
    extras : controller-specific diagnostics (e.g. ``phi0_ddot``, ``beta_sum``).
    """

    tau: np.ndarray
    zdot: np.ndarray
    y: np.ndarray
    ydot: np.ndarray
    cross_track: float
    los_angle: float
    path_s: float
    extras: dict = field(default_factory=dict)


class ControllerError(RuntimeError):
    """The control law is undefined at this state (e.g. ``sum(beta) = 0`` in eq. 58)."""


class Controller(ABC):
    """Extension point for controllers: states, their initial values, and :meth:`evaluate`."""

    #: names of the controller states, in the order of ``z``
    state_names: tuple[str, ...] = ()
    #: identifier used in result files and ``snakepath compare``
    name: str = "controller"

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @abstractmethod
    def initial_state(self, x0: np.ndarray, xdot0: np.ndarray) -> np.ndarray:
        """Controller states at ``t = 0`` for the plant state ``(x0, xdot0)``.

        Parameters
        ----------
        x0 : ndarray, shape (N+2,)
            Initial plant state ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot0 : ndarray, shape (N+2,)
            Its time derivative, rad/s and m/s.

        Returns
        -------
        ndarray, shape (n_states,)
            ``z0``, in the order of :attr:`state_names`.
        """

    @abstractmethod
    def evaluate(self, t: float, x: np.ndarray, xdot: np.ndarray, z: np.ndarray) -> ControlOutput:
        """Torques, state derivatives and diagnostics at one instant.

        Parameters
        ----------
        t : float
            Time, s.
        x : ndarray, shape (N+2,)
            Plant state ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : ndarray, shape (N+2,)
            Its time derivative, rad/s and m/s.
        z : ndarray, shape (n_states,)
            Controller states.

        Returns
        -------
        ControlOutput

        Raises
        ------
        ControllerError
            Where the control law is undefined.
        """


def positive_floats(obj, names) -> None:
    """Store each named field of the frozen dataclass ``obj`` as a float, refusing a value that
    is not finite and > 0 (the gains of the joint and head loops).

    Parameters
    ----------
    obj : dataclass instance
        Frozen; called from its ``__post_init__``.
    names : iterable of str
        The fields to check.
    """
    for name in names:
        v = float(getattr(obj, name))
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be finite and > 0 (got {v})")
        object.__setattr__(obj, name, v)


def check_packed(obj, packed: tuple[str, ...], not_packed: tuple[str, ...] = ()) -> None:
    """Raise ``TypeError`` when a dataclass field of ``obj`` is neither packed nor declared as
    not affecting the dynamics, so that a new field can never be silently ignored by the
    kernels (``pack()`` calls this first).

    Parameters
    ----------
    obj : dataclass instance
        The parameter object being packed.
    packed : tuple of str
        The fields ``pack()`` writes into the packed array.
    not_packed : tuple of str
        The fields declared as not affecting the dynamics.
    """
    names = {f.name for f in dataclasses.fields(obj)}
    unknown = sorted(names - set(packed) - set(not_packed))
    if unknown:
        raise TypeError(
            f"{type(obj).__name__}.{unknown[0]} is neither packed for the control kernels nor declared "
            "as not affecting the dynamics; extend pack() (or the declaration) of "
            f"{type(obj).__name__}"
        )


class UnsupportedByKernels(TypeError):
    """A parameter object the compiled kernels cannot represent (a user subclass or a Python
    path); the message says which and why."""
