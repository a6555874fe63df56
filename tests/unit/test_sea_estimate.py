"""The modal-period estimator of the probe LQR without the sea oracle, on long records of known seas."""

import math

import numpy as np
import pytest

from aalc_gym.constants import knots_to_m_s
from aalc_gym.realisations import harmonic_grid
from aalc_gym.waves import Sea, encounter_frequency
from agents.controllers.sea_estimate import PRIOR_TP_S, TP_GRID_S, mean_frequencies, modal_period

DT_S = 0.05


def record(sea: Sea, speed_m_s: float, duration_s: float, seed: int) -> np.ndarray:
    """The wave elevation (m) a craft at ``speed_m_s`` meets, sampled every DT_S: the harmonics of a record
    period 10% longer than the record (as the env's realisations) below the Nyquist frequency, random phases,
    summed by one inverse FFT."""
    m = round(1.1 * duration_s / DT_S)
    omega, amplitude = harmonic_grid(sea, speed_m_s, m * DT_S)
    harmonic = np.rint(encounter_frequency(omega, speed_m_s) * m * DT_S / (2 * np.pi)).astype(int)
    below = harmonic < m // 2
    phase = np.random.default_rng(seed).uniform(0, 2 * np.pi, omega.size)
    spectrum = np.zeros(m // 2 + 1, complex)
    spectrum[harmonic[below]] = m / 2 * amplitude[below] * np.exp(1j * phase[below])
    return np.fft.irfft(spectrum, m)[: round(duration_s / DT_S)]


@pytest.mark.parametrize("spectrum", ["bretschneider", "jonswap"])
@pytest.mark.parametrize("speed_kn", [30.0, 40.0])
@pytest.mark.parametrize("tp_s", [4.0, 6.0, 10.0])
def test_modal_period_from_a_long_record_within_3_percent(tp_s, speed_kn, spectrum):
    """600 s of sea: the estimate is within 3% of the true Tp (over 20 records per case its bias is below 1%
    and its spread about 1%, so 3% is a few spreads; a 0.5% grid step)."""
    speed = knots_to_m_s(speed_kn)
    for seed in range(3):
        estimate = modal_period(record(Sea(1.3, tp_s, spectrum), speed, 600.0, seed), DT_S, speed, spectrum)
        assert estimate == pytest.approx(tp_s, rel=0.03)


def test_modal_period_ignores_the_height():
    speed = knots_to_m_s(35.0)
    x = record(Sea(1.0, 7.0), speed, 120.0, 0)
    assert modal_period(x, DT_S, speed) == modal_period(3.0 * x, DT_S, speed)


def test_mean_frequency_falls_with_the_period():
    """The table the estimate is read from is one to one (strictly monotonic) over the Tp grid."""
    for speed_kn in (0.0, 30.0, 40.0):
        assert np.all(np.diff(mean_frequencies(knots_to_m_s(speed_kn), DT_S, "bretschneider")) < 0)


def test_flat_record_has_no_estimate():
    assert math.isnan(modal_period(np.full(200, 0.3), DT_S, 10.0))


def test_prior_is_the_middle_of_the_grid():
    assert TP_GRID_S[0] < PRIOR_TP_S < TP_GRID_S[-1]
    assert PRIOR_TP_S == pytest.approx(math.sqrt(TP_GRID_S[0] * TP_GRID_S[-1]))
