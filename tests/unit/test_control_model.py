"""The env's declared control interface (aalc_gym.envs.control) against what the env actually does."""


import gymnasium as gym
import numpy as np
import pytest

import aalc_gym
from aalc_gym.constants import GRAVITY_M_S2


@pytest.fixture
def env():
    env = gym.make(aalc_gym.ENV_IDS[0], effort_weight=0.05, motion_weight=2.0)
    env.reset(seed=7, options={"speed_kn": 35.0, "sea_state": 3})
    return env


def test_needs_a_reset():
    with pytest.raises(RuntimeError, match="reset"):
        gym.make(aalc_gym.ENV_IDS[0]).unwrapped.control_model()


def test_cost_rows_reproduce_the_reward(env):
    """Per step, reward = -(|scale * [a_B, s]|^2 + effort |u|^2) - contact: the declared weights are the env's."""
    model = env.unwrapped.control_model()
    _, scale, effort = model.cost_rows()
    rng = np.random.default_rng(0)
    for _ in range(50):
        u = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        _, reward, _, _, info = env.step(u)
        outputs = np.array([info["bow_accel_g"] * GRAVITY_M_S2, info["rel_bow_motion_m"]])
        cost = np.sum((scale * outputs) ** 2) + effort * np.sum(u.astype(float) ** 2)
        assert reward == pytest.approx(-cost - model.weights.contact * info["contact"], rel=1e-9, abs=1e-12)


def test_rows_and_layout_match_the_state_and_observation(env):
    model = env.unwrapped.control_model()
    obs, _, _, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
    x = env.unwrapped.state
    assert model.output_rows[1] @ x == pytest.approx(info["heave_m"] - model.passive.craft.bow_x_m * x[1])
    index, scale = model.observation_index, model.observation_scale
    assert obs[index["rel_bow_motion"]] / scale[index["rel_bow_motion"]] == pytest.approx(
        info["rel_bow_motion_m"], rel=1e-6)
    assert obs[index["bow_accel"]] / scale[index["bow_accel"]] == pytest.approx(
        info["bow_accel_g"] * GRAVITY_M_S2, rel=1e-6)
    assert obs[index["speed"]] / scale[index["speed"]] == pytest.approx(35.0)
    assert len(index) == env.observation_space.shape[0] == scale.size
    d = model.discrete
    assert d.phi.shape[0] == x.size and d.gamma.shape[1] == model.n_compartments == env.action_space.shape[0]


def test_reward_terms_add_up_to_the_reward(env):
    """info["reward_terms"] names each term of the reward; the terms add up to it, in the single and vector env."""
    rng = np.random.default_rng(1)
    for _ in range(30):
        _, reward, _, _, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        terms = info["reward_terms"]
        assert set(terms) == {"accel", "motion", "effort", "contact"}
        assert terms["contact"] == (-env.unwrapped.settings.contact_penalty if info["contact"] else 0.0)
        assert sum(terms.values()) == pytest.approx(reward, rel=1e-12, abs=1e-12)
    envs = gym.make_vec(aalc_gym.ENV_IDS[1], num_envs=3, vectorization_mode="vector_entry_point")
    envs.reset(seed=0)
    _, rewards, _, _, info = envs.step(rng.uniform(-1, 1, envs.action_space.shape).astype(np.float32))
    total = sum(info["reward_terms"][k] for k in ("accel", "motion", "effort", "contact"))
    np.testing.assert_allclose(total, rewards, rtol=1e-5)
    assert info["_reward_terms"].all() and info["reward_terms"]["_accel"].all()


@pytest.mark.parametrize("condition", ["design", "overweight"])
def test_the_declared_command_bounds_and_slew_are_the_actuators(condition):
    """A controller reads the actuator's limits from the interface: the env applies a command within them as
    given and cuts one beyond them to them."""
    env = gym.make(aalc_gym.ENV_IDS[0], rate_limit_pa_s=3000.0, condition=condition)
    env.reset(seed=1)
    model = env.unwrapped.control_model()
    np.testing.assert_array_equal(model.command_lower, [-1.0, -1.0])
    np.testing.assert_array_equal(model.command_upper, [1.0, 1.0])
    dp_max = env.unwrapped.dynamics.max_pressure_pa
    assert model.command_slew_per_step == pytest.approx(3000.0 * model.dt_s / dp_max, rel=1e-12)
    within = np.array([0.9, -0.9]) * model.command_slew_per_step
    env.step(within.astype(np.float32))
    np.testing.assert_allclose(env.unwrapped.command, within.astype(np.float32), rtol=1e-7)
    env.step(np.array([1.0, -1.0], np.float32))  # beyond the slew
    np.testing.assert_allclose(env.unwrapped.command - within, [model.command_slew_per_step,
                                                                 -model.command_slew_per_step], rtol=1e-6)
    plain = gym.make(aalc_gym.ENV_IDS[0])
    plain.reset(seed=1)
    assert plain.unwrapped.control_model().command_slew_per_step == np.inf
