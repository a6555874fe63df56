"""The long-predictor probe designs against today's and the causal reference, at the Table 2 rows.

    OPENBLAS_NUM_THREADS=1 python benchmarks/causal_design.py [--plant ideal] [--sea-time 240] [--first-seed S]
        [--pairs-only] [--out DIR]
    OPENBLAS_NUM_THREADS=1 python benchmarks/causal_design.py --analytic
    OPENBLAS_NUM_THREADS=1 python benchmarks/causal_design.py --references [--plant ideal]

Comparison (``agents.evaluation.comparison.compare`` on ``--plant``, ``--sea-time`` s of 60-s episodes per row
from ``--first-seed``, by default the comparison's held-out seeds): every classical design of the comparison
(``--pairs-only``: today's probe LQR and probe MPC, 30 taps, nugget 1e-2, an empty history at the start, and the
new ones, ``probe_lqr_long`` and the tuned ``probe_mpc_long``: 300 taps, nugget 1e-6, the backcast), per row
their cost (minus the reward per step, passive = 1), the best classical design, the causal reference
(``agents.evaluation.comparison.causal_reference``) and the new designs' quadratic cost and gap to it; then each
new design's change of cost against today's, paired per episode (mean and standard error over the episodes of
the per-episode change). ``--out`` also writes the comparison's files there.

``--analytic`` (the ideal actuator; the design model of every plant): per row, the stationary cost
(``aalc_gym.causal.law_cost``) of the long predictor's linear law, the probe MPC's own where nothing binds
(effort scales 1 and the tuned plant's), against the optimal causal law on the probe's record
(``aalc_gym.causal.causal_optimum``) at the same white-noise floor: the floor sqrt(nugget R(0)) its nugget
stands for, and the module's default 0.03 m with the law designed for it (``probe_system``'s ``noise_m2``: its
white share sigma^2 / R(0) on both fits, as the designs set it from a plant's noisy sensors); the shipped law with
that noise and without; and the shipped law simulated through the env unclipped
(``aalc_gym.envs.linear_law.run_law``: a sea 0.01 times the row's Hs, 4 seeds x 300 s, the first 30 s unscored,
noise-free probe) over its noise-free analytic cost.

``--references``: per row the comparison's causal reference (every sensor at its documented noise), beside the
probe's alone at 0.03 m (``causal_optimum``) and their non-causal counterparts.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import aalc_gym.envs  # noqa: F401  (registers the envs)
from aalc_gym import causal
from aalc_gym.envs.control import ControlModel
from aalc_gym.envs.linear_law import run_law
from agents.common.plants import plant_kwargs
from agents.controllers.classical import classical_controllers
from agents.controllers.controller import Passive, single
from agents.controllers.lqr import (
    LONG_NAME,
    LONG_NUGGET,
    LONG_TAPS,
    ProbeLQR,
    probe_autocorrelation,
    probe_sea,
    probe_system,
)
from agents.controllers.mpc import TUNED_NAME, ProbeMPC
from agents.evaluation.comparison import causal_reference, compare
from agents.evaluation.reports import write_outputs
from agents.evaluation.rollouts import Records, table2_conditions
from agents.runs.config import COMPARE_SEED


def comparison(plant: str, sea_time_s: float, first_seed: int, out: str | None, pairs_only: bool) -> None:
    start = time.perf_counter()
    entries = [c for c in classical_controllers(plant) if not pairs_only or c.name in {*PAIRS, *PAIRS.values()}]
    comp = compare([Passive(), *entries], table2_conditions(), sea_time_s, first_seed, plant=plant)
    print(f"plant {plant}: {len(comp.seeds)} x {comp.episode_s:g} s per row, seeds {comp.seeds[0]}..{comp.seeds[-1]}")
    for e in entries:
        if isinstance(e, ProbeLQR) and e.name in PAIRS.values():
            print(f"  {e.name}: {design_text(e)}")
    names = comp.controllers[1:]
    print("\ncost (minus the reward per step, passive = 1); quadratic cost and its gap to the causal reference:")
    print("| row | " + " | ".join(names) + " | best classical | causal reference (quadratic) | "
          + " | ".join(f"{n} quadratic (gap)" for n in PAIRS.values()) + " |")
    print("|---|" + "---|" * (len(names) + 2 + len(PAIRS)))
    for i, c in enumerate(comp.conditions):
        reference = comp.references[i]
        cells = [f"{comp.results[i][n]['cost']:.4f}" for n in names] + [str(comp.best_classical(i))]
        cells.append("-" if reference is None else f"{reference['cost']:.4f}")
        for n in PAIRS.values():
            gap = comp.gap_to_reference_pct(i, n)
            cells.append(f"{comp.results[i][n]['quadratic_cost']:.4f}" + ("" if gap is None else f" ({gap:+.1f}%)"))
        print(f"| {c.row} | " + " | ".join(cells) + " |")
    print("\nchange of cost, paired per episode (mean +- standard error over the episodes):")
    print("| row | " + " | ".join(f"{new} vs {old}" for old, new in PAIRS.items()) + " |")
    print("|---|" + "---|" * len(PAIRS))
    for i, c in enumerate(comp.conditions):
        cells = []
        for old, new in PAIRS.items():
            change = 100 * (episode_costs(comp.records[i][new]) / episode_costs(comp.records[i][old]) - 1)
            se = change.std(ddof=1) / np.sqrt(change.size) if change.size > 1 else float("nan")
            cells.append(f"{change.mean():+.1f}% +- {se:.1f}")
        print(f"| {c.row} | " + " | ".join(cells) + " |")
    if out:
        write_outputs(comp, out)
        print(f"wrote the comparison's files to {out}")
    print(f"({time.perf_counter() - start:.0f} s)")


PAIRS = {"probe_mpc": TUNED_NAME, "probe_lqr": LONG_NAME}
"""Today's design -> the new one with the long predictor and the backcast."""


def episode_costs(records: Records) -> np.ndarray:
    """(episodes,) the mean cost per step of each episode."""
    return records.cost.reshape(-1, records.episode_steps).mean(axis=1)


def design_text(c: ProbeLQR) -> str:
    weights = (f"horizon {c.horizon}, rate_weight {c.rate_weight:g}, " if isinstance(c, ProbeMPC) else "")
    return weights + f"effort_scale {c.effort_scale:g}, {c.taps} taps, nugget {c.nugget:g}, backcast {c.backcast}"


def analytic(plant: str) -> None:
    effort = ProbeMPC.tuned(plant).effort_scale
    env = single(gym.make("aalc_gym/JeffB-v1", max_duration_seconds=300.0))
    noise = causal.PROBE_NOISE_M
    print(f"the long predictor's law ({LONG_TAPS} taps; the MPC's own law where nothing binds) against the causal "
          f"optimum (aalc_gym.causal.causal_optimum) at the same probe noise floor sigma; the floor of the shipped "
          f"nugget {LONG_NUGGET:g} is sqrt(nugget R(0)); at the module's default {noise:g} m the law is designed for "
          f"that noise (white share sigma^2 / R(0)); the law also reads the exact state, which the optimum on the "
          f"probe's record does not, so with a noisy probe it can fall below it; simulated unclipped at 0.01 x Hs "
          f"(4 seeds x 300 s, first 30 s unscored, noise-free)")
    print(f"| row | sigma (m) | causal optimum | law, effort 1 | gap | law, effort {effort:g} | gap | "
          f"optimum at {noise:g} m | law designed for {noise:g} m | gap | shipped law at {noise:g} m | "
          "shipped law noise-free | simulated / analytic |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for c in table2_conditions():
        env.reset(seed=0, options=c.reset_options)
        model = env.control_model()
        problem = causal.from_control_model(model)
        variance = float(probe_autocorrelation(model.passive, model.dt_s, probe_sea(model), 1)[0])
        floor = float(np.sqrt(LONG_NUGGET * variance))
        optimum = causal.causal_optimum(problem, floor).cost
        cells = [f"{floor:.2e}", f"{optimum:.4f}"]
        for scale in (1.0, effort):
            k, taps = law(model, problem, scale)
            cost = causal.law_cost(problem, k, taps, floor)
            cells += [f"{cost:.4f}", f"{100 * (cost / optimum - 1):+.2f}%"]
        at_noise = causal.causal_optimum(problem, noise).cost
        matched = causal.law_cost(problem, *law(model, problem, 1.0, noise**2), noise)
        cells += [f"{at_noise:.4f}", f"{matched:.4f}", f"{100 * (matched / at_noise - 1):+.2f}%",
                  f"{causal.law_cost(problem, k, taps, noise):.4f}"]
        clean = causal.law_cost(problem, k, taps)
        sim = np.array([run_law(env, seed, c.reset_options, k, taps, 0.01, BURN_IN_STEPS)["cost"] for seed in range(4)])
        cells += [f"{clean:.4f}", f"{sim.mean() / clean:.4f} +- {sim.std(ddof=1) / np.sqrt(sim.size) / clean:.4f}"]
        print(f"| {c.row} | " + " | ".join(cells) + " |", flush=True)


BURN_IN_STEPS = 2 * LONG_TAPS
"""Unscored steps at the start of a simulated unclipped episode (30 s): the law's history filled twice over."""


def references(plant: str) -> None:
    """Per row the comparison's causal reference (every sensor) and the probe's alone at its 0.03 m."""
    env = single(gym.make("aalc_gym/JeffB-v1", **plant_kwargs(plant)))
    print(f"plant {plant}: the causal references (quadratic cost, passive = 1), from the episode {COMPARE_SEED}")
    print("| row | every sensor (the comparison's) | its non-causal | probe alone, 0.03 m | its non-causal | "
          "every wave known (unconstrained) |")
    print("|---|---|---|---|---|---|")
    for c in table2_conditions():
        reference = causal_reference(c, plant_kwargs(plant), COMPARE_SEED)
        env.reset(seed=COMPARE_SEED, options=c.reset_options)
        problem = causal.from_control_model(env.control_model())
        probe = causal.causal_optimum(problem)
        passive = problem.passive_cost()
        assert reference is not None
        cells = [reference["cost"], reference["sensor_noncausal_cost"], probe.cost / passive,
                 probe.noncausal_cost / passive, reference["noncausal_cost"]]
        print(f"| {c.row} | " + " | ".join(f"{x:.4f}" for x in cells) + " |", flush=True)


def law(model: ControlModel, problem: causal.Problem, effort_scale: float,
        noise_m2: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The long predictor's probe LQR law (state gain K, probe taps F) of :func:`aalc_gym.causal.law_cost`,
    designed for a probe read with white noise of variance ``noise_m2`` (m^2)."""
    design = ProbeLQR(LONG_TAPS, effort_scale, LONG_NUGGET)
    gain = design.solve(*probe_system(model, probe_sea(model), LONG_TAPS, LONG_NUGGET, noise_m2))
    return gain[:, : problem.n_x], gain[:, problem.n_x:].T


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plant", default="ideal")
    parser.add_argument("--sea-time", type=float, default=240.0)
    parser.add_argument("--first-seed", type=int, default=COMPARE_SEED)
    parser.add_argument("--analytic", action="store_true")
    parser.add_argument("--references", action="store_true", help="only the causal references per row")
    parser.add_argument("--pairs-only", action="store_true", help="only today's designs and the new ones")
    parser.add_argument("--out", help="also write the comparison's files (comparison.md, .json, ...) there")
    args = parser.parse_args(argv)
    if args.analytic:
        analytic(args.plant)
    elif args.references:
        references(args.plant)
    else:
        comparison(args.plant, args.sea_time, args.first_seed, args.out, args.pairs_only)


if __name__ == "__main__":
    main()
