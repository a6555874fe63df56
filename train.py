"""Train a PPO ride-control policy for JEFF(B) and write a run folder.

    python train.py                               # the default run (agents/ppo.yaml), about 5 min on 2 cores
    python train.py --timesteps 20000 --out runs/quick
    python train.py --env-id aalc_gym/JeffB-v1 --seed 3

The run folder holds config.yaml, model.zip, vecnormalize.pkl, learning_curve.csv/.png, checkpoints/ and
the comparison against the classical controllers (comparison.md/.csv/.json and plots).
"""

from __future__ import annotations

import argparse
import importlib.util
import time

from aalc_gym import extras

with extras.hint(exit=True):  # without the train extra: one line naming it
    from agents.compare import DEFAULT_SEA_TIME_S, compare_to_files
    from agents.config import DEFAULT_CONFIG, TrainConfig
    from agents.sweep import grid_item, sweep
    from agents.training import train


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", default=str(DEFAULT_CONFIG), help="hyperparameter YAML (default: %(default)s)")
    p.add_argument("--timesteps", type=int, help="total training transitions (default: from the config)")
    p.add_argument("--seed", type=int, default=0, help="training seed (default: %(default)s)")
    p.add_argument("--env-id", help="Gymnasium id to train on (default: from the config)")
    p.add_argument("--n-envs", type=int, help="parallel envs (default: from the config)")
    p.add_argument("--out", default="runs/ppo", help="run folder (default: %(default)s)")
    p.add_argument("--compare-seconds", type=float, default=DEFAULT_SEA_TIME_S,
                   help="sea time per condition of the final comparison, s (default: %(default)s; 0 skips it)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--tensorboard", action="store_true", help="log to OUT/tensorboard (needs tensorboard)")
    p.add_argument("--seeds", type=int, nargs="+", help="sweep on Ray Tune: a run per seed in OUT/seed_K")
    p.add_argument("--grid", action="append", type=grid_item, metavar="KEY=[V1,...]", help="sweep also over a "
                   "setting, e.g. 'gamma=[0.9, 0.95]' or 'env_kwargs.motion_weight=[1, 2]'; repeatable")
    p.add_argument("--ray-address", help="Ray cluster to sweep on, e.g. auto (default: a local Ray)")
    return p.parse_args(argv)


def main(argv=None) -> None:
    args = parse_args(argv)
    if args.tensorboard and importlib.util.find_spec("tensorboard") is None:
        raise SystemExit("--tensorboard needs the tensorboard package: pip install 'aalc-gym[tensorboard]'")
    config = TrainConfig.from_yaml(args.config, total_timesteps=args.timesteps, env_id=args.env_id,
                                   n_envs=args.n_envs)
    if args.seeds or args.grid:
        with extras.hint(exit=True):  # the sweep extra
            results = sweep(config, args.seeds or [args.seed], args.out, dict(args.grid or []), args.ray_address,
                            compare_seconds=args.compare_seconds)
        raise SystemExit(any(r["status"] in ("failed", "not run") for r in results))
    start = time.perf_counter()
    out = train(config, args.seed, args.out, progress_bar=not args.no_progress, tensorboard=args.tensorboard)
    seconds = time.perf_counter() - start
    rate = config.total_timesteps / seconds
    print(f"trained {config.total_timesteps} steps in {seconds:.0f} s ({rate:.0f} steps/s) -> {out}")
    if args.compare_seconds > 0:
        table = compare_to_files(out, [out], sea_time_s=args.compare_seconds)
        print(table)
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
