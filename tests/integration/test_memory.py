"""The observation's memory (aalc_gym/envs/memory.py): the Laguerre filters' closed forms, the env's channels as
the filters of its own history, the layout (bad settings: tests/integration/test_bad_inputs.py); and the best
law on a basis of the probe's record (aalc_gym.causal.basis_law) against the laws it must match or beat."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import aalc_gym
from aalc_gym import causal
from aalc_gym.envs.memory import laguerre_filters, laguerre_impulses
from aalc_gym.envs.task import observation_index
from agents.controllers.lqr import ProbeLQR
from agents.evaluation.rollouts import table2_conditions

DT_S = 0.05


def test_the_filters_are_the_laguerre_network_in_closed_form():
    a = math.exp(-DT_S / 0.3)
    beta = math.sqrt(1 - a * a)
    j = np.arange(400)
    impulses = laguerre_impulses(6, DT_S, 0.3, j.size)
    np.testing.assert_allclose(impulses[:, 0], beta * a**j, rtol=1e-12)
    second = beta * np.where(j == 0, -a, a ** (j - 1.0) * (j - (j + 1) * a * a))  # beta (z^-1 - a) / (1 - a z^-1)^2
    np.testing.assert_allclose(impulses[:, 1], second, rtol=1e-10, atol=1e-15)
    np.testing.assert_allclose(impulses.T @ impulses, np.eye(6), atol=1e-10)  # orthonormal
    matrix, _ = laguerre_filters(6, DT_S, 0.3)
    assert np.allclose(np.triu(matrix, 1), 0) and np.allclose(np.diag(matrix), a)


def test_the_envs_memory_is_the_filters_of_its_history_and_checks_clean():
    kwargs = {"memory_channels": 5, "memory_time_constant_s": 0.4, "history_steps": 1, "sensor_noise_scale": 1.0}
    env = gym.make("aalc_gym/JeffBTrain-v1", **kwargs)
    index = observation_index(2, 1, False, 5)
    assert env.observation_space.shape == (len(index),) and list(index)[-5:] == [f"accel_memory_{m}" for m in range(5)]
    obs, _ = env.reset(seed=4)
    assert env.unwrapped.control_model().observation_index == index
    rows = [obs]
    for _ in range(80):
        rows.append(env.step(env.action_space.sample())[0])
    record = np.array(rows, float)
    impulses = laguerre_impulses(5, DT_S, 0.4, len(record))[::-1]  # newest sample last
    for signal, channel in (("wave_elevation_0", "wave_memory"), ("bow_accel_0", "accel_memory")):
        expected = impulses.T @ record[:, index[signal]]  # the samples before the reset count as zero
        # the memory is filtered in float64 from the float32-rounded history's float64 values
        np.testing.assert_allclose(record[-1, [index[f"{channel}_{m}"] for m in range(5)]], expected, atol=1e-6)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(gym.make("aalc_gym/JeffBValveTrain-v1", memory_channels=3), warn=True)


@pytest.fixture(scope="module")
def row1():
    env = gym.make(aalc_gym.ENV_IDS[0]).unwrapped
    env.reset(seed=0, options=table2_conditions()[0].reset_options)
    model = env.control_model()
    return model, causal.from_control_model(model)


def test_the_best_law_on_a_basis_is_the_quadratics_minimum(row1):
    model, problem = row1
    k, _ = causal.lqr(problem)
    basis = laguerre_impulses(8, DT_S, 0.3, 600)
    taps = causal.basis_law(problem, k, basis, 0.03)
    best = causal.law_cost(problem, k, taps, 0.03)
    coefficients = np.linalg.lstsq(basis, taps, rcond=None)[0]
    rng = np.random.default_rng(0)
    for _ in range(3):  # any other filter in the span costs more
        other = basis @ (coefficients + 0.05 * np.abs(coefficients).max() * rng.standard_normal(coefficients.shape))
        assert causal.law_cost(problem, k, other, 0.03) > best
    assert best > causal.causal_optimum(problem, 0.03).cost  # the optimum over every causal filter is lower
    assert best < causal.law_cost(problem, k)  # and the probe helps


def test_the_best_law_in_the_span_of_a_designs_taps_matches_or_beats_it(row1):
    model, problem = row1
    gain = ProbeLQR.long().design_gain(model)
    k, taps = gain[:, : problem.n_x], gain[:, problem.n_x :].T
    design = causal.law_cost(problem, k, taps)
    assert causal.law_cost(problem, k, causal.basis_law(problem, k, taps)) <= design * (1 + 1e-9)
    with pytest.raises(ValueError, match="basis must be"):
        causal.basis_law(problem, k, np.ones(3))
