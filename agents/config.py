"""Training configuration: the PPO hyperparameters of ``ppo.yaml`` as a typed, frozen dataclass, and the
seed streams that keep training, evaluation during training and the final comparison apart."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

DEFAULT_CONFIG = Path(__file__).with_name("ppo.yaml")

EVAL_SEED_OFFSET = 100_000
"""Evaluation during training uses seeds ``seed + EVAL_SEED_OFFSET + i``; training envs use ``seed + rank``."""

COMPARE_SEED = 1_000_000
"""First seed of the comparison episodes (``evaluate.py compare``): distinct from every training and
evaluation seed of runs with ``--seed`` below ``EVAL_SEED_OFFSET``."""

VEC_ENVS = ("dummy", "subproc")
LR_SCHEDULES = ("constant", "linear")


@dataclass(frozen=True)
class TrainConfig:
    """Everything a training run needs besides its seed and output folder (see ``ppo.yaml`` for units)."""

    env_id: str = "aalc_gym/JeffBRandom-v1"
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    total_timesteps: int = 1_000_000
    n_envs: int = 8
    vec_env: str = "dummy"
    torch_threads: int = 1
    learning_rate: float = 3e-4
    lr_schedule: str = "constant"
    n_steps: int = 256
    batch_size: int = 256
    n_epochs: int = 10
    gamma: float = 0.95
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    net_arch: tuple[int, ...] = (64, 64)
    log_std_init: float = -1.0
    norm_obs: bool = True
    norm_reward: bool = True
    clip_obs: float = 10.0
    eval_freq_steps: int = 100_000
    n_eval_episodes: int = 8
    checkpoint_freq_steps: int = 250_000

    def __post_init__(self):
        for name in ("total_timesteps", "n_envs", "n_steps", "batch_size", "n_epochs", "torch_threads",
                     "eval_freq_steps", "n_eval_episodes", "checkpoint_freq_steps"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if self.vec_env not in VEC_ENVS:
            raise ValueError(f"vec_env {self.vec_env!r} is not supported; valid: {', '.join(VEC_ENVS)}")
        if self.lr_schedule not in LR_SCHEDULES:
            raise ValueError(f"lr_schedule {self.lr_schedule!r} is not supported; valid: {', '.join(LR_SCHEDULES)}")
        if not 0 < self.gamma <= 1:
            raise ValueError(f"gamma must be in (0, 1], got {self.gamma!r}")
        object.__setattr__(self, "net_arch", tuple(int(n) for n in self.net_arch))
        object.__setattr__(self, "env_kwargs", dict(self.env_kwargs))

    @classmethod
    def from_yaml(cls, path: str | Path = DEFAULT_CONFIG, **overrides) -> TrainConfig:
        """The configuration in ``path`` with ``overrides`` (non-None values) applied."""
        data = yaml.safe_load(Path(path).read_text())
        if not isinstance(data, dict):
            raise ValueError(f"{path}: expected a mapping of hyperparameters, got {type(data).__name__}")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - names
        if unknown:
            raise ValueError(f"{path}: unknown hyperparameter(s) {sorted(unknown)}; valid: {', '.join(sorted(names))}")
        data.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**data)

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["net_arch"] = list(self.net_arch)
        return data

    def learning_rate_schedule(self):
        """The learning rate, or for ``linear`` a function of SB3's remaining progress (1 -> 0)."""
        if self.lr_schedule == "constant":
            return self.learning_rate
        return lambda remaining: self.learning_rate * remaining

    def make_env_kwargs(self) -> dict[str, Any]:
        """``env_kwargs`` for ``gym.make``: YAML lists become the tuples the env expects for choices."""
        return {k: tuple(v) if isinstance(v, list) else v for k, v in self.env_kwargs.items()}
