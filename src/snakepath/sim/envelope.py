"""The physical envelope of a run: where the closed loop's numbers still describe a snake.

A run that leaves the envelope stops with status ``left_envelope`` (a state that is not
finite or grows past ``max_state`` stops with ``diverged``) and a reason naming what left it
and when; the samples computed before are kept. The thresholds (:class:`Envelope`, settable in
a scenario's ``[simulation]`` section, docs/envelope.md):

* **joints**: every joint angle ``q_i`` (``i = 1 .. N-1``) inside ``(-joint_limit,
  joint_limit)``, by default ``(-pi, pi)``: at ``|q_i| = pi`` link ``i`` lies folded back on link
  ``i+1``, so past it the links pass through each other. A robot with its own joint limits
  (an attribute ``joint_limit``, rad) uses the smaller of the two;
* **angular rates**: ``|dq_i/dt|`` and ``|dtheta_N/dt|`` at most ``max_angular_rate`` rad/s;
* **speed**: the centre-of-mass speed ``|dp/dt|`` at most ``max_speed`` m/s (default 100 body
  lengths per second);
* **torque**: ``|tau_i|`` at most ``max_torque`` N m (default 100 times the torque of the
  whole robot's weight on a lever of one body length, ``100 N m g 2 N l``);
* **energy**: the kinetic energy (9) at most ``max_kinetic_energy`` J (default: the whole
  robot moving at ``max_speed``, ``N m max_speed^2 / 2``), so energy pumped into the body
  without bound stops the run even while each single rate is still inside its bound.

Divergence (:func:`divergence`) looks only at quantities that can diverge: every state must
be finite, and the velocities ``xdot`` and the joint angles ``q_1 .. q_{N-1}`` must stay below
``max_state`` in magnitude. The gait phase ``eta = omega t``, the arc length, the head angle
``theta_N`` and the absolute position grow with time or sit wherever the map puts them (a
start at ``p = 2e6 m`` is fine), so their magnitude is never a sign of divergence.

Both engines call the same array functions: :func:`first_violation` on a block of samples
``(t, x, xdot, tau)`` and :func:`divergence` on one state vector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np

from ..model import kinematics
from .result import Status

STANDARD_GRAVITY = 9.80665  # m/s^2, the scale of the default torque bound
#: default ``max_speed`` in body lengths per second
SPEED_BODY_LENGTHS_PER_S = 100.0
#: default ``max_torque`` as a multiple of ``N m g * 2 N l``
TORQUE_WEIGHT_LEVERS = 100.0


@dataclass(frozen=True)
class Envelope:
    """Thresholds of the physical envelope (module docstring); ``None`` picks the default
    scaled to the robot (:meth:`limits`).

    Parameters
    ----------
    joint_limit : float
        Bound on every ``|q_i|``, rad, ``0 < joint_limit <= pi``.
    max_angular_rate : float
        Bound on ``|dq_i/dt|`` and ``|dtheta_N/dt|``, rad/s.
    max_speed : float, optional
        Bound on the centre-of-mass speed, m/s (default ``100 * 2 N l`` per second).
    max_torque : float, optional
        Bound on every ``|tau_i|``, N m (default ``100 * N m g * 2 N l``).
    max_kinetic_energy : float, optional
        Bound on the kinetic energy (9), J (default ``N m max_speed^2 / 2``).
    """

    joint_limit: float = math.pi
    max_angular_rate: float = 100.0
    max_speed: float | None = None
    max_torque: float | None = None
    max_kinetic_energy: float | None = None

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None and f.name in ("max_speed", "max_torque", "max_kinetic_energy"):
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise TypeError(f"{f.name} must be a number (got {v!r})")
            v = float(v)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{f.name} must be finite and > 0 (got {v})")
            object.__setattr__(self, f.name, v)
        if self.joint_limit > math.pi:
            raise ValueError(
                f"joint_limit must be <= pi (got {self.joint_limit}): past pi links pass through each other"
            )

    def limits(self, robot) -> Limits:
        """The thresholds in force for ``robot`` (a :class:`~snakepath.model.SnakeRobot`).

        Parameters
        ----------
        robot : SnakeRobot
            Scales the defaults (body length, total mass) and may carry its own
            ``joint_limit``, rad.

        Returns
        -------
        Limits
        """
        body = robot.body_length
        speed = self.max_speed if self.max_speed is not None else SPEED_BODY_LENGTHS_PER_S * body
        torque = (
            self.max_torque
            if self.max_torque is not None
            else TORQUE_WEIGHT_LEVERS * robot.total_mass * STANDARD_GRAVITY * body
        )
        energy = (
            self.max_kinetic_energy
            if self.max_kinetic_energy is not None
            else 0.5 * robot.total_mass * speed**2
        )
        joint = self.joint_limit
        own = getattr(robot, "joint_limit", None)
        if own is not None:
            joint = min(joint, float(own))
        return Limits(joint, self.max_angular_rate, speed, torque, energy)


class Limits(NamedTuple):
    """The thresholds of an :class:`Envelope` resolved for one robot (SI units).

    Parameters
    ----------
    joint : float
        Bound on every ``|q_i|``, rad.
    angular_rate : float
        Bound on ``|dq_i/dt|`` and ``|dtheta_N/dt|``, rad/s.
    speed : float
        Bound on the centre-of-mass speed, m/s.
    torque : float
        Bound on every ``|tau_i|``, N m.
    kinetic_energy : float
        Bound on the kinetic energy (9), J.
    """

    joint: float
    angular_rate: float
    speed: float
    torque: float
    kinetic_energy: float


class Violation(NamedTuple):
    """Where a block of samples first leaves the envelope: sample ``index``, the
    :class:`~snakepath.sim.Status` to stop with and a one-line ``reason``.

    Parameters
    ----------
    index : int
        Index of the first violating sample in the block.
    status : Status
        ``LEFT_ENVELOPE`` or ``DIVERGED``.
    reason : str
        What left the envelope, and when.
    """

    index: int
    status: Status
    reason: str


def divergence(s, n_links: int, max_state: float) -> str | None:
    """Why the closed-loop state ``s = [x, xdot, z]`` has diverged, or None.

    Every entry must be finite; only the joint angles ``q_1 .. q_{N-1}`` and the velocities
    ``xdot`` are bounded by ``max_state`` (module docstring: never ``theta_N``, the position,
    ``eta`` or an arc length).

    Parameters
    ----------
    s : array_like, shape (2 (N+2) + n_z,)
        Closed-loop state ``[x, xdot, z]``.
    n_links : int
        Number of links N.
    max_state : float
        Bound on the joint angles (rad) and velocities (rad/s, m/s).

    Returns
    -------
    str or None
        ``"state is not finite"`` or which bound was exceeded; None inside.
    """
    s = np.asarray(s, dtype=float)
    if not np.all(np.isfinite(s)):
        return "state is not finite"
    nq = n_links + 2
    q = np.abs(s[: n_links - 1]).max()
    v = np.abs(s[nq : 2 * nq]).max()
    if q > max_state or v > max_state:
        which = "a joint angle" if q > max_state else "a velocity"
        return f"{which} exceeded {max_state:g}"
    return None


def _names(prefix: str, columns) -> str:
    return ", ".join(f"{prefix}_{i + 1}" for i in columns)


def first_violation(
    t, x, xdot, tau, robot, envelope: Envelope | None = None, *, max_state: float = 1e6
) -> Violation | None:
    """The first sample that leaves the envelope or diverges, or None if all stay inside.

    Parameters
    ----------
    t : (T,) s
    x, xdot : (T, N+2)
        Plant states in the paper's layout.
    tau : (T, N-1) N m, or None
        Joint torques; None (or NaN entries, e.g. a sample where the controller is undefined)
        skips the torque test.
    robot : SnakeRobot
    envelope : Envelope, optional
        ``Envelope()`` if omitted.
    max_state : float
        The divergence bound of :func:`divergence`.

    Returns
    -------
    Violation or None
        ``status`` is ``diverged`` for a state that is not finite or past ``max_state``,
        ``left_envelope`` otherwise. At the same sample, divergence comes first, then joints,
        rates, speed, torque and energy.
    """
    envelope = envelope or Envelope()
    lim = envelope.limits(robot)
    t = np.asarray(t, dtype=float)
    x = np.atleast_2d(np.asarray(x, dtype=float))
    xdot = np.atleast_2d(np.asarray(xdot, dtype=float))
    if len(t) == 0:
        return None
    n = robot.n_links
    q, dq, dtheta, dp = x[:, : n - 1], xdot[:, : n - 1], xdot[:, n - 1], xdot[:, n : n + 2]
    with np.errstate(over="ignore", invalid="ignore"):
        finite = np.isfinite(x).all(axis=1) & np.isfinite(xdot).all(axis=1)
        big = (np.abs(q).max(axis=1) > max_state) | (np.abs(xdot).max(axis=1) > max_state)
        joints = np.abs(q) >= lim.joint
        rates = np.abs(np.column_stack([dq, dtheta])) > lim.angular_rate
        speed = np.hypot(dp[:, 0], dp[:, 1])
        too_fast = speed > lim.speed
        if tau is not None:
            tau = np.atleast_2d(np.asarray(tau, dtype=float))
            torques = np.abs(tau) > lim.torque  # NaN compares False: unknown is not a violation
        else:
            torques = np.zeros((len(t), max(n - 1, 1)), dtype=bool)
        v = kinematics.link_velocities(x, xdot, robot.half_length)
        w = kinematics.link_angular_velocities(xdot)
        energy = 0.5 * robot.mass * (v**2).sum(axis=(1, 2)) + 0.5 * robot.inertia * (w**2).sum(axis=1)
        too_much = energy > lim.kinetic_energy
    tests = [
        ~finite,
        big,
        joints.any(axis=1),
        rates.any(axis=1),
        too_fast,
        torques.any(axis=1),
        too_much,
    ]
    hit = np.logical_or.reduce(tests)
    if not hit.any():
        return None
    k = int(np.argmax(hit))
    at = f"at t = {t[k]:.6g} s"
    if not finite[k]:
        return Violation(k, Status.DIVERGED, f"state is not finite {at}")
    if big[k]:
        reason = divergence(np.concatenate([x[k], xdot[k]]), n, max_state)
        return Violation(k, Status.DIVERGED, f"{reason} {at}")
    if joints[k].any():
        cols = np.flatnonzero(joints[k])
        values = ", ".join(f"q_{i + 1} = {q[k, i]:.4g}" for i in cols)
        where = "the links pass through each other" if lim.joint == math.pi else "past the joint limits"
        return Violation(
            k,
            Status.LEFT_ENVELOPE,
            f"joints {_names('q', cols)} left (-{lim.joint:.6g}, {lim.joint:.6g}) rad {at} "
            f"({values} rad: {where})",
        )
    if rates[k].any():
        cols = np.flatnonzero(rates[k])
        names = ", ".join(f"dq_{i + 1}" if i < n - 1 else "dtheta_N" for i in cols)
        peak = float(np.abs(np.append(dq[k], dtheta[k]))[cols].max())
        return Violation(
            k,
            Status.LEFT_ENVELOPE,
            f"angular rates {names} exceeded max_angular_rate = {lim.angular_rate:.6g} rad/s {at} "
            f"(largest {peak:.4g} rad/s)",
        )
    if too_fast[k]:
        return Violation(
            k,
            Status.LEFT_ENVELOPE,
            f"centre-of-mass speed {speed[k]:.4g} m/s exceeded max_speed = {lim.speed:.6g} m/s {at}",
        )
    if torques[k].any():
        cols = np.flatnonzero(torques[k])
        values = ", ".join(f"tau_{i + 1} = {tau[k, i]:.4g}" for i in cols)
        return Violation(
            k,
            Status.LEFT_ENVELOPE,
            f"torques {_names('tau', cols)} exceeded max_torque = {lim.torque:.6g} N m {at} ({values} N m)",
        )
    return Violation(
        k,
        Status.LEFT_ENVELOPE,
        f"kinetic energy {energy[k]:.4g} J exceeded max_kinetic_energy = {lim.kinetic_energy:.6g} J {at}",
    )


__all__ = ["Envelope", "Limits", "Violation", "divergence", "first_violation"]
