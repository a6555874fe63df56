"""Wave spectra, the head-sea encounter transform and their input checks (docs/model.md section 4)."""

import numpy as np
import pytest

from aalc_gym.waves import (
    Sea,
    encounter_density,
    encounter_frequency,
    significant_height,
    spectral_variance,
    wave_frequency,
)

WIDE = np.linspace(0.01, 40.0, 200001)  # rad/s: covers every spectrum below to its far tail


@pytest.mark.parametrize("hs_m, tp_s", [(0.67, 7.5), (1.98, 8.8), (3.0, 4.0)])
@pytest.mark.parametrize("spectrum, gamma", [("bretschneider", 3.3), ("jonswap", 1.0), ("jonswap", 3.3),
                                             ("jonswap", 7.0)])
def test_spectrum_integrates_back_to_hs(hs_m, tp_s, spectrum, gamma):
    sea = Sea(hs_m, tp_s, spectrum, gamma)
    assert significant_height(WIDE, sea.density(WIDE)) == pytest.approx(hs_m, rel=0.01)


@pytest.mark.parametrize("spectrum", ["bretschneider", "jonswap"])
def test_spectrum_peaks_at_modal_period(spectrum):
    sea = Sea(1.0, 7.5, spectrum)
    assert WIDE[np.argmax(sea.density(WIDE))] == pytest.approx(2 * np.pi / 7.5, abs=1e-3)


def test_jonswap_is_more_peaked_than_bretschneider():
    wp = 2 * np.pi / 7.5
    assert Sea(1.0, 7.5, "jonswap", 3.3).density(wp) > 2 * Sea(1.0, 7.5).density(wp)


@pytest.mark.parametrize("speed_m_s", [0.0, 15.4, 25.7])
def test_wave_frequency_inverts_encounter_frequency(speed_m_s):
    omega = np.linspace(0.0, 5.0, 501)
    np.testing.assert_allclose(wave_frequency(encounter_frequency(omega, speed_m_s), speed_m_s), omega, rtol=1e-12,
                               atol=1e-14)


def test_encounter_frequency_head_seas():
    """omega_e = omega + omega^2 U / g: a 0.8 rad/s wave met at 20 m/s."""
    assert encounter_frequency(0.8, 20.0) == pytest.approx(0.8 + 0.64 * 20.0 / 9.80665)


@pytest.mark.parametrize("speed_m_s", [15.4, 20.6])
def test_encounter_transform_conserves_variance(speed_m_s):
    sea = Sea(1.01, 7.5)
    omega_e = encounter_frequency(WIDE, speed_m_s)
    in_encounter = spectral_variance(omega_e, encounter_density(sea, omega_e, speed_m_s))
    assert in_encounter == pytest.approx(spectral_variance(WIDE, sea.density(WIDE)), rel=1e-4)


@pytest.mark.parametrize("kwargs, match", [
    ({"hs_m": -1.0, "tp_s": 7.5}, r"hs_m.*> 0.*-1\.0"),
    ({"hs_m": 0.0, "tp_s": 7.5}, r"hs_m.*> 0.*0\.0"),
    ({"hs_m": 1.0, "tp_s": 0.0}, r"tp_s.*> 0.*0\.0"),
    ({"hs_m": 1.0, "tp_s": float("nan")}, r"tp_s.*> 0.*nan"),
    ({"hs_m": 1.0, "tp_s": 7.5, "spectrum": "pierson"}, r"'pierson'.*bretschneider, jonswap"),
])
def test_bad_sea_rejected_naming_value_and_range(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Sea(**kwargs)
