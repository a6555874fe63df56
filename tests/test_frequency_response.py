"""H(omega), impulse responses and the paper's qualitative figures (MODEL.md section 10)."""

import numpy as np
import pytest

from aalc_gym.craft import Craft
from aalc_gym.equations import motion_equations
from aalc_gym.frequency_response import frequency_response, impulse_response
from aalc_gym.presets import apply_parameters, calibrated_parameters

OMEGA = np.linspace(0.0, 8.0, 4001)
CRAFTS = {"MODEL.md defaults": Craft(), "calibrated": apply_parameters(calibrated_parameters())[0]}


@pytest.fixture(scope="module", params=list(CRAFTS))
def craft(request):
    return CRAFTS[request.param]


@pytest.fixture(scope="module")
def eq40(craft):
    return motion_equations(craft, 40.0)


def normalised(h, i):
    return np.abs(h[:, i, i]) / np.abs(h[0, i, i])


def test_heave_force_response_underdamped_near_3_rad_s(eq40):
    h = frequency_response(eq40, OMEGA)
    r33 = normalised(h, 0)
    peak = OMEGA[np.argmax(r33)]
    assert 2.2 <= peak <= 3.5
    assert r33.max() > 1.0  # underdamped: a resonant peak above the static response


@pytest.mark.parametrize("speed_kn", [25.0, 30.0, 40.0, 50.0])
def test_natural_frequency_stays_near_3_rad_s(craft, speed_kn):
    """Paper: the natural frequency stays at about 3 rad/s from 25 to 50 kn."""
    h = frequency_response(motion_equations(craft, speed_kn), OMEGA)
    assert 2.5 <= OMEGA[np.argmax(normalised(h, 1))] <= 3.7


def test_heave_magnification_grows_with_speed(craft):
    """Paper Fig. 10: the effective heave damping decreases with speed; |H33| peak grows over 30-50 kn.

    Pitch does not follow the paper here: with Table 1's derivatives the |H55| peak falls with speed (from 30 to
    40 kn the pitch stiffness M'_theta + M'_w falls by 35% while the damping M'_q + M'_wdot grows by 10%, so
    the uncoupled pitch damping ratio rises by about a third); see docs/model.md.
    """
    peaks = [normalised(frequency_response(motion_equations(craft, s), OMEGA), 0).max() for s in (30, 35, 40, 45, 50)]
    assert np.all(np.diff(peaks) > 0)


@pytest.mark.parametrize("speed_kn", [25.0, 30.0, 40.0, 50.0])
def test_pitch_less_damped_than_heave_at_every_speed(craft, speed_kn):
    """Paper: the pitch motion has less damping than the heave motion for the whole speed range."""
    h = frequency_response(motion_equations(craft, speed_kn), OMEGA)
    assert normalised(h, 1).max() > normalised(h, 0).max()


def test_zero_frequency_limit_is_inverse_stiffness(eq40):
    np.testing.assert_allclose(frequency_response(eq40, 0.0), np.linalg.inv(eq40.stiffness), rtol=1e-12)


def test_h_solves_the_harmonic_equations_of_motion(eq40):
    """H solves the equations of motion for a harmonic force at every frequency."""
    w = np.array([0.5, 3.0, 6.0])
    h = frequency_response(eq40, w)
    lhs = eq40.dynamic_stiffness(w) @ h
    np.testing.assert_allclose(lhs, np.broadcast_to(np.eye(2), lhs.shape), atol=1e-12)


@pytest.fixture(scope="module")
def impulse(eq40):
    return impulse_response(eq40, dt_s=0.005, duration_s=60.0)


def test_impulse_response_is_causal(impulse):
    t, h = impulse
    for i in range(2):
        for j in range(2):
            peak = np.abs(h[t >= 0, i, j]).max()
            assert np.abs(h[t < -0.05, i, j]).max() < 0.01 * peak


def test_impulse_response_transforms_back_to_h(eq40, impulse):
    """Forward Fourier transform of h(t) (Eq. 7 inverted) reproduces H within 1% of its peak."""
    t, h = impulse
    dt = t[1] - t[0]
    w = np.linspace(0.2, 6.0, 30)
    back = np.tensordot(np.exp(-1j * np.outer(w, t)), h, axes=(1, 0)) * dt
    ref = frequency_response(eq40, w)
    for i in range(2):
        for j in range(2):
            scale = np.abs(ref[:, i, j]).max()
            np.testing.assert_allclose(back[:, i, j], ref[:, i, j], atol=0.01 * scale, rtol=0)


def test_impulse_response_period_about_2_s(impulse):
    """Paper: the impulse responses oscillate with a period of about 2 s."""
    t, h = impulse
    pitch = h[t >= 0, 1, 1]
    crossings = np.flatnonzero(np.diff(np.sign(pitch)) != 0)
    period = 2 * np.mean(np.diff(crossings[:4])) * (t[1] - t[0])
    assert 1.6 <= period <= 2.4


def test_negative_frequency_rejected(eq40):
    with pytest.raises(ValueError, match="-1.*rad/s"):
        frequency_response(eq40, [1.0, -1.0])
