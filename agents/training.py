"""PPO training of a ride-control policy (stable-baselines3), writing a self-contained run folder.

A run folder holds ``config.yaml`` (hyperparameters, seed, env), ``model.zip``, ``vecnormalize.pkl``
(observation and reward normalisation, needed to run the policy), ``learning_curve.csv``/``.png``
(evaluation on held-out seeds during training), ``checkpoints/`` and, if asked, the comparison table.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecMonitor, VecNormalize

import aalc_gym  # noqa: F401  (registers the env ids)
from aalc_gym.envs.sb3 import SB3VecEnv

from .config import EVAL_SEED_OFFSET, TrainConfig

MODEL_FILE = "model.zip"
STATS_FILE = "vecnormalize.pkl"
CONFIG_FILE = "config.yaml"
CURVE_FILE = "learning_curve.csv"


class HeldOutEvalCallback(EvalCallback):
    """EvalCallback that replays the same held-out seeds at every evaluation, so the curve compares like
    with like."""

    def __init__(self, eval_env, eval_seed: int, **kwargs):
        super().__init__(eval_env, **kwargs)
        self.eval_seed = eval_seed

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            self.eval_env.seed(self.eval_seed)
        return super()._on_step()


def make_env(config: TrainConfig, n_envs: int, seed: int, vec_env: str = "dummy"):
    """``n_envs`` training envs seeded ``seed + rank``: one batched :class:`~aalc_gym.envs.vector.JeffBVectorEnv`
    behind the SB3 adapter (``batched``), or SB3's DummyVecEnv / SubprocVecEnv of single envs."""
    if vec_env == "batched":
        envs = gym.make_vec(config.env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                            **config.make_env_kwargs())
        venv = VecMonitor(SB3VecEnv(envs))
        venv.seed(seed)
        return venv
    cls = SubprocVecEnv if vec_env == "subproc" else DummyVecEnv
    return make_vec_env(config.env_id, n_envs=n_envs, seed=seed, vec_env_cls=cls,
                        env_kwargs=config.make_env_kwargs())


def train(config: TrainConfig, seed: int, out: str | Path, progress_bar: bool = True,
          tensorboard: bool = False) -> Path:
    """Train PPO with ``config`` from ``seed`` into the run folder ``out``; returns the folder."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(config.torch_threads)
    (out / CONFIG_FILE).write_text(yaml.safe_dump({"seed": seed, **config.to_dict()}, sort_keys=False))

    env = VecNormalize(make_env(config, config.n_envs, seed, config.vec_env), norm_obs=config.norm_obs,
                       norm_reward=config.norm_reward, clip_obs=config.clip_obs, gamma=config.gamma)
    eval_env = VecNormalize(make_env(config, 1, seed + EVAL_SEED_OFFSET), norm_obs=config.norm_obs,
                            norm_reward=False, clip_obs=config.clip_obs, training=False)
    per_env = lambda steps: max(steps // config.n_envs, 1)  # noqa: E731  (callbacks count vector steps)
    callbacks = [
        HeldOutEvalCallback(eval_env, seed + EVAL_SEED_OFFSET, n_eval_episodes=config.n_eval_episodes,
                            eval_freq=per_env(config.eval_freq_steps), log_path=str(out), verbose=0),
        CheckpointCallback(per_env(config.checkpoint_freq_steps), str(out / "checkpoints"), name_prefix="ppo",
                           save_vecnormalize=True),
    ]
    model = PPO(
        "MlpPolicy", env, learning_rate=config.learning_rate_schedule(), n_steps=config.n_steps,
        batch_size=config.batch_size, n_epochs=config.n_epochs, gamma=config.gamma,
        gae_lambda=config.gae_lambda, clip_range=config.clip_range, ent_coef=config.ent_coef,
        vf_coef=config.vf_coef, max_grad_norm=config.max_grad_norm, seed=seed, verbose=0,
        policy_kwargs=config.policy_kwargs(),
        tensorboard_log=str(out / "tensorboard") if tensorboard else None,
    )
    start = time.perf_counter()
    model.learn(config.total_timesteps, callback=callbacks, progress_bar=progress_bar)
    elapsed = time.perf_counter() - start
    model.save(out / MODEL_FILE)
    env.save(str(out / STATS_FILE))
    env.close()
    eval_env.close()
    write_learning_curve(out, episode_steps(config))
    with open(out / CONFIG_FILE, "a") as f:
        rate = config.total_timesteps / elapsed
        f.write(f"# trained {config.total_timesteps} steps in {elapsed:.0f} s ({rate:.0f} steps/s)\n")
    return out


def episode_steps(config: TrainConfig) -> int:
    """Steps per evaluation episode of the training env."""
    env = gym.make(config.env_id, **config.make_env_kwargs())
    steps = env.unwrapped.max_steps
    env.close()
    return steps


def write_learning_curve(out: Path, steps_per_episode: int) -> None:
    """``learning_curve.csv`` and ``.png`` from EvalCallback's ``evaluations.npz``: mean cost per step on
    the held-out episodes (the passive craft scores about 1, lower is better)."""
    path = out / "evaluations.npz"
    if not path.exists():
        return
    data = np.load(path)
    cost = -data["results"] / steps_per_episode
    rows = [(int(t), float(c.mean()), float(c.std())) for t, c in zip(data["timesteps"], cost, strict=True)]
    with open(out / CURVE_FILE, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["timesteps", "mean_cost_per_step", "std_cost_per_step"])
        writer.writerows(rows)
    from .plots import learning_curve_plot

    learning_curve_plot(rows, out / "learning_curve.png")
