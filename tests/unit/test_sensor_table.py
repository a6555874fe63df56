"""The sensor table (aalc_gym.envs.sensors): channel order, scaling and the episode's draws."""

import math

import numpy as np

from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.envs.sensors import MEASURED_MOTION_CHANNELS, TYPICAL_NOISE, draw_sensor_errors, noise_std


def test_noise_std_follows_the_observation_rows_and_scales():
    white, bias = noise_std(4, 2.0)
    assert white.shape == bias.shape == (4 + MEASURED_MOTION_CHANNELS,)
    np.testing.assert_allclose(white[:4], 2 * np.array([0.05, math.radians(0.05), 0.02, math.radians(0.1)]))
    np.testing.assert_array_equal(white[4:8], 2 * TYPICAL_NOISE["pressure_pa"][0])
    assert white[-2] == 2 * 0.0075 * GRAVITY_M_S2 and bias[-1] == 2 * TYPICAL_NOISE["rel_bow_motion_m"][1]
    assert not noise_std(2, 0.0)[0].any()


def test_draws_are_the_generators_standard_normals():
    draws = draw_sensor_errors(np.random.default_rng(0), 8, 100)
    assert draws.shape == (102, 8) and draws.dtype == np.float32
    np.testing.assert_array_equal(draws, np.random.default_rng(0).standard_normal((102, 8), dtype=np.float32))
