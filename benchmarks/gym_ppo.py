"""A short, reproducible PPO run (stable-baselines3) on the default path-following task.

    pip install -e '.[gym,learn]'          # stable-baselines3 and a CPU PyTorch
    python benchmarks/gym_ppo.py [--timesteps 300000] [--eval-every 20000] [--action torque] [--write]

PPO (Schulman et al., 2017, as stable-baselines3 implements it) with its default ``MlpPolicy``
(two hidden layers of 64, tanh) trains on ``gymnasium.make("snakepath/PathFollowing-v0")``:
``--envs`` environments in a ``DummyVecEnv`` whose random starts come from seeds ``1000 +
i`` (never the evaluation seeds), observations and rewards normalised by ``VecNormalize``
(running statistics, as the RL Zoo's MuJoCo settings do). Every ``--eval-every`` environment
steps, the current policy (its mean action, the observation normalised by the statistics of
that moment) is scored on the seeds the reference policies are scored on (``benchmarks/gym.py``,
seeds 0..4), all five episodes in one :class:`snakepath.gym.SnakePathVectorEnv`. The run is
seeded (PyTorch, the policy's sampling, the starts) and uses one thread.

At the end the final policy, the reference policies (:mod:`snakepath.gym.policies`) and the
CMA-ES linear policy of ``benchmarks/gym_learning.py`` (rerun here with its documented
settings; ``--cma-generations 0`` skips it) are scored on those seeds with
:func:`snakepath.gym.policies.episode_return`. Prints the learning curve and the table, writes
the figure (``--out``), and with ``--write`` rewrites the generated block of docs/gym.md.
"""

import argparse
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# Run as a script, this folder is first on sys.path, and its gym.py would answer stable-baselines3's
# ``import gym`` (its system report when it saves a model): take the folder out.
if sys.path and Path(sys.path[0]).resolve() == Path(__file__).resolve().parent:
    del sys.path[0]

from snakepath.gym import ENV_ID, SnakePathEnv, SnakePathVectorEnv  # registers the environment
from snakepath.gym.policies import REFERENCE_CONTROLLERS, ReferencePolicy, episode_return

ROOT = Path(__file__).resolve().parents[1]
EVAL_SEEDS = tuple(range(5))  # benchmarks/gym.py's seeds for the reference returns
TRAIN_SEED = 1000
BLOCK = "ppo"


def _mean_policy(model, normalizer):
    """``obs -> action`` of the trained policy's mean action on the normalised observation (a batch
    or one observation)."""

    def act(obs):
        return model.predict(normalizer.normalize_obs(obs), deterministic=True)[0]

    return act


def _curve_point(policy, envs):
    """Returns of ``policy`` over :data:`EVAL_SEEDS`, one episode per environment of ``envs``."""
    obs, _ = envs.reset(seed=EVAL_SEEDS[0])  # environment i runs seed EVAL_SEEDS[0] + i
    total = np.zeros(envs.num_envs)
    done = np.zeros(envs.num_envs, dtype=bool)
    while not done.all():
        obs, reward, terminated, truncated, _ = envs.step(policy(obs))
        total += np.where(done, 0.0, reward)
        done |= terminated | truncated
    return total


def _score(env, policy):
    """Per-seed returns and the mean episode metrics of ``policy`` over :data:`EVAL_SEEDS`."""
    rows = []
    for seed in EVAL_SEEDS:
        total, info = episode_return(env, policy, seed=seed)
        m = info["metrics"]
        rows.append((total, m["first_entry_s"] is not None, abs(info["cross_track"]),
                     m["mean_forward_speed_mps"], m["energy_J"], m["joint_max_abs_rad"]))  # fmt: skip
    returns, reached, final, speed, energy, joint = (
        np.array(c, dtype=float) for c in zip(*rows, strict=True)
    )
    return {"returns": returns, "reached": int(reached.sum()), "final": final.mean(), "speed": speed.mean(),
            "energy": energy.mean(), "joint": joint.max()}  # fmt: skip


def _cma_policy(action, generations, body_crossing):
    """The CMA-ES linear policy of benchmarks/gym_learning.py, trained by running that script."""
    with tempfile.TemporaryDirectory() as tmp:
        params = Path(tmp) / "cma.npy"
        script = str(ROOT / "benchmarks" / "gym_learning.py")
        cmd = [sys.executable, script, "--action", action, "--generations", str(generations),
               "--save", str(params), "--out", str(Path(tmp) / "cma.png"),
               "--body-crossing", body_crossing]  # fmt: skip
        start = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - start
        theta = np.load(params)
    probe = SnakePathEnv(action=action)
    n_obs, n_act = probe.observation_space.shape[0], probe.action_space.shape[0]
    W, b = theta[: n_obs * n_act].reshape(n_act, n_obs), theta[n_obs * n_act :]
    return (lambda obs: np.tanh(W @ obs + b)), wall


def _task(args):
    """The environment's arguments: the default task, with ``--joint-limit`` as the envelope's joint limit."""
    kwargs = {"action": args.action, "body_crossing": args.body_crossing}
    if args.joint_limit is not None:
        from snakepath import scenarios

        data = scenarios.load("path_following").to_dict()
        data["simulation"]["joint_limit"] = args.joint_limit
        kwargs["scenario"] = data
    return kwargs


def _train(args):
    """Train PPO with an evaluation every ``args.eval_every`` steps; the model, its normaliser and the
    curve ``[(steps, returns over EVAL_SEEDS)]``."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    kwargs = _task(args)
    venv = VecNormalize(
        make_vec_env(ENV_ID, n_envs=args.envs, seed=TRAIN_SEED, env_kwargs=kwargs), gamma=args.gamma
    )
    model = PPO("MlpPolicy", venv, n_steps=args.n_steps, batch_size=args.batch_size, gamma=args.gamma,
                gae_lambda=args.gae_lambda, learning_rate=args.learning_rate, seed=args.seed,
                device="cpu")  # fmt: skip
    evaluator = SnakePathVectorEnv(len(EVAL_SEEDS), **kwargs)
    curve = []

    def evaluate(steps):
        returns = _curve_point(_mean_policy(model, venv), evaluator)
        curve.append((steps, returns))
        print(f"| {steps} | {returns.mean():.2f} | {returns.std():.2f} | "
              f"{time.process_time() - cpu0:.0f} |", flush=True)  # fmt: skip

    class Evaluate(BaseCallback):
        """Evaluates between two PPO updates (at a rollout's start), once ``eval_every`` steps passed."""

        def _on_rollout_start(self):
            if self.num_timesteps >= curve[-1][0] + args.eval_every:
                evaluate(self.num_timesteps)

        def _on_step(self):
            return True

    print("| env steps | mean return (seeds 0..4) | std | CPU time (s) |")
    print("| ---: | ---: | ---: | ---: |")
    cpu0 = time.process_time()
    evaluate(0)
    model.learn(args.timesteps, callback=Evaluate())
    if curve[-1][0] < model.num_timesteps:
        evaluate(model.num_timesteps)
    return model, venv, curve, time.process_time() - cpu0


def _table(rows):
    lines = ["| policy | mean return | std | reached 5 cm band | mean final abs(e) (m) | mean speed (m/s) "
             "| mean energy (J) | largest joint angle (rad) |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]  # fmt: skip
    for name, s in rows:
        lines.append(f"| {name} | {s['returns'].mean():.2f} | {s['returns'].std():.2f} | "
                     f"{s['reached']}/{len(EVAL_SEEDS)} | {s['final']:.3f} | {s['speed']:.4f} | "
                     f"{s['energy']:.1f} | {s['joint']:.2f} |")  # fmt: skip
    return "\n".join(lines)


def _figure(path, curve, rows, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = np.array([c[0] for c in curve])
    returns = np.array([c[1] for c in curve])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(steps, returns.mean(axis=1), "o-", ms=3, label="PPO, mean over seeds 0..4")
    ax.fill_between(steps, returns.min(axis=1), returns.max(axis=1), alpha=0.2, label="PPO, min to max")
    for (name, s), style in zip(rows, ("--", "-.", (0, (3, 1, 1, 1)), ":"), strict=False):
        value = s["returns"].mean()
        ax.axhline(value, color="0.35", lw=1, ls=style, label=f"{name} ({value:.1f})")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("episode return")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _write_block(body):
    page = ROOT / "docs" / "gym.md"
    begin = rf"<!-- generated: {BLOCK} \(python benchmarks/gym_ppo.py --write\) -->"
    pattern = re.compile(rf"({begin}\n).*?(\n<!-- end generated: {BLOCK} -->)", re.S)
    text = page.read_text()
    if not pattern.search(text):
        raise SystemExit(f"docs/gym.md has no generated block {BLOCK!r}")
    page.write_text(pattern.sub(lambda m: m[1] + body + m[2], text))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--action", choices=("torque", "gait"), default="torque")
    parser.add_argument("--timesteps", type=int, default=300_000)
    parser.add_argument(
        "--eval-every", type=int, default=20_000, help="environment steps between evaluations"
    )
    parser.add_argument("--envs", type=int, default=4, help="training environments")
    parser.add_argument("--n-steps", type=int, default=1024, help="PPO rollout length per environment")
    parser.add_argument("--batch-size", type=int, default=128)
    parser.add_argument("--gamma", type=float, default=0.995)
    parser.add_argument("--gae-lambda", type=float, default=0.95)
    parser.add_argument("--learning-rate", type=float, default=3e-4)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--joint-limit", type=float, default=None,
                        help="end episodes at this joint angle (rad; default task: pi)")  # fmt: skip
    parser.add_argument("--body-crossing", choices=("terminate", "allow"), default="terminate",
                        help="the environment's body_crossing")  # fmt: skip
    parser.add_argument("--cma-generations", type=int, default=40, help="0: no CMA-ES row")
    parser.add_argument("--out", default="docs/gym-ppo.png")
    parser.add_argument(
        "--save", default=None, help="save the trained model (.zip) and its VecNormalize statistics"
    )
    parser.add_argument("--write", action="store_true", help="rewrite the generated block of docs/gym.md")
    args = parser.parse_args()

    model, venv, curve, cpu = _train(args)
    if args.save:
        model.save(args.save)
        venv.save(f"{args.save}.vecnormalize.pkl")  # the observation statistics the policy needs
    env = SnakePathEnv(**_task(args))
    final = _score(env, _mean_policy(model, venv))
    rows = [(f"PPO, {args.timesteps:,} steps", final)]
    rows += [(name, _score(env, ReferencePolicy(env, name))) for name in REFERENCE_CONTROLLERS]
    if args.cma_generations > 0:
        cma, wall = _cma_policy(args.action, args.cma_generations, args.body_crossing)
        rows.append((f"CMA-ES linear policy ({args.cma_generations} generations)", _score(env, cma)))
    best_steps, best = max(curve, key=lambda c: c[1].mean())
    settings = (
        f"`python benchmarks/gym_ppo.py --timesteps {args.timesteps} --action {args.action}"
        + ("" if args.joint_limit is None else f" --joint-limit {args.joint_limit:g}")
        + ("" if args.body_crossing == "terminate" else f" --body-crossing {args.body_crossing}")
        + "`: "
        f"{args.envs} environments, `n_steps = {args.n_steps}`, `batch_size = {args.batch_size}`, "
        f"`gamma = {args.gamma:g}`, `gae_lambda = {args.gae_lambda:g}`, "
        f"`learning_rate = {args.learning_rate:g}`, "
        f"seed {args.seed}; {cpu:.0f} s of CPU time for training and evaluations. Best evaluation: "
        f"{best.mean():.2f} at {best_steps:,} steps. Scored on seeds 0..4, action={args.action}:"
    )
    body = settings + "\n\n" + _table(rows)
    print()
    print(body)
    title = f"PPO (stable-baselines3), action={args.action}, default task, {args.timesteps:,} steps"
    _figure(args.out, curve, rows[1:], title)
    print(f"\nwrote {args.out}")
    if args.write:
        _write_block(body)
        print("rewrote the generated block of docs/gym.md")


if __name__ == "__main__":
    main()
