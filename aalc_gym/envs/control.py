"""What the environment declares to a ride-control designer: :class:`ControlModel`.

A classical controller is designed from the craft model and the cost, not from the simulator's internals.
:meth:`JeffBEnv.control_model() <aalc_gym.envs.jeffb.JeffBEnv.control_model>` returns, for the episode the
env was last reset to, the exactly discretised model, the output rows of the bow quantities, the reward's
weights and normalising sigmas, the sea the episode was drawn from, the observation layout by name and the
actuator's command bounds and slew per step.
The full state, which a real craft would estimate from its inertial unit and pressure transducers, is the
documented property :attr:`JeffBEnv.state <aalc_gym.envs.jeffb.JeffBEnv.state>`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..responses import PassiveModel
from ..state_space import DiscreteModel
from ..valves import NonlinearValve
from ..waves import Sea
from .dynamics import command_path
from .episode import EpisodeSetup
from .sensors import noise_std
from .task import (
    OUTPUT_SCALE,
    REFERENCE_SPEED_KN,
    REL_BOW_SCALE_M,
    RewardWeights,
    observation_index,
    observation_scale,
    output_matrix,
)

if TYPE_CHECKING:
    from .settings import EnvSettings


@dataclass(frozen=True)
class ControlModel:
    """The design model of one episode.

    Attributes:
        discrete: x_{k+1} = phi x_k + gamma u_k + d_k at the control step, x = [h (m), theta (rad), dh/dt (m/s),
            dtheta/dt (rad/s), dp_1..dp_n (Pa)], u the applied command (fractions of dp_max), d_k the waves'
            increment.
        passive: the passive craft at the episode's speed and condition (its wave FRFs, for wave models).
        sea: the irregular sea of the episode, or None for a regular wave.
        output_rows: (2, n_x): bow acceleration a_B (m/s^2, down) and bow motion h_B = h - x_B theta (m, down)
            from the state; the measured a_B adds a wave part, and the relative bow motion is s = h_B + eta_B
            with eta_B the wave elevation at the bow (m, up).
        weights: the reward's weights.
        passive_std: the passive craft's standard deviations of a_B (m/s^2) and s (m) in the episode's waves,
            each at least its floor (:data:`~aalc_gym.envs.task.STD_FLOOR`), which normalise the reward's motion
            terms.
        clearance_m: relative bow motion at which the bow's hard structure touches the water, m.
        max_steps: steps before the episode is truncated.
        observation_index: index of each named channel in the observation.
        observation_scale: (n_obs,) the observation is the measured value (SI, speed in kn) times this,
            clipped to the observation bounds.
        command_lower, command_upper: (n,) the bounds of the applied command u (the actuator clips to them; for
            the orifice vent valve, of its position, whose small-signal gain is u's).
        command_slew_per_step: the largest change of u per step (the rate limit; inf: none).
        linearised: True if the plant is not linear in the command (the orifice vent valve) and ``discrete`` is
            its linearisation about the bias opening; False if ``discrete`` steps the plant exactly.
        sensor_noise_scale: the measured channels' white noise, in multiples of their documented figures
            (:data:`~aalc_gym.envs.sensors.TYPICAL_NOISE`; 0: exact sensors).
    """

    discrete: DiscreteModel
    passive: PassiveModel
    sea: Sea | None
    output_rows: np.ndarray
    weights: RewardWeights
    passive_std: tuple[float, float]
    clearance_m: float
    max_steps: int
    observation_index: dict[str, int]
    observation_scale: np.ndarray
    command_lower: np.ndarray
    command_upper: np.ndarray
    command_slew_per_step: float
    linearised: bool = False
    sensor_noise_scale: float = 0.0

    @property
    def dt_s(self) -> float:
        """Control step, s."""
        return self.discrete.dt_s

    @property
    def n_compartments(self) -> int:
        return self.discrete.gamma.shape[1]

    @property
    def probe_noise_m2(self) -> float:
        """The white-noise variance per sample (m^2) of the wave elevation at the bow as read from the measured
        channels, eta_B = s - h_B(x): the probe's noise plus that of the bow motion from the measured heave and
        pitch."""
        std = noise_std(self.n_compartments, self.sensor_noise_scale)[0]
        n_x = self.output_rows.shape[1]
        return float(std[-1] ** 2 + np.sum((self.output_rows[1] * std[:n_x]) ** 2))

    def cost_rows(self) -> tuple[np.ndarray, np.ndarray, float]:
        """The reward's quadratic part as least-squares rows.

        Returns the rows (2, n_x) giving [sqrt(w_a / W) a_B / sigma_a, sqrt(w_s / W) h_B / sigma_s] from the
        state (W = w_a + w_s), the two scale factors (2,) that apply to the wave parts of a_B (m/s^2) and s (m),
        and the effort weight per compartment, w_u / n: per step, the cost is |rows x + scale * wave|^2 +
        (w_u / n) |u|^2.
        """
        scale = np.sqrt(self.weights.output_shares()) / np.array(self.passive_std)
        return scale[:, None] * self.output_rows, scale, self.weights.effort / self.n_compartments


def control_model(setup: EpisodeSetup, settings: EnvSettings) -> ControlModel:
    """The :class:`ControlModel` of an episode's ``setup`` in an env with ``settings`` (its reward weights,
    episode length, command path and observation layout)."""
    dyn = setup.dynamics
    rows = output_matrix(dyn)
    n, history_steps, memory = dyn.actuators.n_compartments, settings.history_steps, settings.memory_channels
    commands = np.ones(n if settings.observes_command else 0)
    signals = [1 / REL_BOW_SCALE_M, OUTPUT_SCALE[0, 0]]  # eta_B (m) and a_B (m/s^2) in the history and memory
    scale = np.concatenate([observation_scale(dyn), OUTPUT_SCALE[:, 0], [1 / REFERENCE_SPEED_KN], commands,
                            np.repeat(signals, history_steps), np.repeat(signals, memory)])
    actuator = command_path(settings.valve_model, [dyn])  # the stepper's
    return ControlModel(dyn.discrete, dyn.model, setup.sea, rows, settings.weights, setup.passive_std,
                        setup.clearance_m, settings.max_steps,
                        observation_index(n, history_steps, settings.observes_command, memory), scale, actuator.lower,
                        actuator.upper, float(actuator.slew_per_step[0]),
                        linearised=isinstance(settings.valve_model, NonlinearValve),
                        sensor_noise_scale=settings.sensor_noise_scale)
