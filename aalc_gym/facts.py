"""The paper's statements about the JEFF(B) craft, measured on the model (docs/model.md section 9).

Each fact (F1-F7) is a set of checks: a quantity of the model, in SI units or dimensionless, and the band
the paper's statement allows it. :func:`scorecard` measures every check of a craft and excitation model;
:func:`miss` says by how much a check falls outside its band (0 inside), which the calibration uses as a
penalty. All measurements are in the frequency domain (or the FFT impulse response of Eq. 7), the craft in
the design condition.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .constants import GRAVITY_M_S2
from .craft import Craft
from .excitation import Excitation
from .frequency_response import frequency_response, impulse_response
from .responses import PassiveModel
from .waves import wave_frequency

FORCE_OMEGA_RAD_S = np.linspace(0.0, 8.0, 1601)
"""Frequencies of the force responses H(omega) (rad/s), 5 mrad/s apart."""

WAVE_OMEGA_E_RAD_S = np.linspace(1.0, 8.0, 1401)
"""Encounter frequencies (rad/s) over which a wave FRF's resonant peak is sought (above the long-wave band)."""

SPEEDS_KN = (25.0, 30.0, 35.0, 40.0, 45.0, 50.0)
"""Speeds of the checks 'at every speed 25-50 kn'."""

LONG_WAVE_RATIO = 50.0
"""lambda/L of the long-wave reference value of a wave FRF."""

CONTACT_RATIOS = np.linspace(1.0, 6.0, 501)
"""lambda/L over which the regular-wave contact onset is sought (F6)."""

SHORT_WAVE_RATIOS = np.linspace(0.25, 1.0, 76)
"""lambda/L of the short waves whose contact onset F6 bounds from below."""

ATTENUATION_RATIOS = (1.0, 0.5, 0.25)
"""lambda/L of the short waves through which F7 requires every response to fall."""


@dataclass(frozen=True)
class Check:
    """One measured quantity and its band: ``lower <= value <= upper`` (either side may be open, None)."""

    name: str
    value: float
    lower: float | None
    upper: float | None
    unit: str = ""

    @property
    def passed(self) -> bool:
        return (self.lower is None or self.value >= self.lower) and (self.upper is None or self.value <= self.upper)

    @property
    def band(self) -> str:
        lo, hi = self.lower, self.upper
        unit = f" {self.unit}" if self.unit else ""
        if lo is not None and hi is not None:
            return f"{lo:g}-{hi:g}{unit}"
        return f">= {lo:g}{unit}" if lo is not None else f"<= {hi:g}{unit}"


@dataclass(frozen=True)
class Fact:
    """A statement of the paper about the craft and the checks that measure it on the model."""

    key: str
    statement: str
    source: str
    paper: str
    checks: tuple[Check, ...]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)


def miss(check: Check, margin: float = 0.0) -> float:
    """How far ``check`` lies outside its band shrunk by ``margin`` (in the check's unit) on each closed side,
    0 inside; in units of the band width for two-sided bands and of the bound (or 1 for a zero bound) for
    one-sided ones."""
    lo, hi = check.lower, check.upper
    if lo is not None and hi is not None:
        scale = hi - lo
    else:
        bound = lo if lo is not None else hi
        scale = abs(bound) if bound else 1.0
    below = 0.0 if lo is None else max(0.0, lo + margin - check.value)
    above = 0.0 if hi is None else max(0.0, check.value - (hi - margin))
    return (below + above) / scale


def wave_frequency_for(wavelength_ratio, length_m: float) -> np.ndarray:
    """Deep-water wave frequency (rad/s) of waves lambda = ratio * L long (L in m)."""
    return np.sqrt(GRAVITY_M_S2 * 2 * np.pi / (np.asarray(wavelength_ratio, dtype=float) * length_m))


@lru_cache(maxsize=8)
def _force_amplitudes(model: PassiveModel) -> np.ndarray:
    """|H_ii(omega)| on :data:`FORCE_OMEGA_RAD_S`, shape (n, 2): heave (H33), pitch (H55)."""
    h = frequency_response(model.equations, FORCE_OMEGA_RAD_S)
    return np.abs(np.stack([h[:, 0, 0], h[:, 1, 1]], axis=-1))


def force_peak_rad_s(model: PassiveModel, mode: int) -> float:
    """Frequency (rad/s) of the peak of |H_ii(omega)|, i = 0 heave (H33), 1 pitch (H55)."""
    return float(FORCE_OMEGA_RAD_S[np.argmax(_force_amplitudes(model)[:, mode])])


def force_magnification(model: PassiveModel, mode: int) -> float:
    """Peak of |H_ii(omega)| / |H_ii(0)| (dimensionless)."""
    h = _force_amplitudes(model)[:, mode]
    return float(h.max() / h[0])


def impulse_period_s(model: PassiveModel, mode: int = 1) -> float:
    """Oscillation period (s) of the impulse response h_ii(t) (Eq. 7; i = 1: pitch per pitch impulse): twice
    the mean spacing of its first four zero crossings after t = 0, located by linear interpolation."""
    t, h = impulse_response(model.equations, dt_s=0.01, duration_s=20.0)
    keep = t >= 0
    t, y = t[keep], h[keep, mode, mode]
    i = np.flatnonzero(np.sign(y[1:]) != np.sign(y[:-1]))[:4]
    crossings = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return float(2 * np.mean(np.diff(crossings)))


@lru_cache(maxsize=8)
def _wave_frfs(model: PassiveModel):
    """The wave FRFs on :data:`WAVE_OMEGA_E_RAD_S` and at lambda/L = :data:`LONG_WAVE_RATIO`."""
    return (model.wave_frf(wave_frequency(WAVE_OMEGA_E_RAD_S, model.speed_m_s)),
            model.wave_frf(wave_frequency_for([LONG_WAVE_RATIO], model.craft.length_m)))


def wave_peak(model: PassiveModel, response: str) -> tuple[float, float]:
    """The resonant peak of a wave FRF (``heave``, ``bow_motion`` or ``pitch_per_slope``) over
    :data:`WAVE_OMEGA_E_RAD_S`: (encounter frequency rad/s, peak / long-wave value)."""
    frf, long = _wave_frfs(model)
    amplitude = np.abs(getattr(frf, response))
    long_wave = abs(getattr(long, response)[0])
    j = int(np.argmax(amplitude))
    return float(WAVE_OMEGA_E_RAD_S[j]), float(amplitude[j] / long_wave)


def contact_onset_m(model: PassiveModel, wavelength_ratios) -> tuple[np.ndarray, np.ndarray]:
    """Regular-wave height (m) at which the bow first touches the water, for each lambda/L, and the ratios.

    A wave of height H puts the bow's hard structure H_c - H/2 above the mean water level (it rides H_c
    above the troughs) and moves the relative bow motion by (H/2) |s/eta0|: contact starts at
    H = 2 H_c / (1 + |s/eta0|).
    """
    ratios = np.asarray(wavelength_ratios, dtype=float)
    frf = model.wave_frf(wave_frequency_for(ratios, model.craft.length_m))
    return 2 * model.craft.cushion_height_m / (1 + np.abs(frf.rel_bow_motion)), ratios


def heave_rao(model: PassiveModel, wavelength_ratio: float) -> float:
    """|h / eta0| in a regular head wave lambda = ratio * L long (dimensionless)."""
    return float(abs(model.wave_frf(wave_frequency_for([wavelength_ratio], model.craft.length_m)).heave[0]))


def scorecard(craft: Craft, excitation: Excitation) -> list[Fact]:
    """Every fact F1-F7 measured on ``craft`` (design condition) with ``excitation``."""
    models = {v: PassiveModel(craft, v, excitation) for v in SPEEDS_KN}
    m40 = models[40.0]
    facts = []

    checks = [Check("|H55| peak, 40 kn", force_peak_rad_s(m40, 1), 2.8, 3.3, "rad/s")]
    checks += [Check(f"|H55| peak, {v:g} kn", force_peak_rad_s(m, 1), 2.6, 3.4, "rad/s") for v, m in models.items()]
    checks.append(Check("|H33| peak, 40 kn", force_peak_rad_s(m40, 0), 2.5, 3.3, "rad/s"))
    facts.append(Fact("F1", "lightly damped mode at about 3 rad/s, constant over 25-50 kn", "Figs. 3, 10, text",
                      "about 3 rad/s", tuple(checks)))

    facts.append(Fact("F2", "impulse responses oscillate with a 2 s period", "Figs. 4-5", "2 s", tuple(
        Check(f"pitch impulse-response period, {v:g} kn", impulse_period_s(models[v]), 1.85, 2.15, "s")
        for v in (30.0, 40.0))))

    (w_h, r_h), (w_b, r_b) = wave_peak(m40, "heave"), wave_peak(m40, "bow_motion")
    facts.append(Fact("F3", "heave and bow motion in waves underdamped near 3 rad/s, bow above heave", "Figs. 8-9",
                      "peaks near 3 rad/s", (
                          Check("heave wave-FRF peak, 40 kn", w_h, 2.6, 3.6, "rad/s"),
                          Check("heave peak / long-wave value", r_h, 1.0, None),
                          Check("bow-motion wave-FRF peak, 40 kn", w_b, 2.6, 3.6, "rad/s"),
                          Check("bow-motion peak / long-wave value", r_b, 1.0, None),
                          Check("bow-motion peak / heave peak", r_b / r_h, 1.0, None),
                      )))

    facts.append(Fact("F4", "pitch less damped than heave at every speed", "Fig. 10, text",
                      "pitch less damped, 25-50 kn", tuple(
                          Check(f"|H55| / |H33| peak magnification, {v:g} kn",
                                force_magnification(m, 1) / force_magnification(m, 0), 1.0, None)
                          for v, m in models.items())))

    checks = []
    for response, label in (("heave", "heave"), ("pitch_per_slope", "pitch per slope")):
        peaks = {v: wave_peak(models[v], response)[1] for v in (30.0, 40.0, 50.0)}
        checks += [Check(f"{label} magnification {b:g} kn / {a:g} kn", peaks[b] / peaks[a], 1.0, None)
                   for a, b in ((30.0, 40.0), (40.0, 50.0))]
    facts.append(Fact("F5", "magnification at resonance grows with speed", "Fig. 10",
                      "grows over 30, 40, 50 kn", tuple(checks)))

    onset, ratios = contact_onset_m(m40, CONTACT_RATIOS)
    j = int(np.argmin(onset))
    short = contact_onset_m(m40, SHORT_WAVE_RATIOS)[0]
    facts.append(Fact("F6", "at 40 kn no bow contact in regular waves below 0.70 m of any length; worst at lambda "
                      "about 2 cushion lengths; short waves up to near the cushion depth negotiated",
                      "text, Figs. 14-15", "0.70 m at lambda/L about 2", (
                          Check("smallest contact height, lambda/L 1-6, 40 kn", float(onset[j]), 0.63, 0.77, "m"),
                          Check("lambda/L of the smallest contact height", float(ratios[j]), 1.5, 2.5),
                          Check("smallest contact height, lambda/L 0.25-1, 40 kn", float(short.min()), 1.2, None,
                                "m"),
                      )))

    checks = [Check(f"heave RAO, lambda/L {r:g}, {v:g} kn", heave_rao(models[v], r), 0.95, None)
              for v in (30.0, 40.0) for r in (5.0, 10.0)]
    successive: dict[str, list[float]] = {name: [] for name in ("heave", "pitch_per_slope", "bow_motion")}
    for m in models.values():
        frf = m.wave_frf(wave_frequency_for(ATTENUATION_RATIOS, craft.length_m))
        for name, steps in successive.items():
            a = np.abs(getattr(frf, name))
            steps.extend(a[1:] / a[:-1])
    checks += [Check(f"{name.replace('_', ' ')}: largest ratio of successive lambda/L 1, 0.5, 0.25, 25-50 kn",
                     float(max(steps)), None, 1.0) for name, steps in successive.items()]
    facts.append(Fact("F7", "long waves contoured, short waves increasingly attenuated", "text",
                      "contoured / attenuated", tuple(checks)))
    return facts


def to_json(facts: list[Fact]) -> list[dict]:
    """The scorecard as JSON-ready dicts (schema of facts.json)."""
    return [{"fact": f.key, "statement": f.statement, "source": f.source, "paper": f.paper, "passed": f.passed,
             "checks": [{"name": c.name, "value": c.value, "lower": c.lower, "upper": c.upper, "unit": c.unit,
                         "passed": c.passed} for c in f.checks]} for f in facts]


def markdown(facts: list[Fact]) -> str:
    """The scorecard as a Markdown table: one row per check, grouped by fact."""
    lines = ["| fact | paper | check | model | band | pass |", "|---|---|---|---|---|---|"]
    for f in facts:
        for i, c in enumerate(f.checks):
            head = f"{f.key}: {f.statement} ({f.source})" if i == 0 else ""
            paper = f.paper if i == 0 else ""
            name = c.name.replace("|", "\\|")
            lines.append(f"| {head} | {paper} | {name} | {c.value:.3f}{' ' + c.unit if c.unit else ''} | "
                         f"{c.band} | {'pass' if c.passed else 'FAIL'} |")
    passed = sum(f.passed for f in facts)
    return "\n".join(lines) + f"\n\n{passed} of {len(facts)} facts hold.\n"
