"""The ride-control task on top of the stepper: what is observed (channels, scales, bound), the reward and its
terms, and the info keys (the env's manual gives the tables).

:class:`~aalc_gym.envs.stepper.BatchStepper` holds the state as it is observed, so the observation's scales
enter its step matrix; everything it rewards comes from here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..constants import GRAVITY_M_S2
from .dynamics import CraftDynamics
from .sensors import TYPICAL_NOISE

OBS_BOUND = 10.0
"""Observations are scaled so that typical values are O(1) and clipped to [-OBS_BOUND, OBS_BOUND]."""

HEAVE_SCALE_M = 0.5
PITCH_SCALE_RAD = 0.05
HEAVE_RATE_SCALE_M_S = 1.0
PITCH_RATE_SCALE_RAD_S = 0.2
REL_BOW_SCALE_M = 1.0
REFERENCE_SPEED_KN = 40.0

N_MOTION_STATES = 4
"""Heave, pitch and their rates lead the state; the compartment pressures follow."""

INFO_ROWS = {"bow_accel_g": -2, "rel_bow_motion_m": -1, "heave_m": 0, "pitch_deg": 1}
"""Rows of :meth:`BatchStepper.info_values` holding the scalar info keys; ``pressures_pa`` holds the rows
:data:`PRESSURE_ROWS`, and the info adds ``contact`` and ``time_s`` (and, after a step, ``reward_terms``)."""

PRESSURE_ROWS = slice(N_MOTION_STATES, -2)

REWARD_TERMS = ("accel", "motion", "effort", "contact")
"""The reward's terms, in ``info["reward_terms"]``: -w_a/W (a_B/sigma_a)^2, -w_s/W (s/sigma_s)^2,
-w_u mean(u^2) and -w_c if the bow touched the water (W = w_a + w_s). They add up to the reward."""


STD_FLOOR = (TYPICAL_NOISE["bow_accel_m_s2"][0], TYPICAL_NOISE["rel_bow_motion_m"][0])
"""The least normalising sigmas of a_B (m/s^2) and s (m): the bow accelerometer's and the bow wave probe's
typical white noise (0.0075 g, 0.03 m; :data:`~aalc_gym.envs.sensors.TYPICAL_NOISE`), the smallest motion the
craft's own sensors resolve. In calm seas, whose passive motions fall below it, the ride is measured against
this instead of against a vanishing passive motion; every Table 2 sea's passive sigmas are far above it (at
least 1.9 m/s^2 and 0.27 m over 25-50 kn and the three loading conditions)."""


def normalising_std(passive_std: tuple[float, float]) -> tuple[float, float]:
    """The reward's normalising sigmas of a_B (m/s^2) and s (m): the passive craft's ``passive_std``, each at
    least its :data:`STD_FLOOR`."""
    return max(float(passive_std[0]), STD_FLOOR[0]), max(float(passive_std[1]), STD_FLOOR[1])


@dataclass(frozen=True)
class RewardWeights:
    """The reward's weights (dimensionless): bow acceleration w_a, relative bow motion w_s, effort w_u and the
    contact penalty w_c (the env's manual gives the reward)."""

    accel: float
    motion: float
    effort: float
    contact: float

    def output_shares(self) -> tuple[float, float]:
        """w_a / W and w_s / W (W = w_a + w_s): the weights of the two normalised motion terms."""
        total = self.accel + self.motion
        return self.accel / total, self.motion / total


def observation_index(n_compartments: int, history_steps: int = 0, commands: bool = False,
                      memory_channels: int = 0) -> dict[str, int]:
    """Index of each observation channel by name; with ``commands`` (a vent valve) the valve positions
    ``command_1``.. follow the speed; the history's samples j steps ago are ``wave_elevation_j`` and
    ``bow_accel_j``, j = 0..history_steps-1; the memory's channels (:mod:`aalc_gym.envs.memory`) are
    ``wave_memory_m`` and ``accel_memory_m``, m = 0..memory_channels-1."""
    names = ["heave", "pitch", "heave_rate", "pitch_rate"]
    names += [f"pressure_{i + 1}" for i in range(n_compartments)]
    names += ["bow_accel", "rel_bow_motion", "speed"]
    names += [f"command_{i + 1}" for i in range(n_compartments if commands else 0)]
    names += [f"wave_elevation_{j}" for j in range(history_steps)]
    names += [f"bow_accel_{j}" for j in range(history_steps)]
    names += [f"wave_memory_{m}" for m in range(memory_channels)]
    names += [f"accel_memory_{m}" for m in range(memory_channels)]
    return {name: i for i, name in enumerate(names)}


def observation_scale(dyn: CraftDynamics) -> np.ndarray:
    """D: the observation's scale of each state [h, theta, dh/dt, dtheta/dt, dp_1..dp_n] (SI units)."""
    n_u = dyn.actuators.n_compartments
    return np.concatenate([[1 / HEAVE_SCALE_M, 1 / PITCH_SCALE_RAD, 1 / HEAVE_RATE_SCALE_M_S,
                            1 / PITCH_RATE_SCALE_RAD_S], np.full(n_u, 1 / dyn.max_pressure_pa)])


OUTPUT_SCALE = np.array([[1 / GRAVITY_M_S2], [1 / REL_BOW_SCALE_M]])
"""Y: the observation's scale of the outputs [a_B (m/s^2), s (m)]."""


def output_matrix(dyn: CraftDynamics) -> np.ndarray:
    """C (2, n_x): the outputs [a_B (m/s^2), s (m)] = C x + w of the state x (SI)."""
    c = np.zeros((2, dyn.bow_accel.size))
    c[0] = dyn.bow_accel
    c[1, :2] = dyn.discrete.continuous.bow  # s = h - x_B theta + eta_B
    return c


@dataclass(frozen=True)
class RewardCoefficients:
    """The reward as coefficients of the observed outputs and the command, for N crafts.

    Attributes:
        output: (2, N), per (a_B / g)^2 and (s / s_ref)^2 (the outputs as observed), <= 0.
        effort: (1, n_u), per u_i^2 (subtracted).
        contact: the penalty of a step with bow contact (subtracted).
    """

    output: np.ndarray
    effort: np.ndarray
    contact: float


def reward_coefficients(weights: RewardWeights, passive_std: np.ndarray, n_u: int) -> RewardCoefficients:
    """The :class:`RewardCoefficients` of ``weights`` for crafts whose passive standard deviations of a_B (m/s^2)
    and s (m) are the columns of ``passive_std`` (2, N)."""
    shares = np.array(weights.output_shares())[:, None]
    return RewardCoefficients(-shares / OUTPUT_SCALE**2 / passive_std**2, np.full((1, n_u), weights.effort / n_u),
                              weights.contact)


def reward_terms(contact_penalty: float, motion: Sequence[Any], effort: Any, contact: Any) -> dict[str, Any]:
    """The reward's :data:`REWARD_TERMS`, each (N,), from a step's two weighted motion terms ``motion``, rows
    (N,) (:attr:`RewardCoefficients.output` times the squared outputs), its ``effort`` (N,) and ``contact``
    flags (N,); each a float for floats (one craft's step)."""
    return {"accel": motion[0], "motion": motion[1], "effort": -effort,
            "contact": contact * -contact_penalty}
