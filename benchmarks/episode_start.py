"""The episode start: each entry's cost in 5-s blocks of a 60-s episode against its long-run average.

    OPENBLAS_NUM_THREADS=1 python benchmarks/episode_start.py [--plant ideal] [--seeds 8] [--long-run 180]
        [--entries probe_mpc probe_mpc_long ...]

For every classical design of the comparison on ``--plant`` (``agents.controllers.classical``) and the shipped
learned policies (``ppo``, ``imitation_ppo``), or the ``--entries`` among them, and every Table 2 row,
``--seeds`` episodes of ``--long-run`` seconds (the comparison's held-out seeds from
``agents.runs.config.COMPARE_SEED``; each episode starts as the comparison's do) give the quadratic cost per
step (minus the reward without its contact term) of each 5-s block of the first 60 s and of the long run (from
60 s to the episode's end), each over the passive craft's on the same waves (the relative cost, which takes out
most of the sea's own variation from block to block). It prints, per entry and row, each block's relative cost
over the long run's (1: as in a running craft) and the long run's relative cost; then, per entry, the 60-s
episode's relative cost over the long run's (how far a 60-s comparison episode is from the running craft's
cost; the seas of the first 60 s and of the rest differ, so this holds the realisations' difference too); then the
start alone: the first block's relative cost over that of the rest of the 60 s, and the excess it adds to the
60-s episode's. Costs are means over the seeds.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from agents.common.plants import plant_kwargs
from agents.controllers.classical import classical_controllers
from agents.controllers.controller import Passive
from agents.controllers.policy import PRETRAINED_DIR, PRETRAINED_IMITATION_PPO_DIR, SB3Policy
from agents.evaluation import rollouts
from agents.runs.config import COMPARE_SEED

BLOCK_S = 5.0
EPISODE_S = 60.0


def costs(controller, condition, seeds: list[int], long_run_s: float, plant: dict) -> np.ndarray:
    """(seeds, steps) the quadratic cost per step of each episode (the contact term left out: spikes of a few
    steps that would swamp a 5-s block)."""
    records = rollouts.run_episodes(controller, condition, seeds, long_run_s, plant=plant)
    return (records.cost - records.contact_cost).reshape(len(seeds), -1)


def block_means(cost: np.ndarray, blocks: int, steps: int) -> np.ndarray:
    """(blocks,) the mean cost of each block of ``steps`` steps from the start, over the episodes (rows)."""
    return cost[:, : blocks * steps].reshape(len(cost), blocks, steps).mean(axis=(0, 2))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plant", default="ideal")
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--long-run", type=float, default=180.0, help="seconds per episode (> 65)")
    parser.add_argument("--entries", nargs="+", help="only these entries (names as in the comparison)")
    args = parser.parse_args(argv)
    plant = plant_kwargs(args.plant)
    if not args.long_run > EPISODE_S + BLOCK_S:
        raise ValueError(f"--long-run must exceed {EPISODE_S + BLOCK_S:g} s, got {args.long_run!r}")
    seeds = list(range(COMPARE_SEED, COMPARE_SEED + args.seeds))
    start = time.perf_counter()
    learned = [SB3Policy.from_run(PRETRAINED_DIR, name="ppo"),
               SB3Policy.from_run(PRETRAINED_IMITATION_PPO_DIR, name="imitation_ppo")]
    entries = [c for c in [*classical_controllers(args.plant), *learned] if not args.entries or c.name in args.entries]
    if args.entries and len(entries) < len(set(args.entries)):
        raise ValueError(f"--entries: unknown names among {args.entries} (the entries: "
                         f"{', '.join(c.name for c in [*classical_controllers(args.plant), *learned])})")
    blocks = int(EPISODE_S / BLOCK_S)
    print(f"plant {args.plant}: {args.seeds} episodes of {args.long_run:g} s per row (seeds {seeds[0]}..{seeds[-1]}); "
          f"each {BLOCK_S:g}-s block's relative cost (entry / passive on the same waves) over the long run's "
          f"(from {EPISODE_S:g} s on)")
    print("| entry | row | " + " | ".join(f"{BLOCK_S * b:g}-{BLOCK_S * (b + 1):g}" for b in range(blocks))
          + f" | 0-{EPISODE_S:g} | long run relative cost |")
    print("|---|---|" + "---|" * (blocks + 2))
    episode_ratio: dict[str, list[float]] = {}
    start_ratio: dict[str, list[tuple[float, float]]] = {}
    conditions = rollouts.table2_conditions()
    passive = {c.row: costs(Passive(), c, seeds, args.long_run, plant) for c in conditions}
    for controller in entries:
        for c in conditions:
            cost, reference = costs(controller, c, seeds, args.long_run, plant), passive[c.row]
            steps = int(round(BLOCK_S / (args.long_run / cost.shape[1])))
            first = steps * blocks
            long_run = cost[:, first:].mean() / reference[:, first:].mean()
            ratios = block_means(cost, blocks, steps) / block_means(reference, blocks, steps) / long_run
            episode = cost[:, :first].mean() / reference[:, :first].mean() / long_run
            episode_ratio.setdefault(controller.name, []).append(episode)
            rest = ratios[1:].mean()  # the 5-60 s blocks
            start_ratio.setdefault(controller.name, []).append((ratios[0] / rest, (ratios[0] - rest) / (blocks * rest)))
            print(f"| {controller.name} | {c.row} | " + " | ".join(f"{r:.2f}" for r in ratios)
                  + f" | {episode:.3f} | {long_run:.4f} |", flush=True)
    print(f"\n{EPISODE_S:g}-s episode's relative cost over the long run's, rows 1-5 (plant {args.plant}):")
    for name, values in episode_ratio.items():
        v = np.array(values)
        print(f"  {name}: " + " / ".join(f"{x:.3f}" for x in v) + f"  (mean {v.mean():.3f})")
    print(f"\nthe start: the first block's relative cost over the mean of the blocks from {BLOCK_S:g} to "
          f"{EPISODE_S:g} s, and the excess it puts on the {EPISODE_S:g}-s episode (rows 1-5):")
    for name, pairs in start_ratio.items():
        print(f"  {name}: " + " / ".join(f"{r:.2f}" for r, _ in pairs) + "; "
              + " / ".join(f"{100 * e:+.1f}%" for _, e in pairs))
    print(f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
