"""One episode's set-up: its speed, loading condition, sea, wave realisation and reward normalisation,
drawn from the env's settings (:class:`~aalc_gym.envs.settings.EnvSettings`) and a random generator.

:class:`~aalc_gym.envs.jeffb.JeffBEnv` draws one per reset; each sub-env of
:class:`~aalc_gym.envs.vector.JeffBVectorEnv` draws its own from its own generator, the same way, so sub-env
i reproduces the single env seeded alike. The sub-envs' set-ups are built together (:func:`draw_episodes`,
:mod:`aalc_gym.batch_setup`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property, lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium.utils import seeding

from ..actuators import Actuators
from ..batch_setup import CraftArrays, bow_sigmas, size_chunks, wave_transfers
from ..constants import knots_to_m_s
from ..craft import CONDITIONS
from ..derivatives import check_speed
from ..parameters import DERIVATIVE_BAND, LCG_BAND_M, MASS_BAND, NOMINAL, ModelParameters
from ..presets import SEA_STATES, passive_model, sea_state
from ..realisations import (
    WaveComponents,
    WaveTransfer,
    harmonic_grid,
    harmonic_grids,
    harmonic_range,
    record_samples,
    regular_components,
)
from ..validation import one_of
from ..waves import SPECTRA, Sea
from . import bounds
from .dynamics import CraftDynamics, crafts_dynamics, regular_sigmas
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
        nominal: the nominal craft's set-up (the cached one of the configuration), or None if ``setup`` is it or
            it is built when first asked for (``design``).
        reports_parameters: whether the reset info reports ``setup.parameters`` (drawn or given).
        sensor_errors: with sensor noise, the episode's standard normals of the measured channels' bias and
            white noise (:func:`~aalc_gym.envs.sensors.draw_sensor_errors`), else None.
        design: for a craft off the nominal one at a speed of its own, what the nominal craft's set-up is built
            from when :attr:`nominal_setup` is first asked for (its :class:`SetupInputs` and the arguments of
            :func:`episode_setups` after them); nothing in the episode's steps needs it.
        bank, bank_index: with the env's ``setup_bank``, the bank and the index of the set-up drawn from it.
    """

    setup: EpisodeSetup
    phase_rad: np.ndarray
    nominal: EpisodeSetup | None = None
    reports_parameters: bool = False
    sensor_errors: np.ndarray | None = None
    design: tuple | None = None
    bank: SetupBank | None = None
    bank_index: int = -1

    @cached_property
    def nominal_setup(self) -> EpisodeSetup:
        """The nominal craft's set-up in the episode's waves: the design model's."""
        if self.nominal is not None:
            return self.nominal
        if self.design is not None:
            inputs, *config = self.design
            return episode_setups([(inputs, NOMINAL)], *config)[0]
        return self.setup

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
    model error or sensor noise are unchanged. :func:`draw_episodes` of one generator."""
    return draw_episodes(settings, [rng], options)[0]


def draw_episodes(settings: EnvSettings, rngs: list[np.random.Generator],
                  options: dict[str, Any] | None) -> list[Episode]:
    """:func:`draw_episode` from each generator, the episodes' set-ups built together.

    A set-up at a fixed speed (one speed, or the ``speed_kn`` option) is the configuration's, cached on its exact
    inputs (:func:`episode_setup`); the set-ups at speeds drawn from a range, and those of drawn or given crafts,
    are each episode's own, built in one batch (:func:`episode_setups`: the same set-up to rounding)."""
    opts = bounds.reset_options(options, tuple(SEA_STATES), CONDITIONS, SPECTRA)
    if settings.setup_bank:
        if opts:
            raise ValueError(f"reset options {sorted(opts)} with setup_bank {settings.setup_bank}: a bank's episodes "
                             f"take their set-ups from it; make the env with setup_bank 0 to set them")
        return setup_bank(settings).draw(settings, rngs)
    cached = "speed_kn" in opts or settings.speed_range_kn[0] == settings.speed_range_kn[1]
    config = settings.actuators, settings.dt_s, settings.max_steps, settings.trough_depth_ratio
    drawn: list[tuple] = []
    for rng in rngs:
        speed_kn = check_speed(opts.get("speed_kn", rng.uniform(*settings.speed_range_kn)))
        condition = one_of("condition", opts.get("condition", _draw(rng, settings.conditions)), CONDITIONS)
        waves: Sea | tuple[float, float]
        if opts.get("waves") == "regular":
            waves = (opts["wave_height_m"], opts["wavelength_m"])
        else:
            waves = _sea(settings, rng, opts)
        setup = episode_setup(speed_kn, condition, waves, *config) if cached else None
        components: WaveComponents | tuple[int, int]  # the harmonics' range, until built below
        if setup is not None:
            components = setup.components
        elif isinstance(waves, Sea):
            components = _harmonics(speed_kn, waves, settings.dt_s, settings.max_steps)
        else:
            components = regular_components(*waves)
        size = components[1] if isinstance(components, tuple) else components.phase_rad.size
        phases = np.zeros(1) if isinstance(waves, tuple) else rng.random(size) * (2 * np.pi)
        parameters: ModelParameters | None = opts.get("model_parameters")
        if parameters is None and settings.model_error_band > 0:
            parameters = ModelParameters.draw(rng, *model_error_bands(settings.model_error_band))
        errors = None
        if settings.sensor_noise_scale > 0:
            errors = draw_sensor_errors(rng, settings.n_compartments + MEASURED_MOTION_CHANNELS, settings.max_steps)
        drawn.append((speed_kn, condition, waves, components, setup, phases, parameters, errors))
    draws = _with_components(drawn, settings.dt_s, settings.max_steps)
    # the set-ups to build: every drawn or given craft's, and the nominal craft's of the uncached draws that sail it
    # (a drawn craft's nominal one is built if its control model is asked for: Episode.design)
    def off_nominal(parameters: ModelParameters | None) -> bool:
        return parameters is not None and not parameters.is_nominal

    todo = [(inputs, p if p is not None and off_nominal(p) else NOMINAL) for inputs, setup, _, p, _ in draws
            if off_nominal(p) or setup is None]
    built = iter(episode_setups(todo, *config))
    episodes = []
    for inputs, setup, phases, parameters, errors in draws:
        true = next(built) if off_nominal(parameters) or setup is None else setup
        nominal = setup if true is not setup else None
        design = (inputs, *config) if setup is None and off_nominal(parameters) else None
        episodes.append(Episode(true, phases, nominal, parameters is not None, errors, design))
    return episodes


@dataclass(frozen=True, eq=False)
class SetupBank:
    """The episodes of seeds 0 .. B-1 of settings with ``setup_bank`` B (drawn as with ``setup_bank`` 0), whose
    set-ups the env's resets draw from (:func:`setup_bank`)."""

    episodes: tuple[Episode, ...]

    def draw(self, settings: EnvSettings, rngs: list[np.random.Generator]) -> list[Episode]:
        """An episode from each generator: the index of its set-up in the bank, then its wave phases and, with
        sensor noise, its sensor errors (the order of :func:`draw_episodes`' draws after the set-up's)."""
        episodes = []
        for rng in rngs:
            index = int(rng.integers(len(self.episodes)))
            e = self.episodes[index]
            phases = rng.random(e.phase_rad.size) * (2 * np.pi)
            errors = None
            if settings.sensor_noise_scale > 0:
                errors = draw_sensor_errors(rng, settings.n_compartments + MEASURED_MOTION_CHANNELS,
                                            settings.max_steps)
            episodes.append(Episode(e.setup, phases, e.nominal, e.reports_parameters, errors, e.design, self, index))
        return episodes


@lru_cache(maxsize=4)
def setup_bank(settings: EnvSettings) -> SetupBank:
    """The :class:`SetupBank` of ``settings`` (its ``setup_bank`` B >= 1): the episodes that
    :func:`draw_episodes` draws from seeds 0 .. B-1 with ``setup_bank`` 0, cached on the settings."""
    rngs = [seeding.np_random(i)[0] for i in range(settings.setup_bank)]
    return SetupBank(tuple(draw_episodes(replace(settings, setup_bank=0), rngs, None)))


@dataclass(frozen=True)
class SetupInputs:
    """What an episode set-up is built from besides the craft: speed (kn), condition, waves (an irregular sea, or
    a regular wave's height and length, m) and the waves' components (phase 0)."""

    speed_kn: float
    condition: str
    waves: Sea | tuple[float, float]
    components: WaveComponents


def wave_components(speed_kn: float, waves: Sea | tuple[float, float], dt_s: float,
                    max_steps: int) -> WaveComponents:
    """The components (phase 0) of ``waves`` met at ``speed_kn`` (kn) over a record of ``max_steps`` steps of
    ``dt_s`` (s): an irregular sea's harmonics of the record period, or a regular wave (height, length m)."""
    if not isinstance(waves, Sea):
        return regular_components(*waves)
    _harmonics(speed_kn, waves, dt_s, max_steps)  # checks their number
    period_s = record_samples(max_steps, dt_s) * dt_s
    omega, amplitude = harmonic_grid(waves, knots_to_m_s(speed_kn), period_s)
    return WaveComponents(omega, amplitude, np.zeros(omega.size), period_s)


def _harmonics(speed_kn: float, sea: Sea, dt_s: float, max_steps: int) -> tuple[int, int]:
    """The first harmonic and the number of harmonics of ``sea``'s components at ``speed_kn`` (kn) over a record of
    ``max_steps`` steps of ``dt_s`` (s) (:func:`~aalc_gym.realisations.harmonic_range`); ValueError if more than
    :data:`~aalc_gym.envs.bounds.MAX_WAVE_COMPONENTS`."""
    period_s = record_samples(max_steps, dt_s) * dt_s
    first, count = harmonic_range(sea, knots_to_m_s(speed_kn), period_s)
    if count > bounds.MAX_WAVE_COMPONENTS:
        raise ValueError(
            f"a sea of tp_s = {sea.tp_s:g} s at {speed_kn:g} kn over a {period_s:g}-s record needs {count} "
            f"wave components, more than {bounds.MAX_WAVE_COMPONENTS}: use a longer tp_s or a shorter "
            f"episode (max_duration_seconds)")
    return first, count


def _with_components(draws: list[tuple], dt_s: float, max_steps: int) -> list[tuple]:
    """``draws`` (speed, condition, waves, components or harmonic range, ...) as (:class:`SetupInputs`, ...), the
    components of the harmonic ranges built for each sea at once (:func:`~aalc_gym.realisations.harmonic_grids`)."""
    period_s = record_samples(max_steps, dt_s) * dt_s
    seas: dict[Sea, list[int]] = {}
    for n, draw in enumerate(draws):
        if isinstance(draw[3], tuple):
            seas.setdefault(draw[2], []).append(n)
    built: dict[int, WaveComponents] = {}
    for sea, members in seas.items():
        first, count = (np.array([draws[n][3][i] for n in members]) for i in range(2))
        speeds = np.array([knots_to_m_s(draws[n][0]) for n in members])
        omega, amplitude = harmonic_grids(sea, speeds, period_s, first, int(count.max()))
        for n, w, a, size in zip(members, omega, amplitude, count.tolist(), strict=True):
            built[n] = WaveComponents(w[:size].copy(), a[:size].copy(), np.zeros(size), period_s)
    return [(SetupInputs(speed, condition, waves, built.get(n, components)), *rest)
            for n, (speed, condition, waves, components, *rest) in enumerate(draws)]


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
    ``parameters``; cached on these exact inputs (an episode's own set-ups come from :func:`episode_setups`)."""
    inputs = SetupInputs(speed_kn, condition, waves, wave_components(speed_kn, waves, dt_s, max_steps))
    return episode_setups([(inputs, parameters)], actuators, dt_s, max_steps, trough_depth_ratio)[0]


TRANSFER_CHUNK = 16
"""Set-ups whose wave transfers are computed together: their working arrays (about 100 kB each) stay in cache."""


def episode_setups(todo: list[tuple[SetupInputs, ModelParameters]], actuators: Actuators, dt_s: float,
                   max_steps: int, trough_depth_ratio: float = 0.5) -> list[EpisodeSetup]:
    """The :class:`EpisodeSetup` of each (inputs, craft) of ``todo``, for ``max_steps`` steps of ``dt_s`` (s), built
    together: one matrix exponential for all discretisations, the passive sigmas of each sea in one batch and
    the wave transfers in batches (:mod:`aalc_gym.batch_setup`). The bow clearance is H_c minus the trough
    depth: ``trough_depth_ratio`` x Hs in an irregular sea, half the height of a regular wave."""
    if not todo:
        return []
    models = [passive_model(i.speed_kn, i.condition, p) for i, p in todo]
    dynamics = crafts_dynamics(models, actuators, dt_s, [p for _, p in todo])
    crafts = CraftArrays.of(models)
    sigmas: list[tuple[float, float]] = [(0.0, 0.0)] * len(todo)
    seas: dict[Sea, list[int]] = {}
    for n, (inputs, _) in enumerate(todo):
        if isinstance(inputs.waves, Sea):
            seas.setdefault(inputs.waves, []).append(n)
        else:
            c = inputs.components
            sigmas[n] = regular_sigmas(models[n], c.omega_rad_s[0], c.amplitude_m[0])
    for sea, members in seas.items():
        for n, sigma in zip(members, bow_sigmas(crafts.rows(np.array(members)), sea).tolist(), strict=True):
            sigmas[n] = (sigma[0], sigma[1])
    transfers: dict[int, WaveTransfer] = {}
    for rows in size_chunks([i.components.omega_rad_s.size for i, _ in todo], TRANSFER_CHUNK):
        components = [todo[n][0].components for n in rows]
        transfers.update(zip(rows.tolist(), _transfers(crafts.rows(rows), [dynamics[n] for n in rows], components,
                                                       dt_s), strict=True))
    setups = []
    for n, (inputs, parameters) in enumerate(todo):
        waves, c, model, transfer = inputs.waves, inputs.components, models[n], transfers[n]
        trough_m = trough_depth_ratio * waves.hs_m if isinstance(waves, Sea) else c.amplitude_m[0]
        clearance_m = model.craft.cushion_height_m - trough_m
        if clearance_m <= 0:
            raise ValueError(
                f"waves too high for the cushion: the trough depth (trough_depth_ratio x hs_m, or wave_height_m "
                f"/ 2 of a regular wave) must stay below the cushion height {model.craft.cushion_height_m} m, "
                f"got {trough_m:.3f} m")
        for array in (*vars(transfer).values(), c.omega_rad_s, c.amplitude_m, c.phase_rad):
            array.setflags(write=False)  # shared by every episode of this setup
        setups.append(EpisodeSetup(inputs.speed_kn, inputs.condition, dynamics[n],
                                   waves if isinstance(waves, Sea) else None, c, transfer,
                                   normalising_std(sigmas[n]),
                                   float(clearance_m), parameters))
    return setups


def _transfers(crafts: CraftArrays, dynamics: list[CraftDynamics], components: list[WaveComponents],
               dt_s: float) -> list[WaveTransfer]:
    """The :class:`~aalc_gym.realisations.WaveTransfer` of each craft's components, computed on the components
    padded to the longest (with the first one's frequency)."""
    sizes = [c.omega_rad_s.size for c in components]
    omega = np.empty((len(sizes), max(sizes)))
    for row, c in zip(omega, components, strict=True):
        row[: c.omega_rad_s.size] = c.omega_rad_s
        row[c.omega_rad_s.size :] = c.omega_rad_s[0]
    phi = np.stack([d.discrete.phi for d in dynamics])
    accel_w = np.stack([d.discrete.continuous.accel_w for d in dynamics])
    we, channels, initial = wave_transfers(crafts, phi, accel_w, dt_s, omega)
    return [WaveTransfer(we[n, :size].copy(), channels[n, :size].copy(), initial[n, :size].copy())
            for n, size in enumerate(sizes)]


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
