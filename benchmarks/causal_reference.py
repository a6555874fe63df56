"""The analytic causal reference at the Table 2 rows (docs/model.md section 12), and its checks through the env.

Per row (the comparison's conditions: speed, loading, basin Hs, the sea state's Tp; the env ``--env``, by default
the ideal actuator's), the
stationary, unconstrained cost J (minus the reward's quadratic part per step; passive about 1) of:

* passive, the plain LQR and the probe LQR (the comparison's design: 30 taps), analytic (``aalc_gym.causal``);
  the probe LQR also with the probe's documented white noise (0.03 m) on its wave elevation;
* the optimal causal law on the probe's record at that noise floor, the same probe measured over all time
  (non-causal), and the law that knows every wave in advance (the unconstrained counterpart of the
  clairvoyant bound);
* on every measured channel (the state, the bow accelerometer, the probe) with ``--sensor-noise`` times the
  sensors' documented white noise (``aalc_gym.envs.reference``): the LQR and the probe LQR as they read them
  (measured state; the probe less the measured bow motion), the optimal causal law (the all-sensor causal
  reference, ``causal_reference``) and the same channels measured over all time (non-causal);
* the clairvoyant bound (it knows the waves, within the actuator's limits) over ``--bound-seeds`` episodes of
  60 s at the row's own Hs, passive = 1 on the same waves, and the lower bound on a causal controller within
  the limits, the larger of it and the all-sensor reference (``CausalReference.lower_bound``);
* the probe LQR simulated through the env, unclipped: ``--seeds`` episodes of ``--sea-time`` seconds in a sea
  ``--hs-scale`` times the row's Hs (its commands far inside the actuator's range; the reward's motion terms
  are scale-free, the calm-sea floor on their sigmas undone, and its effort term is rescaled by
  1 / hs_scale^2), the first ``--burn-in`` seconds unscored,
  as mean and standard error over the seeds, and the ratio to the analytic figure;
* with ``--clipped``, the same law simulated at the row's own Hs, where the actuator clips it.

    OPENBLAS_NUM_THREADS=1 python benchmarks/causal_reference.py [--env ID] [--seeds 8] [--sea-time 300]
        [--sensor-noise 1] [--bound-seeds 4] [--clipped]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import aalc_gym.envs  # noqa: F401  (registers the envs)
from aalc_gym import causal
from aalc_gym import causal_sensors as cs
from aalc_gym.envs.linear_law import run_law
from aalc_gym.envs.reference import causal_reference, measured_sensors
from agents.controllers.clairvoyant import plan_episode
from agents.controllers.lqr import LQR, ProbeLQR
from agents.evaluation.rollouts import EPISODE_S, table2_conditions


def clairvoyant_cost(env, options: dict, seeds: int) -> float:
    """The clairvoyant bound's mean quadratic cost over ``seeds`` episodes of ``env``, passive = 1 (the passive
    craft's on the same waves)."""
    bound = passive = 0.0
    for seed in range(seeds):
        env.reset(seed=seed, options=options)
        _, scale, _ = env.control_model().cost_rows()
        plan = plan_episode(env)
        bound += plan.quadratic_cost
        passive += float(np.mean(np.sum((plan.passive_outputs * scale) ** 2, axis=1)))
    return bound / passive


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="aalc_gym/JeffB-v1", help="env id, e.g. aalc_gym/JeffBValve-v1 (linear)")
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--sea-time", type=float, default=300.0, help="seconds of sea per simulated episode")
    parser.add_argument("--burn-in", type=float, default=10.0, help="unscored seconds at each episode's start")
    parser.add_argument("--hs-scale", type=float, default=0.01)
    parser.add_argument("--noise", type=float, default=causal.PROBE_NOISE_M, help="probe white noise, m")
    parser.add_argument("--sensor-noise", type=float, default=1.0,
                        help="every measured channel's white noise, times its documented figure")
    parser.add_argument("--bound-seeds", type=int, default=4, help="60 s episodes of the clairvoyant bound")
    parser.add_argument("--clipped", action="store_true", help="also simulate at the row's own Hs")
    args = parser.parse_args()
    sim_env = gym.make(args.env, max_duration_seconds=args.sea_time).unwrapped
    bound_env = gym.make(args.env, max_duration_seconds=EPISODE_S).unwrapped
    burn_in = int(round(args.burn_in / sim_env.dt_s))
    print(f"{args.env}: probe noise floor {args.noise:g} m; sensors at {args.sensor_noise:g} x their documented "
          f"white noise; simulation: {args.seeds} seeds x {args.sea_time:g} s at {args.hs_scale:g} x Hs, first "
          f"{args.burn_in:g} s unscored")
    header = ("row", "passive", "LQR", "probeLQR", "probeLQR+noise", "causal opt", "non-causal probe",
              "LQR sensors", "probeLQR sensors", "causal opt sensors", "non-causal sensors", "non-causal",
              "clairvoyant", "lower bound", "sim probeLQR", "sim/analytic")
    print(" | ".join(header))
    for c in table2_conditions():
        start = time.perf_counter()
        sim_env.reset(seed=0, options=c.reset_options)
        model = sim_env.control_model()
        problem = causal.from_control_model(model)
        lqr_gain, _ = causal.lqr(problem)
        lqr_design, design = LQR(), ProbeLQR()
        lqr_design.design([model])
        design.design([model])
        gain = design.gains[0]
        k, taps = gain[:, : problem.n_x], gain[:, problem.n_x :].T
        sensors = measured_sensors(model, args.sensor_noise)
        on_sensors = [cs.sensor_law_cost(problem, sensors, cs.probe_law_taps(kk, ff, model.output_rows))
                      for kk, ff in ((lqr_design.gains[0], np.zeros((1, problem.n_u))), (k, taps))]
        reference = causal_reference(model, args.sensor_noise)
        bound = lower = np.nan
        if args.bound_seeds:
            bound = clairvoyant_cost(bound_env, c.reset_options, args.bound_seeds)
            lower = reference.lower_bound(bound)
        probe = causal.law_cost(problem, k, taps)
        optimum = causal.causal_optimum(problem, args.noise)
        runs = [run_law(sim_env, seed, c.reset_options, k, taps, args.hs_scale, burn_in) for seed in range(args.seeds)]
        sim = np.array([r["cost"] for r in runs])
        peak = max(r["peak_command"] for r in runs)
        if peak >= 1:
            raise RuntimeError(f"row {c.row}: the law's command reached {peak:.3f}: the run clipped; lower --hs-scale")
        se = sim.std(ddof=1) / np.sqrt(sim.size)
        figures = [problem.passive_cost(), causal.law_cost(problem, lqr_gain), probe,
                   causal.law_cost(problem, k, taps, args.noise), optimum.cost, optimum.noncausal_cost, *on_sensors,
                   reference.cost, reference.sensor_noncausal_cost, reference.noncausal_cost, bound, lower]
        print(f"{c.row} | " + " | ".join(f"{f:.4f}" for f in figures)
              + f" | {sim.mean():.4f} +- {se:.4f} | {sim.mean() / probe:.4f} +- {se / probe:.4f}"
              + f"  (peak |u| {peak:.3f}, {time.perf_counter() - start:.1f} s)", flush=True)
        if args.clipped:
            full = np.array([run_law(sim_env, seed, c.reset_options, k, taps, 1.0, burn_in)["cost"]
                             for seed in range(args.seeds)])
            full_se = full.std(ddof=1) / np.sqrt(full.size)
            print(f"  row {c.row} at its own Hs (clipped): {full.mean():.4f} +- {full_se:.4f} = "
                  f"{full.mean() / probe:.3f} x analytic", flush=True)


if __name__ == "__main__":
    main()
