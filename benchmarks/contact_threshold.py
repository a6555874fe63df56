"""Passive bow-contact fraction at Table 2 rows 2-4 as a function of the env's irregular-sea trough depth.

    python benchmarks/contact_threshold.py                  # prints the Markdown table
    python benchmarks/contact_threshold.py --episodes 32 --json contact_threshold.json

The env counts a contact when the relative bow motion s exceeds the clearance H_c - trough_depth_ratio x Hs.
For each row (its speed, Hs and calibrated modal period, design condition) and each ratio, the passive craft
(zero action) runs ``--episodes`` seeded 60-s episodes in the native vector env; the contact fraction is the
share of steps in contact. Beside it, the frequency-domain figure for a Gaussian s of the model's standard
deviation: P(s > c) = erfc(c / (sqrt 2 sigma_s)) / 2. Deterministic for a given ``--seed``.
"""

from __future__ import annotations

import argparse
import json
import math

import gymnasium as gym
import numpy as np

import aalc_gym  # noqa: F401  (registers the ids)
from aalc_gym.presets import passive_model
from aalc_gym.table2 import RUNS
from agents.common.progress import ProgressLog

ROWS = (2, 3, 4)
RATIOS = (0.25, 0.3133, 0.4, 0.5)
"""Trough depth / Hs: 0.3133 is the mean trough depth of a narrow-band sea (sqrt(pi/8) Hs), 0.5 the env's
default, the significant wave's trough (the mean of the deepest third of the troughs, 2 sigma)."""


def contact_fractions(row: int, ratio: float, episodes: int, seed: int) -> tuple[float, float]:
    """(measured through the env, frequency-domain Gaussian) passive contact fraction of one row."""
    run = next(r for r in RUNS if r.row == row)
    sea = run.sea()
    envs = gym.make_vec("aalc_gym/JeffB-v1", num_envs=episodes, vectorization_mode="vector_entry_point",
                        speed_kn=run.speed_kn, condition="design", trough_depth_ratio=ratio)
    _, info = envs.reset(seed=seed, options={"hs_m": sea.hs_m, "tp_s": sea.tp_s})
    clearance_m = float(info["clearance_m"][0])
    zero = np.zeros(envs.action_space.shape, np.float32)
    contacts = 0
    steps = envs.unwrapped.max_steps
    for _ in range(steps):
        contacts += int(envs.step(zero)[4]["contact"].sum())
    envs.close()
    sigma_s = passive_model(run.speed_kn).significant_values(sea)["rel_bow_motion_m"] / 4
    return contacts / (steps * episodes), 0.5 * math.erfc(clearance_m / (math.sqrt(2) * sigma_s))


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--episodes", type=int, default=16, help="60-s episodes per row and ratio")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args(argv)
    results = []
    progress = ProgressLog("contact threshold", len(ROWS) * len(RATIOS), "cells")
    for row in ROWS:
        run = next(r for r in RUNS if r.row == row)
        for ratio in RATIOS:
            env_fraction, gaussian = contact_fractions(row, ratio, args.episodes, args.seed)
            results.append({"row": row, "speed_kn": run.speed_kn, "hs_m": run.hs_m, "tp_s": run.sea().tp_s,
                            "trough_depth_ratio": ratio, "clearance_m": 1.524 - ratio * run.hs_m,
                            "contact_fraction_env": env_fraction, "contact_fraction_gaussian": gaussian})
            progress.advance(note=f"row {row} ratio {ratio:g}: {100 * env_fraction:.1f}% "
                             f"(Gaussian {100 * gaussian:.1f}%)", force=True)
    print(f"\nPassive contact fraction, {args.episodes} x 60 s per cell (seed {args.seed}); env (Gaussian)\n")
    print("| row | kn | Hs m | Tp s | " + " | ".join(f"trough {r:g} Hs" for r in RATIOS) + " |")
    print("|" + "---|" * (4 + len(RATIOS)))
    for row in ROWS:
        cells = [r for r in results if r["row"] == row]
        head = cells[0]
        print(f"| {row} | {head['speed_kn']:g} | {head['hs_m']:g} | {head['tp_s']:.2f} | "
              + " | ".join(f"{100 * c['contact_fraction_env']:.2f}% ({100 * c['contact_fraction_gaussian']:.2f}%)"
                           for c in cells) + " |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    return results


if __name__ == "__main__":
    main()
