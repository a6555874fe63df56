"""What a training configuration costs before it runs: its policy's parameters, the bytes of its rollout or replay
buffer and of its checkpoints, each bounded, so that a configuration that passes its checks cannot exhaust memory
or disk."""

from __future__ import annotations

import math

from aalc_gym.validation import show

MAX_ROLLOUT_BYTES = 256 * 2**20
"""Largest rollout buffer, bytes."""

MAX_REPLAY_BYTES = 2**30
"""Largest replay buffer (SAC, TQC, CrossQ), bytes."""

MAX_CHECKPOINT_BYTES = 2**30
"""Most bytes a run's checkpoints may take together."""

MAX_CHECKPOINTS = 10_000
"""Most checkpoints a run may write (each is a folder of six files)."""

FLOAT_BYTES = 4
"""SB3 stores rollouts and policies in float32."""

ROLLOUT_SCALARS = 6
"""Numbers per transition in SB3's ``RolloutBuffer`` besides the observation and the action: reward, return,
episode start, value, log-probability and advantage."""

REPLAY_SCALARS = 3
"""Numbers per transition in SB3's ``ReplayBuffer`` besides the observation, the next one and the action: reward,
done and timeout."""

PARAMETER_BYTES = 13
"""Bound on a checkpoint's bytes per policy parameter: 4 in ``policy.safetensors``, 8 in ``optimizer.pt`` (Adam's
two moments) and 1 for the files' per-tensor headers."""

CHECKPOINT_FILE_BYTES = 32 * 1024
"""Bound on the bytes of a checkpoint's files besides its tensors and observation entries: ``policy.json``,
``config.yaml``, ``status.json`` and the containers of ``optimizer.pt`` and ``policy.safetensors``."""

OBSERVATION_TEXT_BYTES = 4 * 32
"""Bound on the bytes of one observation entry in JSON: its low and high bound in ``policy.json``, its mean and
variance in ``vecnormalize.json``, each at most 32 characters."""


def rollout_bytes(n_steps: int, n_envs: int, n_obs: int, n_act: int, lstm_states: int = 0) -> int:
    """Bytes of SB3's rollout buffer: n_steps x n_envs transitions of float32 observation, action,
    :data:`ROLLOUT_SCALARS` numbers and ``lstm_states`` numbers (RecurrentPPO's hidden and cell states)."""
    return n_steps * n_envs * FLOAT_BYTES * (n_obs + n_act + ROLLOUT_SCALARS + lstm_states)


def replay_bytes(buffer_size: int, n_obs: int, n_act: int) -> int:
    """Bytes of SB3's replay buffer: ``buffer_size`` transitions of float32 observation, next observation, action
    and :data:`REPLAY_SCALARS` numbers."""
    return buffer_size * FLOAT_BYTES * (2 * n_obs + n_act + REPLAY_SCALARS)


def policy_parameters(config, observation_space, action_space) -> int:
    """Parameters and buffers of the policy ``config`` builds (all its networks: actor, critics, target critics),
    counted on torch's meta device (no memory)."""
    from .run_folder import meta_parameters

    cls, kwargs = config.policy_class(), config.policy_kwargs()
    return meta_parameters(lambda: cls(observation_space, action_space, lambda _: 0.0, **kwargs))


def checkpoint_bytes(parameters: int, n_obs: int) -> int:
    """Bound on the bytes of one checkpoint of a policy of ``parameters`` on ``n_obs`` observations."""
    return PARAMETER_BYTES * parameters + OBSERVATION_TEXT_BYTES * n_obs + CHECKPOINT_FILE_BYTES


def checkpoints(total_timesteps: int, checkpoint_freq_steps: int, n_envs: int) -> int:
    """Checkpoints a run writes: one every ``checkpoint_freq_steps // n_envs`` vector steps (at least one)."""
    every = max(checkpoint_freq_steps // n_envs, 1) * n_envs
    return total_timesteps // every


def check(config, observation_space, action_space) -> None:
    """Refuse a :class:`~agents.runs.config.TrainConfig` whose policy (the bound the run-folder loader applies),
    rollout or replay buffer or checkpoints exceed their bounds, with the figure, the bound and the setting to
    change."""
    n_obs, n_act = observation_space.shape[0], action_space.shape[0]
    if config.on_policy:
        lstm = 4 * config.n_lstm_layers * config.lstm_hidden_size if config.algo == "ppo_lstm" else 0
        buffer = rollout_bytes(config.n_steps, config.n_envs, n_obs, n_act, lstm)
        if buffer > MAX_ROLLOUT_BYTES:
            raise ValueError(f"n_steps x n_envs = {config.n_steps * config.n_envs} transitions of {n_obs} "
                             f"observations and {n_act} actions: a rollout buffer of {buffer / 2**20:.0f} MiB, more "
                             f"than the {MAX_ROLLOUT_BYTES / 2**20:.0f} MiB bound; lower n_steps or n_envs")
    else:
        buffer = replay_bytes(config.buffer_size, n_obs, n_act)
        if buffer > MAX_REPLAY_BYTES:
            raise ValueError(f"buffer_size {config.buffer_size} transitions of {n_obs} observations and {n_act} "
                             f"actions: a replay buffer of {buffer / 2**20:.0f} MiB, more than the "
                             f"{MAX_REPLAY_BYTES / 2**20:.0f} MiB bound; lower buffer_size")
    from .policy_spec import MAX_PARAMETERS

    parameters = policy_parameters(config, observation_space, action_space)
    if parameters > MAX_PARAMETERS:
        actor = "" if config.pi_net_arch is None else f", pi_net_arch {show(list(config.pi_net_arch), 60)}"
        raise ValueError(f"net_arch {show(list(config.net_arch), 60)}{actor}"
                         + f": a policy of {parameters:.3g} parameters (all its networks), more than the "
                         f"{MAX_PARAMETERS:.3g} a run folder's policy may have; use fewer or narrower layers")
    each = checkpoint_bytes(parameters, n_obs)
    count = checkpoints(config.total_timesteps, config.checkpoint_freq_steps, config.n_envs)
    if count > MAX_CHECKPOINTS or count * each > MAX_CHECKPOINT_BYTES:
        allowed = min(MAX_CHECKPOINTS, MAX_CHECKPOINT_BYTES // each)
        fewest = math.ceil(math.ceil(config.total_timesteps / allowed) / config.n_envs) * config.n_envs
        raise ValueError(f"checkpoint_freq_steps {config.checkpoint_freq_steps}: {count} checkpoints of up to "
                         f"{each / 1e3:.0f} kB over total_timesteps {config.total_timesteps}, "
                         f"{count * each / 2**20:.0f} MiB: more than the {MAX_CHECKPOINTS} checkpoints or "
                         f"{MAX_CHECKPOINT_BYTES / 2**20:.0f} MiB a run may write; give checkpoint_freq_steps of at "
                         f"least {fewest}")
