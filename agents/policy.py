"""A trained policy loaded from a run folder (:mod:`agents.run_folder`), behind the
:class:`~agents.controller.Controller` interface."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np

from .controller import Controller
from .run_folder import load_run

PRETRAINED_DIR = Path(__file__).with_name("pretrained")
"""The shipped default policy: the run folder of the default ``python train.py``, without checkpoints."""


class PPOPolicy(Controller):
    """The deterministic (mean) action of a trained policy on normalised observations.

    ``trust_pickle=True`` also opens a folder of stable-baselines3 pickles (``model.zip``,
    ``vecnormalize.pkl``), which runs any code they carry: only for files whose source you trust."""

    def __init__(self, run_dir: str | Path, name: str = "ppo", trust_pickle: bool = False):
        self.run_dir = Path(run_dir)
        self.name = name
        self.run = load_run(self.run_dir, trust_pickle=trust_pickle)
        self.policy, self.stats = self.run.policy, self.run.normalization
        if self.stats is not None and self.stats.obs_mean.shape != self.obs_shape:
            raise ValueError(f"{self.run_dir}: normalisation stats are for observations of shape "
                             f"{self.stats.obs_mean.shape}, the model expects {self.obs_shape}: the files come "
                             f"from different runs")
        if self.run.interrupted:
            status = self.run.status
            warnings.warn(f"{self.run_dir} is an unfinished run ({status['status']} after "
                          f"{status.get('timesteps', '?')} of {status.get('total_timesteps', '?')} steps)",
                          stacklevel=2)

    @property
    def obs_shape(self) -> tuple[int, ...]:
        return self.policy.observation_space.shape

    def reset(self, env: gym.Env) -> None:
        if env.observation_space.shape != self.obs_shape:
            raise ValueError(f"{self.run_dir}: the policy expects observations of shape {self.obs_shape}, "
                             f"the env gives {env.observation_space.shape}")
        if env.action_space.shape != self.policy.action_space.shape:
            raise ValueError(f"{self.run_dir}: the policy gives actions of shape {self.policy.action_space.shape}, "
                             f"the env expects {env.action_space.shape}")

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if obs.shape != self.obs_shape:
            raise ValueError(f"observation of shape {obs.shape}; the policy expects {self.obs_shape}")
        if self.stats is not None:
            obs = self.stats.normalize_obs(obs)
        action, _ = self.policy.predict(obs, deterministic=True)
        return np.clip(action, -1.0, 1.0)
