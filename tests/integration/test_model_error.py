"""The uncertain craft in the env: the true plant drawn per episode (``model_error_band``) or given (reset option
``model_parameters``) drives the episode, the control model stays the nominal one, and the draws of an env
without model error are unchanged."""

import numpy as np
import pytest

from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.envs import JeffBEnv, JeffBVectorEnv
from aalc_gym.envs.episode import episode_setup, model_error_bands
from aalc_gym.parameters import ModelParameters
from aalc_gym.presets import passive_model

RANDOM = {"speed_kn": (25.0, 50.0), "sea_state": (2, 3, 4)}


def test_the_true_craft_is_drawn_after_the_other_draws():
    nominal, uncertain = JeffBEnv(**RANDOM), JeffBEnv(**RANDOM, model_error_band=0.2)
    for seed in (0, 1, 2):
        _, info = nominal.reset(seed=seed)
        _, drawn = uncertain.reset(seed=seed)
        assert "model_parameters" not in info
        assert (drawn["speed_kn"], drawn["tp_s"]) == (info["speed_kn"], info["tp_s"])
        np.testing.assert_array_equal(uncertain.episode.phase_rad, nominal.episode.phase_rad)
        parameters = ModelParameters.from_dict(drawn["model_parameters"])
        assert uncertain.episode.setup.parameters == parameters and not parameters.is_nominal
        factors = np.array(list(drawn["model_parameters"].values())[:12])
        assert np.all(np.abs(factors - 1) <= 0.2) and abs(parameters.mass_scale - 1) <= 0.05
        assert abs(parameters.lcg_shift_m) <= 0.5


def test_bands_scale_together():
    assert model_error_bands(0.2) == (0.2, 0.05, 0.5)
    assert model_error_bands(0.1) == pytest.approx((0.1, 0.025, 0.25))


def test_given_parameters_drive_the_plant_and_the_designer_gets_the_nominal_model():
    values = {"scale_M_q": 1.3, "scale_Z_h": 0.8, "mass_scale": 1.1}
    env = JeffBEnv(speed_kn=40.0)
    _, info = env.reset(seed=4, options={"model_parameters": values})
    parameters = ModelParameters.from_dict(values)
    assert info["model_parameters"] == parameters.as_dict()
    assert env.dynamics.model == passive_model(40.0, "design", parameters)
    true, design = env.control_model(true_plant=True), env.control_model()
    reference = JeffBEnv(speed_kn=40.0)
    reference.reset(seed=4)
    nominal = reference.control_model()
    np.testing.assert_array_equal(design.discrete.phi, nominal.discrete.phi)
    assert design.passive_std == nominal.passive_std and design.passive == nominal.passive
    assert true.passive == env.dynamics.model and true.passive_std != nominal.passive_std
    assert not np.allclose(true.discrete.phi, nominal.discrete.phi)


def test_the_reward_is_normalised_by_the_true_crafts_passive_sigmas():
    env = JeffBEnv(speed_kn=40.0, model_error_band=0.3)
    env.reset(seed=7)
    sigma_a, sigma_s = env.control_model(true_plant=True).passive_std
    for _ in range(50):
        _, reward, _, _, info = env.step(np.zeros(2, np.float32))
        accel, motion = info["bow_accel_g"] * GRAVITY_M_S2 / sigma_a, info["rel_bow_motion_m"] / sigma_s
        expected = -0.5 * (accel**2 + motion**2)
        assert reward == pytest.approx(expected - info["contact"], rel=1e-9)


def test_nominal_parameters_reproduce_the_nominal_episode_to_the_bit():
    a, b = JeffBEnv(), JeffBEnv()
    obs_a, _ = a.reset(seed=2)
    obs_b, info = b.reset(seed=2, options={"model_parameters": {}})
    assert info["model_parameters"] == ModelParameters().as_dict()
    actions = np.random.default_rng(1).uniform(-1, 1, (100, 2)).astype(np.float32)
    for u in actions:
        np.testing.assert_array_equal(obs_a, obs_b)
        obs_a, *_ = a.step(u)
        obs_b, *_ = b.step(u)


def test_drawn_crafts_leave_the_caches_to_the_configurations():
    env = JeffBEnv(model_error_band=0.2)
    env.reset(seed=0)
    setups = episode_setup.cache_info().currsize
    for _ in range(20):
        env.reset()
    assert episode_setup.cache_info().currsize == setups


def test_vector_env_steps_each_sub_envs_own_craft():
    kwargs = {**RANDOM, "model_error_band": 0.2, "actuator": "linear"}
    envs = JeffBVectorEnv(num_envs=3, **kwargs)
    obs, info = envs.reset(seed=9)
    singles = [JeffBEnv(**kwargs) for _ in range(3)]
    resets = [env.reset(seed=9 + i) for i, env in enumerate(singles)]
    np.testing.assert_array_equal(info["model_parameters"]["mass_scale"],
                                  [r[1]["model_parameters"]["mass_scale"] for r in resets])
    single_obs = np.array([r[0] for r in resets])
    for a in np.random.default_rng(2).uniform(-1, 1, (30, 3, 2)).astype(np.float32):
        np.testing.assert_allclose(obs, single_obs, rtol=0, atol=1e-5)
        obs, reward, *_ = envs.step(a)
        steps = [env.step(a[i]) for i, env in enumerate(singles)]
        single_obs = np.array([s[0] for s in steps])
        np.testing.assert_allclose(reward, [s[1] for s in steps], rtol=1e-5)
