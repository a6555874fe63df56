"""What an observation's record of the probe allows: the best linear law on a plain history against the memory.

Per Table 2 row (the comparison's conditions, the env ``--env``, by default the ideal actuator's), the stationary,
unconstrained cost J (minus the reward's quadratic part per step; passive about 1; docs/model.md section 12) of
the best law u = -K x - F * eta_B whose probe filter F a policy could build from its observation's features of
the probe's record (``aalc_gym.causal.basis_law``, K the LQR gain):

* the plain LQR (no probe);
* a plain history of ``--history`` samples (the filter's first H taps free);
* the memory (``memory_channels`` M Laguerre filters at ``memory_time_constant_s`` tau,
  ``aalc_gym.envs.memory``) for each M of ``--channels`` and tau of ``--time-constants``;
* the long probe LQR (the classical design, 300 taps) and the optimal causal law on the probe's record.

All at the probe's white noise ``--noise`` (m, default 0: the comparison's exact sensors; the optimal causal
law at ``max(--noise, 1 mm)``, since its spectral factor needs a floor above zero). The long probe LQR is
designed for the env's sensors (exact on the default env), not for ``--noise``. A policy is nonlinear and could
do better than the best linear law on its features only by nonlinear use of them; the figures are the linear
laws' floors, not the learners'. The analysis covers the probe's record alone: the accelerometer's history and
memory are fed back through the closed loop, which this linear analysis leaves out.

    python benchmarks/memory_capacity.py [--env ID] [--history 10] [--channels 8 16 24]
        [--time-constants 0.2 0.3 0.5] [--noise 0]
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import aalc_gym.envs  # noqa: F401  (registers the envs)
from aalc_gym import causal
from aalc_gym.envs.memory import MAX_MEMORY_CHANNELS, MEMORY_TIME_CONSTANT_RANGE_S, laguerre_impulses
from aalc_gym.validation import integer, real
from agents.controllers.lqr import ProbeLQR
from agents.evaluation.rollouts import table2_conditions

OPTIMUM_NOISE_FLOOR_M = 0.001
"""The least probe noise the optimal causal law is computed at, m (its spectral factor needs a floor > 0)."""
IMPULSE_S = 60.0
"""Length of the memory's impulse responses in the basis, s (the slowest filters' tails are below 1e-6 by then)."""


def costs(env, options: dict, history: int, memories: list[tuple[int, float]], noise_m: float) -> list[float]:
    """The row's costs, in the module docstring's order."""
    env.reset(seed=0, options=options)
    model = env.control_model()
    problem = causal.from_control_model(model)
    k, _ = causal.lqr(problem)

    def best(basis: np.ndarray) -> float:
        return causal.law_cost(problem, k, causal.basis_law(problem, k, basis, noise_m), noise_m)

    long = ProbeLQR.long().design_gain(model)
    steps = int(round(IMPULSE_S / model.dt_s))
    return [causal.law_cost(problem, k), best(np.eye(history)),
            *(best(laguerre_impulses(m, model.dt_s, tau, steps)) for m, tau in memories),
            causal.law_cost(problem, long[:, : problem.n_x], long[:, problem.n_x :].T, noise_m),
            causal.causal_optimum(problem, max(noise_m, OPTIMUM_NOISE_FLOOR_M)).cost]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="aalc_gym/JeffB-v1", help="env id, e.g. aalc_gym/JeffBValve-v1 (linear)")
    parser.add_argument("--history", type=int, default=10, help="samples of the plain history")
    parser.add_argument("--channels", type=int, nargs="+", default=[8, 16, 24], help="memory channels M")
    parser.add_argument("--time-constants", type=float, nargs="+", default=[0.2, 0.3, 0.5],
                        help="memory time constants tau, s")
    parser.add_argument("--noise", type=float, default=0.0, help="probe white noise, m (default 0: exact)")
    args = parser.parse_args(argv)
    history = integer("--history", args.history, 1, 1000)
    memories = [(integer("--channels", m, 1, MAX_MEMORY_CHANNELS),
                 real("--time-constants", tau, *MEMORY_TIME_CONSTANT_RANGE_S, unit="s"))
                for m in args.channels for tau in args.time_constants]
    noise = real("--noise", args.noise, 0.0, 1.0, unit="m")
    env = gym.make(args.env).unwrapped
    header = ["row", "LQR", f"history {history}", *(f"M{m} tau {tau:g}" for m, tau in memories), "long probe LQR",
              f"causal opt (noise {max(noise, OPTIMUM_NOISE_FLOOR_M):g} m)"]
    print(f"{args.env}: J (passive ~1) of the best linear law on each record of the probe, noise {noise:g} m")
    print(" | ".join(header), flush=True)
    for c in table2_conditions():
        row = costs(env, c.reset_options, history, memories, noise)
        print(" | ".join([str(c.row), *(f"{v:.3f}" for v in row)]), flush=True)


if __name__ == "__main__":
    main()
