"""Tune the rate-penalised probe LQR's weights per plant and store them in ``agents/tuned/rate_probe_lqr.json``.

    python benchmarks/tune_rate_probe_lqr.py [--plants ideal valve valve_slow] [--dry-run]

For each plant (``agents.common.plants.PLANTS``) it evaluates every pair of the grid ``EFFORT_SCALES`` x
``RATE_WEIGHTS`` (:class:`agents.controllers.lqr.RateProbeLQR`; rate weight 0 is the plain probe LQR with its effort
weight
scaled) over the five Table 2 conditions, 4 episodes of 60 s each (seeds ``agents.runs.config.TUNE_SEED`` ..
+3, never the comparison seeds), prints the cost per row (passive = 1) and the mean over the rows of every
pair, and chooses the pair of the lowest mean. ``--dry-run`` prints without writing the file.
"""

from __future__ import annotations

import argparse
import itertools
import json

from agents.common.plants import PLANTS, plant_kwargs
from agents.controllers.controller import Passive
from agents.controllers.lqr import TUNED_DIR, RateProbeLQR
from agents.evaluation.comparison import compare
from agents.evaluation.rollouts import table2_conditions
from agents.runs.config import TUNE_SEED

EFFORT_SCALES = (1.0, 2.0, 4.0, 8.0)
RATE_WEIGHTS = (0.0, 0.03, 0.1, 0.3)
SEA_TIME_S = 240.0
"""Sea time per condition and pair: 4 episodes of 60 s."""


def tune(plant: str) -> dict:
    """The grid's costs on ``plant`` and the chosen weights."""
    grid = list(itertools.product(EFFORT_SCALES, RATE_WEIGHTS))
    controllers = [Passive()] + [RateProbeLQR(rate, effort) for effort, rate in grid]
    for i, c in enumerate(controllers):
        c.env_kwargs = plant_kwargs(plant)
        if i:
            c.name = f"effort_scale={grid[i - 1][0]:g} rate_weight={grid[i - 1][1]:g}"
    comp = compare(controllers, table2_conditions(), SEA_TIME_S, first_seed=TUNE_SEED, progress=True)
    tried = []
    for (effort, rate), c in zip(grid, controllers[1:], strict=True):
        costs = [comp.results[i][c.name]["cost"] for i in range(len(comp.conditions))]
        tried.append({"weights": {"rate_weight": rate, "effort_scale": effort}, "costs": costs,
                      "mean_cost": sum(costs) / len(costs)})
        row_costs = " ".join(f"{x:.4f}" for x in costs)
        print(f"{plant:10s} {c.name:32s} {row_costs}  mean {tried[-1]['mean_cost']:.4f}", flush=True)
    best = min(tried, key=lambda t: t["mean_cost"])
    plain = min((t for t in tried if t["weights"]["rate_weight"] == 0), key=lambda t: t["mean_cost"])
    print(f"{plant}: chose {best['weights']} (mean cost {best['mean_cost']:.4f}); best at rate weight 0: "
          f"{plain['weights']} (mean cost {plain['mean_cost']:.4f})")
    return {"weights": best["weights"], "mean_cost": best["mean_cost"], "costs": best["costs"],
            "budget": f"{len(grid)} pairs x 5 Table 2 rows x {len(comp.seeds)} x {comp.episode_s:g} s, seeds "
                      f"{comp.seeds[0]}..{comp.seeds[-1]}"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plants", nargs="+", default=["ideal", "valve", "valve_slow"], choices=list(PLANTS))
    parser.add_argument("--dry-run", action="store_true", help="print the grid and the choice, write nothing")
    args = parser.parse_args()
    table = {plant: tune(plant) for plant in args.plants}
    if not args.dry_run:
        path = TUNED_DIR / f"{RateProbeLQR.name}.json"
        old = json.loads(path.read_text()) if path.exists() else {}
        path.write_text(json.dumps({**old, **table}, indent=2) + "\n")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
