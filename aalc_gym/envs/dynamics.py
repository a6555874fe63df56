"""The crafts' dynamics of the environment and their command paths: built with each episode set-up (cached with it at
a fixed speed), not per step."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..actuators import Actuators, CommandPath, IdealActuator
from ..batch_setup import continuous_models, discretise_many
from ..parameters import ModelParameters
from ..responses import PassiveModel
from ..state_space import DiscreteModel
from ..valves import LinearValve, NonlinearValve


@dataclass(frozen=True)
class CraftDynamics:
    """The calibrated passive model at one speed and condition, with actuators, discretised at dt."""

    model: PassiveModel
    actuators: Actuators
    discrete: DiscreteModel
    bow_accel: np.ndarray  # (n_x,): bow acceleration (m/s^2, down) = bow_accel @ x + wave part
    max_pressure_pa: float


def crafts_dynamics(models: list[PassiveModel], actuators: Actuators, dt_s: float,
                    parameters: list[ModelParameters]) -> list[CraftDynamics]:
    """The :class:`CraftDynamics` of each passive model with ``actuators``, its authority scaled by its
    ``parameters``, discretised at ``dt_s`` (s) in one batched matrix exponential
    (:func:`~aalc_gym.batch_setup.discretise_many`)."""
    scaled = [actuators if p.authority_scale == 1 else
              replace(actuators, max_pressure_ratio=actuators.max_pressure_ratio * p.authority_scale)
              for p in parameters]
    conts = continuous_models(models, scaled)
    phi, gamma = discretise_many(conts, dt_s)
    return [CraftDynamics(m, a, DiscreteModel(c, float(dt_s), p, g), c.bow @ c.accel, a.max_pressure_pa(m.craft))
            for m, a, c, p, g in zip(models, scaled, conts, phi, gamma, strict=True)]


def command_slew(dyn: CraftDynamics) -> float:
    """The rate limit of ``dyn``'s actuators per control step, a fraction of dp_max (inf: none)."""
    return dyn.actuators.slew_per_step(dyn.model.craft, dyn.discrete.dt_s)


def command_path(valve: LinearValve | NonlinearValve | None, dynamics: list[CraftDynamics]) -> CommandPath:
    """The command path of crafts with ``dynamics`` (one, or one per craft): the vent ``valve``'s, or the ideal
    actuator's (each craft's rate limit per step)."""
    n_u, dt_s = dynamics[0].actuators.n_compartments, dynamics[0].discrete.dt_s
    if valve is None:
        return IdealActuator(n_u, np.array([command_slew(d) for d in dynamics]))
    return valve.batch(dt_s, n_u)


def regular_sigmas(model: PassiveModel, omega_rad_s: float, amplitude_m: float) -> tuple[float, float]:
    """RMS bow acceleration (m/s^2) and relative bow motion (m) of the passive craft in a regular wave."""
    frf = model.wave_frf(np.array([omega_rad_s]))
    rms = amplitude_m / np.sqrt(2)
    return float(abs(frf.bow_accel[0]) * rms), float(abs(frf.rel_bow_motion[0]) * rms)
