"""Where the time of ``evaluate.py compare`` goes: each default entry's episodes at the five Table 2 conditions,
stepped together in the vector env (as ``compare`` runs an entry that acts on a batch) and, with ``--single``,
one after the other in the single env (as it ran them before the vector env).

    python benchmarks/compare_speed.py                 # the default entries, 600 s of sea per condition
    python benchmarks/compare_speed.py --single --sea-time 120

Prints per entry its wall-clock seconds (and the single env's, and their ratio), then the totals, with the load
average before and after: wall-clock figures on a shared machine are only comparable at equal load.
"""

from __future__ import annotations

import argparse
import math
import os
import time

from agents.evaluation.comparison import DEFAULT_SEA_TIME_S, default_controllers
from agents.evaluation.rollouts import EPISODE_S, run_episodes, table2_conditions
from agents.runs.config import COMPARE_SEED


def seconds(controller, seeds: list[int], episode_s: float, batched: bool) -> float:
    start = time.perf_counter()
    for condition in table2_conditions():
        run_episodes(controller, condition, seeds, episode_s, batched=batched)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--sea-time", type=float, default=DEFAULT_SEA_TIME_S, help="sea time per condition, s")
    parser.add_argument("--single", action="store_true", help="also time the single env, episode by episode")
    args = parser.parse_args(argv)
    episode_s = min(EPISODE_S, args.sea_time)
    seeds = list(range(COMPARE_SEED, COMPARE_SEED + math.ceil(args.sea_time / episode_s - 1e-9)))
    print(f"load average before: {os.getloadavg()[0]:.2f}; {len(seeds)} episodes of {episode_s:g} s per condition")
    totals = [0.0, 0.0]
    for i, controller in enumerate(default_controllers()):
        batched = seconds(controller, seeds, episode_s, controller.batched)
        line = f"{controller.name:22s} {'vector' if controller.batched else 'single'} env {batched:7.1f} s"
        totals[0] += batched
        if args.single:  # a fresh entry: none of the designs or plans the first run cached
            fresh = default_controllers()[i]
            single = seconds(fresh, seeds, episode_s, False) if controller.batched else batched
            totals[1] += single
            line += f"   single env {single:7.1f} s   ratio {single / batched:5.1f}"
        print(line, flush=True)
    text = f"total {totals[0]:.1f} s" + (f", single env {totals[1]:.1f} s, ratio {totals[1] / totals[0]:.1f}"
                                         if args.single else "")
    print(f"{text}; load average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
