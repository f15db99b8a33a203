"""Steps per second of the path-following environment against MuJoCo's ``Swimmer-v5``, and the
reference policies' mean returns (the numbers a learned policy must beat).

    python benchmarks/gym.py [--steps 20000] [--episodes 5] [--envs 8]

Prints markdown tables (docs/gym.md quotes them). Needs ``gymnasium[mujoco]`` for the
Swimmer. Every environment is made through ``gymnasium.make`` (the same wrappers: order
enforcing, the passive checker), driven by random actions from a seeded generator; the vector
environment is :class:`snakepath.gym.SnakePathVectorEnv` (one compiled call per step for all
its environments), serial and with ``parallel=True`` (the environments on Numba's threads).
Steps per second of the vector environment count every environment's step.
"""

import argparse
import time

import gymnasium
import numpy as np

import snakepath.gym  # noqa: F401  (registers snakepath/PathFollowing-v0)
from snakepath.gym.policies import REFERENCE_CONTROLLERS, ReferencePolicy, episode_return


def _steps_per_second(env, steps: int, seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    space = env.action_space
    actions = rng.uniform(space.low, space.high, (steps,) + space.shape).astype(space.dtype)
    env.reset(seed=seed)
    env.step(actions[0])  # compile / warm
    env.reset(seed=seed)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def _vector_steps_per_second(envs, steps: int, seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    space = envs.action_space
    calls = max(1, steps // envs.num_envs)
    actions = rng.uniform(space.low, space.high, (calls,) + space.shape)
    envs.reset(seed=seed)
    envs.step(actions[0])
    start = time.perf_counter()
    for a in actions:
        envs.step(a)  # next-step autoreset: no reset calls needed
    return calls * envs.num_envs / (time.perf_counter() - start)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="steps per measurement")
    parser.add_argument("--episodes", type=int, default=5, help="seeded episodes per reference policy")
    parser.add_argument("--envs", type=int, default=8, help="environments of the vector env")
    parser.add_argument("--repeats", type=int, default=3, help="measurements per row (the best is shown)")
    args = parser.parse_args()

    rows = []
    try:
        swimmer = gymnasium.make("Swimmer-v5")
        sw = max(_steps_per_second(swimmer, args.steps) for _ in range(args.repeats))
        swimmer.close()
    except Exception as exc:  # noqa: BLE001 - MuJoCo missing: say so and go on
        print(f"Swimmer-v5 unavailable ({exc}); install gymnasium[mujoco]")
        sw = None
    for action in ("torque", "gait"):
        env = gymnasium.make("snakepath/PathFollowing-v0", action=action)
        single = max(_steps_per_second(env, args.steps) for _ in range(args.repeats))
        envs = gymnasium.make_vec(
            "snakepath/PathFollowing-v0", num_envs=args.envs, vectorization_mode="vector_entry_point",
            action=action,
        )  # fmt: skip
        vector = max(_vector_steps_per_second(envs, args.steps) for _ in range(args.repeats))
        threaded = gymnasium.make_vec(
            "snakepath/PathFollowing-v0", num_envs=args.envs, vectorization_mode="vector_entry_point",
            action=action, parallel=True,
        )  # fmt: skip
        threads = _vector_steps_per_second(
            threaded, args.steps // 10
        )  # once, shorter: slow on a busy machine
        rows.append((action, single, vector, threads))
    print("| environment | steps/s | vs Swimmer-v5 | vs single |")
    print("| --- | ---: | ---: | ---: |")
    if sw is not None:
        print(f"| Swimmer-v5 (MuJoCo, frame_skip 4) | {sw:,.0f} | 1.00 | |")
    for action, single, vector, threads in rows:
        ratio = f"{single / sw:.2f}" if sw else "n/a"
        vratio = f"{vector / sw:.2f}" if sw else "n/a"
        print(f"| PathFollowing-v0, action={action} | {single:,.0f} | {ratio} | 1.00 |")
        vs_single = vector / single
        print(f"| vector, {args.envs} envs, action={action} | {vector:,.0f} | {vratio} | {vs_single:.2f} |")
        tratio = f"{threads / sw:.2f}" if sw else "n/a"
        print(f"| vector, {args.envs} envs on threads, action={action} | {threads:,.0f} | {tratio} | "
              f"{threads / single:.2f} |")  # fmt: skip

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
