"""Tune the probe MPC's horizon and weights per plant on the tuning seeds; write ``agents/tuned/probe_mpc.json``.

    python benchmarks/tune_probe_mpc.py                       # the plants ideal, valve, valve_slow
    python benchmarks/tune_probe_mpc.py --plants valve --episodes 4

For each plant, a coordinate search in a fixed order: the horizon (10, 20 steps) at effort scale 1 and no
rate weight, then the effort scale (0.5, 2) at the best horizon, then the rate weight (0.005, 0.02: once and
four times the reward's effort weight per compartment) at the best of those. Each candidate runs ``--episodes``
60-s episodes per Table 2 condition, seeded from ``agents.runs.config.TUNE_SEED`` (never the comparison's seeds);
its objective is the mean over the five conditions of its cost relative to the passive craft's on the same
episodes. It prints every candidate's costs and objective, the choice and the budget (candidates, episodes,
seconds), and stores the choice with its objective.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from agents.common.plants import plant_kwargs
from agents.controllers.controller import Controller, Passive
from agents.controllers.mpc import TUNED, ProbeMPC
from agents.evaluation import rollouts
from agents.runs.config import TUNE_SEED

HORIZONS = (10, 20)
EFFORT_SCALES = (0.5, 2.0)
RATE_WEIGHTS = (0.005, 0.02)
EPISODE_S = 60.0


def costs(controller: Controller, plant: str, seeds: list[int]) -> np.ndarray:
    """(5,) the controller's cost (minus the reward per step) at the Table 2 conditions on ``plant``."""
    controller.env_kwargs = plant_kwargs(plant)
    return np.array([rollouts.run_episodes(controller, c, seeds, EPISODE_S).significant()["cost"]
                     for c in rollouts.table2_conditions()])


def tune(plant: str, seeds: list[int]) -> dict:
    """The coordinate search of the module docstring on ``plant``: the chosen weights and what was tried."""
    passive = costs(Passive(), plant, seeds)
    tried: dict[tuple, float] = {}

    def objective(horizon: int, effort_scale: float, rate_weight: float) -> float:
        key = (horizon, effort_scale, rate_weight)
        if key not in tried:
            relative = costs(ProbeMPC(horizon, effort_scale, rate_weight), plant, seeds) / passive
            tried[key] = float(relative.mean())
            print(f"  {plant}: horizon {horizon:2d} effort_scale {effort_scale:4g} rate_weight {rate_weight:5g}: "
                  f"costs {' / '.join(f'{c:.4f}' for c in relative)}, mean {tried[key]:.4f}", flush=True)
        return tried[key]

    horizon = min(HORIZONS, key=lambda h: objective(h, 1.0, 0.0))
    effort = min((1.0, *EFFORT_SCALES), key=lambda e: objective(horizon, e, 0.0))
    rate = min((0.0, *RATE_WEIGHTS), key=lambda r: objective(horizon, effort, r))
    best = {"horizon": horizon, "effort_scale": effort, "rate_weight": rate}
    print(f"  {plant}: chose {best}, mean relative cost {tried[(horizon, effort, rate)]:.4f} "
          f"({len(tried)} candidates)", flush=True)
    return {"weights": best, "objective": tried[(horizon, effort, rate)], "candidates": len(tried)}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--plants", nargs="+", default=["ideal", "valve", "valve_slow"])
    parser.add_argument("--episodes", type=int, default=2, help="60-s episodes per condition and candidate")
    parser.add_argument("--out", default=str(TUNED))
    args = parser.parse_args(argv)
    for plant in args.plants:
        plant_kwargs(plant)  # a clear error before any run
    seeds = list(range(TUNE_SEED, TUNE_SEED + args.episodes))
    out = Path(args.out)
    table = json.loads(out.read_text()) if out.exists() else {}  # the other plants' entries are kept
    start = time.perf_counter()
    for plant in args.plants:
        entry = tune(plant, seeds)
        entry.update(seeds=[seeds[0], seeds[-1]], episode_s=EPISODE_S)
        table[plant] = entry
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(table, indent=2) + "\n")  # after each plant
    print(f"budget: {sum(e['candidates'] for p, e in table.items() if p in args.plants)} candidates x 5 conditions x "
          f"{args.episodes} episodes of {EPISODE_S:g} s, {time.perf_counter() - start:.0f} s; wrote {args.out}")


if __name__ == "__main__":
    main()
