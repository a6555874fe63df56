"""The valid ranges of the env's arguments and reset options, and their checks (documented in the manual of
:class:`~aalc_gym.envs.jeffb.JeffBEnv` and in docs/environment.md).

The bounds come from the physics (the linear model's speed range, seas and waves a 24-m craft meets, a
control step that resolves the craft's motions) and from memory: an episode's wave record holds
``max_steps x 6`` numbers per craft, and an irregular sea has about ``T_r x (omega_e,max - omega_e,min) / 2 pi``
wave components (T_r the record period, at least the episode), most at a short modal period and high speed.
"""

from __future__ import annotations

import math
from typing import Any

from ..derivatives import SPEED_RANGE_KN
from ..parameters import ModelParameters
from ..validation import integer, one_of, real
from ..valves import LINEAR_VALVES, NONLINEAR_VALVES, LinearValve, NonlinearValve
from ..valves import TIME_CONSTANT_RANGE_S as VALVE_TIME_CONSTANT_RANGE_S

TP_RANGE_S = (3.0, 20.0)
"""Modal period of an irregular sea, s: from a short wind sea (14-m waves) to a long swell (625 m)."""

MAX_WAVE_COMPONENTS = 50_000
"""Most wave components of an irregular sea (about 3 kB each while an episode is set up: 150 MB). A 60-s
episode at 50 kn has 480 at tp_s = 7.5 s and 2 800 at 3 s; a 3600-s episode 28 600 at 7.5 s."""

MAX_HS_M = 6.0
"""Largest significant wave height of an irregular sea, m: the top of sea state 6 (4-6 m), beyond which a 24-m
craft does not operate. The bow clearance refuses seas sooner, at trough_depth_ratio x Hs >= the cushion height
(Hs 3.048 m at the default ratio 0.5); down to the smallest positive float the reward stays well posed (its
normalising sigmas have a floor, :data:`aalc_gym.envs.task.STD_FLOOR`)."""

WAVELENGTH_RANGE_M = (10.0, 1000.0)
"""Length of a regular wave, m: 0.4 to 40 craft lengths (wave periods 2.5 s to 25 s)."""

MAX_STEEPNESS = 1 / 7
"""Largest height / length of a regular wave: the limit at which deep-water waves break."""

DT_RANGE_S = (0.001, 0.5)
"""Control step, s: 0.5 s still resolves the craft's motions (natural periods of 1.5-3 s) at two steps per
half period; below 1 ms the step is far shorter than the actuators' lag."""

MAX_DURATION_S = 3600.0
"""Longest episode, s (an hour of sea)."""

MAX_STEPS = 200_000
"""Most steps per episode: the wave record of one craft, 200 000 x 6 float64 = 9.6 MB."""

MAX_RECORD_BYTES = 2**30
"""Largest wave record of a vector env, bytes: num_envs x max_steps x 6 float32 (e.g. 9300 sub-envs of 60 s)."""

MAX_NUM_ENVS = 65_536

MAX_WEIGHT = 1e6
"""Largest reward weight or contact penalty (dimensionless: the passive craft's cost per step is 1)."""

TIME_CONSTANT_RANGE_S = (0.001, 10.0)
"""Actuator time constant, s."""

RESET_OPTIONS = ("speed_kn", "sea_state", "hs_m", "tp_s", "spectrum", "condition", "waves", "wave_height_m",
                 "wavelength_m", "model_parameters")
WAVE_KINDS = ("irregular", "regular")
KIND_OPTIONS = {"irregular": ("sea_state", "hs_m", "tp_s", "spectrum"),
                "regular": ("wave_height_m", "wavelength_m")}
"""The reset options that apply to each kind of waves."""

REGULAR_DEFAULTS = {"wave_height_m": 0.70, "wavelength_m": 49.1}
"""The regular wave of the paper's Figs. 14-15 (40 kn, lambda / L = 2.02), m."""


def speed(name: str, value: Any) -> float:
    return real(name, value, *SPEED_RANGE_KN, unit="kn")


def timing(dt_s: Any, max_duration_seconds: Any) -> tuple[float, int]:
    """The control step (s) and the number of steps per episode."""
    dt = real("dt_s", dt_s, *DT_RANGE_S, unit="s")
    duration = real("max_duration_seconds", max_duration_seconds, dt, MAX_DURATION_S, unit="s")
    steps = int(round(duration / dt))
    if steps > MAX_STEPS:
        raise ValueError(f"max_duration_seconds / dt_s = {duration:g} s / {dt:g} s gives {steps} steps per "
                         f"episode, more than {MAX_STEPS}: use a longer dt_s or a shorter episode")
    return dt, steps


def weights(accel_weight: Any, motion_weight: Any, effort_weight: Any, contact_penalty: Any) -> tuple[float, ...]:
    values = tuple(real(name, value, 0.0, MAX_WEIGHT) for name, value in (
        ("accel_weight", accel_weight), ("motion_weight", motion_weight), ("effort_weight", effort_weight),
        ("contact_penalty", contact_penalty)))
    if values[0] + values[1] <= 0:
        raise ValueError(f"accel_weight + motion_weight must be > 0, got {values[0]!r} + {values[1]!r}")
    return values


def actuators(n_compartments: Any, max_pressure_ratio: Any, actuator_time_constant_s: Any,
              rate_limit_pa_s: Any) -> tuple[int, float, float, float]:
    """The :class:`~aalc_gym.actuators.Actuators` arguments, checked."""
    n = integer("n_compartments", n_compartments, 1, 4)
    one_of("n_compartments", n, (1, 2, 4))
    return (n, real("max_pressure_ratio", max_pressure_ratio, 0.0, 1.0, low_open=True),
            real("actuator_time_constant_s", actuator_time_constant_s, *TIME_CONSTANT_RANGE_S, unit="s"),
            real("rate_limit_pa_s", rate_limit_pa_s, 0.0, math.inf, unit="Pa/s", low_open=True, allow_inf=True))


ACTUATOR_KINDS = ("ideal", "linear", "nonlinear")
"""``actuator``: the ideal pressure source, the linear vent valve or the orifice (nonlinear) vent valve."""

VALVE_PARAMETERS = {
    "linear": ("valve_time_constant_s", "valve_up_ratio", "valve_slew_per_s"),
    "nonlinear": ("valve_time_constant_s", "valve_slew_per_s", "valve_bias_share", "valve_fan_slope",
                  "valve_open_area_ratio"),
}
"""The valve arguments of each kind of vent valve (None: the ``valve`` preset's value)."""


def valve(actuator: Any, preset: Any, parameters: dict[str, Any], max_pressure_ratio: float,
          actuator_time_constant_s: float, rate_limit_pa_s: float) -> tuple[str, str | None, dict[str, Any],
                                                                            LinearValve | NonlinearValve | None]:
    """The actuator kind, the valve preset's name (None for the ideal actuator), the valve arguments with the
    preset's values filled in (None for the ideal actuator), and the valve, checked.

    The valve's down ratio (linear) or small-signal gain (nonlinear) is ``max_pressure_ratio``; its time
    constant and slew replace ``actuator_time_constant_s`` and ``rate_limit_pa_s``, which must then keep their
    defaults (0.1 s, inf)."""
    kind = one_of("actuator", actuator, ACTUATOR_KINDS)
    if kind == "ideal":
        given = [name for name, v in {"valve": preset, **parameters}.items() if v is not None]
        if given:
            verb = "applies" if len(given) == 1 else "apply"
            raise ValueError(f"{', '.join(given)} {verb} to actuator='linear' or 'nonlinear' only, not 'ideal'")
        return kind, None, parameters, None
    if actuator_time_constant_s != 0.1 or rate_limit_pa_s != math.inf:
        raise ValueError(f"actuator_time_constant_s and rate_limit_pa_s apply to actuator='ideal' only: the "
                         f"{kind} valve's are valve_time_constant_s and valve_slew_per_s")
    name = one_of("valve", "central" if preset is None else preset, tuple(NONLINEAR_VALVES))
    misplaced = [n for n, v in parameters.items() if v is not None and n not in VALVE_PARAMETERS[kind]]
    if misplaced:
        raise ValueError(f"{', '.join(misplaced)} {'does' if len(misplaced) == 1 else 'do'} not apply to "
                         f"actuator={kind!r}; it takes "
                         f"{', '.join(VALVE_PARAMETERS[kind])}")
    linear, orifice = LINEAR_VALVES[name], NONLINEAR_VALVES[name]
    preset_values = {"valve_time_constant_s": linear.time_constant_s, "valve_up_ratio": linear.up_ratio,
                     "valve_slew_per_s": linear.slew_per_s, "valve_bias_share": orifice.bias_share,
                     "valve_fan_slope": orifice.fan_slope, "valve_open_area_ratio": orifice.open_area_ratio}
    ranges = {"valve_time_constant_s": (*VALVE_TIME_CONSTANT_RANGE_S, "s"),
              "valve_up_ratio": (0.0, max_pressure_ratio, "of p_0 (at most max_pressure_ratio)"),
              "valve_slew_per_s": (0.0, math.inf, "dp_max/s"), "valve_bias_share": (0.05, 0.2, ""),
              "valve_fan_slope": (0.5, 1.5, ""), "valve_open_area_ratio": (2.0, 4.0, "")}
    values: dict[str, Any] = dict.fromkeys(parameters)
    for n in VALVE_PARAMETERS[kind]:
        lo, hi, unit = ranges[n]
        given = parameters[n]
        values[n] = preset_values[n] if given is None else real(
            n, given, lo, hi, unit, low_open=n in ("valve_up_ratio", "valve_slew_per_s"),
            allow_inf=n == "valve_slew_per_s")
    if kind == "linear":
        model: LinearValve | NonlinearValve = LinearValve(
            values["valve_time_constant_s"], values["valve_up_ratio"], max_pressure_ratio, values["valve_slew_per_s"])
    else:
        model = NonlinearValve(values["valve_bias_share"], values["valve_fan_slope"], values["valve_open_area_ratio"],
                               values["valve_time_constant_s"], max_pressure_ratio, values["valve_slew_per_s"])
    return kind, name, values, model


MODEL_ERROR_BAND_RANGE = (0.0, 0.4)
"""``model_error_band``: the half-width of the derivative factors' band; at 0.4 the CG's band, scaled alike from
0.5 m at 0.2, is 1.0 m, within the accepted shift (+-5% of the length)."""


def model_parameters(name: str, value: Any) -> ModelParameters:
    """The ``model_parameters`` reset option: a dict as :meth:`ModelParameters.as_dict` gives (missing keys
    nominal), each value checked by :class:`ModelParameters`."""
    if isinstance(value, ModelParameters):
        return value
    if not isinstance(value, dict):
        raise TypeError(f"{name} must be a dict of model parameters (ModelParameters.as_dict()), got "
                        f"{type(value).__name__}")
    try:
        return ModelParameters.from_dict(value)
    except (TypeError, ValueError) as error:  # name the option's key: scale_M_q, not derivative_scale.M_q
        raise type(error)(f"{name}: {str(error).replace('derivative_scale.', 'scale_')}") from None


def num_envs(value: Any, max_steps: int, sensor_channels: int = 0) -> int:
    """The number of sub-envs of a vector env whose episodes last ``max_steps`` steps, checked against memory
    (the wave records and, with sensor noise, the ``sensor_channels`` channels' draws)."""
    n = integer("num_envs", value, 1, MAX_NUM_ENVS)
    record_bytes = n * max_steps * (6 + sensor_channels) * 4
    if record_bytes > MAX_RECORD_BYTES:
        raise ValueError(f"num_envs {n} with {max_steps}-step episodes needs {record_bytes / 2**30:.1f} GiB of "
                         f"wave records and sensor draws, more than {MAX_RECORD_BYTES / 2**30:g} GiB: use fewer envs "
                         f"or shorter episodes (max_duration_seconds)")
    return n


def reset_options(options: Any, sea_states: tuple, conditions: tuple, spectra: tuple) -> dict[str, Any]:
    """The reset ``options``, checked: known names, values of the right type and range, and only the options
    of the chosen kind of waves (``waves``, default irregular)."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise TypeError(f"reset options must be a dict, got {type(options).__name__}")
    unknown = set(options) - set(RESET_OPTIONS)
    if unknown:
        raise ValueError(f"unknown reset option(s) {sorted(map(str, unknown))}; valid options: "
                         f"{', '.join(RESET_OPTIONS)}")
    opts = dict(options)
    kind = one_of("waves", opts.get("waves", "irregular"), WAVE_KINDS)
    other = next(k for k in WAVE_KINDS if k != kind)
    misplaced = [name for name in KIND_OPTIONS[other] if name in opts]
    if misplaced:
        raise ValueError(f"reset option(s) {misplaced} do not apply to {kind} waves (waves={kind!r}); "
                         f"{kind} waves take {', '.join(KIND_OPTIONS[kind])}")
    checks = {
        "speed_kn": speed,
        "sea_state": lambda name, v: one_of(name, v, sea_states),
        "condition": lambda name, v: one_of(name, v, conditions),
        "spectrum": lambda name, v: one_of(name, v, spectra),
        "hs_m": lambda name, v: real(name, v, 0.0, MAX_HS_M, unit="m", low_open=True),
        "tp_s": lambda name, v: real(name, v, *TP_RANGE_S, unit="s"),
        "wave_height_m": lambda name, v: real(name, v, 0.0, math.inf, unit="m", low_open=True),
        "wavelength_m": lambda name, v: real(name, v, *WAVELENGTH_RANGE_M, unit="m"),
        "model_parameters": model_parameters,
    }
    for name, check in checks.items():
        if name in opts:
            opts[name] = check(name, opts[name])
    if kind == "regular":
        opts = {**REGULAR_DEFAULTS, **opts}
        steepness = opts["wave_height_m"] / opts["wavelength_m"]
        if steepness > MAX_STEEPNESS:
            raise ValueError(f"wave_height_m / wavelength_m = {steepness:.3g}: a wave steeper than 1/7 breaks")
    return opts
