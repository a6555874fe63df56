"""Gymnasium environments of aalc-gym, registered under the ``aalc_gym/`` namespace.

Each id has the single env :class:`JeffBEnv` (``gymnasium.make``) and the batched :class:`JeffBVectorEnv`
as its ``vector_entry_point`` (``gymnasium.make_vec``).
"""

from gymnasium.envs.registration import register, registry

from .jeffb import JeffBEnv
from .vector import JeffBVectorEnv

ENV_IDS = ("aalc_gym/JeffB-v1", "aalc_gym/JeffBRandom-v1")

VECTOR_ENTRY_POINT = "aalc_gym.envs.vector:JeffBVectorEnv"


def register_envs() -> None:
    """Register every aalc-gym id (idempotent)."""
    if ENV_IDS[0] not in registry:
        register(id=ENV_IDS[0], entry_point="aalc_gym.envs.jeffb:JeffBEnv", vector_entry_point=VECTOR_ENTRY_POINT,
                 kwargs={"speed_kn": 40.0, "sea_state": 2})
    if ENV_IDS[1] not in registry:
        register(id=ENV_IDS[1], entry_point="aalc_gym.envs.jeffb:JeffBEnv", vector_entry_point=VECTOR_ENTRY_POINT,
                 kwargs={"speed_kn": (25.0, 50.0), "sea_state": (2, 3, 4)})


__all__ = ["ENV_IDS", "JeffBEnv", "JeffBVectorEnv", "register_envs"]
