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
from snakepath.mujoco.export import DEFAULT_MU_N, DEFAULT_MU_T
from snakepath.mujoco.plant import ReferencePlant

MU_T, MU_N = DEFAULT_MU_T, DEFAULT_MU_N


def coulomb_robot(n_links: int = 4, smoothing: float = 0.0, mu_t: float = MU_T, mu_n: float = MU_N):
    """The paper's link (m, l, J) with Coulomb friction only."""
    return SnakeRobot.paper().replace(n_links=n_links, friction=CoulombFriction(mu_t, mu_n, smoothing))


# -- the fixed-rate loop ------------------------------------------------------------------


def run_at_rate(
    plant, controller, x0, xdot0, t_final: float, rate_hz: float = 100.0, record: int = 1, velocities=False
):
    """Drive ``plant`` by ``controller`` at ``rate_hz``: ``(t, x, cross_track[, xdot])`` per ``record`` ticks.

    Torques are held over a tick (``n_steps = period / plant.timestep`` plant steps) and the
    controller states advance by explicit Euler, ``z += dt * zdot``.
    """
    dt = 1.0 / rate_hz
    n_steps = int(round(dt / plant.timestep))
    if not math.isclose(n_steps * plant.timestep, dt, rel_tol=1e-9):
        raise ValueError(f"the tick {dt} s is not a whole number of plant steps {plant.timestep} s")
    ticks = int(round(t_final * rate_hz))
    times, states, errors, rates = [], [], [], []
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
                rates.append(xdot)
            if k == ticks:
                break
            plant.step(out.tau, n_steps)
            z = z + dt * np.asarray(out.zdot, dtype=float)
    result = np.asarray(times), np.asarray(states), np.asarray(errors)
    return (*result, np.asarray(rates)) if velocities else result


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

#: Joint and head gains of every loop on the contact plant (acceleration units, as the
#: scenario's ``controller.kp`` ...). The paper's ``kp = 5, kd = 4`` act through the model's
#: inertia as about 0.01 N m/rad; on the contact ground the joints then barely move.
GAINS = dict(kp=400.0, kd=40.0, kp_head=25.0, kd_head=10.0)
GAIT_PERIOD = 2 * math.pi / (80 * math.pi / 180)  # s, Section V's omega = 80 deg/s


def open_loop_gait(model):
    """Section V's serpenoid gait by computed-torque PD on ``model`` (no steering), :data:`GAINS`."""
    from snakepath.control import JointPDGains, OpenLoopGait

    return OpenLoopGait(model=model, gains=JointPDGains(GAINS["kp"], GAINS["kd"]))


def gait_run(plant, controller, periods: int):
    """The gait from rest for ``1 + periods`` gait periods at 100 Hz.

    Returns ``(speed, slip)``: the CM speed over the last ``periods`` periods, m/s, and the
    link-frame velocities ``(v_t, v_n)`` of every link at every tick of that window, m/s.
    """
    from snakepath.model.kinematics import link_frame_velocities

    n = plant.robot.n_links
    t, x, _, xdot = run_at_rate(
        plant, controller, np.zeros(n + 2), np.zeros(n + 2), (1 + periods) * GAIT_PERIOD, velocities=True
    )
    i = int(np.searchsorted(t, GAIT_PERIOD))
    speed = float(np.linalg.norm(x[-1, n:] - x[i, n:]) / (t[-1] - t[i]))
    v_t, v_n = link_frame_velocities(x[i:], xdot[i:], plant.robot.half_length)
    return speed, (np.ravel(v_t), np.ravel(v_n))


def gait_table(quick: bool = False, n_links: int = 4) -> dict:
    """Open-loop gait speed on snakepath's plant (smoothed Coulomb) and on contact plants.

    The controller is the same in every run: computed torque on snakepath's robot with
    smoothed Coulomb (``smoothing = 0.01`` m/s) of the same mu. Returns ``{"snakepath":
    [(smoothing, speed)], "mujoco": [(label, speed)], "slip": {...}}`` with the slip speed
    percentiles of the default contact plant.
    """
    periods = 1 if quick else 2
    controller = open_loop_gait(coulomb_robot(n_links, 0.01))
    out = {"snakepath": [], "mujoco": []}
    for smoothing in (0.01,) if quick else (0.005, 0.01, 0.02):
        plant = ReferencePlant(coulomb_robot(n_links, smoothing), timestep=0.01, rtol=1e-7, atol=1e-9)
        out["snakepath"].append((smoothing, gait_run(plant, controller, periods)[0]))
    robot = coulomb_robot(n_links)
    variants = [("default: solref 0.002, centre skid", {})]
    if not quick:
        variants += [
            ("solref 0.004", {"solref": (0.004, 1.0)}),
            ("solref 0.02 (MuJoCo's default)", {"solref": (0.02, 1.0)}),
            ("contact along the whole link", {"contact_half_length": robot.half_length}),
        ]
    for label, options in variants:
        speed, slip = gait_run(MujocoContactPlant(robot, **options), controller, periods)
        out["mujoco"].append((label, speed))
        if not options:
            v_t, v_n = np.abs(slip[0]), np.abs(slip[1])
            g = 9.81
            out["slip"] = dict(
                v_t_median=float(np.median(v_t)),
                v_n_median=float(np.median(v_n)),
                v_n_p90=float(np.percentile(v_n, 90)),
                # MuJoCo's friction is Coulomb above v* = mu g timeconst / 2 (table 1)
                above_t=float(np.mean(v_t > MU_T * g * 0.002 / 2)),
                above_n=float(np.mean(v_n > MU_N * g * 0.002 / 2)),
            )
    return out


# -- 3. real-time factor -----------------------------------------------------------------


def real_time_factor(n_links: int = 4, simulated: float = 20.0, with_controller: bool = True) -> float:
    """Simulated seconds per CPU second (``time.process_time``: independent of other load on
    the machine) of the contact plant at 100 Hz ticks, under the open-loop gait or fixed
    sinusoidal torques."""
    plant = MujocoContactPlant(coulomb_robot(n_links))
    if with_controller:
        controller = open_loop_gait(coulomb_robot(n_links, 0.01))
        controller.evaluate(0.0, np.zeros(n_links + 2), np.zeros(n_links + 2), np.zeros(1))  # compile
        start = time.process_time()
        run_at_rate(plant, controller, np.zeros(n_links + 2), np.zeros(n_links + 2), simulated)
    else:
        plant.set_state(np.zeros(n_links + 2), np.zeros(n_links + 2))
        phases = np.arange(n_links - 1)
        start = time.process_time()
        with plant:
            for k in range(int(round(simulated * 100))):
                plant.step(0.5 * np.sin(2 * math.pi * 0.2 * k / 100 + phases), 10)
    return simulated / (time.process_time() - start)


# -- 4. closed loop -----------------------------------------------------------------------

BAND = 0.10  # m


def contact_scenario(
    path: str, controller_type: str, *, mu_t: float = MU_T, mu_n: float = MU_N, **controller
):
    """A shipped scenario (``"paper"``: the x-axis from 1 m off; ``"circle"``: R = 2 m from 0.5 m
    outside) whose robot has smoothed Coulomb friction of ``(mu_t, mu_n)`` and no viscous part,
    controller gains :data:`GAINS` unless given.

    The contact plant takes ``mu_t, mu_n`` from that robot; the controller's model is the same
    robot (smoothed Coulomb, ``smoothing = 0.01`` m/s): what the controller believes about the
    ground, not what MuJoCo does.
    """
    from snakepath.scenarios import resolve

    data = resolve(path).to_dict()
    data["robot"]["friction"] = {"coulomb": {"mu_t": mu_t, "mu_n": mu_n, "smoothing": 0.01}}
    data["controller"].update(type=controller_type, **{**GAINS, **controller})
    data["controller"].pop("model", None)
    from snakepath.scenario import Scenario

    return Scenario.from_dict(data)


def closed_loop(scenario, t_final: float, rate_hz: float = 100.0, plant=None) -> dict:
    """Run ``scenario``'s controller on the contact plant at ``rate_hz``; band metrics (10 cm).

    ``settle_time`` is the last exit from the band; the run counts as converged when it then
    stays inside for at least the last quarter of ``t_final``.
    """
    robot = scenario.build_plant()
    plant = plant or MujocoContactPlant(robot)
    controller = scenario.build_controller(robot)
    x0, xdot0 = scenario.initial_state()
    start = time.perf_counter()
    t, x, e = run_at_rate(plant, controller, x0, xdot0, t_final, rate_hz, record=10)
    wall = time.perf_counter() - start
    outside = np.flatnonzero(np.abs(e) > BAND)
    settle = float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < e.size else 0.0
    if outside.size and outside[-1] + 1 == e.size:
        settle = math.nan
    # converged: inside the band for at least the last quarter of the run
    converged = math.isfinite(settle) and settle <= 0.75 * t_final
    after = np.abs(e[t >= settle]) if converged else np.array([math.nan])
    n = robot.n_links
    return dict(
        settle_time=settle if converged else math.nan,
        converged=converged,
        rms_after=float(np.sqrt(np.mean(after**2))),
        final_error=float(e[-1]),
        max_joint=float(np.abs(x[:, : n - 1]).max()),
        wall=wall,
        t=t,
        e=e,
    )


CONTROLLERS = ("vhc-robust", "classic-los", "vhc-headswing", "vhc")


def closed_loop_table(quick: bool = False) -> list[dict]:
    """Every controller of :data:`CONTROLLERS` on the line and the circle, 100 Hz."""
    t_final = 60.0 if quick else 200.0
    rows = []
    for path in ("paper", "circle"):
        for kind in CONTROLLERS[:2] if quick else CONTROLLERS:
            r = closed_loop(contact_scenario(path, kind), t_final)
            rows.append(dict(path="line" if path == "paper" else "circle R = 2 m", controller=kind, **r))
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter runs, fewer rows")
    args = parser.parse_args(argv)
    q = args.quick

    print(f"MuJoCo contact plant, mu_t = {MU_T}, mu_n = {MU_N}, timestep 1 ms, implicitfast\n")
    print("1. drag: ground force / (mu m g), chain slid along (mu_t) and across (mu_n) its links")
    print("| solref timeconst, s | speed, m/s | along | across |")
    print("|---|---|---|---|")
    for r in drag_table(q):
        print(f"| {r['timeconst']:g} | {r['speed']:g} | {r['along']:.3f} | {r['across']:.3f} |")
    print("\n   oblique slip at 0.1 m/s, solref 0.002: force / (m g), (along, across)")
    print("| angle to the link | measured | ellipse (max dissipation) | eq. (15) box | |f| / |ellipse| |")
    print("|---|---|---|---|---|")
    for r in oblique_table():
        m, e, b = r["measured"], r["ellipse"], r["box"]
        print(
            f"| {r['angle']:g} deg | ({m[0]:.3f}, {m[1]:.3f}) | ({e[0]:.3f}, {e[1]:.3f}) | "
            f"({b[0]:.3f}, {b[1]:.3f}) | {r['of_ellipse']:.2f} |"
        )

    g = gait_table(q)
    ref = dict(g["snakepath"]).get(0.01)
    print("\n2. open-loop gait (Section V serpenoid, 100 Hz, computed torque on smoothed Coulomb)")
    print("| plant | CM speed, m/s | / snakepath eps = 0.01 |")
    print("|---|---|---|")
    for eps, v in g["snakepath"]:
        print(f"| snakepath, smoothed Coulomb eps = {eps:g} m/s | {v:.4f} | {v / ref:.3f} |")
    for label, v in g["mujoco"]:
        print(f"| MuJoCo contact, {label} | {v:.4f} | {v / ref:.3f} |")
    s = g["slip"]
    print(
        f"   slip on the default contact plant: |v_t| median {s['v_t_median']:.3f} m/s "
        f"({100 * s['above_t']:.0f} % above v*_t), |v_n| median {s['v_n_median']:.4f} m/s, "
        f"90th percentile {s['v_n_p90']:.4f} ({100 * s['above_n']:.0f} % above v*_n)"
    )

    print("\n3. real-time factor (simulated s per CPU s), 100 Hz ticks of 10 MuJoCo steps")
    print("| N | plant only | with the open-loop gait controller |")
    print("|---|---|---|")
    for n in (4, 8):
        sim = 10.0 if q else 30.0
        print(f"| {n} | {real_time_factor(n, sim, False):.0f}x | {real_time_factor(n, sim, True):.0f}x |")

    print(f"\n4. closed loop at 100 Hz on the contact plant, band {BAND * 100:g} cm, gains {GAINS}")
    print("| path | controller | in band from, s | RMS after, cm | error at end, cm | max abs q_i, rad |")
    print("|---|---|---|---|---|---|")
    for r in closed_loop_table(q):
        settle = f"{r['settle_time']:.1f}" if r["converged"] else "not in band"
        rms = f"{100 * r['rms_after']:.1f}" if r["converged"] else "-"
        print(
            f"| {r['path']} | {r['controller']} | {settle} | {rms} | "
            f"{100 * r['final_error']:.1f} | {r['max_joint']:.2f} |"
        )


if __name__ == "__main__":
    main()
