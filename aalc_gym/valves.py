"""Vent-valve actuators: what a compartment pair's vent valve makes of a command (docs/model.md section 8).

A vent valve modulates the cushion outflow around a bias opening. Zero action is the bias opening (the
passive craft); closing the valve raises the pressure by at most the fan margin, opening it vents easily.
Two models, both batched over n compartment pairs x N crafts (the :class:`~aalc_gym.actuators.CommandPath`
protocol: (n, N) arrays, a column per craft) and both returning the *applied command* u (a fraction of
dp_max = ``max_pressure_ratio`` p_0) that drives the linear discrete model's pressure states
dp_{k+1} = e dp_k + (1 - e) dp_max u_k, e = exp(-dt / tau) (``state_space.py``), built with this
``max_pressure_ratio`` and ``time_constant_s``:

- :class:`LinearValve`: the first-order lag of the discrete model with asymmetric authority and a slew
  limit; its applied command is the clipped, rate-limited action (an
  :class:`~aalc_gym.actuators.IdealActuator` with the valve's bounds and slew).
- :class:`NonlinearValve`: orifice outflow, fan slope and bias opening, integrated over each step
  (:class:`NonlinearValves`); its applied command is the one that puts the linear model's pressure where the
  nonlinear ODE ends the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from .actuators import IdealActuator
from .validation import integer, real

TIME_CONSTANT_RANGE_S = (0.03, 0.3)
"""Pneumatic time constant tau_p = 2 C p_0 / ((1 + f) Q_0) over the estimated volumes, flows and fan slopes, s."""

AIR_HEAT_CAPACITY_RATIO = 1.4
"""gamma of air: the cushion air is compressed adiabatically."""

ATMOSPHERIC_PRESSURE_PA = 101_325.0
"""Standard atmosphere, Pa."""

PAIR_VOLUME_RANGE_M3 = (244.0, 400.0)
"""Air volume of one fore/aft compartment pair (half the cushion, its water depression and ducts), m^3."""

PAIR_LIFT_FLOW_RANGE_M3_S = (60.0, 175.0)
"""Lift flow through one fore/aft compartment pair (half the craft's 120-350 m^3/s), m^3/s."""


def _check_dt(dt_s: float) -> float:
    return real("dt_s", dt_s, 0.0, 0.5, "s", low_open=True)


@dataclass(frozen=True)
class LinearValve:
    """A first-order pressure lag with asymmetric authority and a slew limit.

    The applied command u is a fraction of dp_max = ``down_ratio`` p_0 (so the gain per unit action equals
    the symmetric actuator's of the same dp_max): the action clipped to [-1, ``up_ratio`` / ``down_ratio``],
    then |u_k - u_{k-1}| <= ``slew_per_s`` dt. Zero action stays zero pressure change; [-1, 1] is not mapped
    affinely onto the asymmetric range.

    Attributes:
        time_constant_s: tau of the pressure response, s, in [0.03, 0.3].
        up_ratio: largest pressure rise, fraction of p_0, in (0, ``down_ratio``] (a vent valve raises the
            pressure by at most the fan margin).
        down_ratio: largest pressure drop dp_max / p_0, in (0, 1].
        slew_per_s: largest rate of change of u, dp_max/s, > 0 (inf: none).
    """

    time_constant_s: float = 0.1
    up_ratio: float = 0.1
    down_ratio: float = 0.2
    slew_per_s: float = 10.0

    def __post_init__(self) -> None:
        real("time_constant_s", self.time_constant_s, *TIME_CONSTANT_RANGE_S, unit="s")
        real("down_ratio", self.down_ratio, 0.0, 1.0, "of p_0", low_open=True)
        real("up_ratio", self.up_ratio, 0.0, self.down_ratio, "of p_0 (at most down_ratio)", low_open=True)
        real("slew_per_s", self.slew_per_s, 0.0, math.inf, "dp_max/s", low_open=True, allow_inf=True)

    @property
    def max_pressure_ratio(self) -> float:
        """dp_max / p_0 of the linear model the applied command drives."""
        return self.down_ratio

    @property
    def upper(self) -> float:
        """Largest applied command, fraction of dp_max (the smallest is -1)."""
        return self.up_ratio / self.down_ratio

    def batch(self, dt_s: float, n_compartments: int) -> IdealActuator:
        """The valves of a batch of crafts stepped every ``dt_s`` (s); ``reset(n)`` before the first step."""
        return IdealActuator(integer("n_compartments", n_compartments), self.slew_per_s * _check_dt(dt_s),
                             -1.0, self.upper)


LINEAR_VALVES = {
    "ideal": LinearValve(0.1, 0.2, 0.2, math.inf),
    "central": LinearValve(0.1, 0.1, 0.2, 10.0),
    "slow": LinearValve(0.2, 0.1, 0.2, 5.0),
}
"""``ideal``: the symmetric actuator of ``actuators.Actuators()`` (+-0.2 p_0, tau 0.1 s, no slew limit);
``central``: a vent valve with the central estimates; ``slow``: its slow pneumatics and stroke."""


@dataclass(frozen=True)
class NonlinearValve:
    """A vent valve with orifice outflow, fan slope and bias opening, per compartment pair.

    With x = dp / p_0 and the valve area alpha A_0 (A_0 the bias opening, alpha in [0, ``open_area_ratio``]):

        C p_0 dx/dt = Q_0 [1 - (f/2) x - ((1 - beta) + beta alpha) sqrt(1 + x)],

    which linearises at x = 0, alpha = 1 to tau_p dx/dt = -x - 2 beta (alpha - 1) / (1 + f). The action a
    sets alpha = 1 - k a, k = ``gain_ratio`` (1 + f) / (2 beta): a = 0 is the bias opening (passive) and the
    small-signal gain is ``gain_ratio`` p_0 per unit action, the linear valve's with ``down_ratio`` =
    ``gain_ratio``. The valve position a is clipped to where alpha is in [0, ``open_area_ratio``] and to
    [-1, 1], and slews at most ``stroke_slew_per_s``.

    Attributes:
        bias_share: beta, the share of the lift flow the bias opening vents, in [0.05, 0.2].
        fan_slope: f, the fan characteristic's slope relative to the leak's, in [0.5, 1.5].
        open_area_ratio: r, the fully open valve area over the bias opening, in [2, 4].
        time_constant_s: tau_p = 2 C p_0 / ((1 + f) Q_0), s, in [0.03, 0.3] (see :func:`pair_time_constant_s`).
        gain_ratio: small-signal pressure change per unit action, fraction of p_0, in (0, 1].
        stroke_slew_per_s: largest rate of the valve position, action units/s, > 0 (inf: none).
    """

    bias_share: float = 0.1
    fan_slope: float = 1.0
    open_area_ratio: float = 3.0
    time_constant_s: float = 0.1
    gain_ratio: float = 0.2
    stroke_slew_per_s: float = 10.0

    def __post_init__(self) -> None:
        real("bias_share", self.bias_share, 0.05, 0.2)
        real("fan_slope", self.fan_slope, 0.5, 1.5)
        real("open_area_ratio", self.open_area_ratio, 2.0, 4.0)
        real("time_constant_s", self.time_constant_s, *TIME_CONSTANT_RANGE_S, unit="s")
        real("gain_ratio", self.gain_ratio, 0.0, 1.0, "of p_0", low_open=True)
        real("stroke_slew_per_s", self.stroke_slew_per_s, 0.0, math.inf, "action units/s", low_open=True,
             allow_inf=True)

    @property
    def max_pressure_ratio(self) -> float:
        """dp_max / p_0 of the linear model the applied command drives."""
        return self.gain_ratio

    @property
    def opening_gain(self) -> float:
        """k: the valve area ratio per unit action, alpha = 1 - k a."""
        return self.gain_ratio * (1 + self.fan_slope) / (2 * self.bias_share)

    @property
    def lower(self) -> float:
        """Lowest valve position: fully open or -1, action units."""
        return max(-1.0, (1 - self.open_area_ratio) / self.opening_gain)

    @property
    def upper(self) -> float:
        """Highest valve position: closed or 1, action units."""
        return min(1.0, 1 / self.opening_gain)

    def static_pressure_ratio(self, position: np.ndarray | float) -> np.ndarray:
        """Steady dp / p_0 at valve ``position`` (action units, clipped to [lower, upper])."""
        a = np.clip(position, self.lower, self.upper)
        return static_pressure_ratio(self.bias_share, self.fan_slope, 1 - self.opening_gain * a)

    def batch(self, dt_s: float, n_compartments: int) -> NonlinearValves:
        """The valves of a batch of crafts stepped every ``dt_s`` (s); ``reset(n)`` before the first step."""
        return NonlinearValves(self, dt_s, n_compartments)


NONLINEAR_VALVES = {
    "central": NonlinearValve(),
    "slow": NonlinearValve(time_constant_s=0.2, stroke_slew_per_s=5.0),
}
"""Orifice valves whose small-signal time constant and slew equal the linear ``central`` and ``slow`` ones
(beta 0.1, f 1, r 3: the valve positions [-1, 0.5] of the linear ones, static limits -0.177 / +0.107 p_0)."""


def static_pressure_ratio(bias_share: float, fan_slope: float, area_ratio: np.ndarray | float) -> np.ndarray:
    """Steady dp / p_0 x solving 1 - (f/2) x = ((1 - beta) + beta alpha) sqrt(1 + x) for valve area ratio
    ``area_ratio`` alpha: with s = sqrt(1 + x), (f/2) s^2 + c s - (1 + f/2) = 0, c = (1 - beta) + beta alpha."""
    f = fan_slope
    c = (1 - bias_share) + bias_share * np.asarray(area_ratio, dtype=float)
    s = (np.sqrt(c * c + f * (2 + f)) - c) / f
    return np.asarray(s * s - 1)


def _pair(volume_m3: float, lift_flow_m3_s: float, cushion_pressure_pa: float) -> tuple[float, float, float]:
    """Checked V, Q_0 and p_0 of one fore/aft pair, and its capacitance C = V / (gamma p_abs), m^3/Pa."""
    v = real("volume_m3", volume_m3, *PAIR_VOLUME_RANGE_M3, unit="m^3")
    q = real("lift_flow_m3_s", lift_flow_m3_s, *PAIR_LIFT_FLOW_RANGE_M3_S, unit="m^3/s")
    p0 = real("cushion_pressure_pa", cushion_pressure_pa, 0.0, math.inf, "Pa", low_open=True)
    return q, p0, v / (AIR_HEAT_CAPACITY_RATIO * (ATMOSPHERIC_PRESSURE_PA + p0))


def pair_time_constant_s(volume_m3: float, lift_flow_m3_s: float, fan_slope: float,
                         cushion_pressure_pa: float) -> float:
    """tau_p = 2 C p_0 / ((1 + f) Q_0) of one fore/aft pair, s, from its air volume V (m^3, in [244, 400]), its
    lift flow Q_0 (m^3/s, in [60, 175]) and p_0 (Pa); C = V / (gamma p_abs), p_abs = p_atm + p_0."""
    q, p0, capacitance_m3_pa = _pair(volume_m3, lift_flow_m3_s, cushion_pressure_pa)
    return 2 * capacitance_m3_pa * p0 / ((1 + real("fan_slope", fan_slope, 0.5, 1.5)) * q)


def pair_pneumatic_slew_pa_s(bias_share: float, volume_m3: float, lift_flow_m3_s: float,
                             cushion_pressure_pa: float) -> float:
    """beta Q_0 / C, Pa/s: the pressure rate right after the bias opening of one fore/aft pair slams shut."""
    q, _, capacitance_m3_pa = _pair(volume_m3, lift_flow_m3_s, cushion_pressure_pa)
    return real("bias_share", bias_share, 0.05, 0.2) * q / capacitance_m3_pa


def _etdrk4_weights(rate_1_s: float, h_s: float) -> tuple[float, ...]:
    """Scalar ETDRK4 (Cox and Matthews 2002) weights for dx/dt = -rate x + F(x) over a step h: e^z, e^(z/2),
    (h/2) phi_1(z/2) and h times the weights of F at the four stages, z = -rate h. The phi functions come from the
    exponential of an augmented matrix (no cancellation at small z)."""
    def phis(z: float) -> np.ndarray:
        m = np.diag([1.0, 1.0, 1.0], 1)
        m[0, 0] = z
        return expm(m)[0]  # e^z, phi_1, phi_2, phi_3

    z = -rate_1_s * h_s
    e, p1, p2, p3 = phis(z)
    e_half, q1 = phis(z / 2)[:2]
    return e, e_half, h_s / 2 * q1, h_s * (p1 - 3 * p2 + 4 * p3), h_s * 2 * (p2 - 2 * p3), h_s * (4 * p3 - p2)


class NonlinearValves:
    """A batch of :class:`NonlinearValve` s as a :class:`~aalc_gym.actuators.CommandPath`: the valve positions
    (an :class:`~aalc_gym.actuators.IdealActuator` with the valve's stroke and slew) and the pressures
    x = dp / p_0, (n, N) arrays with a column per craft.

    Each step the position is held and the pressure ODE is integrated by exponential time differencing
    (ETDRK4: the linear part -x / tau_p exactly, the remainder to fourth order) in ceil(2 dt / tau_p) equal
    sub-steps (h <= tau_p / 2). At dt 0.05 s over the corners of the parameter ranges its one-step error
    against scipy's DOP853 is at most 4.8e-7 p_0, against 9.2e-5 p_0 for classical RK4 with the same sub-steps
    (``benchmarks/valve_integration.py`` prints the figures; ``n_substeps`` overrides the count). The linearised
    valve is integrated exactly, and zero action from zero pressure stays exactly zero.

    :meth:`apply` returns the equivalent applied command u_eq = (x_{k+1} - e x_k) / ((1 - e) gain), e =
    exp(-dt / tau_p), with which the linear model's pressure state equals p_0 x_{k+1} at every step end. Within a
    step the linear model's exponential path differs from the ODE's: under position jumps across the whole
    range by at most 5.4e-4 p_0 (3.6e-4 p_0 in the step mean) for the central valve and 5.8e-3 p_0 (3.8e-3 p_0)
    at the fastest corner (tau_p 0.03 s, beta 0.2, f 0.5), dt 0.05 s (the benchmark prints these too).

    Attributes:
        lower, upper: (n,) the bounds of the valve position, action units.
        slew_per_step: (1,) the largest change of the valve position per step, action units (inf: none).
        applied: (n, N) the last equivalent applied command u_eq, fractions of dp_max.
    """

    def __init__(self, valve: NonlinearValve, dt_s: float, n_compartments: int, n_substeps: int | None = None) -> None:
        self.valve = valve
        self.dt_s = _check_dt(dt_s)
        self.stroke = IdealActuator(integer("n_compartments", n_compartments),
                                    valve.stroke_slew_per_s * self.dt_s, valve.lower, valve.upper)
        self.lower, self.upper, self.slew_per_step = self.stroke.lower, self.stroke.upper, self.stroke.slew_per_step
        tau = valve.time_constant_s
        self.n_substeps = (math.ceil(2 * self.dt_s / tau * (1 - 1e-12)) if n_substeps is None
                           else integer("n_substeps", n_substeps))
        self._weights = _etdrk4_weights(1 / tau, self.dt_s / self.n_substeps)
        self._decay = math.exp(-self.dt_s / tau)  # e of the linear model
        # Q_0 / (C p_0) = 2 / ((1 + f) tau_p), times beta k = gain (1 + f) / 2 on the action's term
        self._action_rate_1_s = valve.gain_ratio / tau
        self._quadratic_rate_1_s = 1 / (2 * tau * (1 + valve.fan_slope))
        self._x = np.zeros((n_compartments, 0))
        self.applied = np.zeros((n_compartments, 0))

    @property
    def position(self) -> np.ndarray:
        """(n, N) the valve positions of the last step, action units (the path's state)."""
        return self.stroke.applied

    @property
    def pressure_ratio(self) -> np.ndarray:
        """(n, N) the pressure changes dp / p_0 now."""
        return self._x.copy()

    def reset(self, n_crafts: int) -> None:
        """N crafts' valves at the bias opening, their pressures at their design value."""
        self.stroke.reset(n_crafts)
        self._x = np.zeros_like(self.stroke.applied)
        self.applied = np.zeros_like(self._x)

    @property
    def constants(self) -> tuple[tuple[float, ...], float, float, int]:
        """The arguments of :func:`orifice_step` after the state: the ETDRK4 weights, the action's and the
        quadratic term's rates (1/s) and the sub-steps per step."""
        return self._weights, self._action_rate_1_s, self._quadratic_rate_1_s, self.n_substeps

    @property
    def decay(self) -> float:
        """e = exp(-dt / tau_p) of the linear model the equivalent applied command drives."""
        return self._decay

    def advance(self, x: np.ndarray, position: np.ndarray) -> np.ndarray:
        """dp / p_0 one step after ``x``, the valves held at ``position`` (action units; arrays of one shape)."""
        return orifice_step(x, position, *self.constants, np.sqrt)

    def apply(self, command: np.ndarray) -> np.ndarray:
        """Move the valves to ``command`` (n, N) (clipped, slew-limited), integrate the pressures over the step
        and return the equivalent applied command u_eq (n, N), a fraction of dp_max, kept as :attr:`applied`."""
        x0 = self._x
        self._x = self.advance(x0, self.stroke.apply(command))
        self.applied = (self._x - self._decay * x0) / ((1 - self._decay) * self.valve.gain_ratio)
        return self.applied


def orifice_step(x, position, weights: tuple[float, ...], action_rate_1_s: float, quadratic_rate_1_s: float,
                 n_substeps: int, sqrt):
    """:meth:`NonlinearValves.advance` written against any array namespace's ``sqrt`` (numpy's, or jax.numpy's
    for :mod:`aalc_gym.envs.jax_env`): dp / p_0 one step after ``x``, the valves held at ``position``, by
    ``n_substeps`` ETDRK4 sub-steps of ``weights`` (:func:`_etdrk4_weights`) on
    dx/dt = -x / tau_p + F(x), F = (Q_0 / (C p_0)) [beta k a sqrt(1 + x) + 1 + x/2 - sqrt(1 + x)], the last
    terms written as x^2 / (4 (1 + x/2 + sqrt(1 + x))) (no cancellation near x = 0)."""
    e, e_half, w_half, w1, w23, w4 = weights
    drive = action_rate_1_s * position  # (Q_0 / (C p_0)) beta k a

    def remainder(x):
        s = sqrt(1 + x)
        return drive * s + quadratic_rate_1_s * x * x / (1 + 0.5 * x + s)

    for _ in range(n_substeps):
        f1 = remainder(x)
        xa = e_half * x + w_half * f1
        f2 = remainder(xa)
        xb = e_half * x + w_half * f2
        f3 = remainder(xb)
        xc = e_half * xa + w_half * (2 * f3 - f1)
        x = e * x + w1 * f1 + w23 * (f2 + f3) + w4 * remainder(xc)
    return x
