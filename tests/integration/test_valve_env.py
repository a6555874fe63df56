"""The env on a vent valve (``actuator='linear'`` / ``'nonlinear'``): zero action stays exactly passive, the
asymmetric authority and the slew act, the valve positions are observed, and the vector env and the control
model follow."""

import gymnasium as gym
import numpy as np
import pytest

from aalc_gym.envs import JeffBEnv, JeffBVectorEnv
from aalc_gym.valves import NONLINEAR_VALVES, LinearValve

KWARGS = {"speed_kn": 40.0, "sea_state": 2}


def zero_action_rollout(steps: int = 300, **kwargs):
    env = JeffBEnv(**KWARGS, **kwargs)
    obs, _ = env.reset(seed=11)
    n = env.settings.n_compartments
    observed, rewards, infos = [obs[: n + 7]], [], []
    for _ in range(steps):
        obs, reward, _, _, info = env.step(np.zeros(n, np.float32))
        observed.append(obs[: n + 7])
        rewards.append(reward)
        infos.append(info["rel_bow_motion_m"])
    return np.array(observed), np.array(rewards), np.array(infos), env


@pytest.mark.parametrize("actuator", ["linear", "nonlinear"])
@pytest.mark.parametrize("n_compartments", [1, 2, 4])
def test_zero_action_is_the_ideal_envs_to_the_bit(actuator, n_compartments):
    obs, reward, info, _ = zero_action_rollout(n_compartments=n_compartments)
    valve_obs, valve_reward, valve_info, env = zero_action_rollout(n_compartments=n_compartments, actuator=actuator)
    np.testing.assert_array_equal(valve_obs, obs)
    np.testing.assert_array_equal(valve_reward, reward)  # the passive craft's cost, exactly
    np.testing.assert_array_equal(valve_info, info)
    assert not env.command.any() and not env.state[4:].any()


def test_linear_valve_saturates_the_raise_and_slews():
    env = JeffBEnv(**KWARGS, actuator="linear")
    env.reset(seed=0)
    index = env.control_model().observation_index
    applied, observed = [], []
    for a in (1.0, 1.0, -1.0, -1.0, -1.0, -1.0, 0.2):
        obs, *_ = env.step(np.array([a, -a], np.float32))
        applied.append(env.command.copy())
        observed.append(obs[[index["command_1"], index["command_2"]]])
    # up to +0.1 p_0 = 0.5 dp_max; 10 dp_max/s x 0.05 s = 0.5 dp_max per step
    np.testing.assert_allclose(np.array(applied)[:, 0], [0.5, 0.5, 0.0, -0.5, -1.0, -1.0, -0.5])
    np.testing.assert_allclose(np.array(applied)[:, 1], [-0.5, -1.0, -0.5, 0.0, 0.5, 0.5, 0.0])
    np.testing.assert_array_equal(np.array(observed), np.array(applied, np.float32))


def test_slow_valve_and_its_arguments():
    env = JeffBEnv(**KWARGS, actuator="linear", valve="slow", valve_up_ratio=0.05)
    assert env.settings.valve_model == LinearValve(0.2, 0.05, 0.2, 5.0)
    assert env.dynamics is None
    env.reset(seed=0)
    assert env.dynamics.actuators.time_constant_s == 0.2
    env.step(np.ones(2, np.float32))
    np.testing.assert_allclose(env.command, [0.25, 0.25])  # 5 dp_max/s x 0.05 s
    for _ in range(3):
        env.step(np.ones(2, np.float32))
    np.testing.assert_allclose(env.command, [0.25, 0.25])  # 0.05 p_0 / 0.2 p_0


def test_nonlinear_valve_reaches_its_static_limits_and_observes_its_position():
    valve = NONLINEAR_VALVES["central"]
    env = JeffBEnv(**KWARGS, actuator="nonlinear")
    env.reset(seed=0)
    for _ in range(60):
        obs, *_ = env.step(np.array([1.0, -1.0], np.float32))
    p0 = env.dynamics.model.craft.cushion_pressure_pa
    limits = valve.static_pressure_ratio(np.array([valve.upper, valve.lower]))
    np.testing.assert_allclose(env.state[4:], p0 * limits, rtol=1e-9)
    np.testing.assert_array_equal(obs[9:11], [valve.upper, valve.lower])


def test_control_model_declares_the_valves_bounds_slew_and_layout():
    for actuator, lower, upper in (("linear", -1.0, 0.5), ("nonlinear", -1.0, 0.5)):
        env = JeffBEnv(**KWARGS, actuator=actuator, history_steps=3)
        obs, _ = env.reset(seed=0)
        cm = env.control_model()
        assert obs.shape == env.observation_space.shape == (2 + 7 + 2 + 6,) == cm.observation_scale.shape
        assert (cm.observation_index["command_2"], cm.observation_index["wave_elevation_0"]) == (10, 11)
        np.testing.assert_array_equal(cm.command_lower, [lower, lower])
        np.testing.assert_array_equal(cm.command_upper, [upper, upper])
        assert cm.command_slew_per_step == pytest.approx(0.5)
    ideal = JeffBEnv(**KWARGS)
    ideal.reset(seed=0)
    assert "command_1" not in ideal.control_model().observation_index


@pytest.mark.parametrize("actuator", ["linear", "nonlinear"])
def test_vector_env_reproduces_the_single_env_on_a_valve(actuator):
    kwargs = {**KWARGS, "actuator": actuator}
    envs = JeffBVectorEnv(num_envs=3, **kwargs)
    obs, _ = envs.reset(seed=5)
    singles = [JeffBEnv(**kwargs) for _ in range(3)]
    single_obs = [env.reset(seed=5 + i)[0] for i, env in enumerate(singles)]
    actions = np.random.default_rng(0).uniform(-1.5, 1.5, (20, 3, 2)).astype(np.float32)
    for a in actions:
        np.testing.assert_allclose(obs, np.array(single_obs), rtol=0, atol=1e-5)
        obs, reward, *_ = envs.step(a)
        steps = [env.step(a[i]) for i, env in enumerate(singles)]
        single_obs = [s[0] for s in steps]
        np.testing.assert_allclose(reward, [s[1] for s in steps], rtol=1e-5)


def test_make_with_a_valve():
    env = gym.make("aalc_gym/JeffB-v1", actuator="nonlinear", valve="slow")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (11,)
