"""Wave realisations on the record period's harmonics and their FFT synthesis (aalc_gym.realisations)."""

import numpy as np
import pytest

from aalc_gym.actuators import Actuators
from aalc_gym.presets import passive_model
from aalc_gym.realisations import CHANNELS, harmonic_grid, record_samples, synthesise, wave_transfer
from aalc_gym.state_space import continuous_model, discretise
from aalc_gym.waves import Sea, encounter_frequency, spectral_variance

DT_S = 0.05


@pytest.mark.parametrize(("speed_kn", "sea"), [(40.0, Sea(0.67, 7.5)), (50.0, Sea(1.0, 4.0, "jonswap"))])
def test_fft_synthesis_equals_the_direct_sum(speed_kn, sea):
    """Also above the Nyquist frequency (the 4-s sea at 50 kn reaches about 110 rad/s > pi / dt)."""
    model = passive_model(speed_kn)
    discrete = discretise(continuous_model(model, Actuators()), DT_S)
    n_steps = 400
    period_s = record_samples(n_steps, DT_S) * DT_S
    omega, amplitude = harmonic_grid(sea, model.speed_m_s, period_s)
    transfer = wave_transfer(model, discrete, omega)
    phases = np.random.default_rng(0).uniform(0, 2 * np.pi, (3, omega.size))
    gain, start = amplitude[:, None] * transfer.channels, amplitude[:, None] * transfer.initial_state
    fft, direct = (np.empty((n_steps + 1, len(CHANNELS), 3), np.float32) for _ in range(2))
    x0_fft = synthesise(transfer.omega_e_rad_s, gain, phases, DT_S, period_s, fft, start)
    x0_direct = synthesise(transfer.omega_e_rad_s, gain, phases, DT_S, None, direct, start)
    for c in range(len(CHANNELS)):
        np.testing.assert_allclose(fft[:, c], direct[:, c], atol=1e-5 * np.abs(direct[:, c]).max(), rtol=0)
    assert np.all(np.abs(x0_fft - x0_direct) <= 1e-5 * np.abs(x0_direct).max(axis=0))
    assert encounter_frequency(omega.max(), model.speed_m_s) * DT_S > np.pi or speed_kn == 40.0


@pytest.mark.parametrize("tp_s", [4.0, 7.5, 12.0])
def test_harmonic_grid_holds_the_band_variance(tp_s):
    sea = Sea(1.0, tp_s)
    period_s = record_samples(1200, DT_S) * DT_S
    _, amplitude = harmonic_grid(sea, 20.0, period_s)
    wide = np.linspace(0.01, 40.0, 200_001)
    assert np.sum(amplitude**2 / 2) == pytest.approx(spectral_variance(wide, sea.density(wide)), rel=0.005)


def test_record_period_covers_the_episode_and_a_minimum():
    assert record_samples(1200, DT_S) >= 1201
    assert record_samples(20, DT_S) * DT_S >= 60.0
