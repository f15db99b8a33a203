"""The Gymnasium environment: API conformance, determinism, the reference policies against
``snakepath run``, the vector environment, clear errors for bad arguments."""

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import snakepath.gym  # noqa: E402
from snakepath import Scenario, scenarios, simulate  # noqa: E402
from snakepath.gym import ENV_ID, EnvConfigError, SnakePathEnv, SnakePathVectorEnv  # noqa: E402
from snakepath.gym.policies import ReferencePolicy, episode_return  # noqa: E402


def _short(name="path_following", t_final=5.0, controller=None):
    data = scenarios.load(name).to_dict()
    data["simulation"]["t_final"] = t_final
    sc = Scenario.from_dict(data)
    return sc.with_controller(controller) if controller else sc


def _with_joint_limits():
    data = scenarios.load("path_following").to_dict()
    data.setdefault("actuators", {})["joint_limit"] = 1.2
    return data


def _eel_gait():
    data = scenarios.load("path_following").to_dict()
    data["gait"]["type"] = "eel"
    data["controller"] = {"type": "vhc", "kp": 5.0, "kd": 4.0, "look_ahead": 3.0}
    return data


@pytest.mark.parametrize("action", ["torque", "gait"])
def test_check_env_passes_without_a_warning(action):
    env = gymnasium.make(ENV_ID, action=action, episode_steps=50)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert not [str(w.message) for w in caught]
    assert isinstance(env.observation_space, gymnasium.spaces.Box)
    assert np.isfinite(env.observation_space.high).all() and np.isfinite(env.action_space.high).all()
    env.close()


def test_rgb_array_render_is_a_frame():
    env = gymnasium.make(ENV_ID, render_mode="rgb_array", episode_steps=5)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert not [str(w.message) for w in caught]
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0  # something is drawn
    assert SnakePathEnv().render() is None


@pytest.mark.parametrize("scenario", ["path_following", "robot_loop"])
def test_the_same_seed_and_actions_give_bit_identical_episodes(scenario):
    """Random start and sensor noise both come from reset(seed=...)."""
    runs = []
    for _ in range(2):
        env = SnakePathEnv(scenario=scenario, episode_steps=120)
        obs, _ = env.reset(seed=7)
        rng = np.random.default_rng(3)
        record = [obs]
        for _ in range(120):
            obs, reward, terminated, truncated, info = env.step(
                rng.uniform(-0.3, 0.3, env.action_space.shape)
            )
            record.append(np.concatenate([obs, [reward, info["cross_track"], info["progress"]]]))
            if terminated or truncated:
                break
        runs.append(record)
    assert len(runs[0]) == len(runs[1])
    for a, b in zip(*runs, strict=True):
        assert np.array_equal(a, b)
    other = SnakePathEnv(scenario=scenario).reset(seed=8)[0]
    assert not np.array_equal(other, runs[0][0])


@pytest.mark.parametrize(
    ("scenario", "controller"),
    [("robot_loop", "vhc-headswing"), ("path_following", "vhc-robust"), ("path_following", "classic-los")],
)
def test_a_reference_policy_episode_is_the_snakepath_run(scenario, controller):
    """Torque action: the policy's episode from the scenario's own start is the sampled run of the
    same scenario, controller and rate (robot_loop: noisy, late, quantized sensors, 100 Hz)."""
    sc = _short(scenario, 5.0, controller)
    run = simulate(sc)
    env = SnakePathEnv(scenario=sc)
    total, info = episode_return(env, ReferencePolicy(env), options={"random_start": False})
    episode = env.episode_result()
    every = round(sc.simulation.sample_dt * env.task.rate_hz)
    assert len(episode.t[::every]) == len(run.t)
    assert np.allclose(episode.t[::every], run.t, rtol=0, atol=1e-12)
    assert np.abs(episode.x[::every] - run.x).max() < 1e-9
    assert np.abs(episode.xdot[::every] - run.xdot).max() < 1e-9
    assert np.abs(episode.cross_track[::every] - run.cross_track).max() < 1e-9
    assert np.abs(episode.tau[::every][:-1] - run.tau[:-1]).max() < 1e-9
    assert info["metrics"]["status"] == "completed"
    assert np.isfinite(total)


def test_on_mujoco_contact_the_policy_episode_is_the_snakepath_run():
    """[plant] type = "mujoco-contact": MuJoCo steps the plant between the compiled halves of the
    tick; every sample agrees, the one at t = 0 (the initial state) included."""
    pytest.importorskip("mujoco")
    data = Scenario.paper().to_dict()
    data["plant"] = {"type": "mujoco-contact", "mu_t": 0.06}
    data["control"] = {"rate_hz": 100.0}
    data["actuators"] = {"torque_limit": 0.5}
    data["simulation"].update(t_final=1.0, sample_dt=0.1)
    sc = Scenario.from_dict(data).with_controller("vhc-robust")
    run = simulate(sc)
    env = SnakePathEnv(scenario=sc)
    episode_return(env, ReferencePolicy(env), options={"random_start": False})
    episode = env.episode_result()
    assert len(episode.x[::10]) == len(run.x)
    assert np.abs(episode.x[::10] - run.x).max() < 1e-9
    assert np.abs(episode.cross_track[::10] - run.cross_track).max() < 1e-9
    with pytest.raises(EnvConfigError, match="its own engine"):
        SnakePathVectorEnv(2, scenario=sc)


def test_vhc_headswing_reaches_the_5cm_band_on_the_default_task():
    env = gymnasium.make(ENV_ID)
    for seed in (0, 1):
        _, info = episode_return(env, ReferencePolicy(env, "vhc-headswing"), seed=seed)
        assert info["metrics"]["first_entry_s"] is not None
        assert abs(info["cross_track"]) < 0.05


def test_gait_action_reference_policy_follows_the_path():
    env = gymnasium.make(ENV_ID, action="gait", episode_steps=2400)
    total, info = episode_return(env, ReferencePolicy(env, "vhc-headswing"), seed=0)
    assert info["metrics"]["first_entry_s"] is not None
    assert total > 0


def test_reward_weights_are_settable_and_documented_in_the_reward():
    env = SnakePathEnv(episode_steps=20, reward_weights={"progress": 0.0, "cross_track": 2.0, "torque": 0.0})
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.zeros(env.action_space.shape))
    assert reward == pytest.approx(-2.0 * abs(info["cross_track"]) * env.unwrapped.period, rel=1e-12)


def test_truncation_at_episode_steps_and_termination_off_the_envelope():
    env = SnakePathEnv(episode_steps=3)
    env.reset(seed=0)
    flags = [env.step(np.zeros(env.action_space.shape))[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(env.action_space.shape))
    env = SnakePathEnv(max_cross_track=0.2, start_offset=0.0, episode_steps=4000, body_crossing="allow")
    env.reset(seed=0)
    for _ in range(4000):
        _, _, terminated, truncated, info = env.step(np.ones(env.action_space.shape))
        if terminated or truncated:
            break
    assert terminated and "envelope" in info["termination"] or "max_cross_track" in info["termination"]
    assert "metrics" in info


@pytest.mark.parametrize(
    ("scenario", "integrator"),
    [("path_following", "dop853"), ("path_following", "rk4"), ("robot_loop", "dop853")],
)
def test_the_vector_env_steps_its_envs_as_single_envs_do(scenario, integrator):
    """Bit for bit, also with noisy sensors (robot_loop); the step after the episodes end resets them."""
    kw = {"episode_steps": 30, "integrator": integrator, "scenario": scenario}
    envs = gymnasium.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", **kw)
    assert isinstance(envs.unwrapped, SnakePathVectorEnv)
    obs, _ = envs.reset(seed=10)
    singles = [SnakePathEnv(**kw) for _ in range(3)]
    for i, env in enumerate(singles):
        assert np.array_equal(env.reset(seed=10 + i)[0], obs[i])
    rng = np.random.default_rng(0)
    for step in range(31):
        actions = rng.uniform(-0.2, 0.2, envs.action_space.shape)
        obs, rewards, terminated, truncated, _ = envs.step(actions)
        if step < 30:
            for i, env in enumerate(singles):
                o, r, te, tr, _ = env.step(actions[i])
                assert (
                    np.array_equal(o, obs[i])
                    and r == rewards[i]
                    and (te, tr) == (terminated[i], truncated[i])
                )
    assert not truncated.any() and np.all(rewards == 0.0)  # the step after truncation reset them


def test_the_vector_env_ends_and_restarts_episodes_as_single_envs_do():
    """With ``[simulation] joint_limit`` the episodes end at the envelope's joint limit many
    times; every step, ending and next-step restart is the single environments' bit for bit."""
    data = scenarios.load("path_following").to_dict()
    data["simulation"]["joint_limit"] = 1.5708
    envs = SnakePathVectorEnv(3, scenario=data)
    singles = [SnakePathEnv(scenario=data) for _ in range(3)]
    obs, _ = envs.reset(seed=10)
    for i, env in enumerate(singles):
        assert np.array_equal(env.reset(seed=10 + i)[0], obs[i])
    phase = np.arange(3 * envs.task.n_act).reshape(3, -1)
    restart, ended = [False] * 3, 0
    for k in range(150):
        actions = 0.5 * np.sin(0.3 * k + phase)
        obs, rewards, terminated, truncated, _ = envs.step(actions)
        for i, env in enumerate(singles):
            if restart[i]:  # next-step autoreset: the single env's reset without a seed
                o, r, te, tr = env.reset()[0], 0.0, False, False
            else:
                o, r, te, tr, _ = env.step(actions[i])
            assert np.array_equal(o, obs[i]) and r == rewards[i]
            assert (te, tr) == (terminated[i], truncated[i])
            restart[i] = te or tr
            ended += te or tr
    assert ended >= 10  # the joint limit ended many episodes


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"action": "joint"}, "action must be one of"),
        ({"scenario": "no_such_scenario"}, "scenario: no_such_scenario"),
        ({"reward_weight": {}}, "unknown argument 'reward_weight'"),
        ({"reward_weights": {"speed": 1.0}}, "unknown key 'speed'"),
        ({"episode_steps": 0}, "episode_steps must be an integer >= 1"),
        ({"rate_hz": -5}, "rate_hz must be finite and > 0"),
        ({"render_mode": "ansi"}, "render_mode must be None or 'rgb_array'"),
        ({"torque_limit": 1.0}, "sets actuators.torque_limit"),
        ({"integrator": "euler"}, "integrator must be one of"),
        ({"substeps": 2}, "substeps is for integrator='rk4'"),
        ({"integrator": "rk4", "substeps": 0}, "substeps must be an integer >= 1"),
        ({"integrator": "rk4", "rate_hz": 2.0, "substeps": 1}, "unstable for this plant.*substeps >= 5"),
        ({"integrator": "rk4", "scenario": _with_joint_limits()}, "actuators.joint_limit"),
        ({"scenario": _eel_gait()}, "gait.type = 'eel' is not supported"),
    ],
)
def test_bad_arguments_give_one_clear_error(kwargs, match):
    with pytest.raises(EnvConfigError, match=match) as info:
        gymnasium.make(ENV_ID, **kwargs)
    assert "\n" not in str(info.value) and str(info.value).startswith("SnakePathEnv")


def test_the_observation_is_path_relative():
    """The same motion relative to a line turned by 0.7 rad and moved elsewhere: the same
    observations and rewards, though every absolute coordinate differs (to the integrator's
    tolerance, rtol = 1e-6: its error control sees other coordinates, so takes other steps)."""
    angle, origin = 0.7, np.array([3.0, -2.0])
    turned = scenarios.load("path_following").to_dict()
    turned["path"].update(origin=origin.tolist(), angle=angle)
    offset = np.array([0.0, 1.0])
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    turned["initial"].update(p=(origin + rot @ offset).tolist(), theta_N=angle)
    runs = []
    for sc in ("path_following", Scenario.from_dict(turned)):
        env = SnakePathEnv(scenario=sc, episode_steps=200)
        obs, _ = env.reset(options={"random_start": False})
        rng = np.random.default_rng(5)
        rows = [obs]
        for _ in range(200):
            obs, reward, *_ = env.step(rng.uniform(-0.5, 0.5, env.action_space.shape))
            rows.append(np.append(obs, reward))
        runs.append((np.concatenate(rows), env.episode_result().x[-1]))
    assert np.allclose(runs[0][0], runs[1][0], rtol=0, atol=1e-5)
    assert np.abs(runs[0][1][-2:] - runs[1][1][-2:]).min() > 0.5  # the CM is elsewhere


def test_the_scenario_is_a_name_a_toml_file_a_table_or_a_scenario(tmp_path):
    sc = _short("robot_loop", 2.0)
    path = tmp_path / "loop.toml"
    path.write_text(sc.to_toml())
    for spec in ("robot_loop", path, str(path), sc.to_dict(), sc):
        env = gymnasium.make(ENV_ID, scenario=spec)
        assert env.unwrapped.task.rate_hz == 100.0 and env.unwrapped.torque_limit == 0.5
    with pytest.raises(EnvConfigError, match="scenario must be"):
        SnakePathEnv(scenario=42)


def test_registered_on_import():
    assert snakepath.gym.ENV_ID in gymnasium.registry
    spec = gymnasium.spec(ENV_ID)
    assert spec.vector_entry_point is not None


def _policy_episode(scenario, action, **kw):
    env = SnakePathEnv(scenario=scenario, action=action, episode_steps=400, **kw)
    total, _ = episode_return(env, ReferencePolicy(env, "vhc-headswing"), options={"random_start": False})
    return total, env.episode_result()


@pytest.mark.parametrize("action", ["torque", "gait"])
def test_the_rk4_integrator_follows_a_tight_dop853(action):
    """integrator="rk4" (2 fixed steps per tick) against the sampled loop's DOP853 at rtol 1e-11:
    20 s of vhc-headswing from the default start (150 s: about 1e-4 in the state, docs/gym.md)."""
    data = scenarios.load("path_following").to_dict()
    data["simulation"].update(rtol=1e-11, atol=1e-13)
    ref_total, ref = _policy_episode(Scenario.from_dict(data), action)
    total, rk4 = _policy_episode("path_following", action, integrator="rk4")
    assert len(rk4.t) == len(ref.t) == 401
    deviation = np.abs(rk4.x - ref.x).max()
    assert 1e-9 < deviation < 2e-5  # a different integrator, within its error
    assert np.abs(rk4.cross_track - ref.cross_track).max() < 1e-6
    assert abs(total - ref_total) < 1e-4 * abs(ref_total)
    _, coarse = _policy_episode("path_following", action, integrator="rk4", substeps=1)
    assert np.abs(coarse.x - ref.x).max() > 8 * deviation  # fourth order: 2^4 = 16 times coarser


def test_docs_show_the_task_the_baselines_and_the_learning_example():
    """docs/gym.md: every argument, observation entry and reward weight; the reference policies'
    returns for both actions; the learning example's figure and numbers; the benchmark's
    Swimmer-v5 ratio."""
    from pathlib import Path

    from snakepath.gym.env import TASK_ARGUMENTS
    from snakepath.gym.policies import REFERENCE_CONTROLLERS
    from snakepath.gym.task import DEFAULT_REWARD_WEIGHTS

    root = Path(__file__).resolve().parents[1]
    doc = (root / "docs" / "gym.md").read_text()
    for name in TASK_ARGUMENTS:
        assert f"`{name}`" in doc, name
    for quantity in ("joint angles", "joint rates", "head angle relative to the path tangent",
                     "head rate", "cross-track error", "CM velocity along and across the path",
                     "gait phase", "path curvature"):  # fmt: skip
        assert quantity in doc, quantity
    for key, weight in DEFAULT_REWARD_WEIGHTS.items():
        assert f"`w_{key} = {weight:g}`" in doc, key
    returns = doc[doc.index("Reference returns on the default task") :]
    for controller in REFERENCE_CONTROLLERS:
        for action in ("torque", "gait"):
            assert f"| {controller} | {action} | " in returns, (controller, action)
    assert "![learning curve" in doc and (root / "docs" / "gym-learning.png").is_file()
    assert "benchmarks/gym_learning.py" in doc and (root / "benchmarks" / "gym_learning.py").is_file()
    assert "vs Swimmer-v5" in doc and "vs Swimmer-v5" in (root / "benchmarks" / "gym.py").read_text()
