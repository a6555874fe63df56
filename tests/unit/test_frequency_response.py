"""H(omega) and the impulse responses (docs/model.md section 2); the paper's facts are in test_facts.py."""

import numpy as np
import pytest

from aalc_gym.craft import Craft
from aalc_gym.equations import motion_equations
from aalc_gym.frequency_response import frequency_response, impulse_response
from aalc_gym.presets import apply_parameters, calibrated_parameters

OMEGA = np.linspace(0.0, 8.0, 4001)
CRAFTS = {"design defaults": Craft(), "calibrated": apply_parameters(calibrated_parameters())[0]}


@pytest.fixture(scope="module", params=list(CRAFTS))
def craft(request):
    return CRAFTS[request.param]


@pytest.fixture(scope="module")
def eq40(craft):
    return motion_equations(craft, 40.0)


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


def test_negative_frequency_rejected(eq40):
    with pytest.raises(ValueError, match="-1.*rad/s"):
        frequency_response(eq40, [1.0, -1.0])
