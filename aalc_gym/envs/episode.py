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
            motion (m) in these waves, from the frequency domain.
        clearance_m: relative bow motion at which the bow's hard structure touches the water, m.
    """

    speed_kn: float
    condition: str
    dynamics: CraftDynamics
    sea: Sea | None
    components: WaveComponents
    transfer: WaveTransfer
    passive_std: tuple[float, float]
    clearance_m: float


@dataclass(frozen=True)
class Episode:
    """An episode: its :class:`EpisodeSetup` and the phases (rad) of its wave components (see :func:`draw_episode`)."""

    setup: EpisodeSetup
    phase_rad: np.ndarray

    @property
    def waves(self) -> WaveComponents:
        return replace(self.setup.components, phase_rad=self.phase_rad)

    def reset_info(self) -> dict[str, Any]:
        """The extra keys of the reset info."""
        s = self.setup
        return {
            "speed_kn": s.speed_kn,
            "condition": s.condition,
            "clearance_m": s.clearance_m,
            "hs_m": None if s.sea is None else s.sea.hs_m,
            "tp_s": None if s.sea is None else s.sea.tp_s,
        }


def draw_episode(settings: EnvSettings, rng: np.random.Generator, options: dict[str, Any] | None) -> Episode:
    """Draw an episode from ``settings`` (speed range,
    sea states, conditions, spectrum, actuators, dt_s, max_steps) and ``rng``, with the reset ``options``:
    speed, condition, sea, then the wave phases, in that order."""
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
    return Episode(setup, phases)


@lru_cache(maxsize=128)
def episode_setup(speed_kn: float, condition: str, waves: Sea | tuple[float, float], actuators: Actuators,
                  dt_s: float, max_steps: int, trough_depth_ratio: float = 0.5) -> EpisodeSetup:
    """The :class:`EpisodeSetup` at ``speed_kn`` (kn) and ``condition`` in ``waves``: an irregular sea, or a regular
    wave's (height m, length m); for ``max_steps`` steps of ``dt_s`` (s). The bow clearance is H_c minus the
    trough depth: ``trough_depth_ratio`` x Hs in an irregular sea, half the height of a regular wave."""
    dyn = craft_dynamics(speed_kn, condition, actuators, dt_s)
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
        sigmas = passive_sigmas(dyn.model, sea)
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
    return EpisodeSetup(speed_kn, condition, dyn, sea, components, transfer, sigmas, float(clearance_m))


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
