"""The JEFF(B) ride-control environment."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..constants import knots_to_m_s
from ..realisations import WaveComponents
from ..waves import Sea
from .blas import one_blas_thread
from .control import ControlModel, control_model
from .dynamics import CraftDynamics
from .episode import Episode, draw_episode
from .settings import EnvSettings
from .stepper import BatchStepper
from .task import INFO_ROWS, OBS_BOUND, PRESSURE_ROWS


class JeffBEnv(gym.Env):
    """
    ## Description

    Active ride control of the JEFF(B) air cushion landing craft (the prototype of the Navy's LCAC)
    running on cushion in irregular head seas. The craft's pitch-heave dynamics are the linear,
    derivative-based model of the DTNSRDC towing-tank tests (Table 1 of the paper), with the wave
    excitation and calibration of :mod:`aalc_gym.presets`, discretised exactly at `dt_s`. The agent
    modulates the pressures of the cushion compartments (four on JEFF(B): fore/aft x port/starboard; by
    default commanded as a fore and an aft pair) to keep the bow's hard structure clear of the water and the
    ride smooth.

    Each episode's irregular sea is a fresh random-phase realisation on the harmonics of a record period
    of at least the episode (:mod:`aalc_gym.realisations`), so it never repeats within an episode; its wave inputs
    are synthesised once at the reset by FFT, exactly at the steps. The same seed gives the same waves.
    `gymnasium.make_vec(id, num_envs, vectorization_mode="vector_entry_point")` steps many crafts as one
    batch (:class:`~aalc_gym.envs.vector.JeffBVectorEnv`; sub-env i reproduces this env seeded seed + i).

    ## Action Space

    `Box(-1, 1, (n_compartments,), float32)`: the pressure command of each compartment as a fraction of
    `dp_max = max_pressure_ratio * p_0` (p_0 = m g / A_c, about 4.5 kPa). Order: fore, aft (2, the
    default); fore-port, fore-starboard, aft-port, aft-starboard (4); cushion (1). Each pressure follows its
    command through a first-order lag of `actuator_time_constant_s`. Out-of-range actions are clipped to
    [-1, 1]; NaN or infinite actions and actions of the wrong shape raise ValueError.

    With a vent valve (`actuator="linear"` or `"nonlinear"`, docs/model.md section 8) the action is the valve
    command: zero is the bias opening (exactly the passive craft), -1 the full opening (-dp_max =
    -max_pressure_ratio p_0), and the raise is limited by the fan margin: commands above up/down
    (`valve_up_ratio / max_pressure_ratio`, 0.5 for the presets) saturate, and the applied command changes by
    at most `valve_slew_per_s` dt per step. [-1, 1] is not mapped affinely onto the asymmetric range, so the
    gain per unit action is the ideal actuator's. The linear valve's pressures follow the applied command
    through the lag `valve_time_constant_s`; the orifice valve's follow its nonlinear pneumatics
    (:class:`~aalc_gym.valves.NonlinearValves`), which linearise to the linear valve's.

    The default `n_compartments=2` commands JEFF(B)'s four compartments as a fore and an aft pair (port and
    starboard alike): each pair has half the cushion area at its centroid +-L/4, so the forces, the
    pressures' lag and the effort term are those of the four compartments with equal port and starboard
    commands. With `n_compartments=4` the action has a two-dimensional null space: the pitch-heave model
    does not see port minus starboard (no roll), so those commands move no output and only cost effort
    and actuator range.

    ## Observation Space

    `Box(-10, 10, (n_compartments + 7 + n_c + 2 history_steps + 2 memory_channels,), float32)`: what a
    ride-control system measures, each divided by a fixed scale and clipped to [-10, 10]. Signs: heave and
    accelerations positive down, pitch bow-up, wave elevation up.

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
    | 7+n .. 6+n+n_c | vent valve position `command_i` (n_c = n with `observe_command`, else 0) | action | 1 | -1 | 1 |
    | 7+n+n_c .. 6+n+n_c+H | bow wave elevation eta_B at steps k, k-1, .., k-H+1 | m | 1.0 | -10 | 10 |
    | 7+n+n_c+H .. 6+n+n_c+2H | bow vertical acceleration a_B at steps k, k-1, .., k-H+1 | m/s^2 | g | -10 | 10 |
    | 7+n+n_c+2H .. 6+n+n_c+2H+M | memory of eta_B: its Laguerre filters 1..M `wave_memory_m` | m | 1.0 | -10 | 10 |
    | 7+n+n_c+2H+M .. 6+n+n_c+2H+2M | memory of a_B: its Laguerre filters 1..M `accel_memory_m` | m/s^2 | g | -10 | 10 |

    A vent valve's slew limit makes its position a state: the observation carries it (the linear valve's
    applied command, the orifice valve's position), so that it stays Markov; the orifice valve's pressure is
    already the dp_i channel. With the ideal actuator (the default) there is no such channel. `observe_command`
    overrides that (True: the channel with the ideal actuator too, its last applied command; False: none with a
    valve either), so that a policy runs on another plant in the layout it was trained with.

    The history (`history_steps` H, default 0: none) is what a ride-control computer keeps of its sensors:
    the wave elevation at the bow is the probe's relative bow motion minus the inertial unit's bow motion,
    eta_B = s - (h - x_B theta), and the bow acceleration is the accelerometer's; the newest sample (k) comes
    first. Before the first step the history holds the reset's samples. The memory (`memory_channels` M,
    default 0: none) keeps the same two signals' record far back in M numbers each: the outputs of M discrete
    Laguerre filters of time constant `memory_time_constant_s` (:mod:`aalc_gym.envs.memory`; 16 at 0.3 s reach
    about 10 s back), which start empty at the reset.

    ## Rewards

    With a_B and s normalised by the passive craft's standard deviations sigma_a, sigma_s at the
    episode's speed, condition and sea (frequency domain), and u the clipped action:

        r = -(w_a (a_B / sigma_a)^2 + w_s (s / sigma_s)^2) / (w_a + w_s) - w_u mean(u^2) - w_c contact

    so the passive craft scores about -1 per step and -0.5 means half the passive cost. Each sigma is at least
    its floor, the bow accelerometer's and wave probe's typical noise (0.0075 g, 0.03 m;
    :data:`~aalc_gym.envs.task.STD_FLOOR`; every Table 2 sea's sigmas are 9 times it or more): in calm seas,
    whose passive motions fall below it, the passive craft scores above -1, tending to 0, and a step of full
    commands at least -1e5 at the default weights (the commands' peak gain to a_B and s, against the floor, bounds a
    step from rest at 3e4 on the nominal crafts; full commands reach -2.1e4 at worst on the ids). The reward is
    finite and <= 0 at any accepted sea, the observation in [-10, 10].

    Bow contact occurs when the relative bow motion uses up the clearance: s > H_c - (trough depth), the craft
    settling so that its hard structure rides its cushion height H_c above the wave troughs (paper,
    Figs. 14-15): half the wave height of a regular wave, `trough_depth_ratio` x Hs in an irregular sea
    (default Hs/2, the trough of the significant wave). Waves whose trough depth reaches H_c are refused.

    ## Info

    Every info: `heave_m` (m, down), `pitch_deg` (deg, bow-up), `bow_accel_g` (g, down), `rel_bow_motion_m`
    (m), `pressures_pa` (the compartments' pressure changes, Pa), `contact` (bool) and `time_s` (s). After a
    step, `reward_terms`: the reward's terms `accel`, `motion` (the two normalised motion terms, weighted),
    `effort` and `contact` (-w_c or 0), which add up to the reward. The reset info adds `speed_kn`,
    `condition`, `clearance_m`, `hs_m` and `tp_s` (None for a regular wave), and, when the craft is drawn
    (`model_error_band` > 0) or given (the `model_parameters` option), `model_parameters`: the episode's true
    craft as :meth:`ModelParameters.as_dict() <aalc_gym.parameters.ModelParameters.as_dict>`. The vector env
    gives the same keys as arrays over its sub-envs, with Gymnasium's `_key` masks.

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

    env = gym.make("aalc_gym/JeffB-v1")  # 40 kn, sea state 2, design condition
    env = gym.make("aalc_gym/JeffBRandom-v1")  # speed 25-50 kn, sea states 2-4
    env = gym.make("aalc_gym/JeffBValve-v1")  # 40 kn, sea state 2, the central linear vent valve
    env = gym.make("aalc_gym/JeffBValveRandom-v1")  # its speeds and seas, drawn craft, noisy sensors
    env = gym.make("aalc_gym/JeffBValveNonlinear-v1")  # 40 kn, sea state 2, the central orifice valve
    env = gym.make("aalc_gym/JeffB-v1", speed_kn=30.0, sea_state=4, n_compartments=4)
    obs, info = env.reset(seed=0, options={"speed_kn": 35.0, "hs_m": 1.2, "tp_s": 8.0})
    obs, info = env.reset(options={"waves": "regular", "wave_height_m": 0.7, "wavelength_m": 49.1})
    ```

    * `speed_kn`: craft speed (kn, 25-50), or a `(low, high)` range drawn uniformly at each reset.
    * `sea_state`: 2, 3 or 4 (presets of :data:`aalc_gym.presets.SEA_STATES`), or a tuple to draw from.
    * `condition`: Table 2 loading condition (`design`, `lcg_fwd_5pct`, `overweight`) or a tuple.
    * `spectrum`: `bretschneider` or `jonswap`.
    * `history_steps`: samples of bow wave elevation and acceleration history in the observation (0 = none).
    * `memory_channels`: Laguerre filters of each of those two signals in the observation (0-64, 0 = none);
      `memory_time_constant_s`: their time constant tau (0.01-60 s, default 0.5).
    * `n_compartments` (2 = fore and aft pairs, the default; 4; 1), `max_pressure_ratio` (dp_max / p_0,
      (0, 1]), `actuator_time_constant_s` (0.001-10 s), `rate_limit_pa_s` (limit on the command's rate of
      change, > 0; inf = none).
    * `actuator`: `ideal` (the default: a pressure source, +-dp_max, lag `actuator_time_constant_s`),
      `linear` (a vent valve: lag, asymmetric authority, slew limit) or `nonlinear` (an orifice vent valve);
      docs/model.md section 8. A valve takes its figures from `valve` (`central`, the default, or `slow`:
      :data:`aalc_gym.valves.LINEAR_VALVES`, :data:`aalc_gym.valves.NONLINEAR_VALVES`), overridden by
      `valve_time_constant_s` (tau_p, 0.03-0.3 s; central 0.1, slow 0.2) and `valve_slew_per_s` (the
      command's or valve position's largest rate, dp_max/s, > 0, inf = none; central 10, slow 5); the linear
      valve by `valve_up_ratio` (the largest pressure rise / p_0, in (0, max_pressure_ratio]; 0.1), the
      orifice valve by `valve_bias_share` (share of the lift flow the bias opening vents, 0.05-0.2; 0.1),
      `valve_fan_slope` (the fan characteristic's slope relative to the leak's, 0.5-1.5; 1) and
      `valve_open_area_ratio` (full-open area / bias area, 2-4; 3). The valve's down ratio (linear) or
      small-signal gain (orifice) is `max_pressure_ratio`; `actuator_time_constant_s` and `rate_limit_pa_s`
      are the ideal actuator's only, and a valve argument of another actuator is refused.
    * `observe_command`: whether the observation carries the command path's state `command_i` (see Observation
      Space): None (the default) with a vent valve only; True or False whatever the actuator.
    * `dt_s`: control step (0.001-0.5 s); `max_duration_seconds`: episode length (dt_s to 3600 s, at most
      200 000 steps).
    * `accel_weight`, `motion_weight`, `effort_weight`, `contact_penalty`: reward weights w_a, w_s, w_u, w_c
      (0 to 1e6, w_a + w_s > 0).
    * `trough_depth_ratio`: the irregular-sea trough depth as a fraction of Hs, in [0, 1] (default 0.5: the
      significant wave's trough, as for the paper's regular waves; docs/environment.md shows how the passive
      contact fraction depends on it).
    * `model_error_band`: the true craft's deviation from the nominal model, drawn per episode from the env's
      generator after the other draws (docs/model.md section 11): each Table 1 derivative's factor uniform in
      1 +- band, the mass factor in 1 +- band / 4 and the centre of gravity's shift in +- 2.5 band m (the
      bands of :func:`ModelParameters.draw <aalc_gym.parameters.ModelParameters.draw>` scaled together:
      0.2 gives 0.2, 0.05 and 0.5 m); in [0, 0.4], 0 (the default) = the nominal craft. The true craft's
      dynamics, wave excitation and passive sigmas (the reward's normalisation) drive the episode; the
      control model stays the nominal one (see Control interface).
    * `sensor_noise_scale`: the sensors' bias (drawn per episode) and white noise (per sample), in multiples
      of the typical figures of docs/environment.md (Sensors), on the observation's measured channels h ..
      s and the history made of them; in [0, 10], 0 (the default) = exact. `sensor_delay_steps`: the sensed
      values shown that many steps late (0-20, default 0). The info and the reward stay the truth.
    * `setup_bank`: 0 (the default) draws each episode's speed, condition, sea and craft afresh and builds its
      set-up (discretisation, wave transfers, passive sigmas) at the reset; B in 1-4096 draws them once, the
      set-ups of the B episodes of seeds 0 .. B-1, and each reset picks one of those from the env's generator,
      then draws fresh wave phases and sensor errors. The episodes then come from B set-ups, not from the
      continuous distribution; the resets of a vector env cost little more than the wave synthesis. The JAX
      env's bank (`aalc_gym.envs.jax_env.make_params`) is the same set-ups. Reset options are refused with a
      bank (they would change the set-up).
    * `render_mode`: `None` or `"rgb_array"` (side view: craft, skirt, wave profile, bow clearance).

    Every argument is a keyword; the defaults are the fields of
    :class:`~aalc_gym.envs.settings.EnvSettings`, and an unknown argument is a TypeError listing the valid ones.

    `reset(options=...)` overrides for one episode: `speed_kn`, `condition`, and either irregular waves
    (the default, `waves="irregular"`) with `sea_state` or `hs_m` ((0, 6] m) and `tp_s` (3-20 s), and
    `spectrum`; or `waves="regular"` with `wave_height_m` (> 0 m, default 0.70) and `wavelength_m`
    (10-1000 m, default 49.1; height / length at most 1/7). Options of the other kind of waves are refused.
    `model_parameters`: the episode's true craft, a dict as `ModelParameters.as_dict()` gives (missing keys
    nominal; each factor and shift in its range of :mod:`aalc_gym.parameters`), instead of a drawn one.

    Every numeric argument and option must be a finite real number (not a bool, string or complex) in its
    range, else TypeError or ValueError names it, its value and the range (bounds and their reasons:
    :mod:`aalc_gym.envs.bounds`, docs/environment.md).

    ## Control interface

    `env.unwrapped.control_model()` declares what a ride-control designer is given for the current
    episode (:class:`~aalc_gym.envs.control.ControlModel`): the exactly discretised model (phi, gamma), the
    output rows of the bow acceleration and bow motion, the reward's weights and passive sigmas, the sea,
    the clearance, the observation layout by name and the actuator's command bounds and slew per step.
    `env.unwrapped.state` is the full true state (SI), which a real craft estimates from its inertial unit and
    pressure transducers (for designs that assume perfect state estimation); `env.unwrapped.measured_state`
    is the state as the sensors give it (with `sensor_noise_scale` / `sensor_delay_steps`), for controllers
    run on the sensors. The classical controllers of `agents/` use only these.

    The control model is the NOMINAL craft's (its discrete model, passive model and passive sigmas), whatever
    craft `model_error_band` drew or `model_parameters` gave: a designer knows the nominal model only.
    `control_model(true_plant=True)` gives the episode's true craft's, for bounds and studies of model error;
    it is not for causal controllers. With a vent valve the command bounds and slew are the valve's (for the
    orifice valve, of its position).

    ## Version History

    * v1: passive model v1 (docs/model.md): the wave excitation is the complete relative-motion force
      (C + i omega_e B - omega_e^2 A) x_w through a causal first-order lag (the real-valued attenuation of v0
      is gone); k_yy, x_B, the lag and a scale on the sea-state presets' modal periods are calibrated against
      Table 2 with the paper's statements about the craft held (lightly damped mode at about 3 rad/s, 2 s
      impulse-response period, regular-wave contact onset 0.63-0.77 m at 40 kn, long waves contoured); the
      sea-state presets' Tp follow that calibrated scale (about 6.0 / 6.0 / 7.0 s instead of 7.5 / 7.5 /
      8.8 s); the trough depth of the irregular-sea bow clearance is an argument (`trough_depth_ratio`).
      The default action is the fore and aft pair commands (`n_compartments=2`; v0: the four compartments,
      with a null space); the observation can carry a sensor history (`history_steps`); step infos carry the
      reward's terms (`reward_terms`). Plant realism (new ids, the existing ids unchanged): vent-valve
      actuators (`actuator`, `valve`, `valve_*`) with their positions observed (`observe_command`); the true
      craft drawn per episode (`model_error_band`) or given (`model_parameters`), the control model staying nominal
      (`control_model(true_plant=True)` for the true one); sensor noise, bias and delay
      (`sensor_noise_scale`, `sensor_delay_steps`) and `measured_state`. Ids `JeffBValve-v1`,
      `JeffBValveRandom-v1`, `JeffBValveNonlinear-v1` and `JeffBValveTrain-v1` (`JeffBTrain-v1`'s shape on
      the vent valve, with `JeffBValveRandom-v1`'s drawn craft and noisy sensors).
    * v0: initial release.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, *, render_mode: str | None = None, **kwargs: Any):
        self.settings = EnvSettings.from_arguments(kwargs)
        """The validated settings (:class:`~aalc_gym.envs.settings.EnvSettings`)."""
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not supported; valid: None, 'rgb_array'")
        self.render_mode = render_mode

        self.action_space, self.observation_space = env_spaces(self.settings)
        self._stepper = BatchStepper(self.settings, 1)
        self._episode: Episode | None = None

    # -- episode set-up -------------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        with one_blas_thread():
            e = self._episode = draw_episode(self.settings, self.np_random, options)
            self._stepper.start([e])
        info = self._info(False)
        info.update(e.reset_info())
        return self._stepper.observation()[0], info

    # -- dynamics ------------------------------------------------------------------------------------

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        reward, contact = self._stepper.step_one(action)
        truncated = self._stepper.k >= self.settings.max_steps
        info = self._info(contact)
        info["reward_terms"] = self._stepper.reward_terms()
        return self._stepper.observation()[0], reward, False, truncated, info

    def _info(self, contact: bool) -> dict[str, Any]:
        values = self._stepper.info_values()[:, 0]
        scalars = values.tolist()
        info = {key: scalars[row] for key, row in INFO_ROWS.items()}
        info["pressures_pa"] = values[PRESSURE_ROWS]
        info["contact"] = contact
        info["time_s"] = self.time_s
        return info

    # -- rendering -----------------------------------------------------------------------------------

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from .render import side_view

        return side_view(self)

    @property
    def state(self) -> np.ndarray:
        """The true continuous state [h (m), theta (rad), dh/dt (m/s), dtheta/dt (rad/s), dp_1..dp_n (Pa)]: for
        designs that assume perfect state estimation."""
        return self._stepper.state[0]

    @property
    def measured_state(self) -> np.ndarray:
        """The state as the sensors measure it, with their noise, bias and delay (``sensor_noise_scale``,
        ``sensor_delay_steps``; :attr:`state` without them), SI: for controllers run on the sensors."""
        return self._stepper.measured_state[0]

    @property
    def command(self) -> np.ndarray:
        """The pressure command applied in the last step, clipped and rate-limited (fractions of dp_max)."""
        return self._stepper.command[0]

    @property
    def dt_s(self) -> float:
        """Control step, s."""
        return self.settings.dt_s

    @property
    def max_steps(self) -> int:
        """Steps before the episode is truncated."""
        return self.settings.max_steps

    @property
    def time_s(self) -> float:
        """Sea time since the reset, s."""
        return self._stepper.k * self.settings.dt_s

    def control_model(self, true_plant: bool = False) -> ControlModel:
        """What a ride-control designer is given for the current episode: the discrete model, the output rows,
        the reward's weights and sigmas, the sea and the observation layout (:mod:`aalc_gym.envs.control`), all
        of the NOMINAL craft. ``true_plant=True`` gives the episode's true craft's instead (drawn with
        ``model_error_band`` or given by the ``model_parameters`` option): an oracle for bounds and studies of
        model error, not for a causal controller, whose designer does not know the true plant."""
        if self._episode is None:
            raise RuntimeError("call reset() before control_model()")
        e = self._episode
        return control_model(e.setup if true_plant else e.nominal_setup, self.settings)

    @property
    def dynamics(self) -> CraftDynamics | None:
        """The episode's :class:`~aalc_gym.envs.dynamics.CraftDynamics` (model, actuators, discrete model)."""
        return None if self._episode is None else self._episode.setup.dynamics

    @property
    def episode(self) -> Episode:
        """The current episode (:class:`~aalc_gym.envs.episode.Episode`): its set-up and wave phases."""
        if self._episode is None:
            raise RuntimeError("call reset() first: there is no episode yet")
        return self._episode

    @property
    def speed_kn(self) -> float:
        """The episode's craft speed, kn."""
        return self.episode.setup.speed_kn

    @property
    def sea(self) -> Sea | None:
        """The episode's irregular sea, or None for a regular wave."""
        return self.episode.setup.sea

    @property
    def waves(self) -> WaveComponents:
        """The episode's wave components, with their phases."""
        return self.episode.waves

    @property
    def clearance_m(self) -> float:
        """Relative bow motion at which the bow's hard structure touches the water in this episode, m."""
        return self.episode.setup.clearance_m

    def wave_elevation(self, x_m: float | np.ndarray) -> np.ndarray:
        """Wave elevation (m, up) at positions ``x_m`` (m, forward of the reference point) now."""
        return self.waves.elevation(x_m, self.time_s, knots_to_m_s(self.speed_kn))


def env_spaces(settings: EnvSettings) -> tuple[spaces.Box, spaces.Box]:
    """The action and observation spaces of an env with ``settings``."""
    n = settings.n_compartments
    n_obs = n + 7 + (n if settings.observes_command else 0) + 2 * (settings.history_steps + settings.memory_channels)
    return spaces.Box(-1.0, 1.0, (n,), np.float32), spaces.Box(-OBS_BOUND, OBS_BOUND, (n_obs,), np.float32)
