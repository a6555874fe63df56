"""Sweeps of ``train.py`` over seeds and a grid of settings, one Ray Tune trial per run folder.

    python train.py --seeds 0 1 2 --out runs/sweep                         # DIR/seed_K/, on this machine
    python train.py --seeds 0 1 --grid "gamma=[0.9, 0.95]" --out runs/g    # DIR/gamma=0.9/seed_K/, ...
    python train.py --seeds 0 1 2 --out /shared/sweep --ray-address auto   # on a running Ray cluster

Each trial trains one run folder exactly as ``python train.py`` does (the same files) and writes
``sweep_result.json`` into it when it finishes; ``DIR/sweep.csv`` lists every trial's status. A trial that
fails is reported with its error and the others carry on; running the same command again keeps the
finished run folders, resumes the interrupted ones (``train.py --resume``; those of SAC, TQC and CrossQ, whose
replay buffer is not saved, start again) and restarts the other run folders
(a folder in a trial's place that is not a run folder fails that trial and is kept), so an interrupted sweep
resumes. On a cluster, ``DIR``
must be on storage every node sees (e.g. NFS) and aalc-gym installed on every node (``pip install
"aalc-gym[sweep]"``); Ray's own bookkeeping goes to ``DIR/.ray`` and its logs to Ray's temp folder.

Each trial takes ``cpus_per_trial`` CPUs (default 1: the training is single-threaded), so Ray runs as many
at once as there are CPUs; ``max_concurrent`` caps that.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import itertools
import json
import logging
import math
import os
import time
from pathlib import Path
from typing import Any

from aalc_gym.validation import show

from ..common.files import atomic_path, plain_loader, write_text
from ..runs.config import TrainConfig

SUMMARY_FILE = "sweep.csv"
ENV_PREFIX = "env_kwargs."
"""Grid keys starting with this set an env argument, e.g. ``env_kwargs.motion_weight``."""


@dataclasses.dataclass(frozen=True)
class Trial:
    """One run of a sweep: its folder under the sweep's (``seed_K``, under ``key=value,...`` for a grid
    point), seed and the settings it overrides."""

    name: str
    seed: int
    overrides: tuple[tuple[str, Any], ...] = ()


def grid_item(item: str) -> tuple[str, list]:
    """``"gamma=[0.9, 0.95]"`` -> ``("gamma", [0.9, 0.95])``: a :class:`TrainConfig` field or
    ``env_kwargs.NAME``, and a YAML list of at least one value (``argparse.ArgumentTypeError`` if not)."""
    fields = {f.name for f in dataclasses.fields(TrainConfig)}
    key, sep, text = item.partition("=")
    key = key.strip()
    if not sep or not (key in fields or (key.startswith(ENV_PREFIX) and len(key) > len(ENV_PREFIX))):
        raise argparse.ArgumentTypeError(f"{item!r}: expected KEY=[V1, V2, ...] with KEY a training setting "
                                         f"({', '.join(sorted(fields))}) or env_kwargs.NAME")
    import yaml  # the train extra's: the parser that takes this type imports this module on the core install

    try:
        values = yaml.load(text, Loader=plain_loader())  # noqa: S506  (safe, without aliases)
    except yaml.YAMLError as err:
        raise argparse.ArgumentTypeError(f"{item!r}: the values are not YAML ({err})") from None
    if not isinstance(values, list) or not values:
        raise argparse.ArgumentTypeError(f"{item!r}: the values must be a non-empty list, e.g. {key}=[0.9, 0.95]")
    return key, values


def grid_of(items: list[tuple[str, list]] | None) -> dict[str, list]:
    """The grid of the ``--grid`` items (:func:`grid_item`); ValueError for a key given twice (one would be
    dropped)."""
    keys = [key for key, _ in items or []]
    twice = sorted({key for key in keys if keys.count(key) > 1})
    if twice:
        raise ValueError(f"--grid {', '.join(twice)} given twice: give each setting once, with all its values")
    return dict(items or [])


MAX_TRIALS = 10_000
"""Most trials (grid points x seeds) of a sweep."""


def trials(seeds: list[int], grid: dict[str, list] | None = None) -> list[Trial]:
    """Every grid point (the Cartesian product of ``grid``) with every seed."""
    if not seeds:
        raise ValueError("a sweep needs at least one seed")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"--seeds must be distinct, got {show(seeds, 100)}")
    grid = grid or {}
    count = math.prod(len(v) for v in grid.values()) * len(seeds)
    if count > MAX_TRIALS:
        raise ValueError(f"--seeds and --grid make {count} trials, more than the {MAX_TRIALS} a sweep may have")
    out = []
    for values in itertools.product(*grid.values()):
        overrides = tuple(zip(grid, values, strict=True))
        point = ",".join(f"{key.removeprefix(ENV_PREFIX)}={_label(v)}" for key, v in overrides)
        out += [Trial(f"{point}/seed_{seed}" if point else f"seed_{seed}", seed, overrides) for seed in seeds]
    return out


def _label(value) -> str:
    return "x".join(map(str, value)) if isinstance(value, list) else str(value)


def apply(config: TrainConfig, overrides) -> TrainConfig:
    """``config`` with a trial's settings (``env_kwargs.NAME`` ones merged into its env arguments)."""
    changes: dict[str, Any] = {}
    env_kwargs = dict(config.env_kwargs)
    for key, value in overrides:
        if key.startswith(ENV_PREFIX):
            env_kwargs[key.removeprefix(ENV_PREFIX)] = value
        else:
            changes[key] = value
    return dataclasses.replace(config, env_kwargs=env_kwargs, **changes)


def plan(config: TrainConfig, seeds: list[int], grid: dict[str, list] | None = None) -> list[Trial]:
    """The :func:`trials` of a sweep, each trial's configuration checked (ValueError or TypeError naming its
    setting), before anything starts."""
    todo = trials(seeds, grid)
    checked: set[str] = set()  # the grid points' reprs (a value may be a list: unhashable)
    for trial in todo:
        if repr(trial.overrides) not in checked:  # the seeds of a grid point share its configuration
            try:
                apply(config, trial.overrides)
            except (TypeError, ValueError) as err:
                raise type(err)(f"--grid {', '.join(f'{k}={show(v, 40)}' for k, v in trial.overrides)}: {err}") \
                    from None
            checked.add(repr(trial.overrides))
    return todo


def run_trial(config: TrainConfig, trial: Trial, out: str | Path, compare_seconds: float = 0.0) -> dict:
    """Train ``trial`` into ``out / trial.name`` (and compare it, if ``compare_seconds`` > 0) unless that
    folder already holds a finished trial; returns its result (also ``sweep_result.json``)."""
    from ..evaluation.reports import compare_to_files
    from ..runs.run_folder import SWEEP_RESULT_FILE, read_status
    from .train import train

    folder = Path(out) / trial.name
    done = folder / SWEEP_RESULT_FILE
    if done.is_file():
        return {**json.loads(done.read_text()), "status": "kept"}
    start = time.perf_counter()
    status = read_status(folder) if folder.is_dir() else None
    config = apply(config, trial.overrides)
    if status is None or status["status"] != "complete":  # an interrupted trial resumes, another run restarts
        resume = status is not None and status["status"] == "interrupted" and config.on_policy
        train(config, trial.seed, folder, progress=False, resume=resume, overwrite=not resume)
    seconds = time.perf_counter() - start
    if compare_seconds > 0:
        compare_to_files(folder, [folder], sea_time_s=compare_seconds, plant=config.plant())
    result = {"trial": trial.name, "seed": trial.seed, "settings": dict(trial.overrides),
              "train_seconds": round(seconds, 1), "final_cost_per_step": _final_cost(folder)}
    write_text(done, json.dumps(result, indent=1) + "\n")
    return {**result, "status": "trained"}


def _final_cost(folder: Path) -> float | None:
    """The last held-out evaluation's mean cost per step (passive ~ 1), if the run evaluated."""
    path = folder / "learning_curve.csv"
    if not path.is_file():
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return float(rows[-1]["mean_cost_per_step"]) if rows else None


def sweep(config: TrainConfig, seeds: list[int], out: str | Path, grid: dict[str, list] | None = None,
          ray_address: str | None = None, cpus_per_trial: float = 1.0, max_concurrent: int | None = None,
          compare_seconds: float = 0.0) -> list[dict]:
    """Run every trial of ``seeds`` x ``grid`` on Ray Tune (a local Ray, or the cluster at ``ray_address``);
    prints each trial as it ends, writes ``DIR/sweep.csv`` and returns one result per trial (in trial
    order) with its ``status``: ``trained``, ``kept`` (finished before) or ``failed`` (with ``error``)."""
    todo = plan(config, seeds, grid)  # every trial checked before Ray starts
    import ray  # the sweep extra, imported only here
    from ray import tune

    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("RAY_AIR_NEW_OUTPUT", "0")
    if not ray.is_initialized():
        ray.init(address=ray_address, include_dashboard=False, log_to_driver=False, logging_level=logging.ERROR,
                 runtime_env={"env_vars": {"PYTHONPATH": os.environ.get("PYTHONPATH", "")}})

    def trainable(params: dict) -> None:
        tune.report(run_trial(config, Trial(**params["trial"]), out, compare_seconds))

    tuner = tune.Tuner(
        tune.with_resources(trainable, {"cpu": cpus_per_trial}),
        param_space={"trial": tune.grid_search([dataclasses.asdict(t) for t in todo])},
        tune_config=tune.TuneConfig(max_concurrent_trials=max_concurrent),
        run_config=tune.RunConfig(name=f"sweep-{time.strftime('%Y%m%d-%H%M%S')}", storage_path=str(out / ".ray"),
                                  failure_config=tune.FailureConfig(max_failures=0), verbose=0,
                                  callbacks=[_report(tune.Callback)()]),
    )
    grid_results = tuner.fit()
    by_name: dict[str, dict] = {}
    for i in range(len(grid_results)):
        r = grid_results[i]
        params, metrics = r.config or {}, r.metrics or {}
        name = params["trial"]["name"]
        if r.error is not None:
            by_name[name] = {"trial": name, "seed": params["trial"]["seed"], "status": "failed",
                             "error": _one_line(r.error)}
        else:
            by_name[name] = dict(metrics)
    results = [by_name.get(t.name, {"trial": t.name, "seed": t.seed, "status": "not run"}) for t in todo]
    _write_summary(results, out / SUMMARY_FILE)
    return results


def _one_line(error: BaseException) -> str:
    cause = error
    while (inner := getattr(cause, "cause", None)) is not None:  # Ray wraps the trial's exception
        cause = inner
    lines = [line for line in str(cause).strip().splitlines() if line.strip()]
    return f"{type(cause).__name__}: {lines[-1] if lines else ''}"


def _write_summary(results: list[dict], path: Path) -> None:
    keys = ["trial", "seed", "status", "train_seconds", "final_cost_per_step", "error"]
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, keys, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(results)


def _report(base: type) -> type:
    """A Ray Tune callback (subclass of ``base``) that prints one line per trial as it ends."""

    class Report(base):
        def on_trial_complete(self, iteration, trials, trial, **info):
            r = trial.last_result
            cost = r.get("final_cost_per_step")
            print(f"{r.get('trial')}: {r.get('status')}"
                  + (f" in {r['train_seconds']:.0f} s" if r.get("status") == "trained" else "")
                  + (f", final cost per step {cost:.3f}" if cost is not None else ""), flush=True)

        def on_trial_error(self, iteration, trials, trial, **info):
            print(f"{trial.config['trial']['name']}: FAILED (see {SUMMARY_FILE})", flush=True)

    return Report
