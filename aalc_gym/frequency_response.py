"""Frequency-response matrix H(omega) (the paper's Eq. 4) and impulse-response matrix h(t) (Eq. 7).

H maps a harmonic force [Z, M] e^{i omega t} (N, N m) to the motion [h, theta] e^{i omega t} (m, rad):
H(omega) = (C - omega^2 M + i omega B)^-1. Its zero-frequency limit is the inverse stiffness matrix.
"""

from __future__ import annotations

import numpy as np

from .equations import MotionEquations


def check_frequencies(omega_rad_s) -> np.ndarray:
    """Return ``omega_rad_s`` as a float array; ValueError if any value is negative or not finite."""
    omega = np.asarray(omega_rad_s, dtype=float)
    bad = ~np.isfinite(omega) | (omega < 0)
    if bad.any():
        value = float(omega[bad].flat[0])
        raise ValueError(f"frequency {value!r} rad/s is invalid: frequencies must be finite and >= 0")
    return omega


def frequency_response(eq: MotionEquations, omega_rad_s) -> np.ndarray:
    """H(omega), shape (..., 2, 2) complex; H[..., i, j] = response of mode i to a unit force in mode j.

    Units: [[m/N, m/(N m)], [rad/N, rad/(N m)]]; modes are (heave, pitch).
    """
    return np.linalg.inv(eq.dynamic_stiffness(check_frequencies(omega_rad_s)))


def impulse_response(eq: MotionEquations, dt_s: float = 0.005, duration_s: float = 60.0):
    """h(t) by the inverse Fourier integral of Eq. (7), evaluated with an FFT.

    Returns ``(t_s, h)`` with t from -duration_s to +duration_s in steps of dt_s and h of shape
    (len(t), 2, 2): h[:, i, j] is the response of mode i (m or rad) to a unit impulse in mode j (N s or
    N m s). The integral runs to the Nyquist frequency pi/dt_s; values at t < 0 measure causality.
    """
    n = 2 * int(round(duration_s / dt_s))
    omega = 2 * np.pi * np.fft.rfftfreq(n, dt_s)
    h_omega = frequency_response(eq, omega)
    # (1/2 pi) int H e^{i w t} dw  ~  (dw / 2 pi) * n * irfft(H)  on t_k = k dt.
    h = np.fft.irfft(h_omega, n=n, axis=0) / dt_s
    h = np.fft.fftshift(h, axes=0)
    t = (np.arange(n) - n // 2) * dt_s
    return t, h
