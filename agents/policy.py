"""A trained PPO policy loaded from a run folder (``model.zip`` + ``vecnormalize.pkl``, see
:mod:`agents.training`), behind the :class:`~agents.controller.Controller` interface."""

from __future__ import annotations

import pickle
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from .controller import Controller
from .training import CONFIG_FILE, MODEL_FILE, STATS_FILE

PRETRAINED_DIR = Path(__file__).with_name("pretrained")
"""The shipped default policy: the run folder of the default ``python train.py``, without checkpoints."""

LAYOUT_KWARGS = ("n_compartments", "history_steps")
"""The env arguments that shape the observation and action: a policy runs in an env made with its run's."""


class PPOPolicy(Controller):
    """The deterministic (mean) action of a trained PPO policy on normalised observations."""

    def __init__(self, run_dir: str | Path, name: str = "ppo"):
        self.run_dir = Path(run_dir)
        self.name = name
        self.model = load_model(self.run_dir / MODEL_FILE)
        self.env_kwargs = env_layout(self.run_dir / CONFIG_FILE)
        self.stats = load_stats(self.run_dir / STATS_FILE)
        model_shape = self.model.observation_space.shape
        stats_shape = np.shape(self.stats.obs_rms.mean) if self.stats.norm_obs else model_shape
        if stats_shape != model_shape:
            raise ValueError(f"{self.run_dir}: normalisation stats are for observations of shape {stats_shape}, "
                             f"the model expects {model_shape}: the files come from different runs")

    @property
    def obs_shape(self) -> tuple[int, ...]:
        return self.model.observation_space.shape

    def reset(self, env: gym.Env) -> None:
        if env.observation_space.shape != self.obs_shape:
            raise ValueError(f"{self.run_dir}: the policy expects observations of shape {self.obs_shape}, "
                             f"the env gives {env.observation_space.shape}")
        if env.action_space.shape != self.model.action_space.shape:
            raise ValueError(f"{self.run_dir}: the policy gives actions of shape {self.model.action_space.shape}, "
                             f"the env expects {env.action_space.shape}")

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if obs.shape != self.obs_shape:
            raise ValueError(f"observation of shape {obs.shape}; the policy expects {self.obs_shape}")
        action, _ = self.model.predict(self.stats.normalize_obs(obs), deterministic=True)
        return np.clip(action, -1.0, 1.0)


def env_layout(path: Path) -> dict:
    """The :data:`LAYOUT_KWARGS` among the ``env_kwargs`` of a run's ``config.yaml`` (none without one)."""
    if not path.is_file():
        return {}
    config = yaml.safe_load(path.read_text())
    kwargs = config.get("env_kwargs") if isinstance(config, dict) else None
    return {k: v for k, v in (kwargs or {}).items() if k in LAYOUT_KWARGS}


def load_model(path: Path) -> PPO:
    if not path.is_file():
        raise FileNotFoundError(f"no PPO model at {path}: a run folder holds {MODEL_FILE} and {STATS_FILE}")
    try:
        return PPO.load(path, device="cpu")
    except (zipfile.BadZipFile, KeyError, EOFError, pickle.UnpicklingError, RuntimeError, ValueError) as err:
        raise ValueError(f"{path} is not a readable stable-baselines3 PPO model ({type(err).__name__}: {err})") \
            from err


def load_stats(path: Path) -> VecNormalize:
    """The VecNormalize statistics saved beside a model (unpickled without an env: only used to normalise)."""
    if not path.is_file():
        raise FileNotFoundError(f"no normalisation stats at {path}: the policy was trained on normalised "
                                f"observations and cannot run without {STATS_FILE}")
    try:
        with open(path, "rb") as f:
            stats = pickle.load(f)
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, IndexError) as err:
        raise ValueError(f"{path} is not a readable VecNormalize file ({type(err).__name__}: {err})") from err
    if not isinstance(stats, VecNormalize):
        raise ValueError(f"{path} holds a {type(stats).__name__}, expected VecNormalize statistics")
    return stats
