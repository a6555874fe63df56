"""The probe history's backcast at the episode start (agents.controllers.lqr.Backcast): the conditional mean of
the samples before t = 0 given those measured since, against the closed form of a Markov process and against the
regression of simulated Gaussian histories."""

import numpy as np
import pytest

from agents.controllers.lqr import Backcast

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
