"""Gymnasium environments of aalc-gym, registered under the ``aalc_gym/`` namespace.

Each id has the single env :class:`JeffBEnv` (``gymnasium.make``) and the batched :class:`JeffBVectorEnv`
as its ``vector_entry_point`` (``gymnasium.make_vec``), and ``max_episode_steps`` equal to its episode length
(``max_duration_seconds / dt_s``), so time-aware wrappers (Gymnasium's ``TimeAwareObservation``, sb3-contrib's
``TimeFeatureWrapper``) read the true horizon from ``env.spec``. Gymnasium's ``make`` takes the ``TimeLimit``
from the registration alone: a ``max_duration_seconds`` or ``dt_s`` override that changes the episode length
goes with the matching ``max_episode_steps``, e.g. ``gym.make(id, max_duration_seconds=30,
max_episode_steps=600)``.
"""

from typing import Any

from gymnasium.envs.registration import register, registry

from ..craft import CONDITIONS
from .jeffb import JeffBEnv
from .settings import EnvSettings
from .vector import JeffBVectorEnv

ENV_IDS = ("aalc_gym/JeffB-v1", "aalc_gym/JeffBRandom-v1", "aalc_gym/JeffBTrain-v1", "aalc_gym/JeffBValve-v1",
           "aalc_gym/JeffBValveRandom-v1", "aalc_gym/JeffBValveNonlinear-v1", "aalc_gym/JeffBTrainHeldIn-v1",
           "aalc_gym/JeffBHeldOut-v1", "aalc_gym/JeffBValveTrain-v1")

HELD_OUT = {"speed_kn": (45.0, 50.0), "sea_state": (3,), "spectrum": "jonswap"}
"""The conditions ``JeffBTrainHeldIn-v1`` never draws and ``JeffBHeldOut-v1`` draws alone: speeds above the
training range (45-50 kn, kn), the sea state between the two it trains on, and the JONSWAP spectrum."""

ENV_KWARGS_TRAIN: dict[str, Any] = {"speed_kn": (25.0, 50.0), "sea_state": (2, 3, 4), "condition": CONDITIONS,
                                    "max_duration_seconds": 30.0, "history_steps": 10}
"""``JeffBTrain-v1``'s arguments, the shape of the training ids."""

ENV_KWARGS: dict[str, dict[str, Any]] = {
    ENV_IDS[0]: {"speed_kn": 40.0, "sea_state": 2},
    ENV_IDS[1]: {"speed_kn": (25.0, 50.0), "sea_state": (2, 3, 4)},
    # The shipped policy's training variant (agents/pretrained/config.yaml): every loading condition, 30 s
    # episodes, 0.5 s of bow wave elevation and acceleration history.
    ENV_IDS[2]: {**ENV_KWARGS_TRAIN},
    # The plant-realism variants (docs/environment.md): the central vent valve; on JeffBRandom-v1's range with
    # a drawn craft and noisy sensors; the central orifice valve.
    ENV_IDS[3]: {"speed_kn": 40.0, "sea_state": 2, "actuator": "linear"},
    ENV_IDS[4]: {"speed_kn": (25.0, 50.0), "sea_state": (2, 3, 4), "actuator": "linear", "model_error_band": 0.2,
                 "sensor_noise_scale": 1.0},
    ENV_IDS[5]: {"speed_kn": 40.0, "sea_state": 2, "actuator": "nonlinear"},
    # The held-out split (docs/environment.md): JeffBTrain-v1 without the HELD_OUT speeds, sea state and spectrum;
    # and those alone, in the same observation layout, over 60-s episodes.
    ENV_IDS[6]: {"speed_kn": (25.0, 45.0), "sea_state": (2, 4), "condition": CONDITIONS,
                 "spectrum": "bretschneider", "max_duration_seconds": 30.0, "history_steps": 10},
    ENV_IDS[7]: {**HELD_OUT, "condition": CONDITIONS, "history_steps": 10},
    # JeffBTrain-v1's shape on the central vent valve (its command observed), with JeffBValveRandom-v1's drawn
    # craft and noisy sensors: the plant the benchmark's valve runs train on (JeffBValveRandom-v1 with
    # agents/ppo.yaml's env_kwargs), as an id of its own.
    ENV_IDS[8]: {**ENV_KWARGS_TRAIN, "actuator": "linear", "model_error_band": 0.2, "sensor_noise_scale": 1.0},
}
"""Each id's constructor arguments of :class:`JeffBEnv` (its manual lists them)."""

ENTRY_POINT = "aalc_gym.envs.jeffb:JeffBEnv"
VECTOR_ENTRY_POINT = "aalc_gym.envs.vector:JeffBVectorEnv"


def register_envs() -> None:
    """Register every aalc-gym id (idempotent)."""
    for env_id, kwargs in ENV_KWARGS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT, kwargs=kwargs,
                     max_episode_steps=episode_steps(kwargs))


def episode_steps(kwargs: dict) -> int:
    """Steps per episode of ``JeffBEnv(**kwargs)`` (its defaults where ``kwargs`` has none), without building it."""
    return EnvSettings.from_arguments(kwargs).max_steps


__all__ = ["ENV_IDS", "ENV_KWARGS", "HELD_OUT", "EnvSettings", "JeffBEnv", "JeffBVectorEnv", "episode_steps",
           "register_envs"]
