"""VecNormalize's statistics as a run folder keeps them (``vecnormalize.json``): :class:`Normalization`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecNormalize

from aalc_gym.validation import show

from .policy_spec import _finite, _finite_array

MAX_SCALE = 1e6
"""Largest factor 1 / sqrt(obs_var + epsilon) by which a normalisation multiplies an observation's departure from
its mean (VecNormalize's epsilon 1e-8 on a constant channel gives 1e4): a larger one is refused, not run."""
MAX_CLIP = 1e4
"""Largest ``clip_obs`` and ``clip_reward`` (VecNormalize's default is 10); a normalised observation stays far
inside float32's range."""


@dataclass(frozen=True)
class Normalization:
    """VecNormalize's statistics: observations normalised as ``clip((obs - mean) / sqrt(var + epsilon),
    -clip_obs, clip_obs)`` exactly as VecNormalize does, and the reward statistics (kept to resume training).

    Attributes:
        obs_mean, obs_var: running mean and variance of each observation entry (units of the observation).
        obs_count: the number of observations they summarise.
        ret_mean, ret_var, ret_count: the same of the discounted return (reward units).
        clip_obs, clip_reward: clip of the normalised observation and reward.
        epsilon: added to the variances. gamma: discount of the return.
        norm_obs, norm_reward: whether observations and rewards are normalised.
    """

    obs_mean: np.ndarray
    obs_var: np.ndarray
    obs_count: float
    ret_mean: float = 0.0
    ret_var: float = 1.0
    ret_count: float = 1e-4
    clip_obs: float = 10.0
    clip_reward: float = 10.0
    epsilon: float = 1e-8
    gamma: float = 0.99
    norm_obs: bool = True
    norm_reward: bool = True

    @classmethod
    def from_vecnormalize(cls, venv: VecNormalize) -> Normalization:
        """The statistics of ``venv`` (without observation normalisation, those of no observation yet)."""
        obs = observation_stats(venv) if venv.norm_obs else RunningMeanStd(shape=observation_shape(venv))
        ret = venv.ret_rms
        return cls(np.array(obs.mean, float), np.array(obs.var, float), float(obs.count), float(ret.mean),
                   float(ret.var), float(ret.count), float(venv.clip_obs), float(venv.clip_reward),
                   float(venv.epsilon), float(venv.gamma), bool(venv.norm_obs), bool(venv.norm_reward))

    def apply_to(self, venv: VecNormalize) -> None:
        """Set the running statistics of ``venv`` (to resume training)."""
        if venv.observation_space.shape != self.obs_mean.shape:
            raise ValueError(f"statistics of observations of shape {self.obs_mean.shape}, the env gives "
                             f"{venv.observation_space.shape}")
        if venv.norm_obs:
            obs = observation_stats(venv)
            obs.mean, obs.var, obs.count = self.obs_mean.copy(), self.obs_var.copy(), self.obs_count
        venv.ret_rms.mean, venv.ret_rms.var = np.array(self.ret_mean), np.array(self.ret_var)
        venv.ret_rms.count = self.ret_count

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        """``obs`` as the policy saw it in training (float32), as ``VecNormalize.normalize_obs``."""
        if not self.norm_obs:
            return np.array(obs)
        z = np.clip((obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon), -self.clip_obs, self.clip_obs)
        return z.astype(np.float32)

    def to_json(self) -> dict[str, Any]:
        data = dict(vars(self))
        data["obs_mean"], data["obs_var"] = self.obs_mean.tolist(), self.obs_var.tolist()
        return data

    @classmethod
    def from_json(cls, data: Any, source: Path) -> Normalization:
        """Checked: every field present, finite, of its type, variances >= 0, counts and clips > 0, clips at most
        :data:`MAX_CLIP`, each observation's scale 1 / sqrt(obs_var + epsilon) finite and at most
        :data:`MAX_SCALE`."""
        names = list(cls.__dataclass_fields__)
        if not isinstance(data, dict) or set(data) != set(names):
            got = sorted(data) if isinstance(data, dict) else type(data).__name__
            raise ValueError(f"{source}: expected the fields {names}, got {show(got, 200)}")
        values = {}
        for name in ("norm_obs", "norm_reward"):
            if not isinstance(data[name], bool):
                raise ValueError(f"{source}: {name} must be true or false, got {show(data[name])}")
            values[name] = data[name]
        for name in ("obs_mean", "obs_var"):
            values[name] = _finite_array(data[name], f"{source}: {name}")
        for name in ("obs_count", "ret_mean", "ret_var", "ret_count", "clip_obs", "clip_reward", "epsilon", "gamma"):
            value = data[name]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value):
                raise ValueError(f"{source}: {name} must be a finite number, got {show(value)}")
            values[name] = float(value)
        if values["obs_mean"].shape != values["obs_var"].shape or values["obs_mean"].ndim != 1:
            raise ValueError(f"{source}: obs_mean and obs_var must be lists of the same length")
        if (values["obs_var"] < 0).any() or values["ret_var"] < 0:
            raise ValueError(f"{source}: variances must be >= 0")
        for name in ("obs_count", "ret_count", "clip_obs", "clip_reward", "epsilon"):
            if not values[name] > 0:
                raise ValueError(f"{source}: {name} must be > 0, got {values[name]!r}")
        for name in ("clip_obs", "clip_reward"):
            if values[name] > MAX_CLIP:
                raise ValueError(f"{source}: {name} must be at most {MAX_CLIP:g}, got {values[name]!r}")
        spread = values["obs_var"] + values["epsilon"]
        if values["norm_obs"] and spread.size and not (np.isfinite(spread).all() and spread.min() >= MAX_SCALE**-2):
            i = int(np.argmin(np.where(np.isfinite(spread), spread, -1.0)))
            raise ValueError(f"{source}: obs_var[{i}] + epsilon = {float(spread[i])!r}: the observation would be "
                             f"scaled by 1/sqrt(obs_var + epsilon): obs_var + epsilon must be finite and at least "
                             f"{MAX_SCALE**-2:g} (a scale of at most {MAX_SCALE:g})")
        if not 0 < values["gamma"] <= 1:
            raise ValueError(f"{source}: gamma must be in (0, 1], got {values['gamma']!r}")
        return cls(**values)


def observation_stats(venv: VecNormalize) -> RunningMeanStd:
    """``venv.obs_rms``: the running statistics of its (array) observations; ValueError for a Dict space's."""
    stats = venv.obs_rms
    if not isinstance(stats, RunningMeanStd):
        raise ValueError("dict observations are not supported by the run folder format")
    return stats


def observation_shape(venv: VecNormalize) -> tuple[int, ...]:
    """The shape of ``venv``'s observations; ValueError for a space without one (Dict, Tuple, ...)."""
    shape = venv.observation_space.shape
    if shape is None:
        raise ValueError(f"{type(venv.observation_space).__name__} observations are not supported by the run "
                         f"folder format (Box, Discrete)")
    return shape
