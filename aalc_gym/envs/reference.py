"""The causal reference of an episode (docs/model.md section 12): the best stationary cost a causal controller
could reach on the env's measured channels at their documented white noise, unconstrained, beside the
non-causal optimum.

The measured channels are the observation's first rows [h, theta, dh/dt, dtheta/dt, dp_1..dp_n, a_B, s]
(:mod:`aalc_gym.envs.sensors`); the rest of the observation adds no wave information (the speed; the valve
positions, the controller's own commands; the history, made of the same channels).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import causal
from ..causal_sensors import Sensors, sensor_optimum, state_sensors
from ..validation import real
from .control import ControlModel
from .sensors import MAX_NOISE_SCALE, MEASURED_MOTION_CHANNELS, noise_std


@dataclass(frozen=True)
class CausalReference:
    """The reference figures of one condition and plant, in the cost J of :mod:`aalc_gym.causal` (minus the
    reward's quadratic part per step; divide by ``passive_cost`` for the comparison's passive = 1).

    Attributes:
        cost: the unconstrained causal optimum on every measured channel at the noise floor.
        sensor_noncausal_cost: the best law on the same channels at the same noise measured over all time (past
            and future).
        noncausal_cost: the unconstrained optimum of a controller that knows every wave in advance (the
            clairvoyant bound's counterpart without the actuator's limits).
        passive_cost: J of the passive craft (about 1).
        noise_scale: the noise floor, in multiples of the sensors' documented white noise.
        noise_std: (n_x + 2,) the white noise's std per channel at that floor, SI.
        channels: the measured channels' names (the observation's).
    """

    cost: float
    sensor_noncausal_cost: float
    noncausal_cost: float
    passive_cost: float
    noise_scale: float
    noise_std: np.ndarray
    channels: tuple[str, ...]

    @property
    def relative_cost(self) -> float:
        """``cost`` on the comparison's scale, passive = 1 (``cost / passive_cost``)."""
        return self.cost / self.passive_cost

    def lower_bound(self, clairvoyant_cost: float) -> float:
        """The lower bound on a causal controller's cost within the actuator's limits, passive = 1: the larger
        of ``clairvoyant_cost`` (the clairvoyant bound's quadratic cost, passive = 1: it includes the limits but
        knows the future) and :attr:`relative_cost` (causal, but without the limits); each bounds it alone.
        Stationary: for long episodes (an episode's end lets a finite-horizon plan spend what follows it)."""
        clairvoyant_cost = real("clairvoyant_cost", clairvoyant_cost, 0.0, np.inf)
        return max(clairvoyant_cost, self.relative_cost)


def measured_sensors(model: ControlModel, noise_scale: float = 1.0) -> Sensors:
    """The env's measured channels of ``model`` with ``noise_scale`` times their documented white noise."""
    n, index = model.n_compartments, model.observation_index
    measured = (name for name, i in index.items() if i < n + MEASURED_MOTION_CHANNELS)  # the observation's first rows
    names = sorted(measured, key=lambda name: index[name])
    return state_sensors(model.output_rows, noise_std(n, noise_scale)[0], tuple(names))


def causal_reference(model: ControlModel, noise_scale: float = 1.0, n: int = causal.GRID_POINTS) -> CausalReference:
    """The :class:`CausalReference` of the episode of ``model`` (``JeffBEnv.control_model()``: its craft, sea and
    cost) with every measured channel's white noise at ``noise_scale`` (in (0, 10]) times its documented figure,
    on a grid of ``n`` frequencies.

    What it bounds: the stationary expected cost of every causal controller, linear or (for a Gaussian sea)
    not, with or without the actuator's limits (a law within them is one of all causal laws), on a plant
    whose sensors carry at least this white noise (``sensor_noise_scale`` >= ``noise_scale``: their bias and
    delay only add to it), stepped exactly by ``model.discrete`` (not ``model.linearised``) and with ``model``
    its true craft (``control_model(true_plant=True)`` where the craft is drawn with model error). On a plant
    with exact sensors (the ideal plant's default) it is a reference at the documented noise, not a bound:
    with noise-free channels the causal optimum falls to the non-causal one. Unconstrained, it can lie below
    the clairvoyant bound, which includes the actuator's limits: within them both bound a causal controller,
    and :meth:`CausalReference.lower_bound` gives the larger.

    The stable entry point for reports: ``causal_reference(model, noise_scale=1.0, n=GRID_POINTS) ->
    CausalReference`` (``relative_cost`` on the comparison's passive = 1 scale); a few seconds of CPU time at
    the default grid.
    """
    noise_scale = real("noise_scale", noise_scale, 0.0, MAX_NOISE_SCALE, low_open=True)
    problem = causal.from_control_model(model, n)
    sensors = measured_sensors(model, noise_scale)
    optimum = sensor_optimum(problem, sensors)
    return CausalReference(optimum.cost, optimum.noncausal_cost, causal.noncausal_optimum(problem),
                           problem.passive_cost(), noise_scale, sensors.noise_std, sensors.names)
