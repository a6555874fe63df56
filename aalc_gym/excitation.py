"""Wave excitation from the stability derivatives (MODEL.md section 5).

The JEFF(B) captive-model wave forces are not published. They are modelled as the derivative forces on
the craft's motion relative to the water surface under the cushion: the cushion-averaged elevation acts
as a wave heave and the least-squares slope of the surface over the cushion as a wave pitch,

    F_wave(omega_e) = G(omega_e) (C + i omega_e B) x_w,    x_w = [-eta_bar, theta_w],

with eta_bar = eta0 sinc(kL/2), theta_w = i 3k (sin u - u cos u) / u^3 eta0 (u = kL/2; the wave
eta0 cos(omega_e t + k x) is referred to the reference point), and G an attenuation for skirt leakage
and wave-pumping losses, G = (1 + a x^2) / (1 + x^2) with x = omega_e / omega_c. G -> 1 for long waves,
so that the craft contours them (heave RAO -> 1, pitch -> wave slope); G -> a for short ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .equations import MotionEquations


@dataclass(frozen=True)
class Excitation:
    """Frequency-dependent attenuation of the relative-motion excitation.

    Attributes:
        high_frequency_gain: a, the gain as omega_e -> infinity (dimensionless, 1 = no attenuation).
        corner_frequency_rad_s: omega_c, where the gain is halfway between 1 and a, rad/s.
    """

    high_frequency_gain: float = 1.0
    corner_frequency_rad_s: float = 3.0

    def __post_init__(self):
        if not self.high_frequency_gain >= 0:
            raise ValueError(f"high_frequency_gain must be >= 0, got {self.high_frequency_gain!r}")
        if not self.corner_frequency_rad_s > 0:
            raise ValueError(f"corner_frequency_rad_s must be > 0, got {self.corner_frequency_rad_s!r}")

    def gain(self, omega_e_rad_s) -> np.ndarray:
        """Attenuation G(omega_e), dimensionless."""
        x2 = (np.asarray(omega_e_rad_s, dtype=float) / self.corner_frequency_rad_s) ** 2
        return (1 + self.high_frequency_gain * x2) / (1 + x2)


def wave_motion(k_rad_m, length_m: float) -> np.ndarray:
    """Equivalent wave heave (m, down) and pitch (rad, bow-up) per metre of amplitude, shape (..., 2).

    Cushion average and least-squares slope of eta0 e^{i k x} over x in [-L/2, L/2].
    """
    k = np.asarray(k_rad_m, dtype=float)
    u = 0.5 * k * length_m
    small = u < 1e-3
    us = np.where(small, 1.0, u)
    mean = np.where(small, 1 - u**2 / 6, np.sin(us) / us)
    slope_shape = np.where(small, 1 / 3 - u**2 / 30, (np.sin(us) - us * np.cos(us)) / us**3)
    return np.stack([-mean + 0j, 3j * k * slope_shape], axis=-1)


def wave_force(eq: MotionEquations, excitation: Excitation, omega_e_rad_s, k_rad_m, length_m: float) -> np.ndarray:
    """Wave force and moment per metre of amplitude, [Z (N/m), M (N m/m)], shape (..., 2), complex."""
    we = np.asarray(omega_e_rad_s, dtype=float)
    relative_stiffness = eq.stiffness + 1j * we[..., None, None] * eq.damping
    x_w = wave_motion(k_rad_m, length_m)
    return excitation.gain(we)[..., None] * np.einsum("...ij,...j->...i", relative_stiffness, x_w)
