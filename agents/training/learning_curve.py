"""The learning curve of a run folder (``learning_curve.csv`` and ``.png``) from its evaluations during training."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import gymnasium as gym
import numpy as np

import aalc_gym  # noqa: F401  (registers the env ids)
from aalc_gym.envs import JeffBEnv

from ..common.files import atomic_path
from ..runs import run_folder
from ..runs.config import TrainConfig
from ..runs.run_folder import CURVE_FILE, EVALUATIONS_FILE


def episode_steps(config: TrainConfig) -> int:
    """Steps per evaluation episode of the training env."""
    env = gym.make(config.env_id, **config.make_env_kwargs())
    try:
        craft = env.unwrapped
        if not isinstance(craft, JeffBEnv):
            raise TypeError(f"{config.env_id} is a {type(craft).__name__}, not a JeffBEnv")
        return craft.max_steps
    finally:
        env.close()


def write_learning_curve(out: Path, steps_per_episode: int, algorithm: str = "PPO") -> None:
    """``learning_curve.csv`` and ``.png`` from EvalCallback's ``evaluations.npz``: mean cost per step on
    the held-out episodes (the passive craft scores about 1, lower is better) against the steps and the seconds of
    training (empty for evaluations recorded without them)."""
    path = out / EVALUATIONS_FILE
    if not path.exists():
        return
    data = run_folder.read_evaluations(path)
    cost = -data["results"] / steps_per_episode
    seconds = data.get("train_seconds", np.full(len(cost), np.nan))
    rows = [(int(t), float(c.mean()), float(c.std())) for t, c in zip(data["timesteps"], cost, strict=True)]
    with atomic_path(out / CURVE_FILE) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["timesteps", "train_seconds", "mean_cost_per_step", "std_cost_per_step"])
        writer.writerows((t, "" if math.isnan(s) else float(s), m, sd) for (t, m, sd), s in zip(rows, seconds,
                                                                                                 strict=True))
    from ..evaluation.plots import learning_curve_plot

    with atomic_path(out / "learning_curve.png") as tmp:
        learning_curve_plot(rows, tmp, algorithm)
