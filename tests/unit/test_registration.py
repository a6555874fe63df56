"""The registered ids: episode lengths Gymnasium's wrappers can read, the shipped policy's variant, and the
env's arguments (one list, one set of defaults: EnvSettings')."""

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.wrappers import TimeAwareObservation

import aalc_gym
from aalc_gym.envs import ENV_IDS, ENV_KWARGS, JeffBEnv, JeffBVectorEnv, episode_steps
from aalc_gym.envs.settings import ARGUMENTS, EnvSettings
from agents.controllers.policy import PRETRAINED_DIR


def episode_length(env) -> int:
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    for step in range(1, 100_000):
        _, _, terminated, truncated, _ = env.step(zero)
        if terminated or truncated:
            return step
    raise AssertionError("the episode did not end")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_max_episode_steps_is_the_episode_length(env_id):
    steps = gym.spec(env_id).max_episode_steps
    env = gym.make(env_id)
    assert steps == env.unwrapped.max_steps == env.spec.max_episode_steps
    timed = TimeAwareObservation(env, normalize_time=True)
    assert timed.max_timesteps == steps
    assert timed.observation_space.shape == (env.observation_space.shape[0] + 1,)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_contrib_time_feature_reads_the_horizon(env_id):
    from sb3_contrib.common.wrappers import TimeFeatureWrapper

    assert TimeFeatureWrapper(gym.make(env_id))._max_steps == gym.spec(env_id).max_episode_steps


def test_time_feature_reaches_one_at_the_truncation():
    env = TimeAwareObservation(gym.make("aalc_gym/JeffBTrain-v1", speed_kn=40.0), normalize_time=True)
    env.reset(seed=0)
    for _ in range(env.max_timesteps):
        obs, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape, np.float32))
    assert truncated and not terminated and obs[-1] == 1.0


def test_an_override_with_its_max_episode_steps_is_consistent():
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=5.0, max_episode_steps=100)
    assert env.unwrapped.max_steps == env.spec.max_episode_steps == 100 == episode_length(env)
    assert aalc_gym.envs.episode_steps({"max_duration_seconds": 5.0}) == 100


def test_make_vec_takes_the_registered_length_and_a_shorter_one():
    envs = gym.make_vec("aalc_gym/JeffBTrain-v1", num_envs=2, vectorization_mode="vector_entry_point")
    assert envs.max_steps == 600
    short = gym.make_vec("aalc_gym/JeffB-v1", num_envs=2, vectorization_mode="vector_entry_point",
                         max_episode_steps=50)
    short.reset(seed=0)
    for step in range(1, 51):
        *_, truncated, _ = short.step(np.zeros(short.action_space.shape, np.float32))
        assert truncated.all() == (step == 50)
    with pytest.raises(ValueError, match="max_episode_steps"):
        gym.make_vec("aalc_gym/JeffB-v1", num_envs=2, vectorization_mode="vector_entry_point", max_episode_steps=0)


def test_train_id_is_the_shipped_policy_variant():
    config = yaml.safe_load((PRETRAINED_DIR / "config.yaml").read_text())
    variant = {"speed_kn": (25.0, 50.0), "sea_state": (2, 3, 4)}  # aalc_gym/JeffBRandom-v1's ranges
    assert config["env_id"] == ENV_IDS[1]
    shipped = {**variant, **{k: tuple(v) if isinstance(v, list) else v for k, v in config["env_kwargs"].items()}}
    assert ENV_KWARGS[ENV_IDS[1]] == variant
    assert ENV_KWARGS[ENV_IDS[2]] == shipped


def test_the_valve_training_id_is_the_train_id_on_the_drawn_valve_plant():
    valve = "aalc_gym/JeffBValveTrain-v1"
    plant = {k: ENV_KWARGS["aalc_gym/JeffBValveRandom-v1"][k] for k in ("actuator", "model_error_band",
                                                                       "sensor_noise_scale")}
    assert ENV_KWARGS[valve] == {**ENV_KWARGS["aalc_gym/JeffBTrain-v1"], **plant}
    env, train = gym.make(valve), gym.make("aalc_gym/JeffBTrain-v1")
    env.reset(seed=0), train.reset(seed=0)
    names, train_names = (list(e.unwrapped.control_model().observation_index) for e in (env, train))
    assert names == [*train_names[:9], "command_1", "command_2", *train_names[9:]]  # the commands, the history
    assert env.spec.max_episode_steps == train.spec.max_episode_steps == 600


@pytest.mark.parametrize("make", [JeffBEnv, JeffBVectorEnv])
def test_an_unknown_argument_is_named_with_the_valid_ones(make):
    with pytest.raises(TypeError, match=r"unknown env argument\(s\) 'speed', 'seastate'; valid: speed_kn, sea_state, "):
        make(speed=40.0, seastate=2)


def test_the_arguments_are_keywords_with_the_settings_defaults():
    with pytest.raises(TypeError, match="positional"):
        JeffBEnv(40.0)  # type: ignore[misc]
    assert JeffBEnv().settings == JeffBVectorEnv(num_envs=2).settings == EnvSettings()
    env = JeffBEnv(history_steps=3, rate_limit_pa_s=500.0, n_compartments=4)
    assert (env.settings.history_steps, env.settings.rate_limit_pa_s, env.settings.n_compartments) == (3, 500.0, 4)
    assert episode_steps({}) == 1200 and episode_steps({"dt_s": 0.1, "max_duration_seconds": 30}) == 300


def test_the_manual_lists_every_argument():
    manual = JeffBEnv.__doc__.split("## Arguments")[1].split("## ")[0]
    assert [name for name in ARGUMENTS if f"`{name}`" not in manual] == []
