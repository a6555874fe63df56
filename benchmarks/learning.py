"""Learning benchmark: the default PPO training run on 3 seeds, each compared with the classical designs and the
clairvoyant bound, with a verdict per seed against the best classical design.

    python benchmarks/learning.py                 # ~3 default runs + one comparison (about 45 min of CPU)
    python benchmarks/learning.py --jobs 3        # the seeds at once (wall time ~ CPU / cores)
    python benchmarks/learning.py --seeds 0 1 --timesteps 200000 --out runs/bench
    python benchmarks/learning.py --jobs 0 --ray-address auto   # on a Ray cluster, as many at once as it has CPUs
    python benchmarks/learning.py --imitation     # also the model-informed agent on each seed (~5 min per seed)
    python benchmarks/learning.py --plant valve   # trained on the vent valve's training id, compared on the valve
    python benchmarks/learning.py --plant valve --runs agents/benchmark/valve/ppo_seed*   # verdicts, no training

The seeds train as one sweep on Ray Tune (agents/training/sweep.py: OUT/seed_K, finished seeds kept on a rerun).
With ``--imitation`` each seed also trains the model-informed agent, in turn: the probe LQR imitated by
DAgger (``python -m agents.training.imitation``, OUT/imitation_seed_K), then PPO from that policy
(``train.py --config agents/finetune.yaml --init-from``, OUT/imitation_ppo_seed_K, reported as
``ppo:imitation_ppo_seed_K``); it learned from the probe LQR, so it is a row of its own, not a PPO seed.

``--plant`` (``ideal`` or ``valve``) picks the plant the comparison runs on and the id the seeds train on
(:data:`TRAIN_IDS`; the configuration's own env id on the ideal plant). ``--runs DIR ...`` compares those run
folders (safe format) instead of training any.

Prints, per Table 2 condition, the % change vs passive of significant bow acceleration and relative bow
motion, then the cost (minus the env's default reward per step, passive = 1) and the share of the achievable
cut (on the cost's quadratic part, up to the clairvoyant bound) of the classical designs and each seed's
policy. Each learned policy gets a verdict per acceptance test: a cost at most ``--margin`` (10%) above the
best classical design's at every condition (the classical entry of least cost there), and the floors: on the
ideal plant -60% / -35% bow acceleration / relative bow motion at 40 kn sea state 2 and -40% / -20%
everywhere; on the valve, at every condition, each cut no less than the best classical design's minus 5
points. The full tables are written to OUT/comparison.*.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from agents.evaluation.comparison import DEFAULT_SEA_TIME_S, Comparison, compare, default_controllers
from agents.evaluation.reports import write_outputs
from agents.evaluation.rollouts import table2_conditions
from agents.runs.config import DEFAULT_CONFIG, TrainConfig
from agents.runs.run_folder import is_complete
from agents.training.imitation import imitate
from agents.training.sweep import sweep
from agents.training.train import train

FINETUNE_CONFIG = DEFAULT_CONFIG.with_name("finetune.yaml")

FLOORS = {"bow_accel_g": (-60.0, -40.0), "rel_bow_motion_m": (-35.0, -20.0)}
"""% change floors on the ideal plant: (40 kn sea state 2, every Table 2 condition)."""

VALVE_FLOOR_POINTS = 5.0
"""On the valve, each cut may fall short of the best classical design's by at most this many points."""

COST_MARGIN = 0.10
"""A learned policy's cost may exceed the best classical design's by at most this fraction at every condition."""

TRAIN_IDS = {"ideal": None, "valve": "aalc_gym/JeffBValveTrain-v1"}
"""The id the seeds train on per plant (None: the configuration's own)."""


def meets_floors(comp: Comparison, name: str, plant: str = "ideal") -> bool:
    """Whether ``name``'s cuts of the significant bow acceleration and relative bow motion meet the plant's
    floors (the module docstring) at every condition."""
    for i, c in enumerate(comp.conditions):
        change = comp.change_pct(i, name)
        if plant == "valve":
            best = comp.change_pct(i, comp.best_classical(i))
            floors = {key: best[key] + VALVE_FLOOR_POINTS for key in FLOORS}
        else:
            headline = c.speed_kn == 40 and c.sea_state == 2 and c.condition == "design"
            floors = {key: strict if headline else loose for key, (strict, loose) in FLOORS.items()}
        if any(change[key] > floor for key, floor in floors.items()):
            return False
    return True


def worst_cost_excess(comp: Comparison, name: str) -> tuple[float, int, str]:
    """The largest cost of ``name`` relative to the best classical design's at the same condition, minus 1,
    over the conditions, with its row and that design's name."""
    excess = []
    for i, c in enumerate(comp.conditions):
        best = comp.best_classical(i)
        excess.append((comp.results[i][name]["cost"] / comp.results[i][best]["cost"] - 1, c.row, best))
    return max(excess)


def verdicts(comp: Comparison, names: list[str], plant: str, margin: float = COST_MARGIN) -> list[str]:
    """One line per learned entry of ``names``: its worst cost against the best classical design and whether it
    is within ``margin`` of it at every condition, and whether it meets the plant's floors."""
    lines = []
    for n in names:
        excess, row, best = worst_cost_excess(comp, n)
        cost_ok, floors_ok = excess <= margin, meets_floors(comp, n, plant)
        lines.append(f"  {n}: worst cost {100 * excess:+.1f}% vs the best classical design (row {row}: {best}): "
                     f"{'pass' if cost_ok else 'FAIL'}; floors: {'pass' if floors_ok else 'FAIL'}")
    return lines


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
    p.add_argument("--plant", default="ideal", choices=sorted(TRAIN_IDS), help="the plant (default: ideal)")
    p.add_argument("--runs", nargs="+", metavar="DIR", help="compare these run folders instead of training")
    p.add_argument("--margin", type=float, default=COST_MARGIN,
                   help=f"the verdict's largest cost above the best classical design's (default: {COST_MARGIN:g})")
    args = p.parse_args(argv)
    if not 0 <= args.margin < 10:
        p.error(f"--margin must be in [0, 10), got {args.margin}")
    if args.imitation and args.plant != "ideal":
        p.error("--imitation trains the model-informed agent of the ideal plant; use --plant ideal")
    if args.jobs < 0:
        p.error(f"--jobs must be >= 0, got {args.jobs}")
    if args.runs and args.imitation:
        p.error("--runs compares existing run folders: it trains nothing, --imitation included")
    out = Path(args.out)
    runs = [Path(r) for r in args.runs] if args.runs else trained_runs(args, out)
    if not runs:
        raise SystemExit("no seed trained")
    comp = compare(default_controllers(runs, plant=args.plant), table2_conditions(), args.sea_time, progress=True,
                   plant=args.plant)
    write_outputs(comp, out)
    report(comp, args.plant, args.margin)


def trained_runs(args: argparse.Namespace, out: Path) -> list[Path]:
    """The seeds' run folders trained (or kept) under ``out``, with the model-informed agents' if asked."""
    config = TrainConfig.from_yaml(args.config, total_timesteps=args.timesteps, env_id=TRAIN_IDS[args.plant])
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
    return runs


def report(comp: Comparison, plant: str, margin: float) -> None:
    """Print the comparison's tables and each learned entry's verdicts."""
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
    print("\nmeets the floors:", ", ".join(f"{n}: {'yes' if meets_floors(comp, n, plant) else 'no'}"
                                          for n in names))

    print("\ncost per step (passive = 1) and share of the achievable cut (quadratic part, clairvoyant bound = 1)\n")
    print(line("condition", names))
    for i, c in enumerate(comp.conditions):
        print(line(f"row {c.row}: {c.label}",
                   [f"{comp.results[i][n]['cost']:.3f} / {comp.cut_share(i, n):.2f}" for n in names]))
    print(f"\nper seed: cost at most {100 * margin:g}% above the best classical design's at every row, and the "
          f"floors ({plant})")
    learned = [n for n in names if n not in comp.classical and n not in comp.bounds]
    print("\n".join(verdicts(comp, learned, plant, margin)))


if __name__ == "__main__":
    main()
