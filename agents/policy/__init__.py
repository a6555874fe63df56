"""The earlier import path of the learned policies, kept for code that imports it: the names of
:mod:`agents.controllers.policy`."""

from ..controllers.policy import (
    LAYOUT_KWARGS,
    PRETRAINED_DIR,
    PRETRAINED_IMITATION_PPO_DIR,
    SB3Policy,
    deterministic_forward,
    env_layout,
    plain_actor,
    trained_env,
)

__all__ = [
    "LAYOUT_KWARGS",
    "PRETRAINED_DIR",
    "PRETRAINED_IMITATION_PPO_DIR",
    "SB3Policy",
    "deterministic_forward",
    "env_layout",
    "plain_actor",
    "trained_env",
]
