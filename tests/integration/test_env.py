"""The Gymnasium environment: API conformance, reproducibility, actuators, bad input."""

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import aalc_gym
from aalc_gym.envs import JeffBEnv

TINY_WAVE = {"waves": "regular", "wave_height_m": 1e-9, "wavelength_m": 50.0}


@pytest.mark.parametrize("env_id", aalc_gym.ENV_IDS)
def test_checkers_pass_without_warnings(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id, render_mode="rgb_array").unwrapped)
        sb3_check_env(gym.make(env_id), warn=True)


@pytest.mark.parametrize("env_id", aalc_gym.ENV_IDS)
def test_spaces(env_id):
    env = gym.make(env_id)
    assert env.action_space == gym.spaces.Box(-1, 1, (2,), np.float32)
    assert env.observation_space.dtype == np.float32
    assert np.isfinite(env.observation_space.low).all() and np.isfinite(env.observation_space.high).all()


def rollout(env, seed, n=200, options=None):
    obs, _ = env.reset(seed=seed, options=options)
    actions = np.random.default_rng(123).uniform(-1, 1, (n, env.action_space.shape[0])).astype(np.float32)
    out = [obs]
    for a in actions:
        obs, reward, *_ = env.step(a)
        out.append(np.append(obs, reward))
    return np.concatenate(out)


@pytest.mark.parametrize("env_id", aalc_gym.ENV_IDS)
def test_same_seed_same_trajectory_different_seed_differs(env_id):
    a, b, c = (rollout(gym.make(env_id), s) for s in (7, 7, 8))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_same_seed_same_waves():
    env = JeffBEnv()
    env.reset(seed=3)
    first = env.waves
    env.reset(seed=3)
    np.testing.assert_array_equal(first.omega_rad_s, env.waves.omega_rad_s)
    np.testing.assert_array_equal(first.phase_rad, env.waves.phase_rad)


def test_waves_do_not_repeat_within_an_episode():
    env = JeffBEnv()
    env.reset(seed=0)
    bow_x, speed = env.dynamics.model.craft.bow_x_m, env.dynamics.model.speed_m_s
    bow = np.array([env.waves.elevation(bow_x, k * env.dt_s, speed) for k in range(env.max_steps + 1)])
    eta = bow - bow.mean()
    lags = np.arange(int(5 / env.dt_s), eta.size // 2)  # 5 s to half the episode
    corr = np.array([np.corrcoef(eta[:-lag], eta[lag:])[0, 1] for lag in lags])
    assert corr.max() < 0.8


def test_pickle_round_trip_continues_identically():
    env = gym.make("aalc_gym/JeffB-v1")
    env.reset(seed=0)
    for _ in range(10):
        env.step(env.action_space.sample())
    clone = pickle.loads(pickle.dumps(env))
    a = np.full(2, 0.3, np.float32)
    for _ in range(20):
        np.testing.assert_array_equal(env.step(a)[0], clone.step(a)[0])


def test_episode_truncates_after_duration_and_never_terminates():
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=2.0, dt_s=0.05)
    env.reset(seed=0)
    for k in range(40):
        _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        assert not terminated
        assert truncated == (k == 39)
    assert info["time_s"] == pytest.approx(2.0)


def test_info_keys_and_units():
    env = gym.make("aalc_gym/JeffB-v1")
    _, info = env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(2, np.float32))
    for key in ("bow_accel_g", "rel_bow_motion_m", "heave_m", "pitch_deg", "contact", "time_s", "pressures_pa"):
        assert key in info
    assert info["pressures_pa"].shape == (2,)
    assert isinstance(info["contact"], bool)


def test_passive_reward_about_minus_one():
    env = JeffBEnv(max_duration_seconds=600.0)
    env.reset(seed=0)
    rewards = [env.step(np.zeros(2))[1] for _ in range(env.max_steps)]
    assert -1.1 < np.mean(rewards) < -0.9


def test_render_rgb_array():
    env = gym.make("aalc_gym/JeffB-v1", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == env.render().shape  # the same frame size every call
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0


# -- actuators ---------------------------------------------------------------------------------------

def test_step_command_reaches_63_percent_in_tau():
    env = JeffBEnv(actuator_time_constant_s=0.1, dt_s=0.05)
    env.reset(seed=0, options=TINY_WAVE)
    dp_max = env.dynamics.max_pressure_pa
    for _ in range(2):  # 2 x 0.05 s = tau
        _, _, _, _, info = env.step(np.ones(2))
    np.testing.assert_allclose(info["pressures_pa"] / dp_max, 1 - np.exp(-1), rtol=1e-9)


def test_fore_pressure_rise_pitches_bow_up_and_lifts():
    env = JeffBEnv()
    env.reset(seed=0, options=TINY_WAVE)
    fore = np.array([1.0, 0.0])
    for _ in range(10):
        _, _, _, _, info = env.step(fore)
    assert info["pitch_deg"] > 0.01  # bow-up
    assert info["heave_m"] < 0  # up (heave is positive down)


@pytest.mark.parametrize("n_compartments", [1, 2, 4])
def test_pressure_limits_hold(n_compartments):
    env = JeffBEnv(n_compartments=n_compartments)
    env.reset(seed=0)
    dp_max = env.dynamics.max_pressure_pa
    rng = np.random.default_rng(0)
    for _ in range(200):
        _, _, _, _, info = env.step(rng.uniform(-3, 3, n_compartments))  # out of range: clipped
        assert np.all(np.abs(info["pressures_pa"]) <= dp_max * (1 + 1e-12))


def test_out_of_range_action_is_clipped():
    a, b = JeffBEnv(), JeffBEnv()
    a.reset(seed=1)
    b.reset(seed=1)
    np.testing.assert_array_equal(a.step(np.full(2, 5.0))[0], b.step(np.ones(2))[0])


def test_rate_limit_bounds_command_changes():
    rate = 2000.0  # Pa/s
    env = JeffBEnv(rate_limit_pa_s=rate)
    env.reset(seed=0, options=TINY_WAVE)
    step_limit = rate * env.dt_s / env.dynamics.max_pressure_pa
    previous = np.zeros(2)
    for a in (np.ones(2), -np.ones(2), np.ones(2)):
        env.step(a)
        assert np.all(np.abs(env.command - previous) <= step_limit + 1e-12)
        previous = env.command.copy()


def test_bow_velocity_feedback_reduces_bow_motion():
    """Damping on bow vertical velocity (more fore pressure while the bow moves down) helps."""

    def significant(gain):
        env = JeffBEnv(max_duration_seconds=300.0)
        env.reset(seed=5)
        x_b = env.dynamics.model.craft.bow_x_m
        accel, rel = [], []
        for _ in range(env.max_steps):
            x = env.state
            bow_velocity = x[2] - x_b * x[3]  # m/s, down
            _, _, _, _, info = env.step(np.array([1, 0]) * gain * bow_velocity)
            accel.append(info["bow_accel_g"])
            rel.append(info["rel_bow_motion_m"])
        return 4 * np.std(accel), 4 * np.std(rel)

    passive, controlled = significant(0.0), significant(1.0)
    assert controlled[0] < 0.9 * passive[0]
    assert controlled[1] < passive[1]


# -- bad input ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("action", [np.array([np.nan, 0]), np.array([0, np.inf])])
def test_non_finite_action_raises(action):
    env = JeffBEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(action)


def test_wrong_action_shape_raises():
    env = JeffBEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"speed_kn": 60.0}, r"speed_kn must be in \[25, 50\] kn, got 60.0"),
        ({"speed_kn": 24.0}, r"speed_kn must be in \[25, 50\] kn, got 24.0"),
        ({"sea_state": 7}, "unknown sea_state 7; valid values: 2, 3, 4"),
        ({"hs_m": -1.0, "tp_s": 7.0}, r"hs_m must be in \(0, 6\] m, got -1.0"),
        ({"hs_m": 1.0, "tp_s": 0.0}, r"tp_s must be in \[3, 20\] s, got 0.0"),
        ({"hs_m": 1.0}, "hs_m and tp_s go together"),
        ({"condition": "heavy"}, "unknown condition 'heavy'; valid values: design"),
        ({"spectrum": "pm"}, "unknown spectrum 'pm'; valid values: bretschneider"),
        ({"waves": "tsunami"}, "unknown waves 'tsunami'; valid values: irregular, regular"),
        ({"waves": "regular", "wave_height_m": -0.5}, r"wave_height_m must be in \(0, inf\) m, got -0.5"),
        ({"speed": 40}, r"unknown reset option\(s\) \['speed'\]; valid options: speed_kn"),
        ({"hs_m": 3.2, "tp_s": 9.0}, "too high.*1.524 m"),
    ],
)
def test_bad_reset_options_raise(options, match):
    env = JeffBEnv()
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"speed_kn": 51.0}, r"speed_kn must be in \[25, 50\] kn, got 51.0"),
     ({"speed_kn": (40.0, 30.0)}, r"speed range \(40.0, 30.0\) kn is empty"),
     ({"sea_state": 5}, "unknown sea_state 5; valid values: 2, 3, 4"),
     ({"n_compartments": 3}, "unknown n_compartments 3; valid values: 1, 2, 4"),
     ({"max_pressure_ratio": 0.0}, r"max_pressure_ratio must be in \(0, 1\], got 0.0"),
     ({"actuator_time_constant_s": -1.0}, r"actuator_time_constant_s must be in \[0.001, 10\] s, got -1.0"),
     ({"dt_s": 0.0}, r"dt_s must be in \[0.001, 0.5\] s, got 0.0"),
     ({"render_mode": "human"}, "render_mode 'human' is not supported")],
)
def test_bad_constructor_arguments_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        JeffBEnv(**kwargs)


def test_step_before_reset_raises():
    with pytest.raises(RuntimeError, match="reset"):
        JeffBEnv().step(np.zeros(2))
