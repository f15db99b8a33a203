"""A short, reproducible learning run on the default task: CMA-ES on a linear policy.

    pip install 'snakepath[gym]' cma
    python benchmarks/gym_learning.py [--action gait] [--generations 30] [--out docs/gym-learning.png]

The policy is ``a = tanh(W obs + b)`` (``W``: 2 x 16 for the gait action, 3 x 16 for the
torque action). Each generation evaluates every candidate on the same seeded random starts in
one :class:`snakepath.gym.SnakePathVectorEnv` (one environment per candidate and start, one
compiled call per step for all of them); the fitness is the mean return. The final mean of the
search distribution is then scored on the seeds the reference policies are scored on
(``benchmarks/gym.py``: seeds 0..4) and compared with them. Prints the learning curve and the
final table; writes the learning-curve figure.
"""

import argparse
import time

import numpy as np

import snakepath.gym  # noqa: F401
from snakepath.gym import SnakePathEnv, SnakePathVectorEnv
from snakepath.gym.policies import REFERENCE_CONTROLLERS, ReferencePolicy, episode_return


def _returns(envs, params, seeds, n_obs, n_act):
    """Mean return of each parameter vector over ``seeds`` (one episode per env, no autoreset used)."""
    k = len(params)
    W = np.stack([p[: n_obs * n_act].reshape(n_act, n_obs) for p in params])
    b = np.stack([p[n_obs * n_act :] for p in params])
    W, b = np.repeat(W, len(seeds), axis=0), np.repeat(b, len(seeds), axis=0)
    obs, _ = envs.reset(seed=[int(s) for _ in range(k) for s in seeds])
    total = np.zeros(envs.num_envs)
    done = np.zeros(envs.num_envs, dtype=bool)
    while not done.all():
        actions = np.tanh(np.einsum("eao,eo->ea", W, obs) + b)
        obs, reward, terminated, truncated, _ = envs.step(actions)
        total += np.where(done, 0.0, reward)
        done |= terminated | truncated
    return total.reshape(k, len(seeds)).mean(axis=1)


def _score(env, policy, seeds):
    """Mean return, band reached, mean final |e| and mean speed of ``policy`` over ``seeds``."""
    returns, reached, final, speed = [], 0, [], []
    for seed in seeds:
        total, info = episode_return(env, policy, seed=seed)
        m = info["metrics"]
        returns.append(total)
        reached += m["first_entry_s"] is not None
        final.append(abs(info["cross_track"]))
        speed.append(m["mean_forward_speed_mps"])
    return float(np.mean(returns)), reached, float(np.mean(final)), float(np.mean(speed))


def main():
    import cma

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--action", choices=("gait", "torque"), default="gait")
    parser.add_argument("--generations", type=int, default=30)
    parser.add_argument("--popsize", type=int, default=12)
    parser.add_argument("--starts", type=int, default=2, help="seeded starts per candidate and generation")
    parser.add_argument("--sigma", type=float, default=0.3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="docs/gym-learning.png")
    parser.add_argument("--save", default=None, help="save the learned parameters (.npy)")
    parser.add_argument("--body-crossing", choices=("terminate", "allow"), default="terminate",
                        help="the environment's body_crossing")  # fmt: skip
    args = parser.parse_args()
    task = {"action": args.action, "body_crossing": args.body_crossing}

    probe = SnakePathEnv(**task)
    n_obs, n_act = probe.observation_space.shape[0], probe.action_space.shape[0]
    dim = n_obs * n_act + n_act
    envs = SnakePathVectorEnv(args.popsize * args.starts, **task)
    es = cma.CMAEvolutionStrategy(
        np.zeros(dim), args.sigma, {"popsize": args.popsize, "seed": args.seed, "verbose": -9}
    )  # fmt: skip
    curve = []
    start = time.perf_counter()
    print("| generation | best return | mean return | wall time (s) |")
    print("| ---: | ---: | ---: | ---: |")
    for gen in range(args.generations):
        seeds = 1000 + gen * args.starts + np.arange(args.starts)  # training starts: never the test seeds
        candidates = es.ask()
        fitness = _returns(envs, candidates, seeds, n_obs, n_act)
        es.tell(candidates, (-fitness).tolist())  # CMA minimises
        curve.append((gen, fitness.max(), fitness.mean()))
        print(f"| {gen} | {fitness.max():.2f} | {fitness.mean():.2f} | {time.perf_counter() - start:.0f} |")
    wall = time.perf_counter() - start
    mean = es.result.xfavorite
    test_seeds = list(range(5))
    env = SnakePathEnv(**task)
    W, bias = mean[: n_obs * n_act].reshape(n_act, n_obs), mean[n_obs * n_act :]
    rows = [(f"CMA-ES linear policy ({args.generations} generations, {wall:.0f} s)",
             _score(env, lambda obs: np.tanh(W @ obs + bias), test_seeds))]  # fmt: skip
    for name in REFERENCE_CONTROLLERS:
        rows.append((name, _score(env, ReferencePolicy(env, name), test_seeds)))
    learned = rows[0][1][0]
    print()
    print(f"Seeds 0..4, action={args.action}:")
    print()
    print(
        "| policy | mean return | reached 5 cm band | mean final abs(e) (m) | mean speed along path (m/s) |"
    )
    print("| --- | ---: | ---: | ---: | ---: |")
    for name, (ret, reached, final, speed) in rows:
        print(f"| {name} | {ret:.2f} | {reached}/{len(test_seeds)} | {final:.3f} | {speed:.4f} |")
    if args.save:
        np.save(args.save, mean)
        print(f"\nsaved the policy's parameters to {args.save}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g, best, avg = np.array(curve).T
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(g, best, label="best candidate")
    ax.plot(g, avg, label="population mean")
    ax.axhline(learned, color="k", lw=1, ls=":", label=f"learned policy on seeds 0..4 ({learned:.1f})")
    for (name, (value, *_)), style in zip(rows[1:], ("--", "-.", (0, (3, 1, 1, 1))), strict=True):
        ax.axhline(value, color="0.4", lw=1, ls=style, label=f"{name} ({value:.1f})")
    ax.set_xlabel("generation")
    ax.set_ylabel("mean episode return")
    ax.set_title(
        f"CMA-ES, linear policy, action={args.action}, {args.popsize} x {args.starts} episodes / generation"
    )
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
