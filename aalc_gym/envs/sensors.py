"""Sensor realism: white noise, a bias drawn per episode and a delay of whole steps on the measured channels
(the env's ``sensor_noise_scale`` and ``sensor_delay_steps``; docs/environment.md gives the figures and
their reasoning).

The measured channels are the observation's first rows, [h, theta, dh/dt, dtheta/dt, dp_1..dp_n, a_B, s]:
the inertial unit, the pressure transducers, the bow accelerometer and the bow wave probe. The craft's speed
is not disturbed.
"""

from __future__ import annotations

import math

import numpy as np

from ..constants import GRAVITY_M_S2

MEASURED_MOTION_CHANNELS = 6
"""Measured channels besides the n pressures: h, theta, dh/dt, dtheta/dt, a_B and s."""

MAX_NOISE_SCALE = 10.0
"""Largest ``sensor_noise_scale``: ten times the typical figures."""

MAX_DELAY_STEPS = 20
"""Largest ``sensor_delay_steps`` (1 s at dt = 0.05 s)."""

TYPICAL_NOISE = {
    # channel: (white noise std, bias std), SI
    "heave_m": (0.05, 0.02),
    "pitch_rad": (math.radians(0.05), math.radians(0.05)),
    "heave_rate_m_s": (0.02, 0.005),
    "pitch_rate_rad_s": (math.radians(0.1), math.radians(0.01)),
    "pressure_pa": (25.0, 25.0),
    "bow_accel_m_s2": (0.0075 * GRAVITY_M_S2, 0.005 * GRAVITY_M_S2),
    "rel_bow_motion_m": (0.03, 0.02),
}
"""The typical standard deviations of each measured channel's white noise per sample and of its bias (drawn
once per episode), SI: at ``sensor_noise_scale`` 1 (docs/environment.md, Sensors)."""


def noise_std(n_compartments: int, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """(n + 6,) the white-noise and bias standard deviations (SI) of the measured channels at ``scale``."""
    keys = ["heave_m", "pitch_rad", "heave_rate_m_s", "pitch_rate_rad_s"] + ["pressure_pa"] * n_compartments
    table = np.array([TYPICAL_NOISE[k] for k in keys + ["bow_accel_m_s2", "rel_bow_motion_m"]])
    return scale * table[:, 0], scale * table[:, 1]


def draw_sensor_errors(rng: np.random.Generator, n_channels: int, max_steps: int) -> np.ndarray:
    """(max_steps + 2, n_channels) float32 standard normals: the bias's (row 0), then the white noise's at the
    reset (row 1) and after each step."""
    return rng.standard_normal((max_steps + 2, n_channels), dtype=np.float32)
