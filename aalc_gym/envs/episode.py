"""One episode's set-up: its speed, loading condition, sea, wave realisation and reward normalisation,
drawn from the env's settings (:class:`~aalc_gym.envs.settings.EnvSettings`) and a random generator.

:class:`~aalc_gym.envs.jeffb.JeffBEnv` draws one per reset; each sub-env of
:class:`~aalc_gym.envs.vector.JeffBVectorEnv` draws its own from its own generator, the same way, so sub-env
i reproduces the single env seeded alike.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np

from ..actuators import Actuators
from ..craft import CONDITIONS
from ..derivatives import check_speed
from ..parameters import DERIVATIVE_BAND, LCG_BAND_M, MASS_BAND, NOMINAL, ModelParameters
from ..presets import SEA_STATES, sea_state
from ..realisations import (
    WaveComponents,
    WaveTransfer,
    harmonic_grid,
    record_samples,
    regular_components,
    wave_transfer,
)
from ..validation import one_of
from ..waves import SPECTRA, Sea
from . import bounds
from .dynamics import CraftDynamics, craft_dynamics, passive_sigmas, regular_sigmas
from .sensors import MEASURED_MOTION_CHANNELS, draw_sensor_errors
from .task import normalising_std

if TYPE_CHECKING:  # the settings import the stepper and the episode draw
    from .settings import EnvSettings


@dataclass(frozen=True)
class EpisodeSetup:
    """What an episode's random draws of speed, condition and sea determine (cached and shared).

    Attributes:
        speed_kn: craft speed, kn.
        condition: Table 2 loading condition.
        dynamics: the calibrated model with actuators, discretised at the env's dt.
        sea: the irregular sea, or None for a regular wave.
        components: the waves' components with phase 0 (the phases are drawn per episode).
        transfer: their :class:`~aalc_gym.realisations.WaveTransfer`.
        passive_std: the passive craft's standard deviations of bow acceleration (m/s^2) and relative bow
            motion (m) in these waves, from the frequency domain, each at least its
            :data:`~aalc_gym.envs.task.STD_FLOOR` (calm seas): the reward's normalisation.
        clearance_m: relative bow motion at which the bow's hard structure touches the water, m.
        parameters: the craft's deviations from the nominal model (docs/model.md section 11).
    """

    speed_kn: float
    condition: str
    dynamics: CraftDynamics
    sea: Sea | None
    components: WaveComponents
    transfer: WaveTransfer
    passive_std: tuple[float, float]
    clearance_m: float
    parameters: ModelParameters = NOMINAL


@dataclass(frozen=True)
class Episode:
    """An episode: its :class:`EpisodeSetup` (the true craft's), the phases (rad) of its wave components and, if
    its craft is drawn or given off the nominal one, the nominal craft's set-up in the same waves, which is what
    a designer knows (see :func:`draw_episode`).

    Attributes:
        setup: the true plant's set-up: its dynamics, wave excitation and passive sigmas drive the episode.
        phase_rad: the wave components' phases, rad.
        nominal: the nominal craft's set-up (the cached one of the configuration), or None if ``setup`` is it.
        reports_parameters: whether the reset info reports ``setup.parameters`` (drawn or given).
        sensor_errors: with sensor noise, the episode's standard normals of the measured channels' bias and
            white noise (:func:`~aalc_gym.envs.sensors.draw_sensor_errors`), else None.
    """

    setup: EpisodeSetup
    phase_rad: np.ndarray
    nominal: EpisodeSetup | None = None
    reports_parameters: bool = False
    sensor_errors: np.ndarray | None = None

    @property
    def nominal_setup(self) -> EpisodeSetup:
        """The nominal craft's set-up in the episode's waves: the design model's."""
        return self.setup if self.nominal is None else self.nominal

    @property
    def waves(self) -> WaveComponents:
        return replace(self.setup.components, phase_rad=self.phase_rad)

    def reset_info(self) -> dict[str, Any]:
        """The extra keys of the reset info."""
        s = self.setup
        info: dict[str, Any] = {
            "speed_kn": s.speed_kn,
            "condition": s.condition,
            "clearance_m": s.clearance_m,
            "hs_m": None if s.sea is None else s.sea.hs_m,
            "tp_s": None if s.sea is None else s.sea.tp_s,
        }
        if self.reports_parameters:
            info["model_parameters"] = s.parameters.as_dict()
        return info


def draw_episode(settings: EnvSettings, rng: np.random.Generator, options: dict[str, Any] | None) -> Episode:
    """Draw an episode from ``settings`` (speed range, sea states, conditions, spectrum, actuators, dt_s,
    max_steps, model error band, sensor noise) and ``rng``, with the reset ``options``: speed, condition, sea,
    the wave phases, the true craft (with ``model_error_band`` > 0 and no ``model_parameters`` option), then
    the sensor errors (with ``sensor_noise_scale`` > 0), in that order, so that the draws of an env without
    model error or sensor noise are unchanged. The nominal craft's set-up is cached per configuration; a drawn
    or given craft's is built for its episode alone (the caches stay the configurations')."""
    opts = bounds.reset_options(options, tuple(SEA_STATES), CONDITIONS, SPECTRA)
    speed_kn = check_speed(opts.get("speed_kn", rng.uniform(*settings.speed_range_kn)))
    condition = one_of("condition", opts.get("condition", _draw(rng, settings.conditions)), CONDITIONS)
    waves: Sea | tuple[float, float]
    if opts.get("waves") == "regular":
        waves = (opts["wave_height_m"], opts["wavelength_m"])
    else:
        waves = _sea(settings, rng, opts)
    setup = episode_setup(speed_kn, condition, waves, settings.actuators, settings.dt_s, settings.max_steps,
                          settings.trough_depth_ratio)
    phases = np.zeros(1) if setup.sea is None else rng.random(setup.components.phase_rad.size) * (2 * np.pi)
    parameters: ModelParameters | None = opts.get("model_parameters")
    if parameters is None and settings.model_error_band > 0:
        parameters = ModelParameters.draw(rng, *model_error_bands(settings.model_error_band))
    true = setup if parameters is None or parameters.is_nominal else episode_setup.__wrapped__(
        speed_kn, condition, waves, settings.actuators, settings.dt_s, settings.max_steps,
        settings.trough_depth_ratio, parameters)
    errors = None
    if settings.sensor_noise_scale > 0:
        errors = draw_sensor_errors(rng, settings.n_compartments + MEASURED_MOTION_CHANNELS, settings.max_steps)
    return Episode(true, phases, None if true is setup else setup, parameters is not None, errors)


def model_error_bands(band: float) -> tuple[float, float, float]:
    """The half-widths of the derivative factors, the mass factor and the CG shift (m) for ``model_error_band``
    ``band``: the derivatives' is ``band``, the mass's and the CG's scale with it from their defaults at the
    default derivative band (0.2: mass 1 +- 0.05, CG +- 0.5 m; :mod:`aalc_gym.parameters`)."""
    ratio = band / DERIVATIVE_BAND
    return band, MASS_BAND * ratio, LCG_BAND_M * ratio


@lru_cache(maxsize=128)
def episode_setup(speed_kn: float, condition: str, waves: Sea | tuple[float, float], actuators: Actuators,
                  dt_s: float, max_steps: int, trough_depth_ratio: float = 0.5,
                  parameters: ModelParameters = NOMINAL) -> EpisodeSetup:
    """The :class:`EpisodeSetup` at ``speed_kn`` (kn) and ``condition`` in ``waves``: an irregular sea, or a regular
    wave's (height m, length m); for ``max_steps`` steps of ``dt_s`` (s); of the craft off the nominal one by
    ``parameters`` (its dynamics, wave excitation and passive sigmas; uncached below this function for a craft
    off the nominal). The bow clearance is H_c minus the trough depth: ``trough_depth_ratio`` x Hs in an
    irregular sea, half the height of a regular wave."""
    nominal = parameters.is_nominal
    dyn = (craft_dynamics if nominal else craft_dynamics.__wrapped__)(speed_kn, condition, actuators, dt_s,
                                                                     parameters)
    if isinstance(waves, Sea):
        sea = waves
        period_s = record_samples(max_steps, dt_s) * dt_s
        omega, amplitude = harmonic_grid(sea, dyn.model.speed_m_s, period_s)
        if omega.size > bounds.MAX_WAVE_COMPONENTS:
            raise ValueError(
                f"a sea of tp_s = {sea.tp_s:g} s at {speed_kn:g} kn over a {period_s:g}-s record needs {omega.size} "
                f"wave components, more than {bounds.MAX_WAVE_COMPONENTS}: use a longer tp_s or a shorter "
                f"episode (max_duration_seconds)")
        components = WaveComponents(omega, amplitude, np.zeros(omega.size), period_s)
        sigmas = (passive_sigmas if nominal else passive_sigmas.__wrapped__)(dyn.model, sea)
        trough_m = trough_depth_ratio * sea.hs_m
    else:
        sea = None
        components = regular_components(*waves)
        sigmas = regular_sigmas(dyn.model, components.omega_rad_s[0], components.amplitude_m[0])
        trough_m = components.amplitude_m[0]
    cushion_height_m = dyn.model.craft.cushion_height_m
    clearance_m = cushion_height_m - trough_m
    if clearance_m <= 0:
        raise ValueError(
            f"waves too high for the cushion: the trough depth (trough_depth_ratio x hs_m, or wave_height_m / 2 "
            f"of a regular wave) must stay below the cushion height {cushion_height_m} m, got {trough_m:.3f} m"
        )
    transfer = wave_transfer(dyn.model, dyn.discrete, components.omega_rad_s)
    for array in (*vars(transfer).values(), components.omega_rad_s, components.amplitude_m, components.phase_rad):
        array.setflags(write=False)  # shared by every episode of this setup
    return EpisodeSetup(speed_kn, condition, dyn, sea, components, transfer, normalising_std(sigmas),
                        float(clearance_m), parameters)


def _draw(rng: np.random.Generator, choices: tuple):
    return choices[int(rng.integers(len(choices)))] if len(choices) > 1 else choices[0]


def _sea(settings: EnvSettings, rng: np.random.Generator, opts: dict) -> Sea:
    spectrum = one_of("spectrum", opts.get("spectrum", settings.spectrum), SPECTRA)
    if "hs_m" in opts or "tp_s" in opts:
        if "sea_state" in opts:
            raise ValueError("give either sea_state or hs_m/tp_s, not both")
        if not ("hs_m" in opts and "tp_s" in opts):
            raise ValueError("hs_m and tp_s go together")
        return Sea(opts["hs_m"], opts["tp_s"], spectrum)
    number = opts.get("sea_state", _draw(rng, settings.sea_states))
    return _sea_state(number, spectrum)


_sea_state = lru_cache(maxsize=32)(sea_state)
