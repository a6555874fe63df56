"""Training configuration: the algorithm and its hyperparameters (``ppo.yaml``, ``sac.yaml``, ...) as a typed,
frozen dataclass, and the seed streams that keep training, evaluation during training and the final comparison
apart.

``algo`` names the algorithm (:data:`ALGOS`); each takes the fields of :data:`ALGO_FIELDS` and refuses the
others, so a configuration never holds a setting its algorithm ignores."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import aalc_gym
from aalc_gym.validation import boolean, integer, one_of, real, show

from ..common.files import read_yaml
from . import budget

DEFAULT_CONFIG = Path(__file__).parents[1] / "ppo.yaml"


def config_path(algo: str) -> Path:
    """The shipped configuration of ``algo``: ``agents/ALGO.yaml`` (``train.py --algo ALGO``)."""
    return DEFAULT_CONFIG.with_name(f"{algo}.yaml")


EVAL_SEED_OFFSET = 100_000
"""Evaluation during training uses seeds ``seed + EVAL_SEED_OFFSET + i``; training envs use ``seed + rank``."""

COMPARE_SEED = 1_000_000
"""First seed of the comparison episodes (``evaluate.py compare``): distinct from every training and
evaluation seed of runs with ``--seed`` below ``EVAL_SEED_OFFSET``."""

TUNE_SEED = 2_000_000
"""First seed of the episodes on which the classical designs' weights are tuned: disjoint from the training,
evaluation and comparison seeds."""

ALGOS = {"ppo": "PPO", "ppo_lstm": "RecurrentPPO", "sac": "SAC", "tqc": "TQC", "crossq": "CrossQ"}
"""The algorithms ``train.py`` trains (rl-zoo3's names) and their stable-baselines3 / sb3-contrib classes."""
ON_POLICY = ("ppo", "ppo_lstm")
"""The algorithms that learn from rollouts (the others from a replay buffer)."""
COMMON_FIELDS = ("algo", "env_id", "env_kwargs", "total_timesteps", "n_envs", "vec_env", "torch_threads",
                 "learning_rate", "lr_schedule", "batch_size", "gamma", "net_arch", "pi_net_arch", "activation",
                 "norm_obs", "norm_reward", "clip_obs", "eval_freq_steps", "n_eval_episodes", "checkpoint_freq_steps")
_ROLLOUT = ("n_steps", "n_epochs", "gae_lambda", "clip_range", "ent_coef", "vf_coef", "max_grad_norm", "log_std_init",
            "use_sde", "sde_sample_freq")
_REPLAY = ("buffer_size", "learning_starts", "train_freq", "gradient_steps", "ent_coef", "n_critics")
ALGO_FIELDS = {
    "ppo": (*COMMON_FIELDS, *_ROLLOUT, "critic_warmup_steps", "library"),
    "ppo_lstm": (*COMMON_FIELDS, *_ROLLOUT, "lstm_hidden_size", "n_lstm_layers"),
    "sac": (*COMMON_FIELDS, *_REPLAY, "tau", "library"),
    "tqc": (*COMMON_FIELDS, *_REPLAY, "tau", "n_quantiles", "top_quantiles_to_drop_per_net", "library"),
    "crossq": (*COMMON_FIELDS, *_REPLAY, "policy_delay"),
}
"""The fields each algorithm takes (stable-baselines3's names)."""
ENTROPY_AUTO = "auto"
"""``ent_coef`` of an off-policy algorithm: learned (``auto``, or ``auto_0.1`` from 0.1), or a fixed number."""

MAX_TIME_BUDGET_S = 30 * 24 * 3600.0
"""Longest budget of wall time of a training run (``train.py --time-budget``), s: 30 days."""

VEC_ENVS = ("batched", "dummy", "subproc")
LR_SCHEDULES = ("constant", "linear")
ACTIVATIONS = ("tanh", "relu")
LIBRARIES = ("sb3", "sbx", "jax")
"""Who trains: stable-baselines3 / sb3-contrib (torch); for SAC and TQC also SBX (JAX,
:mod:`agents.runs.sbx_models`); for PPO also the PPO compiled end to end on the JAX env
(:mod:`agents.training.jax_ppo`)."""
LIBRARY_ALGOS = {"sbx": ("sac", "tqc"), "jax": ("ppo",)}
"""The algorithms each library but stable-baselines3 trains."""
MAX_ROLLOUT = 2_000_000
"""Most transitions per rollout (n_steps or batch_size); the rollout buffer's bytes are bounded by
:mod:`agents.runs.budget`."""


@dataclass(frozen=True)
class TrainConfig:
    """Everything a training run needs besides its seed and output folder (see ``ppo.yaml`` for units)."""

    algo: str = "ppo"
    env_id: str = aalc_gym.ENV_IDS[1]
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    """The env's arguments over its id's registered ones, checked as an :class:`~aalc_gym.envs.EnvSettings`."""
    total_timesteps: int = 1_000_000
    n_envs: int = 8
    vec_env: str = "dummy"
    torch_threads: int = 1
    learning_rate: float = 3e-4
    lr_schedule: str = "constant"
    n_steps: int = 256
    batch_size: int = 256
    n_epochs: int = 10
    gamma: float = 0.95
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float | str | None = None
    """The entropy coefficient; None: 0 for PPO and RecurrentPPO, ``auto`` (learned) for the others."""
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    net_arch: tuple[int, ...] = (64, 64)
    pi_net_arch: tuple[int, ...] | None = None
    log_std_init: float = -1.0
    activation: str = "tanh"
    use_sde: bool = False
    sde_sample_freq: int = -1
    norm_obs: bool = True
    norm_reward: bool = True
    clip_obs: float = 10.0
    eval_freq_steps: int = 100_000
    n_eval_episodes: int = 8
    checkpoint_freq_steps: int = 250_000
    critic_warmup_steps: int = 0
    """Transitions at the start during which only the critic learns (the actor frozen): for a run that starts
    from a learned policy (``train.py --init-from``), so that a fresh critic does not steer it."""
    lstm_hidden_size: int = 256
    n_lstm_layers: int = 1
    buffer_size: int = 1_000_000
    """Transitions the replay buffer holds (bounded in bytes by :mod:`agents.runs.budget`)."""
    learning_starts: int = 100
    """Transitions collected before the first gradient step."""
    train_freq: int = 1
    """Vector steps (``n_envs`` transitions each) between updates."""
    gradient_steps: int = 1
    tau: float = 0.005
    n_critics: int = 2
    n_quantiles: int = 25
    top_quantiles_to_drop_per_net: int = 2
    policy_delay: int = 3
    library: str = "sb3"
    """``sb3``; for SAC and TQC ``sbx``: trained by SBX (:mod:`agents.runs.sbx_models`); for PPO ``jax``: compiled
    end to end on the JAX env (:mod:`agents.training.jax_ppo`); each saved as the torch policy of the same
    networks."""

    def __post_init__(self):
        algo = one_of("algo", self.algo, tuple(ALGOS))
        if self.ent_coef is None:
            object.__setattr__(self, "ent_coef", 0.0 if algo in ON_POLICY else ENTROPY_AUTO)
        for name, check in FIELD_CHECKS.items():
            object.__setattr__(self, name, check(name, getattr(self, name)))
        object.__setattr__(self, "ent_coef", _entropy_coefficient(self.ent_coef, algo in ON_POLICY))
        if self.on_policy and self.batch_size > self.n_steps * self.n_envs:
            raise ValueError(f"batch_size {self.batch_size} is larger than a rollout (n_steps x n_envs = "
                             f"{self.n_steps * self.n_envs} transitions)")
        if self.library in LIBRARY_ALGOS and self.algo not in LIBRARY_ALGOS[self.library]:
            raise ValueError(f"library {self.library} trains {' and '.join(LIBRARY_ALGOS[self.library])}, not "
                             f"{self.algo}")
        if self.library == "jax" and (self.use_sde or self.critic_warmup_steps):
            raise ValueError(f"library jax: no gSDE (use_sde {str(self.use_sde).lower()}) nor critic warm-up "
                             f"(critic_warmup_steps {self.critic_warmup_steps}); set them to false and 0")
        if self.library == "sbx" and self.algo == "tqc" and self.n_critics != 2:
            raise ValueError(f"n_critics {self.n_critics}: SBX's TQC has two critics")
        if self.algo == "tqc" and self.top_quantiles_to_drop_per_net >= self.n_quantiles:
            raise ValueError(f"top_quantiles_to_drop_per_net {self.top_quantiles_to_drop_per_net} must be below "
                             f"n_quantiles {self.n_quantiles}")
        action_space, observation_space = _check_env(self.env_id, self.make_env_kwargs())
        budget.check(self, observation_space, action_space)

    @property
    def on_policy(self) -> bool:
        """Whether the algorithm learns from rollouts (PPO, RecurrentPPO), not from a replay buffer."""
        return self.algo in ON_POLICY

    def algorithm_class(self):
        """The stable-baselines3 / sb3-contrib class of ``algo`` (also of ``library: sbx``: its policy is the one
        a run folder holds)."""
        import sb3_contrib
        import stable_baselines3

        name = ALGOS[self.algo]
        return getattr(stable_baselines3, name, None) or getattr(sb3_contrib, name)

    def policy_class(self):
        """The algorithm's MLP policy class (RecurrentPPO's LSTM one)."""
        return self.algorithm_class().policy_aliases["MlpLstmPolicy" if self.algo == "ppo_lstm" else "MlpPolicy"]

    @classmethod
    def from_yaml(cls, path: str | Path = DEFAULT_CONFIG, **overrides) -> TrainConfig:
        """The configuration in ``path`` with ``overrides`` (non-None values) applied, every field checked."""
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"no configuration file {path}")
        return cls.from_mapping(read_yaml(path), path, **overrides)

    @classmethod
    def from_mapping(cls, data, source: str | Path, **overrides) -> TrainConfig:
        """The configuration of the mapping ``data`` (read from ``source``, named in the errors), with
        ``overrides`` (non-None values) applied."""
        if not isinstance(data, dict):
            raise ValueError(f"{source}: expected a mapping of hyperparameters, got {type(data).__name__}")
        data = {**data, **{k: v for k, v in overrides.items() if v is not None}}
        try:
            algo = one_of("algo", data.get("algo", cls.algo), tuple(ALGOS))
        except ValueError as err:
            raise ValueError(f"{source}: {err}") from None
        names = set(ALGO_FIELDS[algo])
        unknown = set(data) - names
        if unknown:
            names_given = sorted(map(show, unknown))
            more = f" and {len(names_given) - 5} more" if len(names_given) > 5 else ""
            others = {f.name for f in dataclasses.fields(cls)}
            what = (f"hyperparameter(s) {ALGOS[algo]} does not take" if unknown <= others
                    else "unknown hyperparameter(s)")
            raise ValueError(f"{source}: {what} {', '.join(names_given[:5])}{more}; valid for algo {algo}: "
                             f"{', '.join(sorted(names))}")
        try:
            return cls(**data)
        except (TypeError, ValueError) as err:
            raise type(err)(f"{source}: {err}") from None

    def to_dict(self) -> dict[str, Any]:
        """The fields of the algorithm (:data:`ALGO_FIELDS`), as YAML writes them."""
        data = {name: getattr(self, name) for name in ALGO_FIELDS[self.algo]}
        data["net_arch"] = list(self.net_arch)
        if self.pi_net_arch is not None:
            data["pi_net_arch"] = list(self.pi_net_arch)
        return data

    def policy_kwargs(self) -> dict[str, Any]:
        """SB3's ``policy_kwargs``: the critic's hidden layers ``net_arch`` and the actor's, ``pi_net_arch``
        (the same if None; () is a policy linear in the normalised observation), and the algorithm's own."""
        critic = list(self.net_arch)
        arch: list[int] | dict[str, list[int]] = (
            critic if self.pi_net_arch is None else {"pi": list(self.pi_net_arch),
                                                     "vf" if self.on_policy else "qf": critic})
        import torch

        activation = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}[self.activation]
        kwargs: dict[str, Any] = {"net_arch": arch, "activation_fn": activation}
        if self.on_policy:
            kwargs["log_std_init"] = self.log_std_init
        else:
            kwargs["n_critics"] = self.n_critics
        if self.algo == "ppo_lstm":
            kwargs.update(lstm_hidden_size=self.lstm_hidden_size, n_lstm_layers=self.n_lstm_layers)
        if self.algo == "tqc":
            kwargs["n_quantiles"] = self.n_quantiles
        return kwargs

    def algorithm_kwargs(self) -> dict[str, Any]:
        """The algorithm's constructor arguments besides the policy, env and seed (SB3's names)."""
        skip = {*COMMON_FIELDS, "log_std_init", "critic_warmup_steps", "lstm_hidden_size", "n_lstm_layers",
                "n_critics", "n_quantiles", "library"}
        kwargs = {name: getattr(self, name) for name in ALGO_FIELDS[self.algo] if name not in skip}
        return {**kwargs, "learning_rate": self.learning_rate_schedule(), "batch_size": self.batch_size,
                "gamma": self.gamma, "policy_kwargs": self.policy_kwargs()}

    def learning_rate_schedule(self):
        """The learning rate, or for ``linear`` a function of SB3's remaining progress (1 -> 0)."""
        if self.lr_schedule == "constant":
            return self.learning_rate
        return lambda remaining: self.learning_rate * remaining

    def plant(self) -> str:
        """The plant (a name of :data:`agents.common.plants.PLANTS`) of the env this configuration trains on: the one a
        comparison of its policy runs on."""
        from ..common.plants import plant_of

        return plant_of({**aalc_gym.envs.ENV_KWARGS[self.env_id], **self.make_env_kwargs()})

    def make_env_kwargs(self) -> dict[str, Any]:
        """``env_kwargs`` for ``gym.make``: YAML lists become the tuples the env expects for choices."""
        return {k: tuple(v) if isinstance(v, list) else v for k, v in self.env_kwargs.items()}


def _net_arch(name: str, value) -> tuple[int, ...]:
    if not isinstance(value, (list, tuple)) or len(value) > 16:
        raise TypeError(f"{name} must be a list of at most 16 layer widths, got {show(value)}")
    return tuple(integer(f"{name}[{i}]", w, 1, 4096) for i, w in enumerate(value))


def _entropy_coefficient(value, on_policy: bool) -> float | str:
    """``ent_coef``: a number in [0, 10]; off the policy also ``auto`` or ``auto_<initial value>``."""
    if not on_policy and isinstance(value, str) and (value == ENTROPY_AUTO or value.startswith(ENTROPY_AUTO + "_")):
        if value != ENTROPY_AUTO:
            real("ent_coef's initial value", _float(value[len(ENTROPY_AUTO) + 1:]), 0, 10, low_open=True)
        return value
    if isinstance(value, str):
        forms = "a number" if on_policy else f"{ENTROPY_AUTO}, {ENTROPY_AUTO}_<initial value> or a number"
        raise TypeError(f"ent_coef must be {forms}, got {show(value)}")
    return real("ent_coef", value, 0, 10)


def _float(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def _env_kwargs(name: str, value) -> dict[str, Any]:
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise TypeError(f"{name} must be a mapping of the env's arguments, got {show(value)}")
    return dict(value)


def _check_env(env_id: str, kwargs: dict[str, Any]):
    """The env's own checks of ``kwargs``: they, over the id's registered ones, must make an
    :class:`~aalc_gym.envs.EnvSettings` (nothing is allocated); its action and observation spaces."""
    import gymnasium as gym

    from aalc_gym.envs.jeffb import env_spaces
    from aalc_gym.envs.settings import EnvSettings

    spec = gym.spec(env_id)
    try:
        return env_spaces(EnvSettings.from_arguments({**spec.kwargs, **kwargs}))
    except TypeError as err:
        raise TypeError(f"env_kwargs: {err}") from None
    except ValueError as err:
        raise ValueError(f"env_kwargs: {err}") from None


def _between(low, high, **options):
    return lambda name, value: real(name, value, low, high, **options)


def _count(low, high=None):
    return lambda name, value: integer(name, value, low, high)


def _choice(valid):
    return lambda name, value: one_of(name, value, tuple(valid))


FIELD_CHECKS = {
    "algo": _choice(ALGOS),
    "env_id": lambda name, value: one_of(name, value, aalc_gym.ENV_IDS),
    "env_kwargs": _env_kwargs,
    "total_timesteps": _count(1, 10**10),
    "n_envs": _count(1, 1024),
    "vec_env": _choice(VEC_ENVS),
    "torch_threads": _count(1, 256),
    "learning_rate": _between(0, 1, low_open=True),
    "lr_schedule": _choice(LR_SCHEDULES),
    "n_steps": _count(1, MAX_ROLLOUT),
    "batch_size": _count(2, MAX_ROLLOUT),
    "n_epochs": _count(1, 1000),
    "gamma": _between(0, 1, low_open=True),
    "gae_lambda": _between(0, 1),
    "clip_range": _between(0, 1, low_open=True),
    "vf_coef": _between(0, 10),
    "max_grad_norm": _between(0, 1e6, low_open=True),
    "net_arch": _net_arch,
    "pi_net_arch": lambda name, value: None if value is None else _net_arch(name, value),
    "log_std_init": _between(-20, 5),
    "activation": _choice(ACTIVATIONS),
    "use_sde": boolean,
    "sde_sample_freq": lambda name, value: integer(name, value, -1, 10**6),
    "norm_obs": boolean,
    "norm_reward": boolean,
    "clip_obs": _between(0, 1e6, low_open=True),
    "eval_freq_steps": _count(1),
    "n_eval_episodes": _count(1, 10_000),
    "checkpoint_freq_steps": _count(1),
    "critic_warmup_steps": _count(0),
    "lstm_hidden_size": _count(1, 4096),
    "n_lstm_layers": _count(1, 10),
    "buffer_size": _count(1, 10**9),
    "learning_starts": _count(0, 10**10),
    "train_freq": _count(1, 10**6),
    "gradient_steps": _count(1, 10**4),
    "tau": _between(0, 1, low_open=True),
    "n_critics": _count(1, 10),
    "n_quantiles": _count(1, 1000),
    "top_quantiles_to_drop_per_net": _count(0, 1000),
    "policy_delay": _count(1, 1000),
    "library": _choice(LIBRARIES),
}
"""The check of each field: type and range (a check returns the value, normalised)."""
