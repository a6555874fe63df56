"""Learning benchmark: the default PPO training run on 3 seeds, each compared with LQR, the probe LQR and the
clairvoyant bound.

    python benchmarks/learning.py                 # ~3 default runs + one comparison (about 45 min of CPU)
    python benchmarks/learning.py --jobs 3        # the seeds at once (wall time ~ CPU / cores)
    python benchmarks/learning.py --seeds 0 1 --timesteps 200000 --out runs/bench
    python benchmarks/learning.py --jobs 0 --ray-address auto   # on a Ray cluster, as many at once as it has CPUs
    python benchmarks/learning.py --imitation     # also the model-informed agent on each seed (~5 min per seed)

The seeds train as one sweep on Ray Tune (agents/training/sweep.py: OUT/seed_K, finished seeds kept on a rerun).
With ``--imitation`` each seed also trains the model-informed agent, in turn: the probe LQR imitated by
DAgger (``python -m agents.training.imitation``, OUT/imitation_seed_K), then PPO from that policy
(``train.py --config agents/finetune.yaml --init-from``, OUT/imitation_ppo_seed_K, reported as
``ppo:imitation_ppo_seed_K``); it learned from the probe LQR, so it is a row of its own, not a PPO seed.

Prints, per Table 2 condition, the % change vs passive of significant bow acceleration and relative bow
motion, then the cost (minus the env's default reward per step, passive = 1) and the share of the achievable
cut (on the cost's quadratic part, up to the clairvoyant bound) of LQR, the probe LQR and each seed's PPO
policy. Each seed is checked against two acceptance tests: a cost at most 5% above the probe LQR's at every
condition, and the floors (-60% / -35% bow acceleration / relative bow motion at 40 kn sea state 2,
-40% / -20% everywhere). The full tables are written to OUT/comparison.*.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from agents.evaluation.comparison import DEFAULT_SEA_TIME_S, compare, default_controllers
from agents.evaluation.reports import write_outputs
from agents.evaluation.rollouts import table2_conditions
from agents.runs.config import DEFAULT_CONFIG, TrainConfig
from agents.runs.run_folder import is_complete
from agents.training.imitation import imitate
from agents.training.sweep import sweep
from agents.training.train import train

FINETUNE_CONFIG = DEFAULT_CONFIG.with_name("finetune.yaml")

FLOORS = {"bow_accel_g": (-60.0, -40.0), "rel_bow_motion_m": (-35.0, -20.0)}
"""% change floors: (40 kn sea state 2, every Table 2 condition)."""

COST_MARGIN = 0.05
"""A learned policy's cost may exceed the probe LQR's by at most this fraction at every condition."""


def meets_floors(comp, name: str) -> bool:
    for i, c in enumerate(comp.conditions):
        headline = c.speed_kn == 40 and c.sea_state == 2 and c.condition == "design"
        change = comp.change_pct(i, name)
        for key, (strict, loose) in FLOORS.items():
            if change[key] > (strict if headline else loose):
                return False
    return True


def worst_cost_excess(comp, name: str, reference: str = "probe_lqr") -> tuple[float, int]:
    """The largest cost of ``name`` relative to ``reference``'s, minus 1, over the conditions, and its row."""
    excess = [(comp.results[i][name]["cost"] / comp.results[i][reference]["cost"] - 1, c.row)
              for i, c in enumerate(comp.conditions)]
    return max(excess)


def model_informed(seed: int, out: Path) -> Path:
    """The imitation of the probe LQR and PPO from it, for ``seed`` (finished folders kept)."""
    imitated, tuned = out / f"imitation_seed_{seed}", out / f"imitation_ppo_seed_{seed}"
    if is_complete(imitated) and is_complete(tuned):
        print(f"seed {seed}: imitation and PPO from it (kept)")
        return tuned
    start = time.perf_counter()
    imitate(TrainConfig.from_yaml(DEFAULT_CONFIG), seed, imitated, overwrite=True)
    train(TrainConfig.from_yaml(FINETUNE_CONFIG), seed, tuned, overwrite=True, init_from=imitated)
    print(f"seed {seed}: imitation and PPO from it in {time.perf_counter() - start:.0f} s (trained)")
    return tuned


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="training seeds (default: 0 1 2)")
    p.add_argument("--config", default=str(DEFAULT_CONFIG), help="hyperparameter YAML (default: agents/ppo.yaml)")
    p.add_argument("--timesteps", type=int, help="training transitions per seed (default: the config's)")
    p.add_argument("--sea-time", type=float, default=DEFAULT_SEA_TIME_S, help="comparison sea time per condition, s")
    p.add_argument("--out", default="runs/benchmark", help="folder of the runs and the comparison")
    p.add_argument("--jobs", type=int, default=1, help="seeds trained at once (default: 1; 0: one per CPU)")
    p.add_argument("--ray-address", help="Ray cluster to train on, e.g. auto (default: a local Ray)")
    p.add_argument("--imitation", action="store_true", help="also the model-informed agent (imitation, then PPO)")
    args = p.parse_args(argv)
    config = TrainConfig.from_yaml(args.config, total_timesteps=args.timesteps)
    out = Path(args.out)
    if args.jobs < 0:
        p.error(f"--jobs must be >= 0, got {args.jobs}")
    results = sweep(config, args.seeds, out, ray_address=args.ray_address, max_concurrent=args.jobs or None)
    runs = []
    for r in results:
        if r["status"] in ("trained", "kept"):
            runs.append(out / r["trial"])
            print(f"seed {r['seed']}: {config.total_timesteps} steps in {r['train_seconds']:.0f} s ({r['status']})")
        else:
            print(f"seed {r['seed']}: {r['status']} {r.get('error', '')}")
    if args.imitation:
        runs += [model_informed(seed, out) for seed in args.seeds]
    if not runs:
        raise SystemExit("no seed trained")
    comp = compare(default_controllers(runs), table2_conditions(), args.sea_time, progress=True)
    write_outputs(comp, out)
    names = comp.controllers[1:]
    widths = [max(16, len(n)) + 2 for n in names]

    def line(first: str, cells: list[str]) -> str:
        return f"{first:<50}" + "".join(f"{cell:>{w}}" for cell, w in zip(cells, widths, strict=True))

    print(f"\n% change vs passive, significant bow acceleration / relative bow motion "
          f"({comp.sea_time_s:g} s of sea per condition, seeds {comp.seeds[0]}..{comp.seeds[-1]})\n")
    print(line("condition", names))
    for i, c in enumerate(comp.conditions):
        changes = [comp.change_pct(i, n) for n in names]
        print(line(f"row {c.row}: {c.label}",
                   [f"{ch['bow_accel_g']:+.0f}% / {ch['rel_bow_motion_m']:+.0f}%" for ch in changes]))
    print("\nmeets the floors:", ", ".join(f"{n}: {'yes' if meets_floors(comp, n) else 'no'}" for n in names))

    print("\ncost per step (passive = 1) and share of the achievable cut (quadratic part, clairvoyant bound = 1)\n")
    print(line("condition", names))
    for i, c in enumerate(comp.conditions):
        print(line(f"row {c.row}: {c.label}",
                   [f"{comp.results[i][n]['cost']:.3f} / {comp.cut_share(i, n):.2f}" for n in names]))
    print(f"\nper seed: cost at most {100 * COST_MARGIN:g}% above probe_lqr's at every row, and the floors")
    for n in (n for n in names if n.startswith("ppo")):
        excess, row = worst_cost_excess(comp, n)
        cost_ok = excess <= COST_MARGIN
        print(f"  {n}: worst cost {100 * excess:+.1f}% vs probe_lqr (row {row}): {'pass' if cost_ok else 'FAIL'}; "
              f"floors: {'pass' if meets_floors(comp, n) else 'FAIL'}")


if __name__ == "__main__":
    main()
