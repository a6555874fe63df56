"""Learning benchmark: the default PPO training run on 3 seeds, each compared with LQR, the probe LQR and the
clairvoyant bound.

    python benchmarks/learning.py                 # ~3 default runs + one comparison (about 45 min of CPU)
    python benchmarks/learning.py --jobs 3        # the seeds in parallel processes (wall time ~ CPU / cores)
    python benchmarks/learning.py --seeds 0 1 --timesteps 200000 --out runs/bench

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
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from agents.compare import DEFAULT_SEA_TIME_S, compare, default_controllers, table2_conditions, write_outputs
from agents.config import DEFAULT_CONFIG, TrainConfig
from agents.training import train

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


def timed_train(config: TrainConfig, seed: int, out: Path) -> tuple[Path, float]:
    """Train one seed; returns its run folder and the wall time, s."""
    start = time.perf_counter()
    return train(config, seed, out, progress_bar=False), time.perf_counter() - start


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="training seeds (default: 0 1 2)")
    p.add_argument("--config", default=str(DEFAULT_CONFIG), help="hyperparameter YAML (default: agents/ppo.yaml)")
    p.add_argument("--timesteps", type=int, help="training transitions per seed (default: the config's)")
    p.add_argument("--sea-time", type=float, default=DEFAULT_SEA_TIME_S, help="comparison sea time per condition, s")
    p.add_argument("--out", default="runs/benchmark", help="folder of the runs and the comparison")
    p.add_argument("--jobs", type=int, default=1, help="seeds trained at once, in separate processes (default: 1)")
    args = p.parse_args(argv)
    config = TrainConfig.from_yaml(args.config, total_timesteps=args.timesteps)
    out = Path(args.out)
    if args.jobs < 1:
        p.error(f"--jobs must be >= 1, got {args.jobs}")
    with ProcessPoolExecutor(args.jobs) as pool:
        jobs = [pool.submit(timed_train, config, seed, out / f"seed{seed}") for seed in args.seeds]
        runs = []
        for seed, job in zip(args.seeds, jobs, strict=True):
            run, seconds = job.result()
            runs.append(run)
            print(f"seed {seed}: {config.total_timesteps} steps in {seconds:.0f} s", flush=True)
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

    print("\ncost per step (passive = 1) and share of the achievable cut (quadratic part, clairvoyant bound = 1)\n")
    print(f"{'condition':<50}" + "".join(f"{n:>18}" for n in names))
    for i, c in enumerate(comp.conditions):
        print(f"{f'row {c.row}: {c.label}':<50}" + "".join(
            f"{comp.results[i][n]['cost']:>10.3f} /{comp.cut_share(i, n):>5.2f}" for n in names))
    print(f"\nper seed: cost at most {100 * COST_MARGIN:g}% above probe_lqr's at every row, and the floors")
    for n in (n for n in names if n.startswith("ppo")):
        excess, row = worst_cost_excess(comp, n)
        cost_ok = excess <= COST_MARGIN
        print(f"  {n}: worst cost {100 * excess:+.1f}% vs probe_lqr (row {row}): {'pass' if cost_ok else 'FAIL'}; "
              f"floors: {'pass' if meets_floors(comp, n) else 'FAIL'}")


if __name__ == "__main__":
    main()
