"""Wave realisations in the craft's frame and their per-step inputs to the discrete model.

A realisation is a sum of harmonic components; the elevation at x (m, forward of the reference point)
and time t (s) is eta(x, t) = sum_j a_j cos(omega_e,j t + k_j x + phi_j) (m, up).

An irregular sea's components are the harmonics of a record period T_r (s) in encounter frequency,
omega_e,j = 2 pi j / T_r, for every j whose wave frequency lies in :data:`BAND`, with amplitude
a_j = sqrt(2 S_e(omega_e,j) 2 pi / T_r) and a uniform random phase from the caller's generator. T_r covers
the episode, so a record does not repeat within an episode, and the whole record of every wave input is
one inverse real FFT per channel: exact at the steps (no interpolation), O(n log n) per episode. A regular
wave (any frequency) is summed directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.fft import next_fast_len

from .constants import GRAVITY_M_S2
from .responses import PassiveModel
from .state_space import DiscreteModel
from .waves import Sea, encounter_density, encounter_frequency, wave_frequency, wavenumber

BAND = (0.5, 5.0)
"""Frequency band of irregular realisations, in multiples of the peak frequency: it holds all but
about 0.1% of the variance of the wave and of every response (checked in the tests)."""

MIN_RECORD_PERIOD_S = 60.0
"""Shortest record period T_r (s): its harmonic spacing 2 pi / T_r (0.1 rad/s) resolves every response
peak, so even a short episode samples the whole spectrum (discretisation error below 0.1%)."""

CHANNELS = ("d_heave_m", "d_pitch_rad", "d_heave_rate_m_s", "d_pitch_rate_rad_s", "bow_accel_m_s2",
            "bow_elevation_m")
"""Channels of a wave record: the wave's state increment over a step (the first four states of
:class:`~aalc_gym.state_space.DiscreteModel`; it does not act on the pressures), the wave part of the
bow acceleration (m/s^2, down) and the wave elevation at the bow (m, up)."""


@dataclass(frozen=True)
class WaveComponents:
    """Harmonic wave components: wave frequency (rad/s), amplitude (m) and phase (rad), each (n,).

    ``period_s`` is the record period T_r if the components are harmonics of it in encounter frequency
    (irregular seas), else None.
    """

    omega_rad_s: np.ndarray
    amplitude_m: np.ndarray
    phase_rad: np.ndarray
    period_s: float | None = None

    def elevation(self, x_m, t_s: float, speed_m_s: float) -> np.ndarray:
        """Elevation eta (m, up) at positions ``x_m`` (m, forward) and time ``t_s`` (s) in head seas."""
        we = encounter_frequency(self.omega_rad_s, speed_m_s)
        k = wavenumber(self.omega_rad_s)
        x = np.asarray(x_m, dtype=float)[..., None]
        return np.sum(self.amplitude_m * np.cos(we * t_s + k * x + self.phase_rad), axis=-1)


def record_samples(n_steps: int, dt_s: float) -> int:
    """Samples M of a record period T_r = M dt_s covering steps 0..n_steps (and MIN_RECORD_PERIOD_S),
    rounded up to a fast FFT length."""
    return next_fast_len(max(n_steps + 1, math.ceil(MIN_RECORD_PERIOD_S / dt_s)), real=True)


def harmonic_grid(sea: Sea, speed_m_s: float, period_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Wave frequencies (rad/s) and amplitudes (m) of the harmonics of ``period_s`` (s) in encounter
    frequency whose wave frequency lies in :data:`BAND` of ``sea``, for a craft at ``speed_m_s`` (m/s)."""
    first, count = harmonic_range(sea, speed_m_s, period_s)
    omega, amplitude = harmonic_grids(sea, np.array([speed_m_s]), period_s, np.array([first]), count)
    return omega[0], amplitude[0]


def harmonic_range(sea: Sea, speed_m_s: float, period_s: float) -> tuple[int, int]:
    """The first harmonic number and the number of harmonics of :func:`harmonic_grid`."""
    step = 2 * np.pi / period_s
    lo, hi = (float(encounter_frequency(f * sea.peak_frequency_rad_s, speed_m_s)) for f in BAND)
    first = math.ceil(lo / step)
    return first, math.floor(hi / step) + 1 - first


def harmonic_grids(sea: Sea, speed_m_s: np.ndarray, period_s: float, first: np.ndarray,
                   size: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`harmonic_grid` of crafts at speeds ``speed_m_s`` (N,) (m/s), each from its ``first`` harmonic (N,)
    (:func:`harmonic_range`): wave frequencies (rad/s) and amplitudes (m), (N, size); a row runs on past its
    craft's last harmonic if ``size`` is larger."""
    step = 2 * np.pi / period_s
    omega_e = step * (first[:, None] + np.arange(size))
    speed = speed_m_s[:, None]
    amplitude = np.sqrt(2 * encounter_density(sea, omega_e, speed) * step)
    return wave_frequency(omega_e, speed), amplitude


def regular_components(wave_height_m: float, wavelength_m: float, phase_rad: float = 0.0) -> WaveComponents:
    """A regular wave of crest-to-trough height ``wave_height_m`` and length ``wavelength_m`` (m)."""
    for name, value in (("wave_height_m", wave_height_m), ("wavelength_m", wavelength_m)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite value > 0, got {value!r}")
    omega = np.sqrt(2 * np.pi * GRAVITY_M_S2 / wavelength_m)
    return WaveComponents(np.array([omega]), np.array([wave_height_m / 2]), np.array([phase_rad]))


@dataclass(frozen=True)
class WaveTransfer:
    """What one metre of complex wave amplitude of each component puts into a record.

    Attributes:
        omega_e_rad_s: (n,) encounter frequencies, rad/s.
        channels: (n, 6) complex amplitudes of the :data:`CHANNELS` (units per metre of wave).
        initial_state: (n, 4) complex amplitudes of the passive steady state [h, theta, dh/dt, dtheta/dt].
    """

    omega_e_rad_s: np.ndarray
    channels: np.ndarray
    initial_state: np.ndarray


def wave_transfer(model: PassiveModel, discrete: DiscreteModel, omega_rad_s) -> WaveTransfer:
    """:class:`WaveTransfer` of the components at wave frequencies ``omega_rad_s`` (rad/s), from the FRFs."""
    frf = model.wave_frf(omega_rad_s)
    cont = discrete.continuous
    we = frf.omega_e_rad_s
    increment = discrete.wave_input(we, frf.force)[:, :4]  # the pressures' rows are exactly zero
    accel = frf.force @ (cont.bow @ cont.accel_w)
    motion = np.stack([frf.heave, frf.pitch], axis=-1)
    return WaveTransfer(
        we,
        np.column_stack([increment, accel, frf.wave_at_bow]),
        np.hstack([motion, 1j * we[:, None] * motion]),
    )


SYNTHESIS_CHUNK = 128
"""Episodes synthesised together: keeps the FFT's working arrays (a few MB) in cache."""


def synthesise(omega_e_rad_s: np.ndarray, gain: np.ndarray, phase_rad: np.ndarray, dt_s: float,
               period_s: float | None, out: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Records of N episodes: write x_c(t_k) = Re sum_j g_jc exp(i (omega_j t_k + phi_j)), t_k = k dt_s,
    k = 0..n_samples - 1, into ``out`` (n_samples, C, N) (time-major, one column per episode) and return
    Re sum_j s_j exp(i phi_j) (N, S): values at t = 0 of the harmonics ``start`` (n, S).

    ``omega_e_rad_s`` (n,) are the encounter frequencies (rad/s), ``gain`` (n, C) the complex amplitudes
    of the channels per component, ``phase_rad`` (N, n) each episode's phases. Harmonics of ``period_s``
    (s) take one inverse real FFT per channel (harmonics above the Nyquist frequency fold onto their
    aliases, as sampling does), in float32 (7 significant digits, far finer than the model), whatever the
    dtype of ``out``; other components (``period_s`` None) are summed directly.
    """
    if period_s is None:
        phasor = np.exp(1j * (np.outer(dt_s * np.arange(out.shape[0]), omega_e_rad_s)[:, None]
                              + phase_rad[None]))  # (n_samples, N, n)
        out[:] = np.einsum("knj,jc->kcn", phasor, gain).real.astype(np.float32)
        return (phasor[0] @ start).real
    m = int(round(period_s / dt_s))
    harmonic = np.rint(omega_e_rad_s * period_s / (2 * np.pi)).astype(int) % m
    folded = harmonic > m // 2
    bins = np.where(folded, m - harmonic, harmonic)
    # irfft: x_k = (1/M) [X_0 + 2 Re sum X_b e^{2 pi i b k / M}], the mean and Nyquist bins counted once
    weight = np.where((bins == 0) | (2 * bins == m), m, m / 2)
    spectral_gain = (np.where(folded[:, None], gain.conj(), gain) * weight[:, None]).T.astype(np.complex64)
    sign = np.where(folded, -1, 1).astype(np.float32)  # conj(e^{i phi}) for folded harmonics
    # the usual case: the harmonics below the Nyquist frequency one run of bins, written in place, and those
    # folded onto it added (each bin once: the sums add.at would form, in the same order)
    k = int(np.count_nonzero(~folded))  # harmonics ascending: the first k are below the Nyquist frequency
    direct, fold = slice(0, k), slice(k, None)
    band = slice(bins[0], bins[0] + k) if k else slice(0, 0)
    in_band = (k > 0 and not folded[:k].any() and np.array_equal(bins[:k], np.arange(band.start, band.stop))
               and np.unique(bins[fold]).size == bins[fold].size
               and bool(np.all((bins[fold] >= band.start) & (bins[fold] < band.stop))))
    n_envs, n_channels = phase_rad.shape[0], gain.shape[1]
    spectrum = np.zeros((min(SYNTHESIS_CHUNK, n_envs), n_channels, m // 2 + 1), np.complex64)
    initial = np.empty((n_envs, start.shape[1]))
    for i in range(0, n_envs, SYNTHESIS_CHUNK):
        phase = phase_rad[i : i + SYNTHESIS_CHUNK].astype(np.float32)
        cos, sin = np.cos(phase), np.sin(phase)
        initial[i : i + SYNTHESIS_CHUNK] = cos @ start.real - sin @ start.imag
        phasor = np.empty(phase.shape, np.complex64)
        phasor.real, phasor.imag = cos, sign * sin
        block = spectrum[: phase.shape[0]]
        if in_band:
            np.multiply(phasor[:, None, direct], spectral_gain[:, direct], out=block[:, :, band])
            if k < bins.size:
                block[:, :, bins[fold]] += phasor[:, None, fold] * spectral_gain[:, fold]
        else:
            block[:] = 0
            np.add.at(block, (slice(None), slice(None), bins), phasor[:, None, :] * spectral_gain)  # type: ignore[arg-type]
        record = np.fft.irfft(block, n=m, axis=-1)[..., : out.shape[0]]
        out[:, :, i : i + SYNTHESIS_CHUNK] = record.transpose(2, 1, 0)
    return initial


@dataclass(frozen=True)
class SpectralRows:
    """The spectra of R episodes' components as :func:`synthesise_rows` takes them (:func:`spectral_rows`): the
    record's samples M, per row and component (R, J) the bin it writes (``spare``, a bin past the spectrum, for the
    padding and for the other kind), whether it is used, its spectral gain (R, J, C) complex64, the sign of its
    phasor's imaginary part, its harmonics' values at t = 0 ``start`` (R, J, S), and whether each bin of a row
    takes at most one harmonic of each kind (else they are summed one by one)."""

    samples: int
    bins: np.ndarray
    direct_bins: np.ndarray
    folded_bins: np.ndarray
    used: np.ndarray
    spectral_gain: np.ndarray
    sign: np.ndarray
    start: np.ndarray
    unique: bool

    @property
    def spare(self) -> int:
        return self.samples // 2 + 1


def spectral_rows(omega_e_rad_s: np.ndarray, gain: np.ndarray, count: np.ndarray, dt_s: float, period_s: float,
                  start: np.ndarray) -> SpectralRows:
    """The :class:`SpectralRows` of the first ``count`` (R,) components of each row of ``omega_e_rad_s`` (R, J)
    (rad/s), ``gain`` (R, J, C) and ``start`` (R, J, S) (the rest is padding), harmonics of ``period_s`` (s) sampled
    every ``dt_s`` (s)."""
    used = np.arange(omega_e_rad_s.shape[1]) < np.asarray(count)[:, None]
    m, bins, folded, spectral_gain, sign = spectral_terms(omega_e_rad_s, gain, dt_s, period_s)
    spare = m // 2 + 1
    direct_bins = np.where(used & ~folded, bins, spare)
    folded_bins = np.where(used & folded, bins, spare)
    unique = all(_distinct(b, spare) for b in (direct_bins, folded_bins))
    return SpectralRows(m, bins, direct_bins, folded_bins, used, spectral_gain, sign, start, unique)


def synthesise_many(omega_e_rad_s: np.ndarray, gain: np.ndarray, phase_rad: np.ndarray, count: np.ndarray,
                    dt_s: float, period_s: float, out: np.ndarray, start: np.ndarray) -> np.ndarray:
    """:func:`synthesise` of N episodes of irregular seas, each with its own components: ``omega_e_rad_s`` (N, J),
    ``gain`` (N, J, C), ``phase_rad`` (N, J) and ``start`` (N, J, S) hold the first ``count`` (N,) components of
    each episode (the rest is padding, ignored); writes ``out`` (n_samples, C, N) and returns (N, S).

    Each episode's spectrum is built as :func:`synthesise` builds it, in the same float32 arithmetic (each bin
    written by its harmonic below the Nyquist frequency, then the folded one added), and all take one inverse
    real FFT per chunk of :data:`SYNTHESIS_CHUNK` episodes (:func:`synthesise_rows`).
    """
    rows = spectral_rows(omega_e_rad_s, gain, count, dt_s, period_s, start)
    return synthesise_rows(rows, None, phase_rad, out)


def synthesise_rows(rows: SpectralRows, index: np.ndarray | None, phase_rad: np.ndarray,
                    out: np.ndarray) -> np.ndarray:
    """Records of N episodes with the spectra ``rows`` (episode n: row ``index[n]``, or row n with ``index`` None)
    and phases ``phase_rad`` (N, J) (beyond their row's count: ignored): writes ``out`` (n_samples, C, N) and
    returns the values at t = 0 of the rows' ``start`` (N, S)."""
    n_envs = phase_rad.shape[0]
    spare = rows.spare
    spectrum = np.zeros((min(SYNTHESIS_CHUNK, n_envs), rows.spectral_gain.shape[2], spare + 1), np.complex64)
    initial = np.empty((n_envs, rows.start.shape[2]))
    for i in range(0, n_envs, SYNTHESIS_CHUNK):
        chunk = slice(i, i + SYNTHESIS_CHUNK)
        r = chunk if index is None else index[chunk]
        phase = phase_rad[chunk].astype(np.float32)
        cos, sin = np.cos(phase), np.sin(phase)
        unused = ~rows.used[r]
        start = rows.start[r]
        initial[chunk] = (np.where(unused, 0, cos)[:, None] @ start.real
                          - np.where(unused, 0, sin)[:, None] @ start.imag)[:, 0]
        phasor = np.empty(phase.shape, np.complex64)
        phasor.real, phasor.imag = cos, rows.sign[r] * sin
        terms = phasor[..., None] * rows.spectral_gain[r]  # (n, J, C)
        block = spectrum[: phase.shape[0]]
        block[:] = 0
        env = np.arange(phase.shape[0])[:, None]
        if rows.unique:
            block[env, :, rows.direct_bins[r]] = terms
            block[env, :, rows.folded_bins[r]] += terms
        else:
            terms[unused] = 0
            np.add.at(block, (env, slice(None), rows.bins[r]), terms)  # type: ignore[arg-type]
        record = np.fft.irfft(block[..., :spare], n=rows.samples, axis=-1)[..., : out.shape[0]]
        out[:, :, chunk] = record.transpose(2, 1, 0)
    return initial


def spectral_terms(omega_e_rad_s: np.ndarray, gain: np.ndarray, dt_s: float,
                   period_s: float) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The spectrum of harmonics of ``period_s`` (s) at encounter frequencies ``omega_e_rad_s`` (..., J) (rad/s)
    with channel gains ``gain`` (..., J, C) sampled every ``dt_s`` (s), as :func:`synthesise_many` builds it: the
    record's samples M, each harmonic's bin of the real FFT (..., J) and whether it folds onto it from above the
    Nyquist frequency, its spectral gain (..., J, C) complex64 (the irfft's weight applied, conjugated where
    folded) and the sign (..., J) float32 of its phasor's imaginary part (-1 where folded). The record is then
    irfft(sum_j (cos phi_j + i sign_j sin phi_j) spectral_gain_j at bin_j, M)."""
    m = int(round(period_s / dt_s))
    harmonic = np.rint(omega_e_rad_s * period_s / (2 * np.pi)).astype(int) % m
    folded = harmonic > m // 2
    bins = np.where(folded, m - harmonic, harmonic)
    # irfft: x_k = (1/M) [X_0 + 2 Re sum X_b e^{2 pi i b k / M}], the mean and Nyquist bins counted once
    weight = np.where((bins == 0) | (2 * bins == m), m, m / 2)
    spectral_gain = (gain * weight[..., None]).astype(np.complex64)
    np.negative(spectral_gain.imag, out=spectral_gain.imag, where=folded[..., None])  # conj of folded harmonics
    sign = np.where(folded, -1, 1).astype(np.float32)
    return m, bins, folded, spectral_gain, sign


def _distinct(bins: np.ndarray, spare: int) -> bool:
    """Whether each row of ``bins`` (N, J) holds every bin but ``spare`` at most once."""
    ordered = np.sort(bins, axis=1)
    return not ((ordered[:, 1:] == ordered[:, :-1]) & (ordered[:, 1:] != spare)).any()
