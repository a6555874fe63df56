"""The probe history's backcast at the episode start (agents.controllers.lqr.Backcast): the conditional mean of
the samples before t = 0 given those measured since, against the closed form of a Markov process, the joint
Gaussian's precision matrix and the regression of simulated Gaussian histories; and its use by the probe LQR."""

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym  # noqa: F401
from agents.controllers.controller import batch
from agents.controllers.lqr import Backcast, ProbeLQR, probe_autocorrelation, probe_sea
from agents.evaluation.rollouts import table2_conditions

TAPS = 12


def test_a_markov_process_is_backcast_from_its_oldest_known_sample():
    a = 0.8  # R(j) = a^|j|: an AR(1) process, Markov both ways in time
    backcast = Backcast(a ** np.arange(TAPS), nugget=0.0)
    history = np.random.default_rng(0).normal(size=(3, TAPS))
    for known in (1, 4, TAPS - 1):
        filled = backcast.fill(history, known)
        oldest = history[:, known - 1]  # position p >= known is p - known + 1 steps before it
        expected = oldest[:, None] * a ** np.arange(1, TAPS - known + 1)
        np.testing.assert_allclose(filled[:, known:], expected, atol=1e-12)
        np.testing.assert_array_equal(filled[:, :known], history[:, :known])


def test_the_backcast_is_the_conditional_mean_from_the_precision_matrix():
    """For a zero-mean Gaussian with precision L = C^-1, E[u | k] = -L_uu^-1 L_uk k: another route than
    C_uk' C_kk^-1."""
    lags = np.arange(TAPS) * 0.3
    backcast = Backcast(np.exp(-0.1 * lags) * np.cos(lags), nugget=1e-3)
    precision = np.linalg.inv(backcast.covariance)
    for known in (1, 5, TAPS - 1):
        u, k = slice(known, None), slice(0, known)
        expected = -np.linalg.solve(precision[u, u], precision[u, k])
        np.testing.assert_allclose(backcast.map(known), expected, rtol=1e-8, atol=1e-10)


def test_the_backcast_is_the_least_squares_regression_of_gaussian_histories():
    lags = np.arange(TAPS) * 0.3
    autocorr = np.exp(-0.1 * lags) * np.cos(lags)  # a narrow-band process
    backcast = Backcast(autocorr, nugget=1e-3)
    rng = np.random.default_rng(1)
    samples = rng.multivariate_normal(np.zeros(TAPS), backcast.covariance, size=200_000)
    known = 5
    fit, *_ = np.linalg.lstsq(samples[:, :known], samples[:, known:], rcond=None)
    np.testing.assert_allclose(backcast.map(known), fit.T, atol=0.01)
    filled = backcast.fill(samples, known)
    error, zeros = (np.mean((samples[:, known:] - f) ** 2) for f in (filled[:, known:], 0.0))
    assert error < 0.5 * zeros


@pytest.mark.parametrize("bad", [-1.0, 0.0])
def test_a_probe_design_refuses_a_nugget_out_of_range(bad):
    from agents.controllers.lqr import ProbeLQR

    with pytest.raises(ValueError, match="nugget"):
        ProbeLQR(nugget=bad)


def test_the_probe_lqr_designs_on_the_backcast_history_until_its_history_is_full():
    """With the backcast the history the gains see is the measured one with its pre-start positions filled by
    the sea's conditional means (the same as the plain design's measured samples), until it holds ``taps``
    samples; from then on the measured history itself."""
    taps = 6
    envs = batch(gym.make_vec("aalc_gym/JeffB-v1", num_envs=2, vectorization_mode="vector_entry_point",
                              max_duration_seconds=2.0))
    options = table2_conditions()[0].reset_options
    obs, _ = envs.reset(seed=[1, 2], options=options)
    plain, filled = ProbeLQR(taps), ProbeLQR(taps, backcast=True)
    models = [envs.control_model(i) for i in range(2)]
    plain.design(models)
    filled.design(models)
    backcast = Backcast(probe_autocorrelation(models[0].passive, models[0].dt_s, probe_sea(models[0]), taps),
                        plain.nugget)
    for step in range(1, taps + 3):
        measured = plain.augmented_state(obs, envs.state)[:, -taps:]
        seen = filled.augmented_state(obs, envs.state)[:, -taps:]
        if step < taps:
            assert np.all(measured[:, step:] == 0)
            np.testing.assert_allclose(seen, backcast.fill(measured, step), rtol=1e-12)
            assert np.all(seen[:, step:] != 0)
        else:
            np.testing.assert_array_equal(seen, measured)
        obs, *_ = envs.step(np.zeros_like(envs.command, dtype=np.float32))  # passive: the histories alone
    envs.close()
