"""The rate-penalised probe LQR and the probe LQR without the sea oracle, designed from the env's control model."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

from aalc_gym.waves import Sea
from agents.common.plants import plant_kwargs
from agents.controllers.controller import Passive
from agents.controllers.lqr import ProbeLQR, RateProbeLQR, lqr_gain, probe_system, rate_gain
from agents.controllers.sea_estimate import PRIOR_TP_S, EstimatedProbeLQR
from agents.evaluation.comparison import compare
from agents.evaluation.rollouts import table2_conditions

ROW4 = table2_conditions()[3]  # 40 kn, sea state 2, Tp 5.99 s


def episode_commands(controller, duration_s: float, env_kwargs=None, wrong_sea=False, seed=5) -> np.ndarray:
    """The applied commands (steps, n) of one episode of ``controller`` at row 4; with ``wrong_sea`` the env
    declares a sea of the wrong Hs and Tp in its control model."""
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=duration_s, **(env_kwargs or {}))
    obs, _ = env.reset(seed=seed, options=ROW4.reset_options)
    if wrong_sea:
        declared = env.unwrapped.control_model
        env.unwrapped.control_model = lambda *a: dataclasses.replace(declared(*a), sea=Sea(2.5, 14.0))
    controller.reset(env)
    commands, done = [], False
    while not done:
        obs, _, terminated, truncated, _ = env.step(controller.act(obs, env))
        commands.append(env.unwrapped.command.copy())
        done = terminated or truncated
    return np.array(commands)


@pytest.fixture(scope="module")
def model():
    env = gym.make("aalc_gym/JeffBValve-v1")
    env.reset(seed=0, options=ROW4.reset_options)
    return env.unwrapped.control_model()


def test_rate_weight_zero_is_the_probe_lqr(model):
    """With no rate weight the delta-u gain is the probe LQR's on [x, eta_B history] and the identity on u_{k-1}
    (u_k = u_{k-1} + du = -K z), to rounding."""
    phi, gamma, rows, effort = probe_system(model, model.sea, 30)
    probe = lqr_gain(phi, gamma, rows, effort)
    rate = rate_gain(phi, gamma, rows, effort, 0.0)
    n_z = phi.shape[0]
    assert np.allclose(rate[:, :n_z], probe, rtol=1e-6, atol=1e-9 * np.abs(probe).max())
    assert np.allclose(rate[:, n_z:], np.eye(gamma.shape[1]), atol=1e-8)


def test_rate_weight_zero_gives_the_probe_lqr_commands():
    a, b = episode_commands(ProbeLQR(), 10.0), episode_commands(RateProbeLQR(0.0), 10.0)
    assert np.abs(a).max() > 0.1 and np.allclose(a, b, atol=1e-5)


def test_rate_weight_slows_the_command():
    free, slow = (np.diff(episode_commands(RateProbeLQR(rate), 20.0), axis=0) for rate in (0.0, 1.0))
    assert np.sqrt(np.mean(slow**2)) < 0.5 * np.sqrt(np.mean(free**2))


def test_rate_probe_lqr_keeps_to_the_declared_slew(model):
    """On the slow valve the command it asks for never changes by more than the declared slew per step."""
    env = gym.make("aalc_gym/JeffBValve-v1", valve="slow", max_duration_seconds=5.0)
    obs, _ = env.reset(seed=1, options=ROW4.reset_options)
    controller = RateProbeLQR(0.0, 0.25)  # cheap effort: the unclipped law would slew faster
    controller.reset(env)
    slew = env.unwrapped.control_model().command_slew_per_step
    last = env.unwrapped.command.copy()
    for _ in range(100):
        u = controller.act(obs, env)
        assert np.all(np.abs(u - last) <= slew + 1e-6)
        assert np.all(u >= env.unwrapped.control_model().command_lower - 1e-7)
        obs, *_ = env.step(u)
        last = env.unwrapped.command.copy()


def test_tuned_weights_per_plant():
    for plant in ("ideal", "valve", "valve_slow"):
        c = RateProbeLQR.tuned(plant)
        assert c.rate_weight >= 0 and c.effort_scale > 0
    with pytest.raises(ValueError, match="valve_nonlinear"):
        RateProbeLQR.tuned("valve_nonlinear")
    with pytest.raises(ValueError, match="plant"):
        RateProbeLQR.tuned("sail")


def test_tuned_rate_probe_lqr_cheaper_than_the_probe_lqr_on_the_slow_valve():
    """Slow valve, every Table 2 row, one 30 s episode each: the tuned design costs less than the probe LQR
    designed with the reward's weights. (On the central valve the two are within 0.5% of each other and the
    tuned one is not cheaper at every row.)"""
    controllers = [Passive(), ProbeLQR(), RateProbeLQR.tuned("valve_slow")]
    for c in controllers:
        c.env_kwargs = plant_kwargs("valve_slow")
    comp = compare(controllers, table2_conditions(), sea_time_s=30.0)
    for result in comp.results:
        assert result["rate_probe_lqr"]["cost"] < result["probe_lqr"]["cost"]


def test_estimated_probe_lqr_never_reads_the_declared_sea():
    """Commands are the same whether the control model declares the episode's sea or a wrong one; two
    redesigns happen in the episode."""
    right = EstimatedProbeLQR(redesign_s=5.0)
    a = episode_commands(right, 20.0)
    b = episode_commands(EstimatedProbeLQR(redesign_s=5.0), 20.0, wrong_sea=True)
    assert np.array_equal(a, b)
    assert abs(right.estimates_tp_s[0] / ROW4.tp_s - 1) < 0.1 < abs(PRIOR_TP_S / ROW4.tp_s - 1)


def test_estimated_probe_lqr_shares_designs_between_equal_models_only():
    """Sub-envs of equal models share the gain of a modal period: no (model, Tp) is designed twice, and after
    every redesign each gain is the one designed afresh for its sub-env's model and estimate; a model that
    differs has designs of its own."""
    c = EstimatedProbeLQR(first_estimate_s=2.0, redesign_s=2.0)
    envs = gym.make_vec("aalc_gym/JeffB-v1", num_envs=4, vectorization_mode="vector_entry_point",
                        max_duration_seconds=12.0)
    obs, _ = envs.reset(seed=[5, 6, 7, 8], options=ROW4.reset_options)
    c.reset_batch(envs)
    designs, fresh = [], c.sea_gain
    c.sea_gain = lambda model, tp: designs.append(tp) or fresh(model, tp)
    for step in range(1, 240):
        obs, *_ = envs.step(c.act_batch(obs, envs))
        if step % 40 == 0:
            for i, model in enumerate(c.models):
                np.testing.assert_array_equal(c.gains[i], fresh(model, c.estimates_tp_s[i]))
    assert len(set(c.model_keys)) == 1 and len(designs) == len(set(designs)) > 4
    other = dataclasses.replace(c.models[0], clearance_m=c.models[0].clearance_m + 0.1)
    c.design([c.models[0], other])
    assert len(set(c.model_keys)) == 2
    envs.close()


def test_estimated_probe_lqr_starts_from_the_prior_and_resets():
    c = EstimatedProbeLQR()
    episode_commands(c, 15.0)
    assert c.estimates_tp_s[0] != PRIOR_TP_S
    env = gym.make("aalc_gym/JeffB-v1")
    env.reset(seed=0, options=ROW4.reset_options)
    c.reset(env)
    assert c.estimates_tp_s[0] == PRIOR_TP_S and c.steps == 0


def test_estimated_probe_lqr_batched_matches_single():
    envs = gym.make_vec("aalc_gym/JeffB-v1", num_envs=2, vectorization_mode="vector_entry_point",
                        max_duration_seconds=12.0)
    obs, _ = envs.reset(seed=[5, 6], options=ROW4.reset_options)
    c = EstimatedProbeLQR()
    c.reset_batch(envs)
    batched = []
    for _ in range(240):
        obs, *_ = envs.step(c.act_batch(obs, envs))
        batched.append(envs.unwrapped.command.copy())
    single = episode_commands(EstimatedProbeLQR(), 12.0, seed=6)
    assert np.allclose(np.array(batched)[:, 1], single, atol=1e-6)
