"""Wave FRFs, response spectra and significant values of the passive craft (docs/model.md sections 5 and 6)."""

import numpy as np
import pytest

from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.craft import Craft
from aalc_gym.excitation import Excitation
from aalc_gym.presets import passive_model, sea_state
from aalc_gym.responses import PassiveModel, in_encounter_frequency
from aalc_gym.waves import Sea, spectral_variance

SPEEDS_KN = [25.0, 30.0, 40.0, 50.0]
MODELS = {
    "calibrated": lambda v: passive_model(v),
    "design craft, no lag": lambda v: PassiveModel(Craft(), v, Excitation()),
}


def wave_frequency_for(wavelength_ratio: float, length_m: float = Craft().length_m) -> float:
    """Deep-water wave frequency (rad/s) of a wave lambda = ratio * L long."""
    return np.sqrt(GRAVITY_M_S2 * 2 * np.pi / (wavelength_ratio * length_m))


@pytest.mark.parametrize("speed_kn", SPEEDS_KN)
@pytest.mark.parametrize("name", MODELS)
def test_long_waves_are_contoured(name, speed_kn):
    """lambda/L = 50: the craft moves with the surface, in amplitude and phase: heave per amplitude -> -1 (h is
    down, eta up) and pitch per amplitude -> the wave slope i k (pitch per slope -> i)."""
    frf = MODELS[name](speed_kn).wave_frf([wave_frequency_for(50.0)])
    assert abs(frf.heave[0] + 1) < 0.08
    assert abs(frf.pitch_per_slope[0] - 1j) < 0.08


@pytest.mark.parametrize("speed_kn", SPEEDS_KN)
@pytest.mark.parametrize("name", MODELS)
def test_short_waves_are_attenuated(name, speed_kn):
    """Heave, pitch per slope and bow motion are under 0.15 of the wave's at lambda/L = 0.5 and fall as lambda/L
    goes 1 -> 0.5 -> 0.25. Without the lag the acceleration term lets the heave of the design craft at 40 kn rise
    again from 0.0064 to 0.0067 between lambda/L 0.5 and 0.25 (both under 1% of the wave): there only the first
    step is required."""
    frf = MODELS[name](speed_kn).wave_frf([wave_frequency_for(r) for r in (1.0, 0.5, 0.25)])
    for response in (frf.heave, frf.pitch_per_slope, frf.bow_motion):
        amplitude = np.abs(response)
        assert amplitude[0] > amplitude[1] < 0.15
        if name == "calibrated":
            assert amplitude[1] > amplitude[2]


def test_very_long_sea_is_contoured():
    """A sea of 60 s modal period: significant heave -> Hs and the relative bow motion almost vanishes."""
    sig = passive_model(40.0).significant_values(Sea(1.0, 60.0))
    assert sig["heave_m"] == pytest.approx(1.0, abs=0.05)
    assert sig["rel_bow_motion_m"] < 0.1


def test_spectral_integration_matches_oscillator_closed_form():
    """1-DOF oscillator m x'' + c x' + k x = f under one-sided white noise S0: sigma^2 = pi S0 / (2 c k)."""
    m, c, k, s0 = 147e3, 2 * 0.1 * np.sqrt(147e3 * 1.3e6), 1.3e6, 2.0e6  # zeta = 0.1, omega_n = 3 rad/s
    omega = np.linspace(0.0, 300.0, 60001)
    density = s0 / np.abs(k - m * omega**2 + 1j * c * omega) ** 2
    assert spectral_variance(omega, density) == pytest.approx(np.pi * s0 / (2 * c * k), rel=1e-3)


def test_significant_values_use_the_spectral_variance():
    """Each significant value is 4 sqrt of the variance of its response spectrum."""
    model, sea = passive_model(40.0), sea_state(2)
    spectra = model.response_spectra(sea)
    sig = model.significant_values(sea)
    omega = spectra["omega_rad_s"]
    assert sig["heave_m"] == pytest.approx(4 * np.sqrt(spectral_variance(omega, spectra["heave"])), rel=1e-12)
    assert sig["pitch_deg"] == pytest.approx(np.degrees(4 * np.sqrt(spectral_variance(omega, spectra["pitch"]))))
    assert sig["wave_m"] == pytest.approx(sea.hs_m, rel=0.01)


def test_encounter_spectra_keep_the_variance():
    model, sea = passive_model(40.0), sea_state(2)
    spectra = model.response_spectra(sea)
    enc = in_encounter_frequency(spectra, model.speed_m_s)
    for name in ("wave", "heave", "pitch", "bow_accel"):
        assert spectral_variance(enc["omega_e_rad_s"], enc[name]) == pytest.approx(
            spectral_variance(spectra["omega_rad_s"], spectra[name]), rel=1e-3)


def test_significant_values_scale_with_hs():
    model = passive_model(30.0, "lcg_fwd_5pct")
    one, two = model.significant_values(Sea(0.5, 7.5)), model.significant_values(Sea(1.0, 7.5))
    for name, value in one.items():
        assert two[name] == pytest.approx(2 * value, rel=1e-12)


def test_bow_acceleration_is_bow_motion_differentiated_twice():
    frf = passive_model(40.0).wave_frf(np.linspace(0.3, 2.0, 7))
    np.testing.assert_allclose(frf.bow_accel, -(frf.omega_e_rad_s**2) * frf.bow_motion, rtol=1e-12)


@pytest.mark.parametrize("speed_kn", [24.9, 50.1, float("nan")])
def test_speed_outside_range_rejected(speed_kn):
    with pytest.raises(ValueError, match=rf"speed {speed_kn!r} kn.*\[25, 50\] kn"):
        passive_model(speed_kn)
    with pytest.raises(ValueError, match=r"\[25, 50\] kn"):
        PassiveModel(Craft(), speed_kn)


def test_unknown_condition_rejected():
    with pytest.raises(ValueError, match="'heavy'.*design, lcg_fwd_5pct, overweight"):
        passive_model(40.0, "heavy")


@pytest.mark.parametrize("number", [1, 5, "2"])
def test_unknown_sea_state_rejected(number):
    with pytest.raises(ValueError, match=rf"sea state {number!r}.*2, 3, 4"):
        sea_state(number)


def test_negative_wave_frequency_rejected():
    with pytest.raises(ValueError, match=r"-0\.5 rad/s.*>= 0"):
        passive_model(40.0).wave_frf([1.0, -0.5])


def test_excitation_is_the_full_relative_motion_force():
    """With no lag, F = (C + i w B - w^2 A) x_w with A the hydrodynamic added mass only (not the rigid body)."""
    from aalc_gym.excitation import wave_force, wave_motion

    model = PassiveModel(Craft(), 40.0, Excitation())
    eq = model.equations
    rigid = eq.mass - eq.added_mass
    np.testing.assert_allclose(rigid, np.diag([Craft().mass_kg, Craft().pitch_inertia_kg_m2]), rtol=1e-12)
    we, k = np.array([1.0, 3.0, 6.0]), np.array([0.05, 0.2, 0.6])
    x_w = wave_motion(k, Craft().length_m)
    expected = [(eq.stiffness + 1j * w * eq.damping - w**2 * eq.added_mass) @ x for w, x in zip(we, x_w, strict=True)]
    np.testing.assert_allclose(wave_force(eq, Excitation(), we, k, Craft().length_m), expected, rtol=1e-12)


def test_excitation_lag_is_the_steady_state_of_a_first_order_filter():
    """L(w) = 1 / (1 + i w tau) is what tau dF/dt + F = cos(w t), integrated in time, settles to."""
    from scipy.signal import lsim

    tau, w = 0.17, 3.0
    t = np.linspace(0.0, 20.0, 20001)
    _, y, _ = lsim(([1.0], [tau, 1.0]), np.cos(w * t), t)
    expected = (Excitation(tau).lag(w) * np.exp(1j * w * t)).real
    late = t > 5.0  # 30 time constants: the start-up transient has died out
    np.testing.assert_allclose(y[late], expected[late], atol=1e-4)


@pytest.mark.parametrize("tau", [-0.1, float("nan"), float("inf")])
def test_bad_lag_rejected(tau):
    with pytest.raises(ValueError, match=r"lag_time_constant_s must be a finite value >= 0 s"):
        Excitation(tau)
