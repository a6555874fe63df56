"""The probe LQR without the sea oracle: the modal period estimated from the craft's own probe record.

:class:`EstimatedProbeLQR` is :class:`~agents.controllers.lqr.ProbeLQR` designed from an estimated sea instead of the
episode's Hs and Tp (``ControlModel.sea``, which it never reads). It records eta_B (probe minus the bow motion,
as the probe LQR computes it) from the episode's first step; it starts from the wave model of a prior sea,
Tp = :data:`PRIOR_TP_S`, and once the record is ``first_estimate_s`` long, and every ``redesign_s`` after,
it redesigns from the modal period :func:`modal_period` estimates from the whole record so far. The record
and the estimate are per episode: a reset starts again from the prior.

The spectrum's family (the env's ``spectrum``, Bretschneider by default) is assumed known, its Hs is not
needed: the probe LQR's wave model depends on the spectrum's shape only (its fits are ratios of
spectrum-weighted sums), so the design takes Hs = 1 m. For the same reason it designs for an exact reading:
the sensors' noise enters the probe LQR's fits as a share of eta_B's variance, which needs the Hs it does not
estimate.

The estimator matches moments in encounter frequency, where the record lives: the record's mean frequency
m1 / m0 (its periodogram's, the mean removed, every bin up to the Nyquist frequency) against that of the
family's encounter spectrum at the craft's speed (head seas, omega_e = omega + omega^2 U / g) for each Tp of
:data:`TP_GRID_S`, the spectrum taken over the band a realisation holds (``aalc_gym.realisations.BAND``,
up to the Nyquist frequency); the estimate is the grid's Tp whose mean frequency is nearest (in log).
"""

from __future__ import annotations

import hashlib
import math
import pickle
from functools import lru_cache

import numpy as np

from aalc_gym.envs.bounds import TP_RANGE_S
from aalc_gym.envs.control import ControlModel
from aalc_gym.realisations import BAND
from aalc_gym.validation import one_of, real
from aalc_gym.waves import SPECTRA, Sea, encounter_density, encounter_frequency

from .lqr import PROBE_TAPS, ProbeLQR, probe_system

PRIOR_TP_S = math.sqrt(TP_RANGE_S[0] * TP_RANGE_S[1])
"""The prior modal period, s: the geometric middle of the env's Tp range (7.75 s)."""

TP_GRID_S = np.geomspace(*TP_RANGE_S, 400)
"""The modal periods the estimator chooses from, s (0.5% apart)."""

DESIGN_HS_M = 1.0
"""The Hs of the design sea, m (the wave model does not depend on it)."""

SPECTRUM_POINTS = 2000
"""Encounter frequencies of each model spectrum's moments."""


@lru_cache(maxsize=64)
def mean_frequencies(speed_m_s: float, dt_s: float, spectrum: str) -> np.ndarray:
    """(len(TP_GRID_S),) the mean encounter frequency m1 / m0 (rad/s) of the family's spectrum for each Tp of
    :data:`TP_GRID_S`, over the band of a realisation up to the Nyquist frequency pi / dt_s."""
    out = np.empty(TP_GRID_S.size)
    for i, tp in enumerate(TP_GRID_S):
        sea = Sea(DESIGN_HS_M, float(tp), spectrum)
        lo, hi = (float(encounter_frequency(f * sea.peak_frequency_rad_s, speed_m_s)) for f in BAND)
        omega_e = np.linspace(lo, min(hi, math.pi / dt_s), SPECTRUM_POINTS)
        density = encounter_density(sea, omega_e, speed_m_s)
        out[i] = np.trapezoid(omega_e * density, omega_e) / np.trapezoid(density, omega_e)
    return out


def modal_period(record_m: np.ndarray, dt_s: float, speed_m_s: float, spectrum: str = "bretschneider") -> float:
    """The modal period Tp (s) of the head sea of ``spectrum``'s family whose mean encounter frequency is that of
    the wave elevation ``record_m`` (m) sampled every ``dt_s`` (s) by a craft at ``speed_m_s`` (m/s); NaN for a
    record without variance."""
    x = np.asarray(record_m, dtype=float)
    x = x - x.mean()
    power = np.abs(np.fft.rfft(x)[1:]) ** 2
    omega_e = 2 * np.pi * np.fft.rfftfreq(x.size, dt_s)[1:]
    if not power.sum() > 0:
        return math.nan
    mean = float(power @ omega_e / power.sum())
    table = mean_frequencies(float(speed_m_s), float(dt_s), spectrum)
    return float(TP_GRID_S[np.argmin(np.abs(np.log(table / mean)))])


class EstimatedProbeLQR(ProbeLQR):
    """The probe LQR designed from the modal period estimated from its probe record (see the module docstring);
    batched like :class:`~agents.controllers.lqr.ProbeLQR`, one record and estimate per sub-env."""

    name = "probe_lqr_estimated"

    def __init__(self, taps: int = PROBE_TAPS, effort_scale: float = 1.0, prior_tp_s: float = PRIOR_TP_S,
                 spectrum: str = "bretschneider", first_estimate_s: float = 10.0, redesign_s: float = 10.0):
        super().__init__(taps, effort_scale)
        self.prior_tp_s = real("prior_tp_s", prior_tp_s, *TP_RANGE_S, unit="s")
        self.spectrum = one_of("spectrum", spectrum, SPECTRA)
        self.first_estimate_s = real("first_estimate_s", first_estimate_s, 0.0, 3600.0, unit="s", low_open=True)
        self.redesign_s = real("redesign_s", redesign_s, 0.0, 3600.0, unit="s", low_open=True)
        self._sea_gains: dict[tuple[bytes, float], np.ndarray] = {}  # by model (digest of its pickle) and Tp

    def design(self, models: list[ControlModel]) -> None:
        """The prior's gains for the episodes of ``models``, their records emptied."""
        super().design(models)
        self.models = models
        self.model_keys = [hashlib.sha256(pickle.dumps(m)).digest() for m in models]  # equal models, equal keys
        self.record = np.zeros((len(models), models[0].max_steps))
        self.steps = 0
        self.estimates_tp_s = np.full(len(models), self.prior_tp_s)
        """The modal period of each sub-env's current design, s."""

    def design_gain(self, model: ControlModel) -> np.ndarray:
        return self.sea_gain(model, self.prior_tp_s)

    def sea_gain(self, model: ControlModel, tp_s: float) -> np.ndarray:
        """The probe LQR's gain for ``model`` with the wave model of the family's sea of modal period ``tp_s``."""
        return self.solve(*probe_system(model, Sea(DESIGN_HS_M, tp_s, self.spectrum), self.taps))

    def batch_law(self, obs: np.ndarray, states: np.ndarray) -> np.ndarray:
        if self.steps == self.record.shape[1]:
            raise RuntimeError(f"{self.name} acted {self.steps} times since its last reset: more than an episode")
        u = super().batch_law(obs, states)  # this step's eta_B is history[:, 0]
        self.record[:, self.steps] = self.history[:, 0]
        self.steps += 1
        dt_s = self.models[0].dt_s
        first, every = (max(1, round(t / dt_s)) for t in (self.first_estimate_s, self.redesign_s))
        if self.steps >= first and (self.steps - first) % every == 0:
            self.redesign()
        return u

    def redesign(self) -> None:
        """Estimate each sub-env's modal period from its record so far and redesign its gain for the next step."""
        record = self.record[:, : self.steps]
        for i, model in enumerate(self.models):
            tp = modal_period(record[i], model.dt_s, model.passive.speed_m_s, self.spectrum)
            if math.isfinite(tp) and tp != self.estimates_tp_s[i]:
                self.estimates_tp_s[i] = tp
                key = (self.model_keys[i], tp)  # sub-envs of one condition share their designs
                if key not in self._sea_gains:
                    self._sea_gains[key] = self.sea_gain(model, tp)
                self.gains[i] = self._sea_gains[key]
