"""Accuracy of the nonlinear vent valve's step integration, and what the linear model's seam leaves out.

    python benchmarks/valve_integration.py

For valves at the corners of the parameter ranges (docs/model.md section 8) stepped every 0.05 s under
actions that slam between the position limits and then jump at random (no stroke slew, the hardest case),
it prints, per valve:

- the largest one-step error of the valve's integrator (ETDRK4, ceil(2 dt / tau_p) sub-steps) against
  scipy's DOP853 at rtol 1e-12 started from the same state, and for comparison that of classical RK4 with the
  same sub-steps and of ETDRK4 with a single step, in p_0;
- within a step (the valve presets too), the largest distance between the nonlinear pressure path and the linear model's
  exponential path driven by the equivalent applied command (they meet at both ends), and the difference
  of their step means, in p_0.

Deterministic (seed 0).
"""

from __future__ import annotations

import argparse
import itertools
import math

import numpy as np
from scipy.integrate import solve_ivp

from aalc_gym.valves import NONLINEAR_VALVES, NonlinearValve, NonlinearValves

DT_S = 0.05
N_RANDOM = 40


def rate(valve: NonlinearValve, x: np.ndarray, a: float) -> np.ndarray:
    """dx/dt of the pressure ODE at valve position ``a``, 1/s."""
    f = valve.fan_slope
    return 2 / (valve.time_constant_s * (1 + f)) * (1 - f / 2 * x - (1 - valve.opening_gain * valve.bias_share * a)
                                                    * np.sqrt(1 + x))


def rk4(valve: NonlinearValve, x: float, a: float, n_substeps: int) -> float:
    h = DT_S / n_substeps
    for _ in range(n_substeps):
        k1 = rate(valve, x, a)
        k2 = rate(valve, x + h / 2 * k1, a)
        k3 = rate(valve, x + h / 2 * k2, a)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + rate(valve, x + h * k3, a))
    return float(x)


def measure(valve: NonlinearValve, rng: np.random.Generator) -> dict[str, float]:
    """The worst figures over the action sequence, each step started from the reference state."""
    lo, hi = valve.lower, valve.upper
    actions = np.concatenate([[lo, hi, lo, 0.0, hi, 0.0], rng.uniform(lo, hi, N_RANDOM)])
    bank, single = NonlinearValves(valve, DT_S, 1), NonlinearValves(valve, DT_S, 1, n_substeps=1)
    gain, tau = valve.gain_ratio, valve.time_constant_s
    decay = np.exp(-DT_S / tau)
    t = np.linspace(0.0, DT_S, 201)
    decay_t = np.exp(-t / tau)
    worst = dict.fromkeys(("etdrk4", "rk4", "etdrk4_1", "path_max", "path_mean"), 0.0)
    x = 0.0
    for a in actions:
        ref = solve_ivp(lambda _t, y, a=a: rate(valve, y, a), (0.0, DT_S), [x], method="DOP853", rtol=1e-12,
                        atol=1e-14, dense_output=True)
        exact = float(ref.y[0, -1])
        x_next = float(bank.advance(np.array([x]), np.array([a]))[0])
        worst["etdrk4"] = max(worst["etdrk4"], abs(x_next - exact))
        worst["rk4"] = max(worst["rk4"], abs(rk4(valve, x, a, bank.n_substeps) - exact))
        worst["etdrk4_1"] = max(worst["etdrk4_1"], abs(float(single.advance(np.array([x]), np.array([a]))[0]) - exact))
        u_eq = (x_next - decay * x) / ((1 - decay) * gain)  # what NonlinearValves.apply returns
        gap = decay_t * x + (1 - decay_t) * gain * u_eq - ref.sol(t)[0]
        worst["path_max"] = max(worst["path_max"], float(np.abs(gap).max()))
        worst["path_mean"] = max(worst["path_mean"], abs(float(np.mean((gap[1:] + gap[:-1]) / 2))))
        x = exact
    return worst


def main() -> None:
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    rng = np.random.default_rng(0)
    print("| tau_p (s) | beta | f | r | sub-steps | ETDRK4 error (p_0) | RK4 error (p_0) | ETDRK4 1 step (p_0) "
          "| path gap max (p_0) | step-mean gap (p_0) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    totals: dict[str, float] = {}
    corners = [NonlinearValve(beta, f, r, tau, 0.2, math.inf)
               for tau, beta, f, r in itertools.product((0.03, 0.1, 0.3), (0.05, 0.2), (0.5, 1.5), (2.0, 4.0))]
    for name, valve in [(f"{v.time_constant_s}", v) for v in corners] + [
            (f"{name} preset: {v.time_constant_s}", v) for name, v in NONLINEAR_VALVES.items()]:
        w = measure(valve, rng)
        if valve in corners:
            totals = {k: max(totals.get(k, 0.0), v) for k, v in w.items()}
        print(f"| {name} | {valve.bias_share} | {valve.fan_slope} | {valve.open_area_ratio} "
              f"| {NonlinearValves(valve, DT_S, 1).n_substeps} | " + " | ".join(f"{v:.1e}" for v in w.values()) + " |")
    print("worst over the corners: " + ", ".join(f"{k} {v:.2e} p_0" for k, v in totals.items()))


if __name__ == "__main__":
    main()
