"""The reference costs of the bound-normalised score (:mod:`aalc_gym.score`): ``aalc_gym/data/score_references.json``.

    python benchmarks/score_references.py [--out aalc_gym/data/score_references.json]

For each plant with a bound (``ideal``, ``valve``, ``valve_slow`` of :mod:`agents.common.plants`), each Table 2 row
and each comparison episode (seeds 1000000 to 1000009, 60 s), it rolls out the passive craft and the clairvoyant
bound as ``evaluate.py compare`` does (:func:`agents.evaluation.rollouts.run_episodes`) and writes their quadratic
costs,
episode by episode (mean per step of minus the reward without the contact term), with every digit. It prints
per plant and row the costs' ranges and the bound's share of the passive cost. Deterministic; about three
minutes (2.6 min on two shared cores at load 2.9).
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import aalc_gym
from aalc_gym.score import REFERENCE_FILE
from agents.common.files import write_text
from agents.common.plants import PLANTS
from agents.common.progress import ProgressLog
from agents.controllers.clairvoyant import Clairvoyant
from agents.controllers.controller import Passive
from agents.evaluation.rollouts import ENV_ID, EPISODE_S, run_episodes, table2_conditions
from agents.runs.config import COMPARE_SEED

REFERENCE_PLANTS = ("ideal", "valve", "valve_slow")
"""The plants whose clairvoyant plan is a bound (the orifice valve's is an estimate)."""

EPISODES = 10


def reference_document() -> dict:
    """The document :func:`aalc_gym.score.references` reads."""
    seeds = list(range(COMPARE_SEED, COMPARE_SEED + EPISODES))
    conditions = table2_conditions()
    log = ProgressLog("score references", len(REFERENCE_PLANTS) * len(conditions) * 2 * EPISODES, "episodes")
    plants = {}
    for plant in REFERENCE_PLANTS:
        rows = {}
        for c in conditions:
            costs = {}
            for controller in (Passive(), Clairvoyant.for_plant(plant)):
                records = run_episodes(controller, c, seeds, EPISODE_S, plant=PLANTS[plant])
                costs[controller.name] = records.episode_quadratic_costs().tolist()
                log.advance(EPISODES, f"{plant} row {c.row} {controller.name}")
            rows[str(c.row)] = {**c.reset_options, "passive_cost": costs["passive"],
                                "bound_cost": costs["clairvoyant"]}
        plants[plant] = {"env_kwargs": PLANTS[plant], "rows": rows}
    return {"written_by": "python benchmarks/score_references.py", "env_id": ENV_ID, "episode_s": EPISODE_S,
            "seeds": seeds, "plants": plants}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    default = Path(aalc_gym.__file__).parent / "data" / REFERENCE_FILE
    parser.add_argument("--out", type=Path, default=default, help=f"the file to write (default {default})")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    doc = reference_document()
    write_text(args.out, json.dumps(doc, indent=1) + "\n")
    print("plant       row  passive cost     bound cost       bound / passive")
    for plant, entry in doc["plants"].items():
        for row, r in entry["rows"].items():
            ratio = [b / p for p, b in zip(r["passive_cost"], r["bound_cost"], strict=True)]
            print(f"{plant:10s}  {row:>3s}  {min(r['passive_cost']):.3f}-{max(r['passive_cost']):.3f}  "
                  f"{min(r['bound_cost']):.3f}-{max(r['bound_cost']):.3f}  {min(ratio):.3f}-{max(ratio):.3f}")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
