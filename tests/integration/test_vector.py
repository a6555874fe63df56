"""The batched vector env: Gymnasium conformance, reproduction of the single env, autoreset, SB3 adapter."""

import gc
import tracemalloc

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.vector import AutoresetMode

import aalc_gym
from aalc_gym.envs import JeffBEnv, JeffBVectorEnv

N_ENVS = 3


def single_rollout(env_id, seed, actions, options=None):
    env = gym.make(env_id)
    obs, info = env.reset(seed=seed, options=options)
    steps = [(obs, 0.0, info)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        steps.append((obs, reward, info))
    return steps


@pytest.mark.parametrize("env_id", aalc_gym.ENV_IDS)
@pytest.mark.parametrize("options", [None, {"waves": "regular", "wave_height_m": 0.5, "wavelength_m": 40.0}])
def test_sub_env_i_reproduces_single_env_seeded_seed_plus_i(env_id, options):
    seed, n_steps = 11, 60
    actions = np.random.default_rng(0).uniform(-1.2, 1.2, (n_steps, N_ENVS, 2)).astype(np.float32)
    envs = gym.make_vec(env_id, num_envs=N_ENVS, vectorization_mode="vector_entry_point")
    assert isinstance(envs.unwrapped, JeffBVectorEnv)
    obs, info = envs.reset(seed=seed, options=options)
    vector = [(obs, np.zeros(N_ENVS), info)]
    for a in actions:
        obs, reward, terminated, truncated, info = envs.step(a)
        vector.append((obs, reward, info))
    for i in range(N_ENVS):
        single = single_rollout(env_id, seed + i, actions[:, i], options)
        for (obs_s, reward_s, info_s), (obs_v, reward_v, info_v) in zip(single, vector, strict=True):
            np.testing.assert_allclose(obs_v[i], obs_s, rtol=1e-6, atol=1e-9)
            assert reward_v[i] == pytest.approx(reward_s, rel=1e-9, abs=1e-12)
            assert_same_info(info_s, info_v, i)


def assert_same_info(info_s: dict, info_v: dict, i: int) -> None:
    """Sub-env i's entries of the vector info equal the single env's info (nested dicts key by key)."""
    for key, value in info_s.items():
        if isinstance(value, dict):
            assert_same_info(value, info_v[key], i)
        elif isinstance(value, str) or value is None:
            assert info_v[key][i] == value, key
        else:
            np.testing.assert_allclose(info_v[key][i], value, rtol=1e-9, atol=1e-12, err_msg=key)
        assert info_v["_" + key][i]


def test_heterogeneous_sub_envs_use_their_own_dynamics():
    envs = JeffBVectorEnv(num_envs=4, speed_kn=(25.0, 50.0), sea_state=(2, 3, 4), condition=("design", "overweight"))
    _, info = envs.reset(seed=0)
    assert len(set(info["speed_kn"])) == 4
    for i in range(4):
        single = JeffBEnv(speed_kn=(25.0, 50.0), sea_state=(2, 3, 4), condition=("design", "overweight"))
        single.reset(seed=i)
        np.testing.assert_allclose(envs.state[i], single.state, rtol=1e-9)


def test_spaces_and_autoreset_metadata():
    envs = gym.make_vec("aalc_gym/JeffB-v1", num_envs=N_ENVS, vectorization_mode="vector_entry_point")
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert envs.single_observation_space == JeffBEnv().observation_space
    assert envs.observation_space.shape == (N_ENVS, 9) and envs.action_space.shape == (N_ENVS, 2)
    obs, _ = envs.reset(seed=0)
    assert obs.dtype == np.float32 and obs in envs.observation_space
    obs, reward, terminated, truncated, _ = envs.step(envs.action_space.sample())
    assert obs in envs.observation_space
    assert reward.shape == terminated.shape == truncated.shape == (N_ENVS,)


def test_next_step_autoreset_continues_each_generator_like_the_single_env():
    kwargs = {"max_duration_seconds": 1.0}  # 20 steps
    envs = JeffBVectorEnv(num_envs=2, **kwargs)
    envs.reset(seed=5)
    zeros = np.zeros((2, 2), np.float32)
    for k in range(20):
        _, _, terminated, truncated, info = envs.step(zeros)
        assert not terminated.any() and truncated.all() == (k == 19)
    obs, reward, terminated, truncated, info = envs.step(zeros)  # the autoreset step
    assert not (terminated.any() or truncated.any()) and (reward == 0).all()
    np.testing.assert_array_equal(info["time_s"], 0.0)
    for i in range(2):
        single = JeffBEnv(**kwargs)
        single.reset(seed=5 + i)
        second, _ = single.reset()  # the generator's next episode
        np.testing.assert_allclose(obs[i], second, rtol=1e-6)


def test_seed_list_and_bad_arguments():
    envs = JeffBVectorEnv(num_envs=2)
    a, _ = envs.reset(seed=[3, 9])
    b, _ = JeffBVectorEnv(num_envs=2).reset(seed=np.int64(3))
    np.testing.assert_array_equal(a[0], b[0])
    assert not np.allclose(a[1], b[1])
    with pytest.raises(ValueError, match="2 seeds"):
        envs.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="shape"):
        envs.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="finite"):
        envs.step(np.full((2, 2), np.nan))
    with pytest.raises(ValueError, match="num_envs"):
        JeffBVectorEnv(num_envs=0)
    with pytest.raises(RuntimeError, match="reset"):
        JeffBVectorEnv(num_envs=2).step(np.zeros((2, 2)))


def test_stepping_past_the_episode_end_asks_for_a_reset():
    env = JeffBEnv(max_duration_seconds=0.1)
    env.reset(seed=0)
    for _ in range(2):
        env.step(np.zeros(2))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2))


def retained_bytes_per_env(num_envs, duration_s):
    """(traced bytes a reset vector env holds per sub-env, its own bytes_per_env); tracemalloc sees numpy."""
    JeffBVectorEnv(num_envs=2, max_duration_seconds=duration_s).reset(seed=0)  # warm the set-up caches
    gc.collect()
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        envs = JeffBVectorEnv(num_envs=num_envs, max_duration_seconds=duration_s)
        envs.reset(seed=0)
        gc.collect()
        held = tracemalloc.get_traced_memory()[0] - base
    finally:
        tracemalloc.stop()
    return held / num_envs, envs.bytes_per_env


def test_memory_per_env_is_what_the_env_reports():
    """The memory a sub-env holds is its wave record (max_steps x 6 float32) and little else: measured."""
    held, reported = retained_bytes_per_env(64, 60.0)
    assert reported == pytest.approx(1200 * 6 * 4, rel=0.02)
    assert reported < held < 1.3 * reported  # the rest: each episode's wave phases
    held_long, reported_long = retained_bytes_per_env(64, 300.0)
    assert reported_long == pytest.approx(5 * reported, rel=0.02)
    assert held_long < 1.3 * reported_long


def test_sb3_adapter_resets_in_the_ending_step_and_trains():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    from aalc_gym.envs.sb3 import SB3VecEnv

    venv = SB3VecEnv(JeffBVectorEnv(num_envs=2, max_duration_seconds=1.0))  # 20-step episodes
    venv.seed(4)
    first = venv.reset()
    single = JeffBEnv(max_duration_seconds=1.0)
    np.testing.assert_allclose(first[1], single.reset(seed=5)[0], rtol=1e-6)
    for k in range(20):
        venv.step_async(np.zeros((2, 2), np.float32))
        obs, reward, done, infos = venv.step_wait()
        assert reward.dtype == np.float32 and done.all() == (k == 19)
    assert infos[0]["TimeLimit.truncated"] and infos[0]["terminal_observation"].shape == (9,)
    np.testing.assert_allclose(obs[1], single.reset()[0], rtol=1e-6)  # already the next episode
    assert venv.last_info["time_s"][0] == pytest.approx(1.0)  # the last transition's info

    model = PPO("MlpPolicy", VecMonitor(venv), n_steps=16, batch_size=32, n_epochs=1, seed=0)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(64)
    assert model.num_timesteps == 64
    episodes = list(model.ep_info_buffer)  # VecMonitor saw the adapter's 20-step episodes end
    assert [e["l"] for e in episodes] == [20] * 2 and all(np.isfinite(e["r"]) and e["r"] < 0 for e in episodes)
    assert any(not torch.equal(a, b) for a, b in zip(before, model.policy.parameters(), strict=True))
