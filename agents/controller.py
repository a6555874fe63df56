"""The controller interface shared by the classical controllers and the learned policy.

A controller maps what it measures to a normalised compartment command in [-1, 1]^n. It is given the
observation and the env (for the quantities a ride-control system knows besides its sensors: the craft
model, the inertial unit's full state). ``reset(env)`` is called after every ``env.reset``, so a
controller can (re)design itself for the episode's speed, condition and sea. A controller's ``env_kwargs``
are the env arguments it needs (observation and action layout, e.g. a policy trained with a sensor history);
a comparison makes each controller's env with them and the same physics and waves otherwise.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import gymnasium as gym
import numpy as np


class Controller(ABC):
    """Observation (and env) -> action. Subclasses set ``name`` (the column of the comparison)."""

    name: str = "controller"
    env_kwargs: dict = {}
    bound: bool = False
    """True for a non-causal reference (it knows the future waves): a comparison labels it as a bound."""

    def reset(self, env: gym.Env) -> None:  # noqa: B027  (optional hook: most controllers are stateless)
        """Prepare for the episode the env has just been reset to."""

    @abstractmethod
    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        """The command (n_compartments,) in [-1, 1] for observation ``obs``."""


class Passive(Controller):
    """The passive craft: every compartment at its design pressure (zero command)."""

    name = "passive"

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        return np.zeros(env.action_space.shape, dtype=np.float32)
