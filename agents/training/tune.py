"""Hyperparameter tuning of a training configuration with Optuna: ``python -m agents.training.tune --help``.

    python -m agents.training.tune --algo sac --trials 12 --time-budget 120 --out runs/tune_sac
    python -m agents.training.tune --config my.yaml --env-id aalc_gym/JeffBTrain-v1 --trials 20 --out runs/tune
    python -m agents.training.tune --algo ppo --library jax --trials 40 --time-budget 30 --out runs/tune_ppo_jax

Each trial trains the configuration (the shipped ``ALGO.yaml`` or ``--config``) with hyperparameters drawn by
Optuna's TPE sampler from the algorithm's search space (:data:`SPACES`), for at most ``--time-budget`` seconds of
wall time and ``--timesteps`` steps (default the configuration's), from a training seed of its own
(:data:`TRAIN_SEED` + the trial's number, apart from the seeds of the benchmark's runs, which are below it). The
first trial is the configuration as it stands, so the study measures its starting point on the same terms.

The objective is the trained policy's *relative cost*: its quadratic cost J (:mod:`aalc_gym.score`) over the
passive craft's on the same waves, averaged over the five Table 2 conditions, :data:`EPISODES` episodes of 60 s
each from ``agents.runs.config.TUNE_SEED`` (never the comparison's seeds), on the configuration's plant. Passive is 1,
lower is better. A trial whose held-out evaluation during training is worse than the median of the earlier
trials' at the same step is pruned (Optuna's median rule, once :data:`PRUNE_AFTER` trials are complete and the
trial is past ``--prune-warmup`` steps, by default :data:`WARMUP_SHARE` of its cap). With ``library: jax`` (or
``--library jax``) each trial is the PPO compiled end to end on the JAX env (:mod:`agents.training.jax_ppo`), its
compilation and episode draws inside its time budget, pruned on its own evaluations the same way.

Into ``--out`` (new or empty) it writes ``trials/<k>/`` (each trial's run folder), ``trials.csv`` (every trial's
state, relative cost, steps, seconds and hyperparameters), ``tuned.yaml`` (the configuration with the best
trial's hyperparameters and ``--timesteps``, for ``train.py --config``; its header the study's command, budget
and result) and ``tuned.yml`` (the same for rl-zoo3's ``-conf``). A line of progress per trial.
"""

from __future__ import annotations

import argparse
import csv
import os
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from aalc_gym import extras
from aalc_gym.validation import argument_number, integer

from ..common.files import check_output_folder, write_text
from ..common.plants import plant_kwargs
from ..controllers.controller import Passive
from ..evaluation.rollouts import EPISODE_S, run_episodes, table2_conditions
from ..runs.config import LIBRARIES, TUNE_SEED, TrainConfig, config_path

TRAIN_SEED = 10_000
"""Training seed of trial 0 (trial k: ``TRAIN_SEED + k``). Its training envs take ``seed + rank`` and its
evaluation during training ``seed + EVAL_SEED_OFFSET + i``: apart from the runs of seeds below 10000 and from
the objective's episodes (``TUNE_SEED``)."""
EPISODES = 4
"""Episodes of 60 s per Table 2 condition in the objective."""
PRUNE_AFTER = 4
"""Complete trials before any is pruned."""
WARMUP_SHARE = 0.25
"""The default share of a trial's cap of steps before it can be pruned (an off-policy learner's first
evaluations, before or just after ``learning_starts``, say little of where it ends)."""

_OFF_POLICY = {"learning_rate": ("log", 1e-4, 2e-3), "batch_size": [128, 256, 512], "tau": [0.005, 0.01, 0.02, 0.05],
               "train_freq": [1, 2, 4], "gradient_steps": [1, 2, 4], "learning_starts": [1000, 10000],
               "net_arch": ["64x64", "128x128", "256x256"]}
SPACES: dict[str, dict[str, Any]] = {
    "ppo": {"learning_rate": ("log", 1e-4, 1e-3), "lr_schedule": ["constant", "linear"], "n_steps": [64, 128, 256],
            "batch_size": [128, 256, 512], "n_epochs": [5, 10, 20], "gae_lambda": [0.9, 0.95, 0.98],
            "clip_range": [0.1, 0.2, 0.3], "log_std_init": ("uniform", -2.0, 0.0), "net_arch": ["64x64", "128x128"]},
    "ppo_lstm": {"learning_rate": ("log", 1e-4, 1e-3), "lr_schedule": ["constant", "linear"],
                 "n_steps": [128, 256, 512], "batch_size": [128, 256, 512], "n_epochs": [5, 10],
                 "gae_lambda": [0.9, 0.95, 0.98], "clip_range": [0.1, 0.2, 0.3], "log_std_init": ("uniform", -2.0, 0.0),
                 "lstm_hidden_size": [32, 64, 128], "net_arch": ["64x64", "128x128"]},
    "sac": _OFF_POLICY,
    "tqc": _OFF_POLICY,
    "crossq": {**{k: v for k, v in _OFF_POLICY.items() if k != "tau"}, "learning_starts": [100, 1000, 10000],
               "policy_delay": [1, 3], "net_arch": ["128x128", "256x256", "512x512"]},
}
"""Per algorithm the hyperparameters a trial draws: a list of choices, or (``log`` | ``uniform``, low, high).
``net_arch`` "64x64" is two hidden layers of 64. gamma stays the configuration's: the cost is an average per
step, and a shorter horizon caps what a policy reaches."""


def suggest(trial, space: dict[str, Any]) -> dict[str, Any]:
    """The configuration fields an Optuna ``trial`` draws from ``space``."""
    params = {}
    for name, spec in space.items():
        if isinstance(spec, list):
            params[name] = trial.suggest_categorical(name, spec)
        else:
            kind, low, high = spec
            params[name] = trial.suggest_float(name, low, high, log=kind == "log")
    return fields(params)


def fields(params: dict[str, Any]) -> dict[str, Any]:
    """Optuna's parameters as configuration fields (``net_arch`` "64x64" -> (64, 64))."""
    out = dict(params)
    if "net_arch" in out:
        out["net_arch"] = tuple(int(n) for n in str(out["net_arch"]).split("x"))
    return out


def starting_point(config: TrainConfig, space: dict[str, Any]) -> dict[str, Any]:
    """The parameters of ``space`` as ``config`` holds them (the first trial); ValueError for a value outside the
    space, which the sampler could not represent."""
    params = {}
    for name, spec in space.items():
        value = getattr(config, name)
        if name == "net_arch":
            value = "x".join(str(n) for n in value)
        inside = value in spec if isinstance(spec, list) else spec[1] <= value <= spec[2]
        if not inside:
            raise ValueError(f"the configuration's {name} {value!r} is outside the search space {spec!r}")
        params[name] = value
    return params


class Objective:
    """The relative cost of a policy on the tuning episodes of ``plant``, with the passive craft's costs computed
    once."""

    def __init__(self, plant: str, episodes: int = EPISODES):
        self.seeds = list(range(TUNE_SEED, TUNE_SEED + episodes))
        self.conditions, self.env = table2_conditions(), plant_kwargs(plant)
        self.passive = [self.costs(Passive(), c) for c in self.conditions]

    def costs(self, controller, condition) -> np.ndarray:
        return run_episodes(controller, condition, self.seeds, EPISODE_S, plant=self.env).episode_quadratic_costs()

    def __call__(self, controller) -> list[float]:
        """The relative cost per Table 2 condition (mean over the episodes of J / J_passive)."""
        return [float(np.mean(self.costs(controller, c) / p)) for c, p in zip(self.conditions, self.passive,
                                                                             strict=True)]


def warmup_steps(cap: int, warmup: int | None = None) -> int:
    """Steps of a trial before it can be pruned: ``warmup``, by default :data:`WARMUP_SHARE` of the trials' ``cap``."""
    return int(WARMUP_SHARE * cap) if warmup is None else warmup


def median_pruner(cap: int, warmup: int | None = None):
    """Optuna's median rule after :data:`PRUNE_AFTER` complete trials, for trials past :func:`warmup_steps`."""
    import optuna

    return optuna.pruners.MedianPruner(n_startup_trials=PRUNE_AFTER, n_warmup_steps=warmup_steps(cap, warmup))


def study(config: TrainConfig, out: Path, trials: int, time_budget_s: float, timesteps: int | None = None,
          sampler_seed: int = 0, pruner=None, prune_warmup: int | None = None, log=print) -> Any:
    """Run the study of ``config``'s algorithm into ``out`` (see the module docstring); returns the Optuna study.
    ``timesteps``: each trial's cap of steps (default the configuration's); ``pruner``: default the median rule
    after :data:`PRUNE_AFTER` trials and ``prune_warmup`` steps (default :data:`WARMUP_SHARE` of the cap)."""
    import optuna
    from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

    from ..controllers.policy import SB3Policy
    from ..runs.run_folder import read_status
    from .train import train, train_jax

    space = SPACES[config.algo]
    objective = Objective(config.plant())
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.TPESampler(seed=sampler_seed, n_startup_trials=PRUNE_AFTER)
    cap = timesteps or config.total_timesteps
    pruner = pruner or median_pruner(cap, prune_warmup)
    result = optuna.create_study(direction="minimize", sampler=sampler, pruner=pruner)
    result.enqueue_trial(starting_point(config, space))

    class Report(BaseCallback):
        """Reports each held-out evaluation (mean cost per episode) to the trial; stops a pruned one. SB3's
        evaluation calls it as a callback, the jitted PPO's as :meth:`evaluated`."""

        def __init__(self, trial):
            super().__init__()
            self.trial, self.pruned = trial, False

        def evaluated(self, steps: int, mean_reward) -> bool:
            self.trial.report(-float(np.mean(mean_reward)), steps)
            self.pruned = self.trial.should_prune()
            return not self.pruned

        def _on_step(self) -> bool:
            evaluation = self.parent  # SB3 sets it to the evaluation that calls this
            assert isinstance(evaluation, EvalCallback)
            return self.evaluated(self.num_timesteps, evaluation.last_mean_reward)

    def run(trial) -> float:
        drawn = {**config.to_dict(), "total_timesteps": cap, **suggest(trial, space)}
        trial_config = TrainConfig.from_mapping(drawn, f"trial {trial.number}")
        folder, report = out / "trials" / str(trial.number), Report(trial)
        seed = TRAIN_SEED + trial.number
        if trial_config.library == "jax":
            train_jax(trial_config, [seed], [folder], progress=False, time_budget_s=time_budget_s,
                      after_eval=report.evaluated)
        else:
            train(trial_config, seed, folder, progress=False, time_budget_s=time_budget_s, after_eval=report)
        status = read_status(folder) or {}
        trial.set_user_attr("timesteps", status.get("timesteps"))
        trial.set_user_attr("train_seconds", status.get("train_seconds"))
        if report.pruned:
            log(f"tune: trial {trial.number} pruned at {status.get('timesteps'):,} steps, {trial.params}")
            raise optuna.TrialPruned()
        rows = objective(SB3Policy.from_run(folder))
        trial.set_user_attr("rows", rows)
        value = float(np.mean(rows))
        log(f"tune: trial {trial.number} relative cost {value:.4f} (rows {' '.join(f'{r:.3f}' for r in rows)}), "
            f"{status.get('timesteps'):,} steps in {status.get('train_seconds', 0):.0f} s, {trial.params}")
        return value

    started = time.perf_counter()
    result.optimize(run, n_trials=trials)
    elapsed = time.perf_counter() - started
    if complete(result):
        log(f"tune: {trials} trials in {elapsed:.0f} s; best trial {result.best_trial.number}, relative cost "
            f"{result.best_value:.4f} (the starting point: {start_text(result)})")
    else:
        log(f"tune: {trials} trials in {elapsed:.0f} s, none complete")
    return result


def complete(result) -> list:
    """The trials of ``result`` that completed (a pruned one keeps its last report as its value)."""
    import optuna

    return [t for t in result.trials if t.state == optuna.trial.TrialState.COMPLETE]


def start_text(result) -> str:
    """The starting point's (trial 0's) relative cost, or that it was pruned."""
    first = result.trials[0]
    return f"{first.value:.4f}" if first in complete(result) else first.state.name.lower()


def write_trials(result, path: Path) -> None:
    """``trials.csv``: one row per trial."""
    names = sorted({name for t in result.trials for name in t.params})
    done = complete(result)
    rows = [["number", "state", "relative_cost", "timesteps", "train_seconds", *names]]
    for t in result.trials:
        rows.append([t.number, t.state.name, repr(t.value) if t in done else "", t.user_attrs.get("timesteps"),
                     t.user_attrs.get("train_seconds"), *(t.params.get(n, "") for n in names)])
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows)


def zoo_hyperparameters(config: TrainConfig) -> dict[str, Any]:
    """``config`` as rl-zoo3 hyperparameters of its env id (``python -m rl_zoo3.train -conf``)."""
    kwargs = config.algorithm_kwargs()
    policy = kwargs.pop("policy_kwargs")
    kwargs.pop("learning_rate")
    arch = policy.pop("net_arch")
    activation = policy.pop("activation_fn").__name__
    default = "Tanh" if config.on_policy else "ReLU"
    policy_text = ", ".join([f"net_arch={arch}", *(f"{k}={v!r}" for k, v in policy.items()),
                             *([f"activation_fn=nn.{activation}"] if activation != default else [])])
    return {config.env_id: {
        "n_timesteps": float(config.total_timesteps),
        "policy": "MlpLstmPolicy" if config.algo == "ppo_lstm" else "MlpPolicy",
        "n_envs": config.n_envs,
        "normalize": f"{{'norm_obs': {config.norm_obs}, 'norm_reward': {config.norm_reward}, "
                     f"'clip_obs': {config.clip_obs}}}",
        "learning_rate": (f"lin_{config.learning_rate!r}" if config.lr_schedule == "linear"
                          else config.learning_rate),
        **kwargs,
        "policy_kwargs": f"dict({policy_text})",
    }}


def write_tuned(result, config: TrainConfig, out: Path, command: str, time_budget_s: float,
                timesteps: int | None = None, sampler_seed: int = 0, prune_warmup: int = 0) -> TrainConfig:
    """``tuned.yaml`` and ``tuned.yml`` of the best trial (with the trials' cap of steps ``timesteps``, default
    ``config``'s); returns its configuration."""
    best = result.best_trial
    tuned = TrainConfig.from_mapping({**config.to_dict(), "total_timesteps": timesteps or config.total_timesteps,
                                      **fields(best.params)}, "the best trial")
    done = complete(result)
    seconds = sum(float(t.user_attrs.get("train_seconds") or 0) for t in result.trials)
    header = [f"Tuned by: {command}",
              f"Optuna TPE (sampler seed {sampler_seed}), median pruning after {PRUNE_AFTER} complete trials and "
              f"{prune_warmup:,} steps; {len(result.trials)} trials "
              f"({len(done)} complete), each at most {timesteps or config.total_timesteps:,} steps and "
              f"{time_budget_s:g} s of training ({seconds:.0f} s of training in all) on {os.cpu_count()} cores, "
              f"training seeds {TRAIN_SEED}..{TRAIN_SEED + len(result.trials) - 1}",
              f"Objective: relative cost (passive 1) on {EPISODES} x 60 s episodes per Table 2 row, seeds "
              f"{TUNE_SEED}..{TUNE_SEED + EPISODES - 1}: best trial {best.number}, {best.value:.4f} (rows "
              + " ".join(f"{r:.3f}" for r in best.user_attrs["rows"]) + "); the starting point (trial 0) "
              + start_text(result),
              f"Tuned: {', '.join(sorted(best.params))}; total_timesteps {tuned.total_timesteps:,} as the trials'; "
              f"the rest as the configuration's ({config.algo})."]
    comment = "".join(f"# {line}\n" for line in header)
    write_text(out / "tuned.yaml", comment + yaml.safe_dump(tuned.to_dict(), sort_keys=False))
    write_text(out / "tuned.yml", comment + yaml.safe_dump(zoo_hyperparameters(tuned), sort_keys=False))
    return tuned


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.training.tune", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--algo", choices=sorted(SPACES), help="tune the shipped ALGO.yaml (default: ppo)")
    source.add_argument("--config", type=Path, help="tune this configuration (its algo one of --algo's)")
    parser.add_argument("--env-id", help="Gymnasium id to train on (default: the configuration's)")
    parser.add_argument("--library", choices=LIBRARIES, help="who trains the trials (default: the configuration's; "
                        "jax: PPO compiled end to end on the JAX env, a trial in seconds)")
    parser.add_argument("--trials", type=argument_number, default=12,
                        help="trials, the first the configuration as it stands")
    parser.add_argument("--time-budget", type=argument_number, default=120.0, help="wall time of training per trial, s")
    parser.add_argument("--timesteps", type=argument_number, help="steps per trial at most, and the tuned file's "
                        "total_timesteps (default: the configuration's)")
    parser.add_argument("--prune-warmup", type=argument_number,
                        help="steps of a trial before it can be pruned (default: "
                        f"{WARMUP_SHARE:g} of its cap)")
    parser.add_argument("--sampler-seed", type=argument_number, default=0)
    parser.add_argument("--out", type=Path, required=True, help="new or empty folder of the study")
    args = parser.parse_args(argv)
    with extras.hint(exit=True):  # without the tune extra: one line naming it
        import optuna  # noqa: F401
    try:
        integer("--trials", args.trials, 1, 10_000)
        integer("--sampler-seed", args.sampler_seed, 0, 2**31 - 1)
        if args.timesteps is not None:
            integer("--timesteps", args.timesteps, 1, 10**10)
        if args.prune_warmup is not None:
            integer("--prune-warmup", args.prune_warmup, 0, 10**10)
        if not 0 < args.time_budget <= 30 * 24 * 3600:
            raise ValueError(f"--time-budget must be in (0, 2592000] s, got {args.time_budget!r}")
        path = args.config or config_path(args.algo or "ppo")
        config = TrainConfig.from_yaml(path, env_id=args.env_id, library=args.library)
        TrainConfig.from_mapping({**config.to_dict(), "total_timesteps": args.timesteps or config.total_timesteps,
                                  **fields(starting_point(config, SPACES[config.algo]))}, path)  # the first trial
        check_output_folder(args.out)
        if args.out.exists() and any(args.out.iterdir()):
            raise ValueError(f"--out {args.out} is not empty: a study starts in a new or empty folder")
    except (OSError, TypeError, ValueError) as err:
        parser.error(str(err))
    args.out.mkdir(parents=True, exist_ok=True)
    cap = args.timesteps or config.total_timesteps
    warmup = warmup_steps(cap, args.prune_warmup)
    command = shlex.join(["python", "-m", "agents.training.tune", *(argv if argv is not None else sys.argv[1:])])
    print(f"tune: {config.algo} on {config.env_id}, {args.trials} trials of at most {cap:,} steps and "
          f"{args.time_budget:g} s -> {args.out}", flush=True)
    result = study(config, args.out, args.trials, args.time_budget, args.timesteps, args.sampler_seed,
                   prune_warmup=warmup, log=lambda line: print(line, flush=True))
    write_trials(result, args.out / "trials.csv")
    if not complete(result):
        print(f"tune: no trial completed (all pruned); {args.out / 'trials.csv'} lists them", file=sys.stderr)
        return 1
    write_tuned(result, config, args.out, command, args.time_budget, args.timesteps, args.sampler_seed, warmup)
    print(f"tune: wrote {args.out / 'tuned.yaml'} and {args.out / 'tuned.yml'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
