"""Gymnasium environments of aalc-gym, registered under the ``aalc_gym/`` namespace."""

from gymnasium.envs.registration import register, registry

from .jeffb import JeffBEnv

ENV_IDS = ("aalc_gym/JeffB-v0", "aalc_gym/JeffBRandom-v0")


def register_envs() -> None:
    """Register every aalc-gym id (idempotent)."""
    if ENV_IDS[0] not in registry:
        register(id=ENV_IDS[0], entry_point="aalc_gym.envs.jeffb:JeffBEnv",
                 kwargs={"speed_kn": 40.0, "sea_state": 2})
    if ENV_IDS[1] not in registry:
        register(id=ENV_IDS[1], entry_point="aalc_gym.envs.jeffb:JeffBEnv",
                 kwargs={"speed_kn": (25.0, 50.0), "sea_state": (2, 3, 4)})


__all__ = ["ENV_IDS", "JeffBEnv", "register_envs"]
