"""The environment's settings: one frozen, validated object (:class:`EnvSettings`).

:class:`~aalc_gym.envs.jeffb.JeffBEnv` and :class:`~aalc_gym.envs.vector.JeffBVectorEnv` take the same keyword
arguments and turn them into one :class:`EnvSettings` (:meth:`EnvSettings.from_arguments`), whose fields hold
their only defaults and whose construction is the only place where they are checked; the stepper and the
episode draw read it, never the env. A training configuration's ``env_kwargs`` are checked by building
one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import Any

from ..actuators import Actuators
from ..craft import CONDITIONS
from ..derivatives import SPEED_RANGE_KN
from ..presets import SEA_STATES
from ..validation import integer, one_of, real
from ..valves import LinearValve, NonlinearValve
from ..waves import SPECTRA
from . import bounds
from .memory import MAX_MEMORY_CHANNELS, MEMORY_TIME_CONSTANT_RANGE_S
from .sensors import MAX_DELAY_STEPS, MAX_NOISE_SCALE
from .task import RewardWeights

MAX_HISTORY_STEPS = 1000
"""Most samples of sensor history in the observation (50 s at dt = 0.05 s)."""
MAX_SETUP_BANK = 4096
"""Most episode set-ups in a ``setup_bank`` (each about 0.24 MB while the env lives, at a 60-s record: 1 GB)."""


@dataclass(frozen=True)
class EnvSettings:
    """Validated settings of the ride-control env (the arguments of :class:`~aalc_gym.envs.jeffb.JeffBEnv`,
    whose manual says what each means and its valid range).

    Choices are held as tuples (``speed_kn`` as its ``(low, high)`` range, a single speed as ``(v, v)``) and
    numbers as floats, whatever form they were given in.
    """

    speed_kn: float | tuple[float, float] = 40.0
    sea_state: int | tuple[int, ...] = 2
    condition: str | tuple[str, ...] = "design"
    spectrum: str = "bretschneider"
    n_compartments: int = 2
    max_pressure_ratio: float = 0.2
    actuator_time_constant_s: float = 0.1
    rate_limit_pa_s: float = math.inf
    actuator: str = "ideal"
    valve: str | None = None
    valve_time_constant_s: float | None = None
    valve_up_ratio: float | None = None
    valve_slew_per_s: float | None = None
    valve_bias_share: float | None = None
    valve_fan_slope: float | None = None
    valve_open_area_ratio: float | None = None
    observe_command: bool | None = None
    dt_s: float = 0.05
    max_duration_seconds: float = 60.0
    accel_weight: float = 1.0
    motion_weight: float = 1.0
    effort_weight: float = 0.01
    contact_penalty: float = 1.0
    trough_depth_ratio: float = 0.5
    history_steps: int = 0
    memory_channels: int = 0
    memory_time_constant_s: float = 0.5
    model_error_band: float = 0.0
    sensor_noise_scale: float = 0.0
    sensor_delay_steps: int = 0
    setup_bank: int = 0
    max_steps: int = field(init=False, default=0)
    """Steps per episode, from dt_s and max_duration_seconds."""
    valve_model: LinearValve | NonlinearValve | None = field(init=False, default=None, compare=False, repr=False)
    """The vent valve of ``actuator`` 'linear' or 'nonlinear' (None: the ideal actuator)."""

    def __post_init__(self) -> None:
        speed_kn = _speed_range(self.speed_kn)
        sea_state = _choices("sea_state", self.sea_state, tuple(SEA_STATES))
        condition = _choices("condition", self.condition, CONDITIONS)
        spectrum = one_of("spectrum", self.spectrum, SPECTRA)
        n, ratio, tau, rate = bounds.actuators(self.n_compartments, self.max_pressure_ratio,
                                               self.actuator_time_constant_s, self.rate_limit_pa_s)
        valve_arguments = {name: getattr(self, name) for name in VALVE_ARGUMENTS}
        actuator, valve, valve_arguments, valve_model = bounds.valve(self.actuator, self.valve, valve_arguments,
                                                                     ratio, tau, rate)
        dt_s, max_steps = bounds.timing(self.dt_s, self.max_duration_seconds)
        weights = bounds.weights(self.accel_weight, self.motion_weight, self.effort_weight, self.contact_penalty)
        canonical = {
            "speed_kn": speed_kn, "sea_state": sea_state, "condition": condition, "spectrum": spectrum,
            "n_compartments": n, "max_pressure_ratio": ratio, "actuator_time_constant_s": tau, "rate_limit_pa_s": rate,
            "actuator": actuator, "valve": valve, **valve_arguments,
            "observe_command": _observe_command(self.observe_command),
            "dt_s": dt_s, "max_duration_seconds": float(self.max_duration_seconds),
            **dict(zip(("accel_weight", "motion_weight", "effort_weight", "contact_penalty"), weights, strict=True)),
            "trough_depth_ratio": real("trough_depth_ratio", self.trough_depth_ratio, 0.0, 1.0),
            "history_steps": integer("history_steps", self.history_steps, 0, MAX_HISTORY_STEPS),
            "memory_channels": integer("memory_channels", self.memory_channels, 0, MAX_MEMORY_CHANNELS),
            "memory_time_constant_s": real("memory_time_constant_s", self.memory_time_constant_s,
                                           *MEMORY_TIME_CONSTANT_RANGE_S, unit="s"),
            "model_error_band": real("model_error_band", self.model_error_band, *bounds.MODEL_ERROR_BAND_RANGE),
            "sensor_noise_scale": real("sensor_noise_scale", self.sensor_noise_scale, 0.0, MAX_NOISE_SCALE),
            "sensor_delay_steps": integer("sensor_delay_steps", self.sensor_delay_steps, 0, MAX_DELAY_STEPS),
            "setup_bank": integer("setup_bank", self.setup_bank, 0, MAX_SETUP_BANK),
        }
        canonical["max_steps"] = max_steps
        for name, value in canonical.items():
            object.__setattr__(self, name, value)
        object.__setattr__(self, "valve_model", valve_model)

    @classmethod
    def from_arguments(cls, kwargs: dict[str, Any]) -> EnvSettings:
        """The settings of the env's keyword ``kwargs`` (the fields' defaults for the others); an argument not in
        :data:`ARGUMENTS` is a TypeError naming it and the valid ones."""
        unknown = [name for name in kwargs if name not in ARGUMENTS]
        if unknown:
            raise TypeError(f"unknown env argument(s) {', '.join(map(repr, unknown))}; valid: {', '.join(ARGUMENTS)}"
                            " (and render_mode)")
        return cls(**kwargs)

    @property
    def speed_range_kn(self) -> tuple[float, float]:
        """The (low, high) speeds drawn from at each reset, kn."""
        return self.speed_kn  # type: ignore[return-value]  # canonical after __post_init__

    @property
    def sea_states(self) -> tuple[int, ...]:
        return self.sea_state  # type: ignore[return-value]

    @property
    def conditions(self) -> tuple[str, ...]:
        return self.condition  # type: ignore[return-value]

    @cached_property
    def actuators(self) -> Actuators:
        """The discrete model's actuators: a vent valve's dp_max and time constant (its slew is the command
        path's), or the ideal actuator's."""
        if self.valve_model is not None:
            return Actuators(self.n_compartments, self.max_pressure_ratio, self.valve_model.time_constant_s)
        return Actuators(self.n_compartments, self.max_pressure_ratio, self.actuator_time_constant_s,
                         self.rate_limit_pa_s)

    @property
    def senses(self) -> bool:
        """Whether the observation carries sensed values (noise, bias or delay) instead of the true ones."""
        return self.sensor_noise_scale > 0 or self.sensor_delay_steps > 0

    @property
    def observes_command(self) -> bool:
        """Whether the observation carries the command path's state (the valve positions, the ideal actuator's
        last applied command): ``observe_command``, by default (None) with a vent valve only."""
        return self.valve_model is not None if self.observe_command is None else self.observe_command

    @property
    def weights(self) -> RewardWeights:
        return RewardWeights(self.accel_weight, self.motion_weight, self.effort_weight, self.contact_penalty)


VALVE_ARGUMENTS = ("valve_time_constant_s", "valve_up_ratio", "valve_slew_per_s", "valve_bias_share",
                   "valve_fan_slope", "valve_open_area_ratio")

ARGUMENTS = tuple(f.name for f in fields(EnvSettings) if f.init)
"""The env's keyword arguments besides ``render_mode``, in the manual's order; their defaults are
:class:`EnvSettings`'."""


def _observe_command(value: Any) -> bool | None:
    if value is not None and not isinstance(value, bool):
        raise TypeError(f"observe_command must be None (with a vent valve only), True or False, got {value!r:.80} "
                        f"({type(value).__name__})")
    return value


def _speed_range(speed_kn: Any) -> tuple[float, float]:
    if isinstance(speed_kn, (tuple, list)):
        if len(speed_kn) != 2:
            raise ValueError(f"speed_kn must be a speed or a (low, high) range, got {speed_kn!r}")
        lo, hi = (bounds.speed(f"speed_kn[{i}]", v) for i, v in enumerate(speed_kn))
    else:
        lo = hi = bounds.speed("speed_kn", speed_kn)
    if lo > hi:
        raise ValueError(f"speed range ({lo}, {hi}) kn is empty; valid speeds: {SPEED_RANGE_KN} kn")
    return lo, hi


def _choices(name: str, value: Any, valid: tuple) -> tuple:
    values = tuple(value) if isinstance(value, (tuple, list)) else (value,)
    if not values:
        raise ValueError(f"{name} needs at least one value from {valid}")
    return tuple(one_of(name, v, valid) for v in values)
