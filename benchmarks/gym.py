"""Steps per second of the path-following environment against MuJoCo's ``Swimmer-v5``, and the
reference policies' mean returns (the numbers a learned policy must beat).

    python benchmarks/gym.py [--steps 20000] [--episodes 5] [--envs 8] [--repeats 3] [--threads]

Prints markdown tables (docs/gym.md quotes them). Times are the process's CPU time by default
(``--clock cpu``: on a machine shared with other jobs, elapsed time mostly counts the waits
for a core); ``--clock wall`` measures elapsed time. Needs ``gymnasium[mujoco]`` for the
Swimmer. Every environment is made through ``gymnasium.make`` (the same wrappers: order
enforcing, the passive checker), driven by random actions from a seeded generator; the vector
environment is :class:`snakepath.gym.SnakePathVectorEnv` (one compiled call per step for all
its environments; with ``--threads`` also ``parallel=True``, the environments on Numba's
threads). Steps per second of the vector environment count every environment's step. Every
row is measured with both integrators of the tick (``integrator="dop853"``, the sampled
loop's, and the fixed-step ``"rk4"``), and a second table splits a step's time.
"""

import argparse
import time

import gymnasium
import numpy as np
from numba import njit

from snakepath.fast.held import held_torque_rhs
from snakepath.gym import ENV_ID, SnakePathEnv  # registers snakepath/PathFollowing-v0
from snakepath.gym import kernels as GK
from snakepath.gym.batch import Batch
from snakepath.gym.policies import REFERENCE_CONTROLLERS, ReferencePolicy, episode_return
from snakepath.gym.task import INTEGRATORS, RK4_SUBSTEPS

CLOCKS = {"cpu": time.process_time, "wall": time.perf_counter}
_clock = CLOCKS["cpu"]


def _steps_per_second(env, steps: int, seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    space = env.action_space
    actions = rng.uniform(space.low, space.high, (steps,) + space.shape).astype(space.dtype)
    env.reset(seed=seed)
    env.step(actions[0])  # compile / warm
    env.reset(seed=seed)
    start = _clock()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (_clock() - start)


def _vector_steps_per_second(envs, steps: int, seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    space = envs.action_space
    calls = max(1, steps // envs.num_envs)
    actions = rng.uniform(space.low, space.high, (calls,) + space.shape)
    envs.reset(seed=seed)
    envs.step(actions[0])
    start = _clock()
    for a in actions:
        envs.step(a)  # next-step autoreset: no reset calls needed
    return calls * envs.num_envs / (_clock() - start)


def _median(f, repeats):
    return float(np.median([f() for _ in range(repeats)]))


@njit(cache=False)
def _rhs_loop(y, pp, p2, W, D, out, reps):
    e = np.zeros(1)
    for _ in range(reps):
        held_torque_rhs(0.0, y, pp, p2, e, e, W, D, out)


def _profile(action, integrator, envs, ticks, repeats, seed=0):
    """Microseconds per environment step: the compiled tick alone (a batch of 1 and of ``envs``;
    the call timed, the resets between episodes not) and its plant integration (right-hand-side
    evaluations per tick times one evaluation's cost)."""
    env = SnakePathEnv(action=action, integrator=integrator)
    task = env.task
    rng = np.random.default_rng(seed)
    out = {}
    for size in (1, envs):
        batch = Batch(task, size)
        acts = rng.uniform(-1.0, 1.0, (ticks, size, task.n_act))

        def run(batch=batch, acts=acts, size=size):
            for b in range(size):
                batch.reset_one(b, *task.draw_start(rng), 0)
            spent = 0.0
            for a in acts:
                start = _clock()
                GK.step_envs(task.mode, batch.all, a, batch.SH, batch.L, batch.S, batch.I)
                spent += _clock() - start
                ended = (batch.CODE != GK.RUNNING) | batch.TRUNC
                for b in np.flatnonzero(ended):  # not timed
                    batch.reset_one(b, *task.draw_start(rng), 0)
            return spent / (ticks * size) * 1e6

        run()
        out[size] = _median(run, repeats)
        nfev = float(batch.STATS[:, 3].sum() / max(1, batch.TICK.sum()))
    y = np.ascontiguousarray(batch.Y[0])
    f = np.zeros_like(y)
    _rhs_loop(y, task.pp, batch.P2[0], batch.WP[0], batch.DP[0], f, 10)
    reps = 20000

    def rhs():
        start = _clock()
        _rhs_loop(y, task.pp, batch.P2[0], batch.WP[0], batch.DP[0], f, reps)
        return (_clock() - start) / reps * 1e6

    return out[1], out[envs], nfev, _median(rhs, repeats)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="steps per measurement")
    parser.add_argument("--episodes", type=int, default=5, help="seeded episodes per reference policy")
    parser.add_argument("--envs", type=int, default=8, help="environments of the vector env")
    parser.add_argument("--repeats", type=int, default=3, help="measurements per row (the median is shown)")
    parser.add_argument("--threads", action="store_true", help="also the vector env on Numba's threads")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="cpu",
                        help="cpu: the CPU time (steady when shared); wall: elapsed time")  # fmt: skip
    args = parser.parse_args()
    global _clock
    _clock = CLOCKS[args.clock]
    print(f"clock: {args.clock}")

    rows = []
    try:
        swimmer = gymnasium.make("Swimmer-v5")
        sw = _median(lambda: _steps_per_second(swimmer, args.steps), args.repeats)
        swimmer.close()
    except Exception as exc:  # noqa: BLE001 - MuJoCo missing: say so and go on
        print(f"Swimmer-v5 unavailable ({exc}); install gymnasium[mujoco]")
        sw = None
    for integrator in INTEGRATORS:
        for action in ("torque", "gait"):
            kw = {"action": action, "integrator": integrator}
            env = gymnasium.make(ENV_ID, **kw)
            single = _median(lambda env=env: _steps_per_second(env, args.steps), args.repeats)
            envs = gymnasium.make_vec(
                ENV_ID, num_envs=args.envs, vectorization_mode="vector_entry_point", **kw
            )
            vector = _median(lambda envs=envs: _vector_steps_per_second(envs, args.steps), args.repeats)
            threads = None
            if args.threads:
                threaded = gymnasium.make_vec(
                    ENV_ID, num_envs=args.envs, vectorization_mode="vector_entry_point", parallel=True, **kw
                )  # fmt: skip
                threads = _median(lambda e=threaded: _vector_steps_per_second(e, args.steps), args.repeats)
            rows.append((integrator, action, single, vector, threads))
    print("| environment | integrator | steps/s | vs Swimmer-v5 | vs single |")
    print("| --- | --- | ---: | ---: | ---: |")
    if sw is not None:
        print(f"| Swimmer-v5 (MuJoCo, frame_skip 4) | MuJoCo RK4, 0.01 s | {sw:,.0f} | 1.00 | |")
    for integrator, action, single, vector, threads in rows:
        label = "dop853 (the sampled loop's)" if integrator == "dop853" else f"rk4, {RK4_SUBSTEPS} steps/tick"
        for name, value in ((f"PathFollowing-v0, action={action}", single),
                            (f"vector, {args.envs} envs, action={action}", vector),
                            (f"vector, {args.envs} envs on threads, action={action}", threads)):  # fmt: skip
            if value is None:
                continue
            ratio = f"{value / sw:.2f}" if sw else "n/a"
            print(f"| {name} | {label} | {value:,.0f} | {ratio} | {value / single:.2f} |")

    print()
    print(f"Where a step's time goes (microseconds per environment step, median of {args.repeats}; random")
    print("torque or gait actions, random starts):")
    print()
    print(
        f"| integrator | action | make() step | compiled tick, 1 env | tick per env, {args.envs} envs "
        "| of it the plant (evaluations x cost) | the rest of the tick | vector step per env "
        "| of it outside the kernel | ceiling: make() step / tick per env |"
    )
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    ticks = max(200, args.steps // 10)
    for integrator, action, single, vector, _ in rows:
        one, many, nfev, rhs = _profile(action, integrator, args.envs, ticks, args.repeats)
        step, vstep = 1e6 / single, 1e6 / vector
        plant = nfev * rhs
        print(f"| {integrator} | {action} | {step:.1f} | {one:.1f} | {many:.1f} | "
              f"{plant:.1f} ({nfev:.1f} x {rhs:.2f}) | {many - plant:.1f} | {vstep:.1f} | "
              f"{vstep - many:.1f} | {step / many:.2f} |")  # fmt: skip

    if args.episodes < 1:
        return
    print()
    seeds = f"seeds 0..{args.episodes - 1}"
    print(f"Reference policies, {args.episodes} seeded episodes each ({seeds}), default task:")
    print()
    print("| policy | action | mean return | std | reached 5 cm band | mean first entry (s) | speed (m/s) |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |")
    for action in ("torque", "gait"):
        env = gymnasium.make("snakepath/PathFollowing-v0", action=action)
        for name in REFERENCE_CONTROLLERS:
            policy = ReferencePolicy(env, name)
            returns, entries, speeds = [], [], []
            for seed in range(args.episodes):
                total, info = episode_return(env, policy, seed=seed)
                returns.append(total)
                m = info["metrics"]
                entries.append(m["first_entry_s"])
                speeds.append(m["mean_forward_speed_mps"] or np.nan)
            reached = [e for e in entries if e is not None]
            first = f"{np.mean(reached):.1f}" if reached else "-"
            print(f"| {name} | {action} | {np.mean(returns):.2f} | {np.std(returns):.2f} | "
                  f"{len(reached)}/{len(entries)} | {first} | {np.nanmean(speeds):.4f} |")  # fmt: skip


if __name__ == "__main__":
    main()
