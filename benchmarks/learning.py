"""Learning benchmark: the default PPO training run on 3 seeds, each compared with LQR and the probe LQR.

    python benchmarks/learning.py                 # ~3 default runs + one comparison (about 45 min of CPU)
    python benchmarks/learning.py --jobs 3        # the seeds at once (wall time ~ CPU / cores)
    python benchmarks/learning.py --seeds 0 1 --timesteps 200000 --out runs/bench
    python benchmarks/learning.py --jobs 0 --ray-address auto   # on a Ray cluster, as many at once as it has CPUs

The seeds train as one sweep on Ray Tune (agents/sweep.py: OUT/seed_K, finished seeds kept on a rerun).

Prints, per Table 2 condition, the % change vs passive of significant bow acceleration and relative bow
motion for LQR, the probe LQR and each seed's PPO policy, with the floors (-60%/-35% at 40 kn sea state 2,
-40%/-20% everywhere) checked per seed. The full tables are written to OUT/comparison.*.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from agents.compare import DEFAULT_SEA_TIME_S, compare, default_controllers, table2_conditions, write_outputs
from agents.config import DEFAULT_CONFIG, TrainConfig
from agents.sweep import sweep

FLOORS = {"bow_accel_g": (-60.0, -40.0), "rel_bow_motion_m": (-35.0, -20.0)}
"""% change floors: (40 kn sea state 2, every Table 2 condition)."""


def meets_floors(comp, name: str) -> bool:
    for i, c in enumerate(comp.conditions):
        headline = c.speed_kn == 40 and c.sea_state == 2 and c.condition == "design"
        change = comp.change_pct(i, name)
        for key, (strict, loose) in FLOORS.items():
            if change[key] > (strict if headline else loose):
                return False
    return True


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="training seeds (default: 0 1 2)")
    p.add_argument("--config", default=str(DEFAULT_CONFIG), help="hyperparameter YAML (default: agents/ppo.yaml)")
    p.add_argument("--timesteps", type=int, help="training transitions per seed (default: the config's)")
    p.add_argument("--sea-time", type=float, default=DEFAULT_SEA_TIME_S, help="comparison sea time per condition, s")
    p.add_argument("--out", default="runs/benchmark", help="folder of the runs and the comparison")
    p.add_argument("--jobs", type=int, default=1, help="seeds trained at once (default: 1; 0: one per CPU)")
    p.add_argument("--ray-address", help="Ray cluster to train on, e.g. auto (default: a local Ray)")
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
    if not runs:
        raise SystemExit("no seed trained")
    comp = compare(default_controllers(runs), table2_conditions(), args.sea_time)
    write_outputs(comp, out)
    names = comp.controllers[1:]
    print(f"\n% change vs passive, significant bow acceleration / relative bow motion "
          f"({comp.sea_time_s:g} s of sea per condition, seeds {comp.seeds[0]}..{comp.seeds[-1]})\n")
    print(f"{'condition':<50}" + "".join(f"{n:>18}" for n in names))
    for i, c in enumerate(comp.conditions):
        cells = [comp.change_pct(i, n) for n in names]
        print(f"{f'row {c.row}: {c.label}':<50}"
              + "".join(f"{ch['bow_accel_g']:>+8.0f}% /{ch['rel_bow_motion_m']:>+4.0f}%" for ch in cells))
    print("\nmeets the floors:", ", ".join(f"{n}: {'yes' if meets_floors(comp, n) else 'no'}" for n in names))


if __name__ == "__main__":
    main()
