"""The designs' check of stability under saturation: exploiting the undriven block (the probe history's wave model)
gives the verdict of the whole closed loop's eigenvalues."""

import numpy as np
import pytest

from agents.controllers.lqr import GAIN_FACTORS, autonomous_states, lqr_gain, rate_system, stable_under_saturation


def whole_loop_verdict(phi, gamma, gain):
    return all(np.abs(np.linalg.eigvals(phi - f * gamma @ gain)).max() < 1 for f in GAIN_FACTORS)


def system(rng, n_x=4, taps=12, wave_radius=0.9):
    """A driven plant fed by an undriven AR block (the probe LQR's shape), in a random order of its states."""
    a = rng.standard_normal((n_x, n_x)) * 0.5
    companion = np.zeros((taps, taps))
    companion[1:, :-1] = np.eye(taps - 1)
    roots = wave_radius * np.exp(1j * rng.uniform(0, np.pi, taps // 2))
    companion[0] = -np.poly(np.concatenate([roots, roots.conj()])).real[1:]
    phi = np.block([[a, rng.standard_normal((n_x, taps))], [np.zeros((taps, n_x)), companion]])
    gamma = np.vstack([rng.standard_normal((n_x, 2)), np.zeros((taps, 2))])
    order = rng.permutation(n_x + taps)
    return phi[np.ix_(order, order)], gamma[order], np.sort(np.flatnonzero(order >= n_x))


@pytest.mark.parametrize("seed", range(6))
def test_the_verdict_is_the_whole_loops(seed):
    rng = np.random.default_rng(seed)
    stable_waves = seed % 3 != 0
    phi, gamma, taps = system(rng, wave_radius=0.9 if stable_waves else 1.05)
    assert np.array_equal(autonomous_states(phi, gamma), taps)
    driven = np.setdiff1d(np.arange(len(phi)), taps)
    design = lqr_gain(phi[np.ix_(driven, driven)], gamma[driven], np.eye(len(driven)), 0.1)
    verdicts = []
    for trial in range(8):  # the plant's own LQR, then ever larger random changes of it
        gain = rng.standard_normal((2, len(phi))) * 0.3 * trial
        gain[:, driven] += design
        verdicts.append(stable_under_saturation(phi, gamma, gain))
        assert verdicts[-1] == whole_loop_verdict(phi, gamma, gain)
    assert any(verdicts) == stable_waves and not all(verdicts)  # both verdicts met where the waves are stable


def test_a_driven_or_coupled_state_is_not_autonomous():
    phi, gamma = np.diag([0.5, 0.5, 0.5]), np.array([[1.0], [0.0], [0.0]])
    assert autonomous_states(phi, gamma).tolist() == [1, 2]
    phi[1, 0] = 0.1  # state 1 now follows state 0, which the input drives
    assert autonomous_states(phi, gamma).tolist() == [2]
    a, b = rate_system(phi, gamma)  # the rate design's last-command state is driven
    assert autonomous_states(a, b).tolist() == [2]
