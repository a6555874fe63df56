"""The episode start: each classical entry's cost in 5-s blocks of a 60-s episode against its long-run average.

    OPENBLAS_NUM_THREADS=1 python benchmarks/episode_start.py [--plant ideal] [--seeds 8] [--long-run 180]

For every classical design of the comparison on ``--plant`` (``agents.controllers.classical``) and every Table 2
row, ``--seeds`` episodes of ``--long-run`` seconds (the comparison's held-out seeds from
``agents.runs.config.COMPARE_SEED``; each episode starts as the comparison's do) give the cost per step (minus
the reward, all its terms) of each 5-s block of the first 60 s and the long-run average: the mean over the steps
from 60 s to the episode's end. It prints, per entry and row, each block's cost over that average (1: as
stationary as the long run) and the long-run cost over the passive craft's long-run cost; then, per entry, the
60-s episode's mean cost over the long-run average (how far a 60-s comparison episode is from the running
craft's cost), with the mean and the spread over the rows. The ratios are of means over the seeds.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from agents.common.plants import plant_kwargs
from agents.controllers.classical import classical_controllers
from agents.controllers.controller import Passive
from agents.evaluation import rollouts
from agents.runs.config import COMPARE_SEED

BLOCK_S = 5.0
EPISODE_S = 60.0


def costs(controller, condition, seeds: list[int], long_run_s: float, plant: dict) -> np.ndarray:
    """(seeds, steps) the cost per step of each episode."""
    records = rollouts.run_episodes(controller, condition, seeds, long_run_s, plant=plant)
    return records.cost.reshape(len(seeds), -1)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plant", default="ideal")
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--long-run", type=float, default=180.0, help="seconds per episode (> 60)")
    args = parser.parse_args(argv)
    plant = plant_kwargs(args.plant)
    if not args.long_run > EPISODE_S + BLOCK_S:
        raise ValueError(f"--long-run must exceed {EPISODE_S + BLOCK_S:g} s, got {args.long_run!r}")
    seeds = list(range(COMPARE_SEED, COMPARE_SEED + args.seeds))
    start = time.perf_counter()
    entries = classical_controllers(args.plant)
    blocks = int(EPISODE_S / BLOCK_S)
    print(f"plant {args.plant}: {args.seeds} episodes of {args.long_run:g} s per row (seeds {seeds[0]}..{seeds[-1]}); "
          f"cost of each {BLOCK_S:g}-s block of the first {EPISODE_S:g} s over the mean from {EPISODE_S:g} s on")
    print("| entry | row | " + " | ".join(f"{BLOCK_S * b:g}-{BLOCK_S * (b + 1):g}" for b in range(blocks))
          + " | 0-60 | long run / passive |")
    print("|---|---|" + "---|" * (blocks + 2))
    episode_ratio: dict[str, list[float]] = {}
    conditions = rollouts.table2_conditions()
    passive = {}
    for c in conditions:
        cost = costs(Passive(), c, seeds, args.long_run, plant)
        passive[c.row] = cost
    for controller in [Passive(), *entries]:
        for c in conditions:
            cost = passive[c.row] if controller.name == "passive" else costs(controller, c, seeds, args.long_run, plant)
            steps = int(round(BLOCK_S / (args.long_run / cost.shape[1])))
            first = steps * blocks
            long_run = cost[:, first:].mean()
            ratios = cost[:, :first].reshape(len(seeds), blocks, steps).mean(axis=(0, 2)) / long_run
            episode = cost[:, :first].mean() / long_run
            episode_ratio.setdefault(controller.name, []).append(episode)
            print(f"| {controller.name} | {c.row} | " + " | ".join(f"{r:.3f}" for r in ratios)
                  + f" | {episode:.3f} | {long_run / passive[c.row][:, first:].mean():.4f} |", flush=True)
    print(f"\n60-s episode's mean cost over the long-run average, rows 1-5 (plant {args.plant}):")
    for name, values in episode_ratio.items():
        v = np.array(values)
        print(f"  {name}: " + " / ".join(f"{x:.3f}" for x in v) + f"  (mean {v.mean():.3f})")
    print(f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
