"""MuJoCo's own contact friction as a plant: how Coulomb it is, gait speed, speed, closed loops.

Run ``python benchmarks/mujoco_contact.py`` (needs the ``mujoco`` extra; a few minutes on one
core). ``--quick`` shortens every run (the tests use the same functions). Tables:

1. drag: the straight chain slid at a constant speed along and across its links (velocity
   imposed every step), ground force over ``mu m g`` for several ``solref`` time constants;
   and oblique slip against the elliptic cone's and eq. (15)'s (box) friction.
2. gait: the open-loop serpenoid gait (Section V) at 100 Hz on the contact plant and on
   snakepath's own plant with smoothed Coulomb friction of the same mu.
3. real time: simulated seconds per wall-clock second of the contact plant, N = 4 and 8.
4. closed loop: controllers at 100 Hz on the contact plant, straight line and R = 2 m circle.

Every closed loop here is the fixed-rate loop: each tick reads ``(x, xdot)``, evaluates
``controller.evaluate(t, x, xdot, z)``, holds ``out.tau`` for the tick and advances
``z += dt * out.zdot`` (explicit Euler at the tick).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from snakepath import CoulombFriction, SnakeRobot
from snakepath.mujoco.contact import MujocoContactPlant
from snakepath.mujoco.plant import ReferencePlant

MU_T, MU_N = 0.1, 1.0


def coulomb_robot(n_links: int = 4, smoothing: float = 0.0, mu_t: float = MU_T, mu_n: float = MU_N):
    """The paper's link (m, l, J) with Coulomb friction only."""
    return SnakeRobot.paper().replace(n_links=n_links, friction=CoulombFriction(mu_t, mu_n, smoothing))


# -- the fixed-rate loop ------------------------------------------------------------------


def run_at_rate(plant, controller, x0, xdot0, t_final: float, rate_hz: float = 100.0, record: int = 1):
    """Drive ``plant`` with ``controller`` at ``rate_hz``; returns ``(t, x, cross_track)`` per tick.

    Torques are held over a tick (``n_steps = period / plant.timestep`` plant steps) and the
    controller states advance by explicit Euler, ``z += dt * zdot``.
    """
    dt = 1.0 / rate_hz
    n_steps = int(round(dt / plant.timestep))
    if not math.isclose(n_steps * plant.timestep, dt, rel_tol=1e-9):
        raise ValueError(f"the tick {dt} s is not a whole number of plant steps {plant.timestep} s")
    ticks = int(round(t_final * rate_hz))
    times, states, errors = [], [], []
    with plant:
        plant.set_state(x0, xdot0, 0.0)
        z = np.asarray(controller.initial_state(*plant.state()), dtype=float)
        for k in range(ticks + 1):
            t = k * dt
            x, xdot = plant.state()
            out = controller.evaluate(t, x, xdot, z)
            if k % record == 0:
                times.append(t)
                states.append(x)
                errors.append(out.cross_track)
            if k == ticks:
                break
            plant.step(out.tau, n_steps)
            z = z + dt * np.asarray(out.zdot, dtype=float)
    return np.asarray(times), np.asarray(states), np.asarray(errors)


# -- 1. drag ------------------------------------------------------------------------------


def drag_ratio(
    speed: float, direction: float, *, timeconst: float, timestep: float = 1e-3, duration: float = 0.3
):
    """The chain (N = 4) slid at ``speed`` at angle ``direction`` to its links, held every step.

    Returns ``(along, across)``: the mean ground force along and across the links over the
    second half of ``duration``, each over ``m g`` (so ``mu_t``, ``mu_n`` for ideal Coulomb).
    """
    robot = coulomb_robot()
    plant = MujocoContactPlant(robot, timestep=timestep, solref=(timeconst, 1.0))
    n = robot.n_links
    v = speed * np.array([math.cos(direction), math.sin(direction)])
    x = np.zeros(n + 2)
    xdot = np.zeros(n + 2)
    xdot[n:] = v
    plant.set_state(x, xdot)
    forces = []
    steps = int(round(duration / timestep))
    for k in range(steps):
        plant.data.qvel[[0, 1]] = v  # the whole chain translates: the head moves like the CM
        plant.data.qvel[3:] = 0.0
        plant.step(np.zeros(n - 1))
        if k >= steps // 2:
            forces.append(plant.link_contact_forces().sum(axis=0))
    f = -np.mean(forces, axis=0) / (n * robot.mass * 9.81)
    return float(f[0]), float(f[1])


def drag_table(quick: bool = False) -> list[dict]:
    """Rows ``{timeconst, speed, along, across}`` with the ratios to ``mu_t``, ``mu_n``."""
    speeds = (0.01, 0.05) if quick else (0.005, 0.01, 0.02, 0.05, 0.1)
    rows = []
    for timeconst in (0.02, 0.004, 0.002):
        for speed in speeds:
            along = drag_ratio(speed, 0.0, timeconst=timeconst)[0] / MU_T
            across = drag_ratio(speed, math.pi / 2, timeconst=timeconst)[1] / MU_N
            rows.append(dict(timeconst=timeconst, speed=speed, along=along, across=across))
    return rows


def oblique_table(speed: float = 0.1, timeconst: float = 0.002) -> list[dict]:
    """Oblique slip at ``speed``: the measured force against the ellipse's and the box law's.

    Maximum dissipation on the ellipse ``(f_t/mu_t)^2 + (f_n/mu_n)^2 <= 1`` (per m g) gives
    ``f = (mu_t^2 v_t, mu_n^2 v_n) / sqrt(mu_t^2 v_t^2 + mu_n^2 v_n^2)``; eq. (15) gives
    ``(mu_t, mu_n) sgn(v)``.
    """
    rows = []
    for degrees in (5.0, 20.0, 45.0, 70.0):
        a = math.radians(degrees)
        vt, vn = math.cos(a), math.sin(a)
        ft, fn = drag_ratio(speed, a, timeconst=timeconst)
        norm = math.hypot(MU_T * vt, MU_N * vn)
        ellipse = np.array([MU_T**2 * vt, MU_N**2 * vn]) / norm
        box = np.array([MU_T, MU_N])
        measured = np.array([ft, fn])
        rows.append(
            dict(
                angle=degrees,
                measured=measured,
                ellipse=ellipse,
                box=box,
                of_ellipse=float(np.linalg.norm(measured) / np.linalg.norm(ellipse)),
                of_box=float(np.linalg.norm(measured) / np.linalg.norm(box)),
            )
        )
    return rows


# -- 2. gait speed ------------------------------------------------------------------------


def open_loop_gait(model):
    """Section V's serpenoid gait by computed-torque PD on ``model`` (no steering)."""
    from snakepath.control import OpenLoopGait

    return OpenLoopGait(model=model)


def gait_speed(plant, controller, t_final: float, t_start: float, rate_hz: float = 100.0) -> float:
    """Mean CM speed over ``[t_start, t_final]`` from rest, straight, m/s."""
    n = plant.robot.n_links
    x0 = np.zeros(n + 2)
    t, x, _ = run_at_rate(plant, controller, x0, np.zeros(n + 2), t_final, rate_hz)
    i = int(np.searchsorted(t, t_start))
    return float(np.linalg.norm(x[-1, n:] - x[i, n:]) / (t[-1] - t[i]))


def gait_table(quick: bool = False, n_links: int = 4) -> list[dict]:
    """Open-loop gait speed on the contact plant and on snakepath's plant (smoothed Coulomb).

    Two whole gait periods (2 pi / omega = 4.5 s each) after one period of start-up; the
    controller's model is snakepath's smoothed Coulomb robot in both runs.
    """
    period = 2 * math.pi / (80 * math.pi / 180)
    t_start, t_final = (period, 2 * period) if quick else (period, 3 * period)
    rows = []
    for smoothing in (0.01,) if quick else (0.005, 0.01, 0.02):
        model = coulomb_robot(n_links, smoothing)
        controller = open_loop_gait(model)
        reference = ReferencePlant(model, timestep=0.01, rtol=1e-7, atol=1e-9)
        v_ref = gait_speed(reference, controller, t_final, t_start)
        contact = MujocoContactPlant(coulomb_robot(n_links))
        v_mj = gait_speed(contact, controller, t_final, t_start)
        rows.append(dict(smoothing=smoothing, snakepath=v_ref, mujoco=v_mj, ratio=v_mj / v_ref))
    return rows


# -- 3. real-time factor -----------------------------------------------------------------


def real_time_factor(n_links: int = 4, simulated: float = 20.0, with_controller: bool = True) -> float:
    """Simulated / wall-clock seconds of the contact plant under the open-loop gait at 100 Hz."""
    plant = MujocoContactPlant(coulomb_robot(n_links))
    if with_controller:
        controller = open_loop_gait(coulomb_robot(n_links, 0.01))
        controller.evaluate(0.0, np.zeros(n_links + 2), np.zeros(n_links + 2), np.zeros(1))  # compile
        start = time.perf_counter()
        run_at_rate(plant, controller, np.zeros(n_links + 2), np.zeros(n_links + 2), simulated)
    else:
        plant.set_state(np.zeros(n_links + 2), np.zeros(n_links + 2))
        tau = 0.1 * np.ones(n_links - 1)
        start = time.perf_counter()
        with plant:
            for k in range(int(round(simulated * 100))):
                plant.step(tau * math.sin(k / 100), 10)
    return simulated / (time.perf_counter() - start)
