"""The env's ``setup_bank``: its set-ups are the episodes of seeds 0 .. B-1 drawn without one (the JAX env's bank
too), each reset picks one from the env's generator with fresh phases and sensor errors, the vector env's sub-envs
reproduce the single env, and what a bank cannot take is refused."""

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym  # noqa: F401  (registers the ids)
from aalc_gym.envs import JeffBEnv, JeffBVectorEnv
from aalc_gym.envs.episode import setup_bank
from aalc_gym.envs.settings import MAX_SETUP_BANK, EnvSettings

BANK = 6
# JeffBValveTrain-v1's drawn speeds, conditions, seas and crafts and noisy sensors, in 2-s episodes
KWARGS = {**gym.spec("aalc_gym/JeffBValveTrain-v1").kwargs, "max_duration_seconds": 2.0}


def test_the_bank_holds_the_set_ups_of_seeds_0_to_b_minus_1():
    bank = setup_bank(EnvSettings(**KWARGS, setup_bank=BANK))
    assert len(bank.episodes) == BANK
    plain = JeffBEnv(**KWARGS)
    for k, episode in enumerate(bank.episodes):
        _, info = plain.reset(seed=k)
        s = episode.setup
        assert (s.speed_kn, s.condition, s.sea.hs_m, s.sea.tp_s) == (info["speed_kn"], info["condition"],
                                                                     info["hs_m"], info["tp_s"])
        assert s.parameters.as_dict() == info["model_parameters"]
        np.testing.assert_array_equal(s.dynamics.discrete.phi, plain.control_model(true_plant=True).discrete.phi)
        np.testing.assert_allclose(s.passive_std, plain.control_model(true_plant=True).passive_std, rtol=1e-12)


def test_the_jax_env_s_bank_is_the_same_set_ups():
    jax_env = pytest.importorskip("aalc_gym.envs.jax_env")
    from aalc_gym.envs.task import REFERENCE_SPEED_KN

    banked = EnvSettings(**KWARGS, setup_bank=BANK)
    speeds = [e.setup.speed_kn / REFERENCE_SPEED_KN for e in setup_bank(banked).episodes]
    for params in (jax_env.make_params(EnvSettings(**KWARGS), bank_size=BANK), jax_env.make_params(banked)):
        np.testing.assert_allclose(np.asarray(params.bank.speed), speeds, rtol=1e-7)
    with pytest.raises(ValueError, match="bank_size 3 and seed 0 with setup_bank 6"):
        jax_env.make_params(banked, bank_size=3)


def test_each_reset_draws_a_set_up_then_fresh_phases_and_sensor_errors():
    env = JeffBEnv(**KWARGS, setup_bank=2)
    env.reset(seed=0)
    drawn = [env.reset()[1] for _ in range(12)]
    episodes = []
    for _ in range(12):
        env.reset()
        episodes.append(env.unwrapped._episode)
    assert {e.bank_index for e in episodes} == {0, 1}
    bank = episodes[0].bank
    for e in episodes:
        assert e.setup is bank.episodes[e.bank_index].setup and e.bank is bank
    first = [e for e in episodes if e.bank_index == episodes[0].bank_index]
    assert len(first) > 1
    assert not np.array_equal(first[0].phase_rad, first[1].phase_rad)
    assert not np.array_equal(first[0].sensor_errors, first[1].sensor_errors)
    assert {info["speed_kn"] for info in drawn} == {e.setup.speed_kn for e in bank.episodes}


def test_the_design_model_is_the_nominal_craft_s():
    env = JeffBEnv(**KWARGS, setup_bank=BANK)
    plain = JeffBEnv(**KWARGS)
    for seed in range(3):
        env.reset(seed=seed)
        plain.reset(seed=env.unwrapped._episode.bank_index)
        np.testing.assert_array_equal(env.control_model().discrete.phi, plain.control_model().discrete.phi)
        np.testing.assert_array_equal(env.control_model(true_plant=True).discrete.phi,
                                      plain.control_model(true_plant=True).discrete.phi)


def test_sub_env_i_reproduces_the_single_env_across_autoresets():
    n, kwargs = 4, {**KWARGS, "setup_bank": BANK}
    steps = 2 * EnvSettings(**kwargs).max_steps + 2  # into the third episode, through two autoresets
    actions = np.random.default_rng(1).uniform(-1.2, 1.2, (steps, n, 2)).astype(np.float32)
    envs = JeffBVectorEnv(num_envs=n, **kwargs)
    vector = [envs.reset(seed=7)[0]]
    vector += [envs.step(a)[0] for a in actions]
    for i in range(n):
        env = JeffBEnv(**kwargs)
        single, truncated = [env.reset(seed=7 + i)[0]], False
        for a in actions[:, i]:  # the step after a truncation is the vector env's autoreset: its action ignored
            if truncated:
                obs, truncated = env.reset()[0], False
            else:
                obs, _, _, truncated, _ = env.step(a)
            single.append(obs)
        for k, (v, s) in enumerate(zip(vector, single, strict=True)):
            np.testing.assert_allclose(v[i], s, rtol=1e-6, atol=1e-9, err_msg=f"sub-env {i}, step {k}")


@pytest.mark.parametrize(("bank", "error", "message"), [
    (-1, ValueError, "setup_bank"), (MAX_SETUP_BANK + 1, ValueError, "setup_bank"), (1.5, TypeError, "setup_bank"),
    ("4", TypeError, "setup_bank"),
])
def test_bad_banks_are_refused(bank, error, message):
    with pytest.raises(error, match=message):
        JeffBEnv(setup_bank=bank)


def test_reset_options_are_refused_with_a_bank():
    env = JeffBEnv(**KWARGS, setup_bank=2)
    with pytest.raises(ValueError, match=r"reset options \['speed_kn'\] with setup_bank 2"):
        env.reset(seed=0, options={"speed_kn": 40.0})
    assert env.reset(seed=0, options={})[0].shape == env.observation_space.shape
