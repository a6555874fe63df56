"""Train a ride-control policy for JEFF(B) (PPO, RecurrentPPO, SAC, TQC or CrossQ) and write a run folder.

    python train.py                               # the default run (ppo.yaml, 2.4M steps: 3-7 min on 2 cores)
    python train.py --timesteps 20000 --out runs/quick
    python train.py --algo sac --time-budget 300 --out runs/sac   # sac.yaml, stopped after 5 min of training
    python train.py --algo sac --library sbx --out runs/sac_sbx   # the same SAC trained by SBX (JAX)
    python train.py --library jax --seeds 0 1 2 --out runs/ppo_jax  # PPO compiled on the JAX env, 3 seeds at once
    python train.py --env-id aalc_gym/JeffB-v1 --seed 3
    python train.py --resume --out runs/quick     # continue an interrupted run (Ctrl-C saves it)
    python train.py --config finetune.yaml --init-from runs/imitation --out runs/imitation_ppo
                                                  # PPO from a policy of python -m agents.training.imitation

``aalc-gym train`` (``python -m aalc_gym train``) is the same command, from any folder once installed.
The run folder holds config.yaml, the policy (policy.json, policy.safetensors, vecnormalize.json: opened
without unpickling), status.json, learning_curve.csv/.png, checkpoints/ and the comparison against the
classical controllers (comparison.md/.csv/.json and plots). A non-empty --out is refused unless --overwrite
(clears it, only a run folder) or --resume (continues its run) is given; a folder another run is writing is
refused. --algo ALGO trains the shipped ALGO.yaml (the algorithm is the configuration's ``algo``); --resume
continues PPO and RecurrentPPO runs only. Progress: a bar on a terminal; in a log, a line at each
tenth of the steps and every 30 s (steps/s, elapsed, remaining, the latest held-out cost).
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

from aalc_gym import extras
from aalc_gym.validation import integer, real

from ..common.files import DiskFullError
from ..evaluation.comparison import DEFAULT_SEA_TIME_S, MAX_SEA_TIME_S, MIN_SEA_TIME_S
from ..evaluation.reports import compare_to_files
from ..runs.config import ALGOS, DEFAULT_CONFIG, LIBRARIES, MAX_TIME_BUDGET_S, TrainConfig, config_path
from ..runs.lock import locked
from ..training.sweep import grid_item, grid_of, plan, sweep
from . import checked, rerun

SHIPPED_CONFIGS = tuple(sorted(p.name for p in DEFAULT_CONFIG.parent.glob("*.yaml")))
"""The configurations shipped beside :data:`~agents.runs.config.DEFAULT_CONFIG`, which ``--config`` takes by name."""


def config_file(text: str) -> Path:
    """The ``--config`` file: the path ``text``, or if there is no such file and it names a shipped configuration
    (``finetune.yaml``, also as ``agents/finetune.yaml``, the clone's path), the installed package's."""
    path = Path(text)
    if not path.exists() and path.name in SHIPPED_CONFIGS and path.parent in (Path("."), Path("agents")):
        return DEFAULT_CONFIG.with_name(path.name)
    return path


def compare_seconds(value: float) -> float:
    """``--compare-seconds``: 0 (no comparison) or a sea time the comparison takes."""
    return 0.0 if value == 0 else real("--compare-seconds", value, MIN_SEA_TIME_S, MAX_SEA_TIME_S, unit="s")


def time_budget(value: float) -> float:
    """``--time-budget``: a wall time of training above 0 s."""
    return real("--time-budget", value, 0, MAX_TIME_BUDGET_S, low_open=True, unit="s")


def add_arguments(p: argparse.ArgumentParser) -> None:
    source = p.add_mutually_exclusive_group()
    source.add_argument("--config", help=f"hyperparameter YAML, or a shipped one by name: "
                        f"{', '.join(SHIPPED_CONFIGS)} (default: {DEFAULT_CONFIG})")
    source.add_argument("--algo", choices=tuple(ALGOS), help="train the shipped configuration of this algorithm "
                        "(ALGO.yaml beside the default; = --config ALGO.yaml)")
    p.add_argument("--timesteps", type=checked(lambda v: integer("--timesteps", v, 1, 10**10)),
                   help="total training transitions (default: from the config)")
    p.add_argument("--seed", type=checked(lambda v: integer("--seed", v, 0, 2**31 - 1)),
                   help="training seed (default: 0)")
    p.add_argument("--env-id", help="Gymnasium id to train on (default: from the config)")
    p.add_argument("--n-envs", type=checked(lambda v: integer("--n-envs", v, 1, 1024)),
                   help="parallel envs (default: from the config)")
    p.add_argument("--library", choices=LIBRARIES, help="train SAC or TQC with stable-baselines3 (sb3) or with "
                   "SBX, the same algorithms in JAX (sbx: more steps/s on a CPU; extra sbx); PPO with "
                   "stable-baselines3 or compiled end to end on the JAX env (jax: --seeds train at once, vmapped; "
                   "extras jax and sbx); the run folder holds a torch policy either way (default: from the config, "
                   "sb3)")
    p.add_argument("--out", default="runs/ppo", help="run folder (default: %(default)s)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--overwrite", action="store_true", help="clear a non-empty --out first")
    mode.add_argument("--resume", action="store_true",
                      help="continue the run in --out (interrupted, or complete with a larger --timesteps)")
    p.add_argument("--init-from", metavar="RUN", help="start from the policy of a run folder, e.g. one made by "
                   "python -m agents.training.imitation (its weights and fixed observation statistics)")
    p.add_argument("--time-budget", metavar="SECONDS", type=checked(time_budget),
                   help="stop training at the first step after this much wall time (evaluations included), s, "
                   "and save the run complete (--timesteps stays the cap; a resumed run's sessions count together)")
    p.add_argument("--compare-seconds", type=checked(compare_seconds),
                   default=DEFAULT_SEA_TIME_S,
                   help="sea time per condition of the final comparison, s (default: %(default)s; 0 skips it)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar nor progress lines")
    p.add_argument("--tensorboard", action="store_true", help="log to OUT/tensorboard (needs tensorboard)")
    p.add_argument("--seeds", type=checked(lambda v: integer("--seeds", v, 0, 2**31 - 1)), nargs="+",
                   help="sweep on Ray Tune: a run per seed in OUT/seed_K (library jax: the seeds train together in "
                   "one process, vmapped)")
    p.add_argument("--grid", action="append", type=grid_item, metavar="KEY=[V1,...]", help="sweep also over a "
                   "setting, e.g. 'gamma=[0.9, 0.95]' or 'env_kwargs.motion_weight=[1, 2]'; repeatable")
    p.add_argument("--ray-address", help="Ray cluster to sweep on, e.g. auto (default: a local Ray)")
    p.set_defaults(func=run, parser=p)


def add_train(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The ``train`` sub-command of ``aalc-gym``."""
    p = subparsers.add_parser("train", help="train a policy and write a run folder (= python train.py)",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(p)


def run(args: argparse.Namespace) -> None:
    """Train (or sweep) as ``args`` say; ``args.parser`` reports a bad combination of them."""
    parser: argparse.ArgumentParser = args.parser
    if args.tensorboard and importlib.util.find_spec("tensorboard") is None:
        parser.error("--tensorboard needs the tensorboard package: pip install 'aalc-gym[tensorboard]'")
    if args.init_from and args.resume:
        parser.error("--init-from starts a new run: --resume continues a run from its own weights")
    try:
        if args.resume:
            fixed = [name for name in ("config", "algo", "seed", "env_id", "n_envs", "library")
                     if getattr(args, name) is not None]
            if fixed:
                parser.error(f"--resume continues the run in --out with its own config.yaml: "
                             f"{', '.join('--' + n.replace('_', '-') for n in fixed)} cannot be changed")
            with extras.hint(exit=True):  # the run folder's files need the train extra
                from ..training.train import read_run_config
            config, seed = read_run_config(Path(args.out), total_timesteps=args.timesteps)
        else:
            path = config_file(args.config) if args.config else config_path(args.algo or "ppo")
            config = TrainConfig.from_yaml(path, total_timesteps=args.timesteps, env_id=args.env_id,
                                           n_envs=args.n_envs, library=args.library)
            seed = 0 if args.seed is None else args.seed
    except (OSError, TypeError, ValueError) as err:
        parser.error(str(err))
    if config.library == "jax" and args.seeds and not args.grid:
        if args.resume or args.init_from or args.tensorboard:
            parser.error("library jax: a run starts afresh (no --resume, no --init-from) and logs no tensorboard")
        seeds, outs = args.seeds, [Path(args.out) / f"seed_{k}" for k in args.seeds]
        with extras.hint(exit=True):  # the train, jax and sbx extras
            from ..training.train import train_jax
        _train_and_compare(parser, args, config, lambda: train_jax(config, seeds, outs, not args.no_progress,
                                                                     args.overwrite, args.time_budget))
        return
    if args.seeds or args.grid:
        if args.resume or args.overwrite:
            parser.error("--resume and --overwrite apply to one run: a sweep keeps its finished trials and resumes "
                         "or restarts the others")
        if args.init_from:
            parser.error("--init-from applies to one run, not to a sweep")
        try:
            grid = grid_of(args.grid)
            plan(config, args.seeds or [seed], grid)
        except (TypeError, ValueError) as err:
            parser.error(str(err))
        with extras.hint(exit=True):  # the sweep extra
            results = sweep(config, args.seeds or [seed], args.out, grid, args.ray_address,
                            compare_seconds=args.compare_seconds)
        raise SystemExit(any(r["status"] in ("failed", "not run") for r in results))
    with extras.hint(exit=True):  # without the train extra: one line naming it
        from ..training.train import train
    _train_and_compare(parser, args, config, lambda: [train(
        config, seed, args.out, progress=not args.no_progress, tensorboard=args.tensorboard, overwrite=args.overwrite,
        resume=args.resume, init_from=args.init_from, time_budget_s=args.time_budget)])


def _train_and_compare(parser: argparse.ArgumentParser, args: argparse.Namespace, config: TrainConfig,
                       train) -> None:
    """Run ``train()`` (the run folders it returns), report each and, unless ``--compare-seconds 0``, compare each
    policy against the classical controllers into its folder."""
    start = time.perf_counter()
    try:
        outs = train()
    except KeyboardInterrupt as err:
        print(err or "interrupted", file=sys.stderr)
        if config.library != "jax":
            print(f"continue with: {rerun(parser.prog)} --resume --out {args.out}", file=sys.stderr)
        raise SystemExit(130) from None
    except DiskFullError as err:
        parser.error(f"{err}; the checkpoints written are kept: free some space, then continue with --resume")
    except (OSError, ValueError) as err:  # the folder: not empty, not a run folder, in use, nothing to resume
        parser.error(str(err))
    from ..runs.run_folder import read_status

    for out in outs:
        status = read_status(out) or {}
        steps, seconds = status.get("timesteps", 0), status.get("train_seconds", time.perf_counter() - start)
        budget = " (its time budget spent)" if status.get("stopped_by") == "time_budget" else ""
        print(f"trained {steps} steps in {seconds:.0f} s ({steps / max(seconds, 1e-9):.0f} steps/s){budget} -> "
              f"{out}", flush=True)
    for out in outs if args.compare_seconds > 0 else []:
        try:
            with locked(out):  # the comparison's files go into the run folder: no other writer meanwhile
                print(compare_to_files(out, [out], sea_time_s=args.compare_seconds, progress=not args.no_progress,
                                       plant=config.plant()))
        except KeyboardInterrupt:
            print(f"interrupted during the comparison: the run in {out} is complete; compare it with "
                  f"evaluate.py compare --run {out}", file=sys.stderr)
            raise SystemExit(130) from None
        except (OSError, ValueError) as err:  # a full disk, another writer
            parser.error(f"the comparison: {err}")
    print(f"total {time.perf_counter() - start:.0f} s")


def main(argv: list[str] | None = None) -> None:
    """``python train.py [options]`` (``argv``: the options; default: the command line's)."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(parser)
    args = parser.parse_args(argv)
    run(args)
