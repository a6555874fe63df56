"""The default fore/aft pair action and the sensor-history observation: equivalence with four compartments
commanded alike, the history against the wave elevation at the bow, the checkers, and the vector env."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import aalc_gym
from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.envs import JeffBEnv
from aalc_gym.envs.vector import JeffBVectorEnv

H = 6


def test_pair_commands_equal_four_compartments_commanded_alike():
    pairs, four = JeffBEnv(speed_kn=30.0, sea_state=3), JeffBEnv(speed_kn=30.0, sea_state=3, n_compartments=4)
    pairs.reset(seed=2)
    four.reset(seed=2)
    actions = np.random.default_rng(0).uniform(-1.3, 1.3, (200, 2))
    for a in actions:
        _, r2, _, _, i2 = pairs.step(a.astype(np.float32))
        _, r4, _, _, i4 = four.step(np.repeat(a, 2).astype(np.float32))
        for key in ("heave_m", "pitch_deg", "bow_accel_g", "rel_bow_motion_m"):
            assert i2[key] == pytest.approx(i4[key], rel=1e-9, abs=1e-12)
        np.testing.assert_allclose(i4["pressures_pa"], np.repeat(i2["pressures_pa"], 2), rtol=1e-9)
        assert r2 == pytest.approx(r4, rel=1e-9)


@pytest.mark.parametrize("env_id", aalc_gym.ENV_IDS)
def test_checkers_pass_with_history(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id, history_steps=H, render_mode="rgb_array").unwrapped)
        sb3_check_env(gym.make(env_id, history_steps=H), warn=True)


def test_history_holds_the_bow_wave_elevation_and_acceleration():
    env = JeffBEnv(sea_state=3, history_steps=H)
    obs, _ = env.reset(seed=4)
    index = env.control_model().observation_index
    assert obs.shape == (9 + 2 * H,) and index["wave_elevation_0"] == 9 and index[f"bow_accel_{H - 1}"] == 8 + 2 * H
    bow_x_m = env.control_model().discrete.continuous.bow_x_m
    waves = [float(env.wave_elevation(np.array([bow_x_m]))[0])] * H  # the reset fills the history
    accels = [obs[index["bow_accel"]]] * H
    rng = np.random.default_rng(1)
    for _ in range(40):
        obs, _, _, _, info = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        waves.insert(0, float(env.wave_elevation(np.array([bow_x_m]))[0]))
        accels.insert(0, info["bow_accel_g"])
        np.testing.assert_allclose(obs[9 : 9 + H], waves[:H], rtol=1e-5, atol=1e-6)  # m (scale 1 m)
        np.testing.assert_allclose(obs[9 + H :], accels[:H], rtol=1e-5, atol=1e-6)  # g
    assert accels[0] * GRAVITY_M_S2 != 0


def test_history_does_not_change_the_rest_of_the_observation():
    plain, history = JeffBEnv(), JeffBEnv(history_steps=H)
    a, _ = plain.reset(seed=0)
    b, _ = history.reset(seed=0)
    np.testing.assert_array_equal(a, b[:9])
    for _ in range(10):
        a, ra, *_ = plain.step(np.array([0.5, -0.5], np.float32))
        b, rb, *_ = history.step(np.array([0.5, -0.5], np.float32))
        np.testing.assert_array_equal(a, b[:9])
        assert ra == rb


def test_vector_env_history_matches_the_single_env():
    envs = JeffBVectorEnv(num_envs=3, speed_kn=(25.0, 50.0), history_steps=H)
    obs, _ = envs.reset(seed=10)
    singles = [JeffBEnv(speed_kn=(25.0, 50.0), history_steps=H) for _ in range(3)]
    first = [s.reset(seed=10 + i)[0] for i, s in enumerate(singles)]
    np.testing.assert_allclose(obs, first, rtol=1e-6, atol=1e-7)
    actions = np.random.default_rng(2).uniform(-1, 1, (15, 3, 2)).astype(np.float32)
    for a in actions:
        obs, *_ = envs.step(a)
        expected = [s.step(a[i])[0] for i, s in enumerate(singles)]
    np.testing.assert_allclose(obs, expected, rtol=1e-5, atol=1e-6)
    assert envs.single_observation_space.shape == (9 + 2 * H,)


@pytest.mark.parametrize("bad, error", [(-1, ValueError), (1001, ValueError), (1.5, TypeError), (True, TypeError),
                                        ("3", TypeError)])
def test_bad_history_steps_are_refused(bad, error):
    with pytest.raises(error, match="history_steps"):
        JeffBEnv(history_steps=bad)
