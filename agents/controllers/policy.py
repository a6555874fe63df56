"""A trained stable-baselines3 / sb3-contrib policy behind the :class:`~agents.controllers.controller.Controller`
interface, loaded from a run folder (:mod:`agents.runs.run_folder`; the layouts of :mod:`agents.runs.run_layouts`)."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium.vector import VectorEnv

from .controller import Controller

PRETRAINED_DIR = Path(__file__).parents[1] / "pretrained"
"""The shipped default policy: the run folder of the default ``python train.py``, without checkpoints."""
PRETRAINED_IMITATION_PPO_DIR = Path(__file__).parents[1] / "pretrained_imitation_ppo"
"""The shipped model-informed policy: PPO started from the imitated probe LQR (``python -m agents.training.imitation``,
then ``train.py --config agents/finetune.yaml --init-from``), the run folder without checkpoints."""

LAYOUT_KWARGS = ("n_compartments", "history_steps", "observe_command", "memory_channels", "memory_time_constant_s")
"""The env arguments that shape the observation and action: a policy runs in an env made with its run's."""


class SB3Policy(Controller):
    """The deterministic action of a trained SB3 / sb3-contrib policy (its ``BasePolicy``: ``model.policy``)
    on observations normalised by ``stats`` (anything with ``normalize_obs``, e.g. a
    :class:`~agents.runs.normalization.Normalization`) if given; a recurrent policy (sb3-contrib's LSTM policies)
    carries its state from step to step and starts afresh at each ``reset``. It acts on a batch of sub-envs too."""

    batched = True

    def __init__(self, policy, stats=None, name: str = "policy", source: str = "policy", algorithm: str = ""):
        self.policy, self.stats, self.name, self.source, self.algorithm = policy, stats, name, source, algorithm
        self.recurrent = getattr(policy, "lstm_actor", None) is not None
        self.trained_env_kwargs: dict | None = None
        """The arguments of the env it was trained in (its id's with the run's over them), None if unknown."""
        self.training_seed: int | None = None
        """The seed of its training run (the run's ``config.yaml``), None if unknown."""
        self._state: list | None = None  # a recurrent policy's state per sub-env
        self._start = True

    @classmethod
    def from_run(cls, folder: str | Path, algo: str | None = None, name: str = "policy",
                 trust_pickle: bool = False) -> SB3Policy:
        """The policy of the run folder ``folder`` (:func:`agents.runs.run_folder.load_run`): a folder of pickles
        (SB3's ``model.zip``, ``vecnormalize.pkl``; rl-zoo3's layout) only with ``trust_pickle=True``, which
        runs any code they carry: only for files whose source you trust. Warns if the run is unfinished."""
        from ..runs.run_folder import load_run

        run = load_run(folder, trust_pickle=trust_pickle, algorithm=algo)
        shape = run.policy.observation_space.shape
        if run.normalization is not None and run.normalization.obs_mean.shape != shape:
            raise ValueError(f"{folder}: normalisation stats are for observations of shape "
                             f"{run.normalization.obs_mean.shape}, the model expects {shape}: the files come from "
                             f"different runs")
        status = run.status
        if status is not None and run.interrupted:
            warnings.warn(f"{folder} is an unfinished run ({status['status']} after {status.get('timesteps', '?')} "
                          f"of {status.get('total_timesteps', '?')} steps)", stacklevel=2)
        policy = cls(run.policy, run.normalization, name, f"{folder} ({run.algorithm})", run.algorithm)
        policy.trained_env_kwargs = trained_env(run.config, Path(folder))
        seed = run.config.get("seed") if isinstance(run.config, dict) else None
        policy.training_seed = seed if isinstance(seed, int) and not isinstance(seed, bool) else None
        try:
            policy.env_kwargs = env_layout(policy.trained_env_kwargs or {})
        except (TypeError, ValueError) as err:
            raise ValueError(f"{folder}: the env it was trained in: {err}") from None
        return policy

    def reset(self, env: gym.Env) -> None:
        self._check_spaces(env.observation_space, env.action_space)

    def reset_batch(self, envs: VectorEnv) -> None:
        self._check_spaces(envs.single_observation_space, envs.single_action_space)

    def _check_spaces(self, observation_space: gym.Space, action_space: gym.Space) -> None:
        """Refuse an env whose spaces are not the policy's; start a recurrent policy afresh."""
        for what, ours, theirs in (("observations", self.policy.observation_space, observation_space),
                                   ("actions", self.policy.action_space, action_space)):
            if ours.shape != theirs.shape:
                raise ValueError(f"{self.source}: the policy has {what} of shape {ours.shape}, the env {theirs.shape}")
        self._state, self._start = None, True

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if obs.shape != self.policy.observation_space.shape:
            raise ValueError(f"observation of shape {obs.shape}; the policy expects "
                             f"{self.policy.observation_space.shape}")
        return self.predict(obs[None])[0]

    def act_batch(self, obs: np.ndarray, envs: VectorEnv) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if obs.shape[1:] != self.policy.observation_space.shape:
            raise ValueError(f"observations of shape {obs.shape}; the policy expects (N, "
                             f"{', '.join(map(str, self.policy.observation_space.shape))})")
        return self.predict(obs)

    def predict(self, obs: np.ndarray) -> np.ndarray:
        """The clipped deterministic actions (N, n) for the observations ``obs`` (N, n_obs) float32 of a batch,
        row by row: torch rounds a batch's matrix products differently from one row's, and the network turns
        that into differences of 1e-6 in the commands, so each sub-env gets exactly the command the single env
        would. A recurrent policy carries one state per row."""
        if self.stats is not None:
            obs = self.stats.normalize_obs(obs)
        if self.recurrent:
            actions = self._recurrent_actions(obs)
        else:
            actions = self._actions(obs)
        return np.clip(actions, -1.0, 1.0)

    def _actions(self, obs: np.ndarray) -> np.ndarray:
        """What SB3's ``policy.predict(row, deterministic=True)`` gives for each row, with its per-call work
        (evaluation mode, input checks) done once per batch: the same network calls, so the same floats."""
        import torch

        policy = self.policy
        if policy.training:  # a live model's policy, between its updates
            policy.set_training_mode(False)
        forward, device = deterministic_forward(policy), policy.device
        with torch.no_grad():
            # each row copied into an array of its own, as predict does: a vectorised kernel may round a row
            # differently at another alignment in memory
            rows = [forward(torch.as_tensor(np.array(row[None]), device=device)) for row in obs]
        actions = torch.cat(rows).cpu().numpy().reshape(-1, *policy.action_space.shape)
        if policy.squash_output:
            return policy.unscale_action(actions)
        return np.clip(actions, policy.action_space.low, policy.action_space.high)

    def _recurrent_actions(self, obs: np.ndarray) -> np.ndarray:
        if self._state is None:
            self._state = [None] * len(obs)
        actions = []
        start = np.array([self._start])
        for i, row in enumerate(obs):
            action, self._state[i] = self.policy.predict(row, state=self._state[i], episode_start=start,
                                                         deterministic=True)
            actions.append(action)
        self._start = False
        return np.array(actions)


def deterministic_forward(policy):
    """``policy._predict(obs, deterministic=True)``; for an actor-critic policy of diagonal Gaussian actions (PPO's)
    the same calls without building the distribution, whose mode is the action network's output, and where its
    networks are plain (:func:`plain_actor`) the same functions without torch's module calls."""
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.policies import ActorCriticPolicy, BasePolicy

    if isinstance(policy, ActorCriticPolicy) and type(policy.action_dist) is DiagGaussianDistribution:
        layers = plain_actor(policy)
        if layers is not None:
            def plain(obs):
                x = obs.float().flatten(1)  # preprocess_obs of a Box, then FlattenExtractor
                for layer in layers:
                    x = layer(x)
                return x
            return plain

        def forward(obs):
            features = BasePolicy.extract_features(policy, obs, policy.pi_features_extractor)
            return policy.action_net(policy.mlp_extractor.forward_actor(features))
        return forward
    return lambda obs: policy._predict(obs, deterministic=True)


def plain_actor(policy) -> list[Callable] | None:
    """The functions the actor of an actor-critic ``policy`` applies after flattening its Box observation: the
    ``torch.nn.functional`` calls its Linear, Tanh and ReLU modules make (so the same floats, without the module
    machinery's per-call cost); None for any other architecture."""
    import torch
    from gymnasium import spaces
    from stable_baselines3.common.torch_layers import FlattenExtractor, MlpExtractor

    extractor = policy.mlp_extractor
    if not (isinstance(policy.observation_space, spaces.Box) and type(policy.pi_features_extractor) is FlattenExtractor
            and type(extractor) is MlpExtractor and type(extractor.policy_net) is torch.nn.Sequential
            and type(policy.action_net) is torch.nn.Linear):
        return None
    layers: list[Callable[[torch.Tensor], torch.Tensor]] = []
    for module in (*extractor.policy_net, policy.action_net):
        if type(module) is torch.nn.Linear:
            layers.append(_linear(module.weight, module.bias))
        elif type(module) is torch.nn.Tanh:
            layers.append(torch.tanh)
        elif type(module) is torch.nn.ReLU and not module.inplace:
            layers.append(torch.nn.functional.relu)
        else:
            return None
    return layers


def _linear(weight, bias) -> Callable:
    """What ``torch.nn.Linear.forward`` computes with these parameters."""
    import torch

    return lambda x: torch.nn.functional.linear(x, weight, bias)


def env_layout(kwargs: dict) -> dict:
    """The :data:`LAYOUT_KWARGS` of an env made with ``kwargs``: those given, and whether it observes the command
    path (``observe_command``, which the actuator decides by default)."""
    from aalc_gym.envs.settings import EnvSettings

    if not kwargs:
        return {}
    layout = {k: v for k, v in kwargs.items() if k in LAYOUT_KWARGS}
    layout["observe_command"] = EnvSettings.from_arguments(kwargs).observes_command
    return layout


def trained_env(config: dict, folder: Path) -> dict | None:
    """The arguments of the env a run was trained in: its training configuration's id's registered ones with the
    configuration's ``env_kwargs`` over them (``config.yaml``), or those of the registered id an rl-zoo3 run
    folder names (its ``<env>/args.yml``, with its ``env_kwargs``); None if the folder records no aalc-gym id."""
    from aalc_gym.envs import ENV_KWARGS

    from ..runs.config import TrainConfig
    from ..runs.run_layouts import _zoo_yaml

    env_id, kwargs = None, None
    if isinstance(config, dict) and config:
        env_id, kwargs = config.get("env_id", TrainConfig.env_id), config.get("env_kwargs")
    elif folder.is_dir():
        for sub in (d for d in folder.iterdir() if d.is_dir() and (d / "args.yml").is_file()):
            args = _zoo_yaml(sub / "args.yml")
            env_id, kwargs = args.get("env"), args.get("env_kwargs")
            break
    if not isinstance(env_id, str) or env_id not in ENV_KWARGS:
        return None
    own = {k: tuple(v) if isinstance(v, list) else v for k, v in kwargs.items()} if isinstance(kwargs, dict) else {}
    return {**ENV_KWARGS[env_id], **own}
