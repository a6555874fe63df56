"""What a training configuration costs before it runs: the bytes of its rollout buffer and of its checkpoints,
each bounded, so that a configuration that passes its checks cannot exhaust memory or disk."""

from __future__ import annotations

import math

MAX_ROLLOUT_BYTES = 256 * 2**20
"""Largest rollout buffer, bytes."""

MAX_CHECKPOINT_BYTES = 2**30
"""Most bytes a run's checkpoints may take together."""

MAX_CHECKPOINTS = 10_000
"""Most checkpoints a run may write (each is a folder of six files)."""

FLOAT_BYTES = 4
"""SB3 stores rollouts and policies in float32."""

ROLLOUT_SCALARS = 6
"""Numbers per transition in SB3's ``RolloutBuffer`` besides the observation and the action: reward, return,
episode start, value, log-probability and advantage."""

PARAMETER_BYTES = 13
"""Bound on a checkpoint's bytes per policy parameter: 4 in ``policy.safetensors``, 8 in ``optimizer.pt`` (Adam's
two moments) and 1 for the files' per-tensor headers."""

CHECKPOINT_FILE_BYTES = 32 * 1024
"""Bound on the bytes of a checkpoint's files besides its tensors and observation entries: ``policy.json``,
``config.yaml``, ``status.json`` and the containers of ``optimizer.pt`` and ``policy.safetensors``."""

OBSERVATION_TEXT_BYTES = 4 * 32
"""Bound on the bytes of one observation entry in JSON: its low and high bound in ``policy.json``, its mean and
variance in ``vecnormalize.json``, each at most 32 characters."""


def rollout_bytes(n_steps: int, n_envs: int, n_obs: int, n_act: int) -> int:
    """Bytes of SB3's rollout buffer: n_steps x n_envs transitions of float32 observation, action and
    :data:`ROLLOUT_SCALARS` numbers."""
    return n_steps * n_envs * FLOAT_BYTES * (n_obs + n_act + ROLLOUT_SCALARS)


def mlp_parameters(sizes: list[int]) -> int:
    """Weights and biases of a stack of linear layers of ``sizes`` (input, hidden..., output)."""
    return sum((a + 1) * b for a, b in zip(sizes[:-1], sizes[1:], strict=True))


def policy_parameters(n_obs: int, n_act: int, pi_arch: list[int], vf_arch: list[int]) -> int:
    """Parameters of SB3's PPO ``MlpPolicy`` on a Box action space: the actor's layers to the action mean, the
    critic's to the value and the log std of each action."""
    return mlp_parameters([n_obs, *pi_arch, n_act]) + mlp_parameters([n_obs, *vf_arch, 1]) + n_act


def checkpoint_bytes(parameters: int, n_obs: int) -> int:
    """Bound on the bytes of one checkpoint of a policy of ``parameters`` on ``n_obs`` observations."""
    return PARAMETER_BYTES * parameters + OBSERVATION_TEXT_BYTES * n_obs + CHECKPOINT_FILE_BYTES


def checkpoints(total_timesteps: int, checkpoint_freq_steps: int, n_envs: int) -> int:
    """Checkpoints a run writes: one every ``checkpoint_freq_steps // n_envs`` vector steps (at least one)."""
    every = max(checkpoint_freq_steps // n_envs, 1) * n_envs
    return total_timesteps // every


def check(config, n_obs: int, n_act: int) -> None:
    """Refuse a :class:`~agents.config.TrainConfig` whose rollout buffer or checkpoints exceed their bounds, with
    the figure, the bound and the setting to change."""
    buffer = rollout_bytes(config.n_steps, config.n_envs, n_obs, n_act)
    if buffer > MAX_ROLLOUT_BYTES:
        raise ValueError(f"n_steps x n_envs = {config.n_steps * config.n_envs} transitions of {n_obs} observations "
                         f"and {n_act} actions: a rollout buffer of {buffer / 2**20:.0f} MiB, more than the "
                         f"{MAX_ROLLOUT_BYTES / 2**20:.0f} MiB bound; lower n_steps or n_envs")
    vf_arch = list(config.net_arch)
    pi_arch = vf_arch if config.pi_net_arch is None else list(config.pi_net_arch)
    each = checkpoint_bytes(policy_parameters(n_obs, n_act, pi_arch, vf_arch), n_obs)
    count = checkpoints(config.total_timesteps, config.checkpoint_freq_steps, config.n_envs)
    if count > MAX_CHECKPOINTS or count * each > MAX_CHECKPOINT_BYTES:
        allowed = min(MAX_CHECKPOINTS, MAX_CHECKPOINT_BYTES // each)
        fewest = math.ceil(math.ceil(config.total_timesteps / allowed) / config.n_envs) * config.n_envs
        raise ValueError(f"checkpoint_freq_steps {config.checkpoint_freq_steps}: {count} checkpoints of up to "
                         f"{each / 1e3:.0f} kB over total_timesteps {config.total_timesteps}, "
                         f"{count * each / 2**20:.0f} MiB: more than the {MAX_CHECKPOINTS} checkpoints or "
                         f"{MAX_CHECKPOINT_BYTES / 2**20:.0f} MiB a run may write; give checkpoint_freq_steps of at "
                         f"least {fewest}")
