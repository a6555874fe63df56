"""Single-env reset cost of every id (or of the ids given): the median of ``--resets`` resets (``gymnasium.make``,
after a first seeded reset), wall-clock and process CPU time, ms, with the load average (on a loaded machine the
wall-clock time includes the waits for a core; the CPU time does not); ``--profile ID`` prints the top cProfile
entries of those resets of one id.

    python benchmarks/reset_time.py                       # the medians of 100 resets per id
    python benchmarks/reset_time.py aalc_gym/JeffBTrain-v1 --resets 200
    python benchmarks/reset_time.py --profile aalc_gym/JeffBTrain-v1 --top 25
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import time

import gymnasium as gym
import numpy as np

import aalc_gym  # noqa: F401  (registers the ids)
from aalc_gym.envs import ENV_IDS


def reset_seconds(env_id: str, resets: int) -> np.ndarray:
    """(resets, 2) wall-clock and process CPU seconds of each of ``resets`` resets of a single env of ``env_id``
    after a first seeded reset."""
    env = gym.make(env_id)
    env.reset(seed=0)
    seconds = []
    for _ in range(resets):
        wall, cpu = time.perf_counter(), time.process_time()
        env.reset()
        seconds.append((time.perf_counter() - wall, time.process_time() - cpu))
    return np.array(seconds)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("ids", nargs="*", default=list(ENV_IDS), help="env ids (default: every id)")
    p.add_argument("--resets", type=int, default=100, help="timed resets per id (default: %(default)s)")
    p.add_argument("--profile", metavar="ID", help="print the top cProfile entries of the resets of this id")
    p.add_argument("--top", type=int, default=20, help="entries printed by --profile (default: %(default)s)")
    args = p.parse_args(argv)
    if args.profile:
        profiler = cProfile.Profile()
        profiler.runcall(reset_seconds, args.profile, args.resets)
        pstats.Stats(profiler).sort_stats("tottime").print_stats(args.top)
        return
    print(f"load average {os.getloadavg()[0]:.2f} before")
    for env_id in args.ids:
        wall, cpu = np.median(reset_seconds(env_id, args.resets), axis=0) * 1e3
        print(f"reset {env_id:36s} median {wall:7.3f} ms wall, {cpu:7.3f} ms CPU, of {args.resets}")
    print(f"load average {os.getloadavg()[0]:.2f} after")


if __name__ == "__main__":
    main()
