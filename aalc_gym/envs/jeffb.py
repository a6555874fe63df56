"""The JEFF(B) ride-control environment."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..actuators import Actuators
from ..constants import GRAVITY_M_S2, knots_to_m_s
from ..craft import CONDITIONS
from ..derivatives import SPEED_RANGE_KN, check_speed
from ..presets import SEA_STATES, sea_state
from ..sea import irregular_components, regular_components, wave_record
from ..waves import SPECTRA, Sea
from .dynamics import craft_dynamics, passive_sigmas, regular_sigmas

OBS_BOUND = 10.0
"""Observations are scaled so that typical values are O(1) and clipped to [-OBS_BOUND, OBS_BOUND]."""

HEAVE_SCALE_M = 0.5
PITCH_SCALE_RAD = 0.05
HEAVE_RATE_SCALE_M_S = 1.0
PITCH_RATE_SCALE_RAD_S = 0.2
REL_BOW_SCALE_M = 1.0
REFERENCE_SPEED_KN = 40.0

RESET_OPTIONS = ("speed_kn", "sea_state", "hs_m", "tp_s", "spectrum", "condition", "waves", "wave_height_m",
                 "wavelength_m")


class JeffBEnv(gym.Env):
    """
    ## Description

    Active ride control of the JEFF(B) air cushion landing craft (the prototype of the Navy's LCAC)
    running on cushion in irregular head seas. The craft's pitch-heave dynamics are the linear,
    derivative-based model of the DTNSRDC towing-tank tests (Table 1 of the paper), with the wave
    excitation and calibration of :mod:`aalc_gym.presets`, discretised exactly at `dt_s`. The agent
    modulates the pressures of the cushion compartments (four on JEFF(B): fore/aft x port/starboard) to
    keep the bow's hard structure clear of the water and the ride smooth.

    ## Action Space

    `Box(-1, 1, (n_compartments,), float32)`: the pressure command of each compartment as a fraction of
    `dp_max = max_pressure_ratio * p_0` (p_0 = m g / A_c, about 4.5 kPa). Order: fore-port,
    fore-starboard, aft-port, aft-starboard (4); fore, aft (2); cushion (1). Each pressure follows its
    command through a first-order lag of `actuator_time_constant_s`. Out-of-range actions are clipped to
    [-1, 1]; NaN or infinite actions and actions of the wrong shape raise ValueError.

    ## Observation Space

    `Box(-10, 10, (n_compartments + 7,), float32)`: what a ride-control system measures, each divided by
    a fixed scale and clipped to [-10, 10]. Signs: heave and accelerations positive down, pitch bow-up.

    | Num | Observation | Unit | Scale | Min | Max |
    |-----|-------------|------|-------|-----|-----|
    | 0 | heave h of the reference point (inertial unit) | m | 0.5 | -10 | 10 |
    | 1 | pitch angle theta (inertial unit) | rad | 0.05 | -10 | 10 |
    | 2 | heave rate dh/dt | m/s | 1.0 | -10 | 10 |
    | 3 | pitch rate dtheta/dt | rad/s | 0.2 | -10 | 10 |
    | 4 .. 3+n | compartment pressure change dp_i (transducers) | Pa | dp_max | -10 | 10 |
    | 4+n | bow vertical acceleration a_B (accelerometer) | m/s^2 | g | -10 | 10 |
    | 5+n | relative bow motion s (bow wave probe) | m | 1.0 | -10 | 10 |
    | 6+n | craft speed | kn | 40 | -10 | 10 |

    ## Rewards

    With a_B and s normalised by the passive craft's standard deviations sigma_a, sigma_s at the
    episode's speed, condition and sea (frequency domain), and u the clipped action:

        r = -(w_a (a_B / sigma_a)^2 + w_s (s / sigma_s)^2) / (w_a + w_s) - w_u mean(u^2) - w_c contact

    so the passive craft scores about -1 per step and -0.5 means half the passive cost. Bow contact
    occurs when the relative bow motion uses up the clearance: s > H_c - (wave height / 2), the craft
    settling so that its hard structure rides its cushion height H_c above the wave troughs (paper,
    Figs. 14-15; the significant trough Hs/2 in irregular seas). Waves with height/2 >= H_c are refused.

    ## Starting State

    The passive craft's steady-state response to the episode's waves at t = 0, with all compartment
    pressures at their design value (dp = 0): there is no start-up transient.

    ## Episode End

    The linear model has no failure state, so the episode never terminates; it is truncated after
    `max_duration_seconds` of sea time (default 60 s, 1200 steps at dt = 0.05 s). Contacts are penalised
    and counted, not terminal.

    ## Arguments

    ```python
    import gymnasium as gym
    import aalc_gym

    env = gym.make("aalc_gym/JeffB-v0")  # 40 kn, sea state 2, design condition
    env = gym.make("aalc_gym/JeffBRandom-v0")  # speed 25-50 kn, sea states 2-4
    env = gym.make("aalc_gym/JeffB-v0", speed_kn=30.0, sea_state=4, n_compartments=2)
    obs, info = env.reset(seed=0, options={"speed_kn": 35.0, "hs_m": 1.2, "tp_s": 8.0})
    obs, info = env.reset(options={"waves": "regular", "wave_height_m": 0.7, "wavelength_m": 49.1})
    ```

    * `speed_kn`: craft speed (kn, 25-50), or a `(low, high)` range drawn uniformly at each reset.
    * `sea_state`: 2, 3 or 4 (presets of :data:`aalc_gym.presets.SEA_STATES`), or a tuple to draw from.
    * `condition`: Table 2 loading condition (`design`, `lcg_fwd_5pct`, `overweight`) or a tuple.
    * `spectrum`: `bretschneider` or `jonswap`; `n_wave_components`: components per realisation.
    * `n_compartments` (1, 2, 4), `max_pressure_ratio` (dp_max / p_0), `actuator_time_constant_s`,
      `rate_limit_pa_s` (limit on the command's rate of change; inf = none).
    * `dt_s`: control step (s); `max_duration_seconds`: episode length (s).
    * `accel_weight`, `motion_weight`, `effort_weight`, `contact_penalty`: reward weights w_a, w_s, w_u, w_c.
    * `render_mode`: `None` or `"rgb_array"` (side view: craft, skirt, wave profile, bow clearance).

    `reset(options=...)` overrides for one episode: `speed_kn`, `sea_state` or `hs_m`/`tp_s`, `spectrum`,
    `condition`, and `waves="regular"` with `wave_height_m` and `wavelength_m`.

    ## Version History

    * v0: initial release.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(
        self,
        speed_kn: float | tuple[float, float] = 40.0,
        sea_state: int | tuple[int, ...] = 2,
        condition: str | tuple[str, ...] = "design",
        spectrum: str = "bretschneider",
        n_compartments: int = 4,
        max_pressure_ratio: float = 0.2,
        actuator_time_constant_s: float = 0.1,
        rate_limit_pa_s: float = math.inf,
        dt_s: float = 0.05,
        max_duration_seconds: float = 60.0,
        accel_weight: float = 1.0,
        motion_weight: float = 1.0,
        effort_weight: float = 0.01,
        contact_penalty: float = 1.0,
        n_wave_components: int = 200,
        render_mode: str | None = None,
    ):
        self.speed_range_kn = _speed_range(speed_kn)
        self.sea_states = _choices("sea_state", sea_state, tuple(SEA_STATES))
        self.conditions = _choices("condition", condition, CONDITIONS)
        self.spectrum = _one_of("spectrum", spectrum, SPECTRA)
        self.actuators = Actuators(n_compartments, max_pressure_ratio, actuator_time_constant_s, rate_limit_pa_s)
        if not (dt_s > 0 and max_duration_seconds >= dt_s):
            raise ValueError(f"need dt_s > 0 and max_duration_seconds >= dt_s, got {dt_s!r}, {max_duration_seconds!r}")
        self.dt_s = float(dt_s)
        self.max_steps = int(round(max_duration_seconds / dt_s))
        weights = (accel_weight, motion_weight, effort_weight, contact_penalty)
        if min(weights) < 0 or accel_weight + motion_weight <= 0:
            raise ValueError(f"reward weights must be >= 0 with accel_weight + motion_weight > 0, got {weights}")
        self.accel_weight, self.motion_weight, self.effort_weight, self.contact_penalty = map(float, weights)
        if int(n_wave_components) < 1:
            raise ValueError(f"n_wave_components must be >= 1, got {n_wave_components!r}")
        self.n_wave_components = int(n_wave_components)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not supported; valid: None, 'rgb_array'")
        self.render_mode = render_mode

        n = n_compartments
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (n + 7,), np.float32)
        self._obs = np.zeros(n + 7)
        self._dyn = None

    # -- episode set-up -------------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        opts = dict(options or {})
        unknown = set(opts) - set(RESET_OPTIONS)
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; valid options: {', '.join(RESET_OPTIONS)}")
        rng = self.np_random
        speed_kn = check_speed(opts.get("speed_kn", rng.uniform(*self.speed_range_kn)))
        condition = _one_of("condition", opts.get("condition", self._draw(self.conditions)), CONDITIONS)
        dyn = craft_dynamics(speed_kn, condition, self.actuators, self.dt_s)
        model = dyn.model

        kind = opts.get("waves", "irregular")
        if kind == "regular":
            waves = regular_components(float(opts.get("wave_height_m", 0.70)), float(opts.get("wavelength_m", 49.1)))
            sigma_a, sigma_s = regular_sigmas(model, waves.omega_rad_s[0], waves.amplitude_m[0])
            clearance = model.craft.cushion_height_m - waves.amplitude_m[0]
            self.sea = None
        elif kind == "irregular":
            self.sea = self._sea(opts)
            waves = irregular_components(self.sea, rng, self.n_wave_components)
            sigma_a, sigma_s = passive_sigmas(model, self.sea)
            clearance = model.craft.cushion_height_m - self.sea.hs_m / 2
        else:
            raise ValueError(f"unknown waves {kind!r}; valid: 'irregular', 'regular'")
        if clearance <= 0:
            raise ValueError(
                f"waves too high for the cushion: half the wave height must stay below the cushion height "
                f"{model.craft.cushion_height_m} m, got {model.craft.cushion_height_m - clearance:.3f} m"
            )

        record = wave_record(model, dyn.discrete, waves, self.max_steps)
        self._dyn, self.waves, self.speed_kn, self.condition = dyn, waves, speed_kn, condition
        self._phi, self._gamma = dyn.discrete.phi, dyn.discrete.gamma
        self._increment = record.state_increment
        self._accel_wave = record.bow_accel_m_s2
        self._bow_wave = record.bow_elevation_m
        self._x = record.initial_state.copy()
        total = self.accel_weight + self.motion_weight
        self._accel_cost = self.accel_weight / total / sigma_a**2
        self._motion_cost = self.motion_weight / total / sigma_s**2
        self._effort_cost = self.effort_weight / self.actuators.n_compartments
        self.passive_std = (sigma_a, sigma_s)  # passive bow accel (m/s^2) and rel. bow motion (m) std
        self.clearance_m = float(clearance)
        self._bow_x = model.craft.bow_x_m
        self._command = np.zeros(self.actuators.n_compartments)
        self._rate_step = self.actuators.rate_limit_pa_s * self.dt_s / dyn.max_pressure_pa
        self._k = 0
        n = self.actuators.n_compartments
        self._scale = np.concatenate([
            [1 / HEAVE_SCALE_M, 1 / PITCH_SCALE_RAD, 1 / HEAVE_RATE_SCALE_M_S, 1 / PITCH_RATE_SCALE_RAD_S],
            np.full(n, 1 / dyn.max_pressure_pa),
        ])
        self._obs[-1] = speed_kn / REFERENCE_SPEED_KN
        self._outputs()
        info = self._info(False)
        info.update(speed_kn=speed_kn, condition=condition, clearance_m=self.clearance_m,
                    hs_m=None if self.sea is None else self.sea.hs_m,
                    tp_s=None if self.sea is None else self.sea.tp_s)
        return self._observation(), info

    def _draw(self, choices: tuple):
        return choices[int(self.np_random.integers(len(choices)))] if len(choices) > 1 else choices[0]

    def _sea(self, opts: dict) -> Sea:
        spectrum = _one_of("spectrum", opts.get("spectrum", self.spectrum), SPECTRA)
        if "hs_m" in opts or "tp_s" in opts:
            if "sea_state" in opts:
                raise ValueError("give either sea_state or hs_m/tp_s, not both")
            if not ("hs_m" in opts and "tp_s" in opts):
                raise ValueError("hs_m and tp_s go together")
            return Sea(opts["hs_m"], opts["tp_s"], spectrum)
        number = opts.get("sea_state", self._draw(self.sea_states))
        return sea_state(number, spectrum)

    # -- dynamics ------------------------------------------------------------------------------------

    def step(self, action):
        if self._dyn is None:
            raise RuntimeError("call reset() before step()")
        u = np.asarray(action, dtype=np.float64)
        if u.shape != self.action_space.shape:
            raise ValueError(f"action shape {u.shape} != expected {self.action_space.shape}")
        if not np.isfinite(u).all():
            raise ValueError(f"action {u} has NaN or infinite entries; actions must be finite in [-1, 1]")
        u = np.clip(u, -1.0, 1.0)
        if self._rate_step != math.inf:
            u = np.clip(u, self._command - self._rate_step, self._command + self._rate_step)
        self._command = u
        k = self._k
        self._x = self._phi @ self._x + self._gamma @ u + self._increment[k]
        self._k = k = k + 1
        accel, rel = self._outputs()
        contact = rel > self.clearance_m
        reward = -(
            self._accel_cost * accel * accel
            + self._motion_cost * rel * rel
            + self._effort_cost * float(u @ u)
            + self.contact_penalty * contact
        )
        return self._observation(), float(reward), False, k >= self.max_steps, self._info(contact)

    def _outputs(self) -> tuple[float, float]:
        """Bow acceleration (m/s^2) and relative bow motion (m) at the current step; fills the observation."""
        x, k = self._x, self._k
        accel = float(self._dyn.bow_accel @ x + self._accel_wave[k])
        rel = float(x[0] - self._bow_x * x[1] + self._bow_wave[k])
        n = x.size
        self._obs[:n] = x * self._scale
        self._obs[n] = accel / GRAVITY_M_S2
        self._obs[n + 1] = rel / REL_BOW_SCALE_M
        self._accel, self._rel = accel, rel
        return accel, rel

    def _observation(self) -> np.ndarray:
        return np.clip(self._obs, -OBS_BOUND, OBS_BOUND).astype(np.float32)

    def _info(self, contact: bool) -> dict[str, Any]:
        x = self._x
        return {
            "bow_accel_g": self._accel / GRAVITY_M_S2,
            "rel_bow_motion_m": self._rel,
            "heave_m": float(x[0]),
            "pitch_deg": math.degrees(x[1]),
            "contact": bool(contact),
            "time_s": self._k * self.dt_s,
            "pressures_pa": x[4:].copy(),
        }

    # -- rendering -----------------------------------------------------------------------------------

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from .render import side_view

        return side_view(self)

    @property
    def state(self) -> np.ndarray:
        """The continuous state [h (m), theta (rad), dh/dt (m/s), dtheta/dt (rad/s), dp_1..dp_n (Pa)]."""
        return self._x.copy()

    @property
    def dynamics(self):
        """The episode's :class:`~aalc_gym.envs.dynamics.CraftDynamics` (model, actuators, discrete model)."""
        return self._dyn

    def wave_elevation(self, x_m) -> np.ndarray:
        """Wave elevation (m, up) at positions ``x_m`` (m, forward of the reference point) now."""
        return self.waves.elevation(x_m, self._k * self.dt_s, knots_to_m_s(self.speed_kn))


def _speed_range(speed_kn) -> tuple[float, float]:
    lo, hi = (speed_kn, speed_kn) if np.isscalar(speed_kn) else tuple(speed_kn)
    lo, hi = check_speed(lo), check_speed(hi)
    if lo > hi:
        raise ValueError(f"speed range ({lo}, {hi}) kn is empty; valid speeds: {SPEED_RANGE_KN} kn")
    return lo, hi


def _choices(name: str, value, valid: tuple) -> tuple:
    values = tuple(value) if isinstance(value, (tuple, list)) else (value,)
    if not values:
        raise ValueError(f"{name} needs at least one value from {valid}")
    for v in values:
        _one_of(name, v, valid)
    return values


def _one_of(name: str, value, valid: tuple):
    if value not in valid:
        raise ValueError(f"unknown {name} {value!r}; valid values: {', '.join(map(str, valid))}")
    return value



