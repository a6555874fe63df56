"""Motions in regular and irregular head seas: wave FRFs (Eqs. 8-13), response spectra and significant
values (Eqs. 14-16).

FRFs are complex amplitudes per metre of wave amplitude, with the wave eta0 cos(omega_e t) at the
reference point: heave h (m/m, down), pitch theta (rad/m, bow-up), bow motion h_B = h - x_B theta
(m/m, down), bow acceleration a_B = -omega_e^2 h_B ((m/s^2)/m, down) and relative bow motion
s = eta_B + h_B (m/m; positive closes the gap between the bow's hard structure and the water).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .constants import GRAVITY_M_S2, knots_to_m_s
from .craft import Craft
from .derivatives import UNIT_SCALE, Derivatives, check_speed
from .equations import MotionEquations, motion_equations
from .excitation import Excitation, wave_force
from .frequency_response import check_frequencies, frequency_response
from .waves import Sea, encounter_frequency, spectral_variance, wavenumber

RESPONSES = ("heave", "pitch", "bow_motion", "bow_accel", "rel_bow_motion")

SPECTRAL_GRID_POINTS = 4000
"""Default number of wave frequencies in :func:`spectral_grid`."""


@dataclass(frozen=True)
class WaveFRF:
    """Wave frequency-response functions on a grid of wave frequencies (see module docstring for units)."""

    omega_rad_s: np.ndarray
    omega_e_rad_s: np.ndarray
    wavenumber_rad_m: np.ndarray
    force: np.ndarray  # (n, 2): Z (N/m) and M (N m/m) per metre of wave amplitude
    heave: np.ndarray
    pitch: np.ndarray
    bow_motion: np.ndarray
    bow_accel: np.ndarray
    rel_bow_motion: np.ndarray
    wave_at_bow: np.ndarray

    @property
    def pitch_per_slope(self) -> np.ndarray:
        """Pitch per unit wave slope (rad/rad), Eq. (10): (lambda / 2 pi) theta / eta0 = theta / (k eta0)."""
        return self.pitch / self.wavenumber_rad_m


@dataclass(frozen=True)
class PassiveModel:
    """The passive craft at one speed (knots, 25-50): equations of motion plus the wave-excitation model, with
    Table 1's derivatives times ``derivative_scale`` (default none; :mod:`aalc_gym.parameters`)."""

    craft: Craft
    speed_kn: float
    excitation: Excitation = Excitation()
    derivative_scale: Derivatives = UNIT_SCALE

    def __post_init__(self):
        check_speed(self.speed_kn)

    @cached_property
    def equations(self) -> MotionEquations:
        return motion_equations(self.craft, self.speed_kn, self.derivative_scale)

    @property
    def speed_m_s(self) -> float:
        return knots_to_m_s(self.speed_kn)

    def wave_frf(self, omega_rad_s) -> WaveFRF:
        """FRFs at wave frequencies ``omega_rad_s`` (rad/s, > 0) in head seas."""
        omega = check_frequencies(omega_rad_s)
        we = encounter_frequency(omega, self.speed_m_s)
        k = wavenumber(omega)
        force = wave_force(self.equations, self.excitation, we, k, self.craft.length_m)
        motion = np.einsum("...ij,...j->...i", frequency_response(self.equations, we), force)
        heave, pitch = motion[..., 0], motion[..., 1]
        bow = heave - self.craft.bow_x_m * pitch
        wave_at_bow = np.exp(1j * k * self.craft.bow_x_m)
        return WaveFRF(omega, we, k, force, heave, pitch, bow, -(we**2) * bow, wave_at_bow + bow, wave_at_bow)

    def significant_values(self, sea: Sea, omega_rad_s=None) -> dict[str, float]:
        """Significant (4 sigma) responses in ``sea``: heave_m, pitch_deg, bow_motion_m, bow_accel_g,
        rel_bow_motion_m, and wave_m (the sea's own 4 sigma on the grid, a check of the integration)."""
        spectra = self.response_spectra(sea, omega_rad_s)
        omega = spectra.pop("omega_rad_s")
        sig = {name: 4 * np.sqrt(spectral_variance(omega, s)) for name, s in spectra.items()}
        return {
            "heave_m": sig["heave"],
            "pitch_deg": np.degrees(sig["pitch"]),
            "bow_motion_m": sig["bow_motion"],
            "bow_accel_g": sig["bow_accel"] / GRAVITY_M_S2,
            "rel_bow_motion_m": sig["rel_bow_motion"],
            "wave_m": sig["wave"],
        }

    def response_spectra(self, sea: Sea, omega_rad_s=None) -> dict[str, np.ndarray]:
        """Response spectra S_r(omega) = |FRF|^2 S(omega) on wave frequencies (Eq. 14, in the wave-frequency
        domain, where it integrates to the same variance as in encounter frequency). Units: m^2 s for
        motions, rad^2 s for pitch, (m/s^2)^2 s for acceleration; key ``omega_rad_s`` holds the grid."""
        omega = spectral_grid(sea) if omega_rad_s is None else check_frequencies(omega_rad_s)
        frf = self.wave_frf(omega)
        s_wave = sea.density(omega)
        out = {name: np.abs(getattr(frf, name)) ** 2 * s_wave for name in RESPONSES}
        out["wave"] = s_wave
        out["omega_rad_s"] = omega
        return out


def in_encounter_frequency(spectra: dict[str, np.ndarray], speed_m_s: float) -> dict[str, np.ndarray]:
    """The spectra of :meth:`PassiveModel.response_spectra` on encounter frequency (head seas):
    S(omega_e) = S(omega) / (1 + 2 omega U / g), same units; key ``omega_e_rad_s`` holds the grid."""
    omega = spectra["omega_rad_s"]
    jacobian = 1 + 2 * omega * speed_m_s / GRAVITY_M_S2
    out = {name: s / jacobian for name, s in spectra.items() if name != "omega_rad_s"}
    out["omega_e_rad_s"] = encounter_frequency(omega, speed_m_s)
    return out


def spectral_grid(sea: Sea, n: int = SPECTRAL_GRID_POINTS) -> np.ndarray:
    """Wave-frequency grid (rad/s) for spectral integration: 0.2 to 12 times the peak frequency."""
    wp = sea.peak_frequency_rad_s
    return np.linspace(0.2 * wp, 12 * wp, n)
