"""No output of the env (observation, reward, info values) is NaN or infinite for any input it accepts: arguments,
reset options and actions drawn over their documented ranges (the manual of ``JeffBEnv``, ``envs/bounds.py``),
their ends and actions far outside [-1, 1] (clipped) included."""

from __future__ import annotations

import math
import numbers

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from aalc_gym.derivatives import SPEED_RANGE_KN
from aalc_gym.envs import JeffBEnv
from aalc_gym.envs.bounds import MODEL_ERROR_BAND_RANGE, TP_RANGE_S, WAVELENGTH_RANGE_M
from aalc_gym.envs.sensors import MAX_DELAY_STEPS, MAX_NOISE_SCALE
from aalc_gym.parameters import DERIVATIVE_SCALE_RANGE, MASS_SCALE_RANGE

STEPS = 30


def between(low: float, high: float) -> st.SearchStrategy[float]:
    """A float in [low, high], its ends drawn often."""
    return st.one_of(st.sampled_from([low, high]), st.floats(low, high))


ACTUATORS = st.one_of(
    st.fixed_dictionaries({"actuator": st.just("ideal"), "max_pressure_ratio": between(0.01, 1.0),
                           "actuator_time_constant_s": between(0.001, 10.0),
                           "rate_limit_pa_s": st.one_of(st.just(math.inf), between(1.0, 1e6))}),
    st.fixed_dictionaries({"actuator": st.just("linear"), "valve_time_constant_s": between(0.03, 0.3),
                           "valve_up_ratio": between(0.001, 0.2), "valve_slew_per_s": between(0.1, 100.0)}),
    st.fixed_dictionaries({"actuator": st.just("nonlinear"), "valve_bias_share": between(0.05, 0.2),
                           "valve_fan_slope": between(0.5, 1.5), "valve_open_area_ratio": between(2.0, 4.0)}),
)

ARGUMENTS = st.fixed_dictionaries({
    "speed_kn": st.one_of(between(*SPEED_RANGE_KN), st.tuples(between(25.0, 37.0), between(38.0, 50.0))),
    "sea_state": st.sampled_from([2, 3, 4, (2, 4)]),
    "condition": st.sampled_from(["design", "lcg_fwd_5pct", "overweight", ("design", "overweight")]),
    "n_compartments": st.sampled_from([1, 2, 4]),
    "dt_s": between(0.005, 0.5),
    "accel_weight": between(0.0, 1e6), "motion_weight": between(1e-3, 1e6), "effort_weight": between(0.0, 1e6),
    "contact_penalty": between(0.0, 1e6), "trough_depth_ratio": between(0.0, 1.0),
    "history_steps": st.integers(0, 5), "model_error_band": between(*MODEL_ERROR_BAND_RANGE),
    "sensor_noise_scale": between(0.0, MAX_NOISE_SCALE), "sensor_delay_steps": st.integers(0, MAX_DELAY_STEPS),
})

OPTIONS = st.one_of(
    st.just({}),
    st.fixed_dictionaries({"speed_kn": between(*SPEED_RANGE_KN), "hs_m": between(0.01, 3.0),
                           "tp_s": between(*TP_RANGE_S)}),
    st.fixed_dictionaries({"waves": st.just("regular"), "wave_height_m": between(0.01, 3.0),
                           "wavelength_m": between(*WAVELENGTH_RANGE_M)}),
    st.fixed_dictionaries({"model_parameters": st.fixed_dictionaries({
        "scale_M_q": between(*DERIVATIVE_SCALE_RANGE), "mass_scale": between(*MASS_SCALE_RANGE)})}),
)

ACTION = st.one_of(st.sampled_from([-1.0, 1.0, 0.0, -1e9, 1e9]), st.floats(-1.0, 1.0), st.floats(-1e3, 1e3))


def finite_values(value) -> bool:
    """Whether every number in ``value`` (an array, a number, or a dict of them; strings and bools aside) is
    finite."""
    if isinstance(value, dict):
        return all(finite_values(v) for v in value.values())
    if isinstance(value, (str, bool, np.bool_)):
        return True
    if isinstance(value, (numbers.Number, np.ndarray)):
        return bool(np.isfinite(np.asarray(value, float)).all())
    return True


def accepted(make):
    """``make()``, or a rejected draw if the env refuses the combination (some are out of range together)."""
    try:
        return make()
    except (TypeError, ValueError):
        assume(False)


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(ARGUMENTS, ACTUATORS, OPTIONS, st.integers(0, 2**32 - 1), st.data())
def test_no_output_is_nan_or_infinite_for_an_accepted_input(arguments, actuator, options, seed, data):
    if actuator["actuator"] != "ideal":
        arguments = {**arguments, "n_compartments": 2}
    env = accepted(lambda: JeffBEnv(**arguments, **actuator, max_duration_seconds=STEPS * arguments["dt_s"]))
    obs, info = accepted(lambda: env.reset(seed=seed, options=options))
    assert finite_values(obs) and finite_values(info), (obs, info)
    n = env.action_space.shape[0]
    for _ in range(STEPS):
        action = np.array(data.draw(st.lists(ACTION, min_size=n, max_size=n)))
        obs, reward, terminated, truncated, info = env.step(action)
        assert finite_values(obs) and math.isfinite(reward) and finite_values(info), (action, obs, reward, info)
        if terminated or truncated:
            break
