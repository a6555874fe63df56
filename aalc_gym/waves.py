"""Head-sea wave spectra and the encounter-frequency transform (docs/model.md section 4); the sea-state presets are in
:mod:`aalc_gym.presets`, realisations of a sea in :mod:`aalc_gym.realisations`.

Frequencies are rad/s, elevations m, spectral densities m^2 s (per rad/s). Deep water: k = omega^2 / g.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .constants import GRAVITY_M_S2
from .validation import one_of

SPECTRA = ("bretschneider", "jonswap")


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite value > 0, got {value!r}")
    return value


@dataclass(frozen=True)
class Sea:
    """An irregular head sea: significant wave height (m), modal period (s) and spectrum shape.

    ``spectrum`` is ``"bretschneider"`` (two-parameter ITTC) or ``"jonswap"`` with peak enhancement
    ``gamma`` (sigma = 0.07 below and 0.09 above the peak), normalised to the same Hs.
    """

    hs_m: float
    tp_s: float
    spectrum: str = "bretschneider"
    gamma: float = 3.3

    def __post_init__(self):
        _check_positive("significant wave height hs_m", self.hs_m)
        _check_positive("modal period tp_s", self.tp_s)
        _check_positive("JONSWAP gamma", self.gamma)
        one_of("spectrum", self.spectrum, SPECTRA)

    @property
    def peak_frequency_rad_s(self) -> float:
        return 2 * np.pi / self.tp_s

    def density(self, omega_rad_s) -> np.ndarray:
        """Wave elevation spectral density S(omega), m^2 s, at wave frequencies omega (rad/s, >= 0)."""
        omega = np.asarray(omega_rad_s, dtype=float)
        s = bretschneider(omega, self.hs_m, self.tp_s)
        if self.spectrum == "jonswap":
            s = s * _jonswap_factor(omega, self.peak_frequency_rad_s, self.gamma) / _jonswap_norm(self.gamma)
        return s


def bretschneider(omega_rad_s, hs_m: float, tp_s: float) -> np.ndarray:
    """Two-parameter Bretschneider/ITTC spectrum S(omega) = 5/16 Hs^2 wp^4 w^-5 exp(-1.25 (wp/w)^4), m^2 s."""
    omega = np.asarray(omega_rad_s, dtype=float)
    wp = 2 * np.pi / tp_s
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s = 5.0 / 16.0 * hs_m**2 * wp**4 / omega**5 * np.exp(-1.25 * (wp / omega) ** 4)
    return np.where(omega > 0, s, 0.0)


def _jonswap_factor(omega, wp, gamma):
    sigma = np.where(omega <= wp, 0.07, 0.09)
    return gamma ** np.exp(-((omega - wp) ** 2) / (2 * sigma**2 * wp**2))


@lru_cache(maxsize=16)
def _jonswap_norm(gamma: float) -> float:
    """Variance ratio of the peak-enhanced to the plain spectrum (independent of Hs and Tp)."""
    x = np.linspace(0.05, 20.0, 40001)  # omega / omega_p
    base = bretschneider(x, 1.0, 2 * np.pi)
    return np.trapezoid(base * _jonswap_factor(x, 1.0, gamma), x) / np.trapezoid(base, x)


def wavenumber(omega_rad_s) -> np.ndarray:
    """Deep-water wavenumber k = omega^2 / g, rad/m."""
    return np.asarray(omega_rad_s, dtype=float) ** 2 / GRAVITY_M_S2


def encounter_frequency(omega_rad_s, speed_m_s: float | np.ndarray) -> np.ndarray:
    """Head-sea encounter frequency omega_e = omega + omega^2 U / g, rad/s (U a speed, or speeds that broadcast)."""
    omega = np.asarray(omega_rad_s, dtype=float)
    return omega + omega**2 * speed_m_s / GRAVITY_M_S2


def wave_frequency(omega_e_rad_s, speed_m_s: float | np.ndarray) -> np.ndarray:
    """Inverse of :func:`encounter_frequency` for head seas (unique), rad/s (U a speed, or speeds that broadcast)."""
    we = np.asarray(omega_e_rad_s, dtype=float)
    if np.ndim(speed_m_s) == 0 and speed_m_s == 0:
        return we
    a = speed_m_s / GRAVITY_M_S2
    return 2 * we / (1 + np.sqrt(1 + 4 * a * we))


def encounter_density(sea: Sea, omega_e_rad_s, speed_m_s: float | np.ndarray) -> np.ndarray:
    """Spectral density at encounter frequency, S(omega_e) = S(omega) / (1 + 2 omega U / g), m^2 s."""
    omega = wave_frequency(omega_e_rad_s, speed_m_s)
    return sea.density(omega) / (1 + 2 * omega * speed_m_s / GRAVITY_M_S2)


def spectral_variance(omega_rad_s, density) -> float:
    """Variance m0 = integral of a one-sided spectrum sampled on ``omega_rad_s`` (trapezoidal rule, Eq. 15).

    Units: those of ``density`` times rad/s (m^2 for an elevation spectrum in m^2 s).
    """
    return float(np.trapezoid(density, omega_rad_s))


def significant_height(omega_rad_s, density_m2s) -> float:
    """4 sqrt(m0) of a spectrum sampled on ``omega_rad_s``, m (Eq. 16)."""
    return 4.0 * np.sqrt(spectral_variance(omega_rad_s, density_m2s))
