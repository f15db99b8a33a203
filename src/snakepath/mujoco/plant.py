"""The MuJoCo plants' shared body (:class:`MujocoBody`), a MuJoCo plant of a
:class:`~snakepath.SnakeRobot` with the paper's friction (:class:`MujocoPlant`), and snakepath's
own reference plant with the same stepping interface (:class:`ReferencePlant`).

All are :class:`~snakepath.sim.plant.Plant` s: they hold the joint torques constant over each
step (zero-order hold), so driving two of them with the same torque sequence compares their
integrations of eq. (11) and nothing else.
"""

from __future__ import annotations

import numpy as np
import scipy  # scipy.integrate loads on first use (SciPy's lazy submodules)

from ..model.dynamics import forward_dynamics
from ..sim.plant import Plant
from . import mapping
from .export import export_mjcf
from .friction import FrictionScope

__all__ = ["MujocoBody", "MujocoPlant", "ReferencePlant"]


class MujocoBody(FrictionScope, Plant):
    """What both MuJoCo plants share: the MJCF loaded, the paper's state mapped onto MuJoCo's
    planar coordinates, stepping, and MuJoCo's own link positions.

    A subclass calls :meth:`_load` and :meth:`_init_scope` in its constructor and may set
    ``self._planar`` (the ``qpos``/``qvel`` entries of the planar chain; all by default) and
    override :meth:`_place_extra` (coordinates outside the plane).

    Attributes
    ----------
    robot : SnakeRobot
        The robot exported.
    timestep : float
        MuJoCo timestep, s.
    model, data : mujoco.MjModel, mujoco.MjData
        MuJoCo's model and state.
    """

    _planar = slice(None)

    def _load(self, robot, timestep: float, xml: str) -> None:
        """Import MuJoCo (an optional extra) and load ``xml``."""
        import mujoco

        self._mj = mujoco
        self.robot = robot
        self.timestep = float(timestep)
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self.body_ids = mapping.link_body_ids(self.model)

    def _place_extra(self, data) -> None:
        """Set the coordinates outside the paper's chart before ``mj_forward`` (none here)."""
        return None

    # -- state ------------------------------------------------------------------------------
    def set_state(self, x, xdot, t: float = 0.0) -> None:
        """Set MuJoCo's ``qpos, qvel`` from the paper's ``(x, xdot)`` and run ``mj_forward``.

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        t : float
            Time, s.
        """
        x = self.robot.check_state(x)
        xdot = self.robot.check_state(xdot, "xdot")
        l = self.robot.half_length
        d = self.data
        d.qpos[self._planar] = mapping.x_to_qpos(x, l)
        d.qvel[self._planar] = mapping.xdot_to_qvel(x, xdot, l)
        self._place_extra(d)
        d.time = float(t)
        d.ctrl[:] = 0.0
        with self:
            self._mj.mj_forward(self.model, d)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """``(x, xdot)`` in the paper's coordinates.

        Returns
        -------
        x, xdot : ndarray, shape (N+2,)
        """
        d = self.data
        qpos, qvel = d.qpos[self._planar].copy(), d.qvel[self._planar].copy()
        return mapping.mujoco_to_paper(qpos, qvel, self.robot.half_length)

    def step(self, tau, n_steps: int = 1) -> None:
        """Advance ``n_steps`` timesteps holding ``ctrl = tau`` (eq. 10), N m.

        Parameters
        ----------
        tau : array_like, shape (N-1,)
            Joint torques, N m.
        n_steps : int
            Number of MuJoCo timesteps.
        """
        self.data.ctrl[:] = mapping.tau_to_ctrl(tau)
        with self:
            self._mj.mj_step(self.model, self.data, int(n_steps))

    # -- observations (MuJoCo's own kinematics) ---------------------------------------------
    def refresh(self) -> None:
        """Recompute MuJoCo's derived quantities (positions, energy, contacts) at the current state.

        After ``mj_step`` with RK4 they belong to the last stage, not to the new state.
        """
        with self:
            self._mj.mj_forward(self.model, self.data)

    def link_positions(self) -> np.ndarray:
        """Link centres from MuJoCo's ``xpos`` (call :meth:`refresh` after stepping), m, (N, 2).

        Returns
        -------
        ndarray, shape (N, 2)
            m.
        """
        return self.data.xpos[self.body_ids, :2].copy()


class MujocoPlant(MujocoBody):
    """The exported MJCF of ``robot`` stepped by MuJoCo, friction applied at every stage.

    Parameters
    ----------
    robot : SnakeRobot
        Parameters and friction law (any :class:`FrictionModel`).
    timestep : float
        MuJoCo timestep, s.
    integrator : str
        MuJoCo integrator; ``"RK4"`` evaluates the friction in each of its four stages.

    Notes
    -----
    Use the plant as a context manager around a stepping loop to keep the passive callback
    installed; outside one, each call installs it for its own duration.
    """

    def __init__(self, robot, *, timestep: float = 1e-3, integrator: str = "RK4"):
        self._load(robot, timestep, export_mjcf(robot, timestep=timestep, integrator=integrator))
        self._init_scope(robot)

    def accelerations(self, x, xdot, tau) -> np.ndarray:
        """The paper's ``xddot`` computed by MuJoCo (``mj_forward`` with friction), (N+2,).

        Sets the plant's state to ``(x, xdot)`` on the way.

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        tau : array_like, shape (N-1,)
            Joint torques, N m.

        Returns
        -------
        ndarray, shape (N+2,)
        """
        self.set_state(x, xdot, self.time)
        self.data.ctrl[:] = mapping.tau_to_ctrl(tau)
        with self:
            self._mj.mj_forward(self.model, self.data)
        d = self.data
        return mapping.qacc_to_xddot(d.qpos, d.qvel, d.qacc, self.robot.half_length)

    def kinetic_energy(self) -> float:
        """MuJoCo's kinetic energy ``data.energy[1]`` (call :meth:`refresh` first), J.

        Returns
        -------
        float
            J.
        """
        return float(self.data.energy[1])


class ReferencePlant(Plant):
    """snakepath's own plant: ``robot.forward_dynamics`` (eq. 11) integrated by DOP853.

    Each :meth:`step` is one ``solve_ivp`` over ``[t, t + timestep]`` with the torque held,
    so the integrator restarts at every torque change (no error from the discontinuity).

    Parameters
    ----------
    robot : SnakeRobot
    timestep : float
        Hold interval, s.
    rtol, atol : float
        DOP853 tolerances.
    """

    def __init__(self, robot, *, timestep: float = 1e-3, rtol: float = 1e-12, atol: float = 1e-12):
        self.robot = robot
        self.timestep = float(timestep)
        self.rtol, self.atol = float(rtol), float(atol)
        self._y = np.zeros(2 * robot.n_coordinates)
        self._t = 0.0
        self._steps = 0
        self._t0 = 0.0

    @property
    def time(self) -> float:
        """The plant's clock, s."""
        return self._t

    def set_state(self, x, xdot, t: float = 0.0) -> None:
        """Set the state and the time.

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        t : float
            Time, s.
        """
        self._y = np.concatenate([self.robot.check_state(x), self.robot.check_state(xdot, "xdot")])
        self._t = self._t0 = float(t)
        self._steps = 0

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """The current state.

        Returns
        -------
        x, xdot : ndarray, shape (N+2,)
        """
        n = self.robot.n_coordinates
        return self._y[:n].copy(), self._y[n:].copy()

    def step(self, tau, n_steps: int = 1) -> None:
        """Advance ``n_steps`` hold intervals with ``tau`` held.

        Parameters
        ----------
        tau : array_like, shape (N-1,)
            Joint torques, N m.
        n_steps : int
            Number of MuJoCo timesteps.
        """
        tau = np.asarray(tau, dtype=float)
        n = self.robot.n_coordinates
        robot = self.robot

        def rhs(_t, y):
            return np.concatenate([y[n:], forward_dynamics(y[:n], y[n:], tau, robot)])

        for _ in range(n_steps):
            # Step boundaries from an integer count, so they match MuJoCo's clock without drift.
            t1 = self._t0 + (self._steps + 1) * self.timestep
            sol = scipy.integrate.solve_ivp(
                rhs,
                (self._t, t1),
                self._y,
                method="DOP853",
                rtol=self.rtol,
                atol=self.atol,
                first_step=t1 - self._t,
            )
            if not sol.success:
                raise RuntimeError(f"reference integration failed at t={self._t}: {sol.message}")
            self._y = sol.y[:, -1]
            self._t = t1
            self._steps += 1

    def refresh(self) -> None:
        """Nothing to recompute (present for the interface of :class:`MujocoPlant`)."""
        return None

    def accelerations(self, x, xdot, tau) -> np.ndarray:
        """``robot.forward_dynamics(x, xdot, tau)`` (eq. 11).

        Parameters
        ----------
        x : array_like, shape (N+2,)
            State ``[q_1 .. q_{N-1}, theta_N, p_x, p_y]``, rad and m.
        xdot : array_like, shape (N+2,)
            Its time derivative, rad/s and m/s.
        tau : array_like, shape (N-1,)
            Joint torques, N m.

        Returns
        -------
        ndarray, shape (N+2,)
        """
        return self.robot.forward_dynamics(x, xdot, tau)

    def link_positions(self) -> np.ndarray:
        """Link centres of the current state (eq. 2-8).

        Returns
        -------
        ndarray, shape (N, 2)
            m.
        """
        return self.robot.link_positions(self.state()[0])

    def kinetic_energy(self) -> float:
        """Kinetic energy (9) of the current state.

        Returns
        -------
        float
            J.
        """
        return self.robot.kinetic_energy(*self.state())
