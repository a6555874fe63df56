"""Wave realisations in the craft's frame and their per-step inputs to the discrete model.

A realisation is a sum of harmonic components; the elevation at x (m, forward of the reference point)
and time t (s) is eta(x, t) = sum_j a_j cos(omega_e,j t + k_j x + phi_j) (m, up). Irregular seas draw
jittered frequencies and random phases from the caller's generator, so a record does not repeat within
an episode and the same seed gives the same waves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constants import GRAVITY_M_S2
from .responses import PassiveModel
from .state_space import DiscreteModel
from .waves import Sea, encounter_frequency, wavenumber

BAND = (0.5, 5.0)
"""Frequency band of irregular realisations, in multiples of the peak frequency: it holds all but
about 0.1% of the variance of the wave and of every response (checked in the tests)."""


@dataclass(frozen=True)
class WaveComponents:
    """Harmonic wave components: wave frequency (rad/s), amplitude (m) and phase (rad), each (n,)."""

    omega_rad_s: np.ndarray
    amplitude_m: np.ndarray
    phase_rad: np.ndarray

    @property
    def complex_amplitude_m(self) -> np.ndarray:
        return self.amplitude_m * np.exp(1j * self.phase_rad)

    def elevation(self, x_m, t_s: float, speed_m_s: float) -> np.ndarray:
        """Elevation eta (m, up) at positions ``x_m`` (m, forward) and time ``t_s`` (s) in head seas."""
        we = encounter_frequency(self.omega_rad_s, speed_m_s)
        k = wavenumber(self.omega_rad_s)
        x = np.asarray(x_m, dtype=float)[..., None]
        return np.sum(self.amplitude_m * np.cos(we * t_s + k * x + self.phase_rad), axis=-1)


def irregular_components(sea: Sea, rng: np.random.Generator, n: int = 200) -> WaveComponents:
    """``n`` components of ``sea``: one per equal-width frequency bin of :data:`BAND`, at a uniformly
    jittered frequency inside its bin, amplitude sqrt(2 S(omega) d omega) and a uniform random phase."""
    lo, hi = (f * sea.peak_frequency_rad_s for f in BAND)
    width = (hi - lo) / n
    omega = lo + width * (np.arange(n) + rng.uniform(size=n))
    amplitude = np.sqrt(2 * sea.density(omega) * width)
    return WaveComponents(omega, amplitude, rng.uniform(0, 2 * np.pi, size=n))


def regular_components(wave_height_m: float, wavelength_m: float, phase_rad: float = 0.0) -> WaveComponents:
    """A regular wave of crest-to-trough height ``wave_height_m`` and length ``wavelength_m`` (m)."""
    for name, value in (("wave_height_m", wave_height_m), ("wavelength_m", wavelength_m)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite value > 0, got {value!r}")
    omega = np.sqrt(2 * np.pi * GRAVITY_M_S2 / wavelength_m)
    return WaveComponents(np.array([omega]), np.array([wave_height_m / 2]), np.array([phase_rad]))


@dataclass(frozen=True)
class WaveRecord:
    """Per-step wave inputs of one episode, k = 0..n_steps.

    Attributes:
        state_increment: (n_steps + 1, n_x) d_k of :class:`~aalc_gym.state_space.DiscreteModel`.
        bow_accel_m_s2: (n_steps + 1,) wave part of the bow acceleration at t_k (m/s^2, down).
        bow_elevation_m: (n_steps + 1,) wave elevation at the bow at t_k (m, up): the bow probe's wave.
        initial_state: (n_x,) the passive craft's steady-state response at t = 0.
    """

    state_increment: np.ndarray
    bow_accel_m_s2: np.ndarray
    bow_elevation_m: np.ndarray
    initial_state: np.ndarray


def wave_record(model: PassiveModel, discrete: DiscreteModel, waves: WaveComponents, n_steps: int) -> WaveRecord:
    """Precompute the episode's wave inputs (vectorised over components and steps)."""
    frf = model.wave_frf(waves.omega_rad_s)
    c = waves.complex_amplitude_m
    force = frf.force * c[:, None]
    cont = discrete.continuous
    we = frf.omega_e_rad_s
    phasor = np.exp(1j * np.outer(discrete.dt_s * np.arange(n_steps + 1), we))
    increment = discrete.wave_input(we, force)
    accel = force @ (cont.bow @ cont.accel_w)
    bow_wave = c * frf.wave_at_bow
    x0 = np.zeros(cont.n_states)
    motion = np.stack([frf.heave, frf.pitch], axis=-1) * c[:, None]
    x0[0:2] = np.sum(motion, axis=0).real
    x0[2:4] = np.sum(1j * we[:, None] * motion, axis=0).real
    return WaveRecord(
        (phasor @ increment).real,
        (phasor @ accel).real,
        (phasor @ bow_wave).real,
        x0,
    )
