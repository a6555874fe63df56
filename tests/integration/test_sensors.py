"""Sensor realism: the observation carries sensed values (bias drawn per episode, white noise, delay), the
info, the reward and ``state`` stay the truth, and ``measured_state`` is what the sensors give."""

import numpy as np
import pytest

from aalc_gym.envs import JeffBEnv, JeffBVectorEnv
from aalc_gym.envs.sensors import TYPICAL_NOISE, noise_std
from aalc_gym.envs.task import HEAVE_SCALE_M, PITCH_SCALE_RAD

ACTIONS = np.random.default_rng(5).uniform(-1, 1, (1200, 2)).astype(np.float32)


def run(steps: int = 200, seed: int = 1, **kwargs):
    env = JeffBEnv(**kwargs)
    obs, info = env.reset(seed=seed)
    record = {"obs": [obs], "info": [info], "reward": [], "state": [env.state], "measured": [env.measured_state]}
    for a in ACTIONS[:steps]:
        obs, reward, _, _, info = env.step(a)
        for key, value in (("obs", obs), ("info", info), ("reward", reward), ("state", env.state),
                           ("measured", env.measured_state)):
            record[key].append(value)
    return {k: v if k == "info" else np.array(v) for k, v in record.items()}, env


def test_noise_leaves_the_truth_alone():
    clean, _ = run()
    noisy, _ = run(sensor_noise_scale=1.0)
    np.testing.assert_array_equal(noisy["reward"], clean["reward"])
    np.testing.assert_array_equal(noisy["state"], clean["state"])
    for a, b in zip(noisy["info"][1:], clean["info"][1:], strict=True):
        assert a["rel_bow_motion_m"] == b["rel_bow_motion_m"] and a["bow_accel_g"] == b["bow_accel_g"]
    assert not np.allclose(noisy["obs"][:, :8], clean["obs"][:, :8])
    np.testing.assert_array_equal(noisy["obs"][:, 8], clean["obs"][:, 8])  # the speed is not disturbed


def test_the_errors_have_the_tables_size_and_scale_linearly():
    one, _ = run(1200, sensor_noise_scale=1.0)
    two, _ = run(1200, sensor_noise_scale=2.0)
    error = one["measured"] - one["state"]
    np.testing.assert_allclose(two["measured"] - two["state"], 2 * error, rtol=1e-9, atol=1e-12)
    white, _ = noise_std(2, 1.0)
    # 1201 samples: the sample std is within 3 x 2% of the white noise's std
    np.testing.assert_allclose(error.std(axis=0), white[:6], rtol=0.06)
    assert white[4] == TYPICAL_NOISE["pressure_pa"][0]
    biases = np.array([run(1, seed=s, sensor_noise_scale=1.0)[0]["measured"][0] - run(1, seed=s)[0]["state"][0]
                       for s in range(3)])
    assert np.unique(biases[:, 0]).size == 3  # a bias of its own per episode


def test_delay_shows_the_sensors_d_steps_late_history_included():
    clean, _ = run(50, history_steps=3)
    late, env = run(50, history_steps=3, sensor_delay_steps=2)
    measured = slice(0, 8)
    for k in range(51):
        np.testing.assert_array_equal(late["obs"][k, measured], clean["obs"][max(k - 2, 0), measured])
        np.testing.assert_array_equal(late["obs"][k, 9:], clean["obs"][max(k - 2, 0), 9:])
    np.testing.assert_array_equal(late["measured"][10], clean["state"][8])
    np.testing.assert_array_equal(env.state, clean["state"][-1])


def test_history_is_made_of_sensed_values():
    noisy, env = run(20, sensor_noise_scale=1.0, history_steps=2)
    obs, index = noisy["obs"][-1], env.control_model().observation_index
    bow_x_m = env.dynamics.discrete.continuous.bow_x_m
    eta = obs[index["rel_bow_motion"]] - (obs[index["heave"]] * HEAVE_SCALE_M
                                          - bow_x_m * obs[index["pitch"]] * PITCH_SCALE_RAD)
    assert obs[index["wave_elevation_0"]] == pytest.approx(eta, abs=1e-6)
    assert obs[index["bow_accel_0"]] == obs[index["bow_accel"]]


def test_vector_env_reproduces_the_single_env_with_sensors():
    kwargs = {"sensor_noise_scale": 1.0, "sensor_delay_steps": 1, "actuator": "linear"}
    envs = JeffBVectorEnv(num_envs=2, **kwargs)
    obs, _ = envs.reset(seed=3)
    singles = [JeffBEnv(**kwargs) for _ in range(2)]
    single = np.array([env.reset(seed=3 + i)[0] for i, env in enumerate(singles)])
    for a in ACTIONS[:20]:
        np.testing.assert_allclose(obs, single, rtol=0, atol=1e-5)
        np.testing.assert_allclose(envs.measured_state[1], singles[1].measured_state, rtol=1e-5, atol=1e-6)
        obs, *_ = envs.step(np.stack([a, -a]))
        single = np.array([env.step(u)[0] for env, u in zip(singles, (a, -a), strict=True)])
