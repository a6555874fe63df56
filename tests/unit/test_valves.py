"""Vent-valve actuators (aalc_gym.valves): the linear valve's command path, the orifice valve's static limits,
linearisation, integration and its seam into the linear discrete model."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from aalc_gym.actuators import Actuators
from aalc_gym.craft import Craft
from aalc_gym.presets import passive_model
from aalc_gym.state_space import continuous_model, discretise
from aalc_gym.valves import (
    LINEAR_VALVES,
    NONLINEAR_VALVES,
    LinearValve,
    NonlinearValve,
    NonlinearValves,
    pair_pneumatic_slew_pa_s,
    pair_time_constant_s,
    static_pressure_ratio,
)

DT_S = 0.05
FASTEST = NonlinearValve(bias_share=0.2, fan_slope=0.5, open_area_ratio=4.0, time_constant_s=0.03)
"""The parameter corner whose integration and seam errors are the largest (benchmarks/valve_integration.py)."""
ONE_STEP_TOLERANCE = 1e-6
"""The integrator's documented one-step error bound against DOP853, p_0."""


def rate_1_s(valve: NonlinearValve, x: float, a: float) -> float:
    """dx/dt of the pressure ODE, written from docs/model.md section 8 with the area ratio alpha = 1 - k a."""
    beta, f = valve.bias_share, valve.fan_slope
    alpha = 1 - valve.opening_gain * a
    flow_time_s = valve.time_constant_s * (1 + f) / 2  # C p_0 / Q_0
    return (1 - f / 2 * x - ((1 - beta) + beta * alpha) * math.sqrt(1 + x)) / flow_time_s


def reference_step(valve: NonlinearValve, x: float, a: float, dt_s: float = DT_S, dense: bool = False):
    return solve_ivp(lambda _t, y: [rate_1_s(valve, y[0], a)], (0.0, dt_s), [x], method="DOP853", rtol=1e-12,
                     atol=1e-14, dense_output=dense)


# the linear valve


def test_ideal_valve_is_the_symmetric_actuator():
    ideal, actuators = LINEAR_VALVES["ideal"], Actuators()
    assert ideal.time_constant_s == actuators.time_constant_s
    assert ideal.max_pressure_ratio == ideal.up_ratio == actuators.max_pressure_ratio
    stroke = ideal.batch(DT_S, 2)
    stroke.reset(3)
    actions = np.array([[1.7, -2.0, 0.0], [-0.3, 0.9, -1.0]])  # (compartments, crafts)
    for _ in range(2):  # no slew limit: the command is the clipped action, every step
        np.testing.assert_array_equal(stroke.apply(actions), actions.clip(-1, 1))
        actions = -actions


def test_central_valve_clips_the_raise_and_slews():
    valve = LINEAR_VALVES["central"]
    stroke = valve.batch(DT_S, 1)
    stroke.reset(1)
    assert (stroke.lower[0], stroke.upper[0], stroke.slew_per_step[0]) == (-1.0, 0.5, pytest.approx(0.5))
    applied = [stroke.apply(np.array([[a]]))[0, 0] for a in (0.3, 1.0, -1.0, -1.0, -1.0, 0.2, 0.0)]
    # the gain per unit action is 1 (not an affine map onto [-1, 0.5]), then 0.5 per step at most
    np.testing.assert_allclose(applied, [0.3, 0.5, 0.0, -0.5, -1.0, -0.5, 0.0], atol=1e-15)
    slow = LINEAR_VALVES["slow"].batch(DT_S, 1)
    slow.reset(1)
    assert [slow.apply(np.array([[-1.0]]))[0, 0] for _ in range(5)] == pytest.approx([-0.25, -0.5, -0.75, -1, -1])


def test_zero_action_applies_zero_and_reset_clears_the_command():
    stroke = LINEAR_VALVES["central"].batch(DT_S, 2)
    stroke.reset(4)
    assert stroke.applied.shape == (2, 4)
    for _ in range(100):
        assert not stroke.apply(np.zeros((2, 4))).any()
    stroke.apply(np.full((2, 4), 0.4))
    stroke.reset(4)
    assert stroke.applied.shape == (2, 4) and not stroke.applied.any()
    stroke.reset(3)
    out = stroke.apply(np.full((2, 3), 0.4, np.float32))
    assert out.shape == (2, 3) and out.dtype == np.float64


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"time_constant_s": 0.02}, r"time_constant_s must be in \[0.03, 0.3\] s, got 0.02"),
    ({"down_ratio": 0.0}, r"down_ratio must be in \(0, 1\] of p_0, got 0.0"),
    ({"up_ratio": 0.3}, r"up_ratio must be in \(0, 0.2\] of p_0 \(at most down_ratio\), got 0.3"),
    ({"slew_per_s": -1.0}, r"slew_per_s must be in \(0, inf\] dp_max/s, got -1.0"),
    ({"slew_per_s": math.nan}, "slew_per_s must be a finite number"),
])
def test_linear_valve_rejects_bad_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        LinearValve(**kwargs)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"bias_share": 0.3}, r"bias_share must be in \[0.05, 0.2\], got 0.3"),
    ({"fan_slope": 0.1}, r"fan_slope must be in \[0.5, 1.5\], got 0.1"),
    ({"open_area_ratio": 5.0}, r"open_area_ratio must be in \[2, 4\], got 5.0"),
    ({"time_constant_s": 1.0}, r"time_constant_s must be in \[0.03, 0.3\] s, got 1.0"),
    ({"gain_ratio": 1.5}, r"gain_ratio must be in \(0, 1\] of p_0, got 1.5"),
    ({"stroke_slew_per_s": 0.0}, r"stroke_slew_per_s must be in \(0, inf\] action units/s, got 0.0"),
])
def test_nonlinear_valve_rejects_bad_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        NonlinearValve(**kwargs)


def test_bad_types_and_steps_are_refused():
    """(The actions' shape, type and finiteness are the stepper's to check: tests/integration/test_bad_inputs.py.)"""
    with pytest.raises(TypeError, match="bias_share must be a real number"):
        NonlinearValve(bias_share=True)
    with pytest.raises(ValueError, match=r"dt_s must be in \(0, 0.5\] s, got 0.0"):
        LINEAR_VALVES["central"].batch(0.0, 2)
    with pytest.raises(ValueError, match=r"n_compartments must be an integer >= 1, got 0"):
        NONLINEAR_VALVES["central"].batch(DT_S, 0)
    with pytest.raises(ValueError, match=r"n_compartments must be an integer >= 1, got 0"):
        LINEAR_VALVES["central"].batch(DT_S, 0)


# the orifice valve: static limits, pneumatics


@pytest.mark.parametrize(("beta", "f", "up", "down"), [
    (0.05, 1.0, 0.052, -0.094), (0.10, 1.0, 0.107, -0.177), (0.10, 0.5, 0.146, -0.225),
    (0.10, 1.5, 0.084, -0.146), (0.15, 1.0, 0.165, -0.251),
])
def test_static_limits_reproduce_the_authority_table(beta, f, up, down):
    """docs/model.md section 8's table (r = 3), given to three decimals."""
    assert static_pressure_ratio(beta, f, 0.0) == pytest.approx(up, abs=5e-4)
    assert static_pressure_ratio(beta, f, 3.0) == pytest.approx(down, abs=5e-4)
    x = np.array([static_pressure_ratio(beta, f, 0.0), static_pressure_ratio(beta, f, 3.0)])
    np.testing.assert_allclose(1 - f / 2 * x, np.array([1 - beta, 1 + 2 * beta]) * np.sqrt(1 + x), rtol=1e-14)


def test_central_orifice_valve_has_the_central_linear_valve_range():
    valve = NONLINEAR_VALVES["central"]
    assert (valve.lower, valve.upper) == (-1.0, 0.5) == (-1.0, LINEAR_VALVES["central"].upper)
    np.testing.assert_allclose(valve.static_pressure_ratio([-1.0, 0.5, 1.0]), [-0.17711, 0.10654, 0.10654],
                               atol=5e-6)
    # inside the stroke the response depends on the gain and f only (beta k = gain (1 + f) / 2); beta sets
    # where the stroke ends: with beta 0.15, k = 4/3 and a = -1 opens the valve to alpha 7/3 of r = 3 only
    partial = NonlinearValve(bias_share=0.15)
    assert partial.lower == -1.0
    assert partial.static_pressure_ratio(-1.0) == pytest.approx(valve.static_pressure_ratio(-1.0), rel=1e-14)
    assert static_pressure_ratio(0.15, 1.0, 3.0) < partial.static_pressure_ratio(-1.0) - 0.07


def test_time_constant_and_pneumatic_slew_ranges():
    """The ranges of docs/model.md section 8 from the volume, lift-flow and fan-slope ranges."""
    p0 = Craft().cushion_pressure_pa
    assert pair_time_constant_s(244.0, 175.0, 1.5, p0) == pytest.approx(0.034, abs=5e-4)
    assert pair_time_constant_s(400.0, 60.0, 0.5, p0) == pytest.approx(0.27, abs=5e-3)
    assert pair_pneumatic_slew_pa_s(0.1, 400.0, 60.0, p0) == pytest.approx(2.2e3, abs=50)
    assert pair_pneumatic_slew_pa_s(0.1, 244.0, 175.0, p0) == pytest.approx(10.6e3, abs=50)
    with pytest.raises(ValueError, match=r"volume_m3 must be in \[244, 400\] m\^3, got 800.0"):
        pair_time_constant_s(800.0, 100.0, 1.0, p0)


def test_slamming_shut_raises_the_pressure_at_the_pneumatic_slew():
    """The ODE's rate right after the bias opening closes is beta Q_0 / C (dt small: a first-order estimate)."""
    p0 = Craft().cushion_pressure_pa
    tau = pair_time_constant_s(300.0, 100.0, 1.0, p0)
    valve = NonlinearValve(time_constant_s=tau, stroke_slew_per_s=math.inf)
    dt_s = 1e-5
    bank = valve.batch(dt_s, 1)
    bank.reset(1)
    bank.apply(np.array([[valve.upper]]))
    slew = pair_pneumatic_slew_pa_s(valve.bias_share, 300.0, 100.0, p0)
    assert bank.pressure_ratio[0, 0] * p0 / dt_s == pytest.approx(slew, rel=1e-3)


# the orifice valve: behaviour in time


@pytest.mark.parametrize("valve", [NONLINEAR_VALVES["central"], NONLINEAR_VALVES["slow"], FASTEST])
def test_zero_action_stays_exactly_passive(valve):
    bank = valve.batch(DT_S, 2)
    bank.reset(3)
    bank.apply(np.full((2, 3), -0.7))
    bank.reset(3)
    for _ in range(500):
        assert not bank.apply(np.zeros((2, 3))).any()
    assert not bank.pressure_ratio.any() and not bank.position.any()


@pytest.mark.parametrize("valve", [NONLINEAR_VALVES["central"], NONLINEAR_VALVES["slow"], FASTEST])
def test_large_actions_saturate_at_the_static_limits(valve):
    bank = valve.batch(DT_S, 2)
    bank.reset(1)
    for _ in range(int(40 * valve.time_constant_s / DT_S) + 10):  # 40 time constants and the stroke
        u_eq = bank.apply(np.array([[5.0], [-5.0]]))
    limits = valve.static_pressure_ratio(np.array([valve.upper, valve.lower]))
    np.testing.assert_allclose(bank.position[:, 0], [valve.upper, valve.lower], rtol=0, atol=0)
    np.testing.assert_allclose(bank.pressure_ratio[:, 0], limits, rtol=0, atol=1e-12)
    np.testing.assert_allclose(u_eq[:, 0], limits / valve.gain_ratio, rtol=0, atol=1e-10)


@pytest.mark.parametrize("valve", [NONLINEAR_VALVES["central"], NONLINEAR_VALVES["slow"], FASTEST])
def test_linearised_valve_is_the_linear_valve(valve):
    """The step map's Jacobian at rest (central differences, truncation ~ delta^2 ~ 1e-10) is the linear
    valve's: decay e = exp(-dt / tau_p) and gain (1 - e) dp_max / p_0."""
    bank = valve.batch(DT_S, 1)
    e = math.exp(-DT_S / valve.time_constant_s)
    delta = 1e-5
    zero, step = np.zeros(1), np.array([delta])
    d_dx = (bank.advance(step, zero) - bank.advance(-step, zero))[0] / (2 * delta)
    d_da = (bank.advance(zero, step) - bank.advance(zero, -step))[0] / (2 * delta)
    assert d_dx == pytest.approx(e, rel=1e-6)
    assert d_da == pytest.approx((1 - e) * valve.gain_ratio, rel=1e-6)


@pytest.mark.parametrize("valve", [NONLINEAR_VALVES["central"], NONLINEAR_VALVES["slow"], FASTEST])
def test_small_step_response_is_the_linear_valves(valve):
    """At amplitude 1e-6 the nonlinear terms are ~x / 2 ~ 1e-7 of the linear ones."""
    linear = LinearValve(valve.time_constant_s, valve.gain_ratio * valve.upper, valve.gain_ratio,
                         valve.stroke_slew_per_s)
    bank, stroke = valve.batch(DT_S, 1), linear.batch(DT_S, 1)
    bank.reset(1)
    stroke.reset(1)
    e = math.exp(-DT_S / valve.time_constant_s)
    x_linear = 0.0
    for k in range(60):
        a = np.array([[1e-6 if k < 30 else -1e-6]])
        u = stroke.apply(a)
        u_eq = bank.apply(a)
        x_linear = e * x_linear + (1 - e) * valve.gain_ratio * u[0, 0]
        assert u_eq[0, 0] == pytest.approx(u[0, 0], rel=1e-6)
        assert bank.pressure_ratio[0, 0] == pytest.approx(x_linear, rel=1e-6)


@pytest.mark.parametrize("valve", [NONLINEAR_VALVES["central"], FASTEST])
def test_integration_agrees_with_solve_ivp(valve):
    """Each step within the documented 1e-6 p_0 of DOP853 from the same state; the trajectory, whose errors
    decay by about e = exp(-dt / tau_p) a step (the local rate is 0.84-1.18 times the linear one over the
    parameter corners, stroke and static pressures), within 1e-6 / (1 - e) p_0."""
    bank = valve.batch(DT_S, 1)
    bank.reset(1)
    actions = np.random.default_rng(3).uniform(-1.2, 1.2, 80)
    e = math.exp(-DT_S / valve.time_constant_s)
    x_ref, largest = 0.0, 0.0
    for a in actions:
        bank.apply(np.array([[a]]))
        position = bank.position[0, 0]
        exact = reference_step(valve, x_ref, position).y[0, -1]
        assert bank.advance(np.array([x_ref]), np.array([position]))[0] == pytest.approx(exact, abs=ONE_STEP_TOLERANCE)
        x_ref, largest = exact, max(largest, abs(exact))
        assert bank.pressure_ratio[0, 0] == pytest.approx(x_ref, abs=ONE_STEP_TOLERANCE / (1 - e))
    assert largest > 0.1  # p_0: the actions drove the valve well into its nonlinear range


def test_equivalent_command_drives_the_discrete_model_to_the_valve_pressure():
    """Fed to the state-space model built with the valve's dp_max and tau_p, u_eq puts its pressure states at
    p_0 x at every step end (to rounding: the model's matrix exponential against exp)."""
    valve = FASTEST
    model = passive_model(40.0)
    p0 = model.craft.cushion_pressure_pa
    actuators = Actuators(n_compartments=2, max_pressure_ratio=valve.gain_ratio,
                          time_constant_s=valve.time_constant_s)
    discrete = discretise(continuous_model(model, actuators), DT_S)
    bank = valve.batch(DT_S, 2)
    bank.reset(1)
    state = np.zeros(6)
    for a in np.random.default_rng(4).uniform(-1, 1, (100, 2)):
        state = discrete.phi @ state + discrete.gamma @ bank.apply(a[:, None])[:, 0]
        np.testing.assert_allclose(state[4:], p0 * bank.pressure_ratio[:, 0], rtol=0, atol=1e-9 * p0)


def test_intra_step_gap_of_the_seam_is_second_order():
    """Inside a step the linear model's exponential path differs from the ODE's (they meet at both ends);
    for the central valve slammed from fully open to shut the gap is small and shrinks at least as dt^2."""
    valve = NONLINEAR_VALVES["central"]
    x0, a = float(valve.static_pressure_ratio(valve.lower)), valve.upper
    gaps = []
    for dt_s in (0.05, 0.025):
        x1 = NonlinearValves(valve, dt_s, 1).advance(np.array([x0]), np.array([a]))[0]
        e = math.exp(-dt_s / valve.time_constant_s)
        t = np.linspace(0.0, dt_s, 401)
        decay = np.exp(-t / valve.time_constant_s)
        target = (x1 - e * x0) / (1 - e)  # gain_ratio u_eq
        path = reference_step(valve, x0, a, dt_s, dense=True).sol(t)[0]
        gaps.append(np.abs(decay * x0 + (1 - decay) * target - path).max())
    assert 1e-5 < gaps[0] < 1e-3  # p_0: 0.1% of the step's 0.107 p_0 rise
    assert gaps[1] < gaps[0] / 4

