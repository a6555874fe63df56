"""The controller interface shared by the classical controllers and the learned policy.

A controller maps what it measures to a normalised compartment command in [-1, 1]^n. It is given the
observation and the env (for the quantities a ride-control system knows besides its sensors: the craft
model of ``env.unwrapped.control_model()``, the state as the inertial unit and pressure transducers measure it,
``env.unwrapped.measured_state``, which is the true ``state`` when the env has no sensor noise or delay).
``reset(env)`` is called after every ``env.reset``, so a controller can (re)design itself for the episode's
speed, condition and sea. A controller's ``env_kwargs`` are the env arguments it needs (observation and action
layout, e.g. a policy trained with a sensor history); a comparison makes each controller's env with them and
the same physics and waves otherwise.

A controller with ``batched = True`` also drives the N sub-envs of a
:class:`~aalc_gym.envs.vector.JeffBVectorEnv` at once: ``reset_batch(envs)`` after every ``envs.reset`` (it
designs for each sub-env's episode, ``envs.unwrapped.control_model(i)``), then ``act_batch(obs, envs)`` with the
observations (N, n_obs), using the measured states ``envs.unwrapped.measured_state`` (N, n_x). Sub-env i then gets
the commands the
controller would give a single env in the same episode.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import VectorEnv

from aalc_gym.envs import JeffBEnv, JeffBVectorEnv
from aalc_gym.envs.control import ControlModel


class Controller(ABC):
    """Observation (and env) -> action. Subclasses set ``name`` (the column of the comparison)."""

    name: str = "controller"
    env_kwargs: dict[str, Any] = {}
    bound: bool = False
    """True for a non-causal reference (it knows the future waves): a comparison labels it as a bound."""
    batched: bool = False
    """True if it implements ``reset_batch`` and ``act_batch`` (the batched form of ``reset`` and ``act``)."""
    classical: bool = False
    """True for a classical design (from the control model, not learned): a comparison reports the best of them
    per condition as ``best_classical``."""

    def reset(self, env: gym.Env) -> None:  # noqa: B027  (optional hook: most controllers are stateless)
        """Prepare for the episode the env has just been reset to."""

    @abstractmethod
    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        """The command (n_compartments,) in [-1, 1] for observation ``obs``."""

    def reset_batch(self, envs: VectorEnv) -> None:  # noqa: B027  (optional hook, as reset)
        """Prepare for the episodes the sub-envs of ``envs`` have just been reset to."""

    def act_batch(self, obs: np.ndarray, envs: VectorEnv) -> np.ndarray:
        """The commands (N, n_compartments) in [-1, 1] for the sub-envs' observations ``obs`` (N, n_obs)."""
        raise NotImplementedError(f"{type(self).__name__} acts on one env at a time (batched is False)")


def single(env: gym.Env) -> JeffBEnv:
    """``env.unwrapped``, which must be a :class:`~aalc_gym.envs.jeffb.JeffBEnv` (TypeError otherwise)."""
    e = env.unwrapped
    if not isinstance(e, JeffBEnv):
        raise TypeError(f"a controller drives a JeffBEnv, got {type(e).__name__}")
    return e


def batch(envs: VectorEnv) -> JeffBVectorEnv:
    """``envs.unwrapped``, which must be a :class:`~aalc_gym.envs.vector.JeffBVectorEnv` (TypeError otherwise)."""
    e = envs.unwrapped
    if not isinstance(e, JeffBVectorEnv):
        raise TypeError(f"a batched controller drives a JeffBVectorEnv, got {type(e).__name__}")
    return e


def control_models(envs: VectorEnv, true_plant: bool = False) -> list[ControlModel]:
    """The :class:`~aalc_gym.envs.control.ControlModel` of each sub-env's episode, in order: the nominal craft's,
    or with ``true_plant`` the episode's true craft's (for the bound only)."""
    e = batch(envs)
    return [e.control_model(i, true_plant) for i in range(e.num_envs)]


class ModelController(Controller):
    """A controller designed from each episode's control model: :meth:`design` takes the models of a batch (one
    for a single env)."""

    batched = True
    classical = True
    true_plant = False
    """Design on the episode's true craft instead of the nominal one: a redesign for studies of model error (an
    oracle; a fielded controller knows the nominal model only)."""

    def reset(self, env: gym.Env) -> None:
        self.design([single(env).control_model(self.true_plant)])

    def reset_batch(self, envs: VectorEnv) -> None:
        self.design(control_models(envs, self.true_plant))

    @abstractmethod
    def design(self, models: list[ControlModel]) -> None:
        """(Re)design for the episodes of ``models``, one per sub-env."""


class Passive(Controller):
    """The passive craft: every compartment at its design pressure (zero command)."""

    name = "passive"
    batched = True

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        return np.zeros_like(single(env).command, dtype=np.float32)

    def act_batch(self, obs: np.ndarray, envs: VectorEnv) -> np.ndarray:
        return np.zeros_like(batch(envs).command, dtype=np.float32)


def with_env(controllers: list[Controller], env_kwargs: dict) -> list[Controller]:
    """``controllers`` with ``env_kwargs`` (e.g. the sensor noise, the spectrum) added to each one's own, so that
    a comparison runs all of them in envs made so."""
    for c in controllers:
        c.env_kwargs = {**c.env_kwargs, **env_kwargs}
    return controllers
