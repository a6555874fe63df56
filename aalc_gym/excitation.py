"""Wave excitation from the stability derivatives (docs/model.md section 5).

The JEFF(B) captive-model wave forces are not published. They are modelled as the derivative forces on
the craft's motion relative to the water surface under the cushion: the cushion-averaged elevation acts
as a wave heave and the least-squares slope of the surface over the cushion as a wave pitch, and the
complete derivative operator (stiffness, damping and the hydrodynamic acceleration derivatives) acts on
that relative motion,

    F_wave(omega_e) = L(omega_e) (C + i omega_e B - omega_e^2 A) x_w,    x_w = [-eta_bar, theta_w],

with eta_bar = eta0 sinc(kL/2), theta_w = i 3k (sin u - u cos u) / u^3 eta0 (u = kL/2; the wave
eta0 cos(omega_e t + k x) is referred to the reference point), A the added-mass matrix of Table 1
(-Z_wdot, -Z_qdot, -M_wdot, -M_qdot; not the rigid-body mass), and L(omega_e) = 1 / (1 + i omega_e tau) a
first-order lag of the cushion's response to the wave (the time it takes the skirt and cushion to fill).
L is a causal rational transfer function: it is the steady state of tau dF/dt + F = F_0(t), so a
time-domain model integrates it exactly, and L -> 1 for long waves, which the craft contours (heave
RAO -> 1, pitch -> wave slope).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .equations import MotionEquations


@dataclass(frozen=True)
class Excitation:
    """First-order lag of the relative-motion excitation.

    Attributes:
        lag_time_constant_s: tau, s (0 = no lag): L(omega_e) = 1 / (1 + i omega_e tau).
    """

    lag_time_constant_s: float = 0.0

    def __post_init__(self):
        if not (np.isfinite(self.lag_time_constant_s) and self.lag_time_constant_s >= 0):
            raise ValueError(f"lag_time_constant_s must be a finite value >= 0 s, got {self.lag_time_constant_s!r}")

    def lag(self, omega_e_rad_s) -> np.ndarray:
        """L(omega_e) = 1 / (1 + i omega_e tau), dimensionless complex."""
        return 1 / (1 + 1j * np.asarray(omega_e_rad_s, dtype=float) * self.lag_time_constant_s)


def wave_motion(k_rad_m, length_m: float | np.ndarray) -> np.ndarray:
    """Equivalent wave heave (m, down) and pitch (rad, bow-up) per metre of amplitude, shape (..., 2).

    Cushion average and least-squares slope of eta0 e^{i k x} over x in [-L/2, L/2].
    """
    k = np.asarray(k_rad_m, dtype=float)
    u = 0.5 * k * length_m
    small = u < 1e-3
    us = np.where(small, 1.0, u)
    sin = np.sin(us)
    mean = np.where(small, 1 - u**2 / 6, sin / us)
    slope_shape = np.where(small, 1 / 3 - u**2 / 30, (sin - us * np.cos(us)) / us**3)
    return np.stack([-mean + 0j, 3j * k * slope_shape], axis=-1)


def wave_force(eq: MotionEquations, excitation: Excitation, omega_e_rad_s, k_rad_m, length_m: float) -> np.ndarray:
    """Wave force and moment per metre of amplitude, [Z (N/m), M (N m/m)], shape (..., 2), complex."""
    we = np.asarray(omega_e_rad_s, dtype=float)[..., None, None]
    relative = eq.stiffness + 1j * we * eq.damping - we**2 * eq.added_mass
    x_w = wave_motion(k_rad_m, length_m)
    return excitation.lag(we[..., 0, 0])[..., None] * np.einsum("...ij,...j->...i", relative, x_w)
