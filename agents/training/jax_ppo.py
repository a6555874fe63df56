"""PPO compiled end to end on the JAX env (:mod:`aalc_gym.envs.jax_env`; a configuration's ``library: jax``, the
``jax`` and ``sbx`` extras), PureJaxRL's shape: the rollout of the env and the policy, the normalisation, GAE and
the epochs of minibatch updates of one PPO update are one compiled function, vmapped over the seeds trained
together.

It is stable-baselines3's PPO with VecNormalize as ``train.py`` runs it, written functionally: the same fields of
the configuration (rollout ``n_steps`` x ``n_envs``, ``batch_size``, ``n_epochs``, ``gamma``, ``gae_lambda``,
``clip_range``, ``ent_coef``, ``vf_coef``, ``max_grad_norm``, the learning rate and its schedule, ``net_arch``,
``pi_net_arch``, ``activation``, ``log_std_init``; ``norm_obs``, ``norm_reward``, ``clip_obs``), the same
arithmetic (orthogonal initialisation, Adam with eps 1e-5 after clipping the gradient's global norm, advantages
normalised per minibatch, the truncated episodes' last reward bootstrapped with the value of their final
observation, the observation and return statistics updated at every step and reset as VecNormalize's) and the
same run folder (:func:`agents.runs.run_folder.save_policy`: the stable-baselines3 ``ActorCriticPolicy`` of the
same layers, the statistics in ``vecnormalize.json``), so that ``evaluate.py compare --run`` and the benchmark open
it like any other. ``vec_env`` and ``torch_threads`` do not apply; gSDE and the critic's warm-up are not offered.

What differs: the random numbers (JAX's); the episodes, drawn from a *bank* of episode set-ups (speed, loading, sea
state, craft; the env's ``setup_bank``, by default :data:`aalc_gym.envs.jax_env.BANK_SIZE`) drawn once by the numpy
env from seeds ``0 ..`` (the same for every training seed; :func:`aalc_gym.envs.jax_env.make_params`; with
``setup_bank`` in ``env_kwargs``, stable-baselines3 trains on the same bank) with fresh wave phases and sensor
draws at every reset; the
evaluations during training, on the ``n_eval_episodes`` held-out episodes of seeds ``EVAL_SEED_OFFSET + i``
replayed exactly (their set-ups, phases and sensor draws) for every training seed, at the first update that ends
at or past each multiple of ``eval_freq_steps`` (checkpoints likewise); and no ``optimizer.pt``: a run does not
resume. Several seeds train at once (:func:`train_seeds`), one run folder each; their ``train_seconds`` is the wall
time of the run they shared (``seeds_together`` in ``status.json``).

XLA's CPU threads are set before JAX starts (:func:`set_xla_threads`) unless ``XLA_FLAGS`` is set already.
"""

from __future__ import annotations

import math
import os
import signal
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

XLA_THREAD_FLAGS = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
"""XLA's CPU flags of :func:`set_xla_threads`: one thread per operation (a batch of a few hundred rows of a 64-wide
network gains nothing from splitting an operation, and loses to the threads' hand-offs on a loaded machine)."""


def set_xla_threads() -> None:
    """Set ``XLA_FLAGS`` to :data:`XLA_THREAD_FLAGS` before JAX's CPU backend starts, unless it is set."""
    os.environ.setdefault("XLA_FLAGS", XLA_THREAD_FLAGS)


set_xla_threads()

from aalc_gym.extras import hint  # noqa: E402

with hint():  # a missing jax, flax or optax named with its extra
    import jax
    import jax.numpy as jnp
    import optax

from aalc_gym.envs import jax_env  # noqa: E402
from aalc_gym.envs.episode import draw_episodes  # noqa: E402
from aalc_gym.envs.settings import EnvSettings  # noqa: E402

OBS_EPSILON = 1e-8
"""VecNormalize's epsilon: added to the variances."""
CLIP_REWARD = 10.0
"""VecNormalize's clip of the normalised reward."""
COUNT_START = 1e-4
"""RunningMeanStd's initial count."""
ADAM_EPS = 1e-5
"""stable-baselines3's Adam epsilon for PPO."""


# -- networks --------------------------------------------------------------------------------------------------


def orthogonal(rng: np.random.Generator, shape: tuple[int, int], gain: float) -> np.ndarray:
    """A (semi-)orthogonal matrix of ``shape`` times ``gain``, as ``torch.nn.init.orthogonal_`` draws one."""
    rows, cols = shape
    q, r = np.linalg.qr(rng.standard_normal((max(rows, cols), min(rows, cols))))
    q *= np.sign(np.diag(r))
    return (gain * (q if rows >= cols else q.T)).astype(np.float32)


def init_network(seed: int, n_obs: int, n_act: int, pi_arch: tuple[int, ...], vf_arch: tuple[int, ...],
                 log_std_init: float) -> dict[str, Any]:
    """The actor's and the critic's layers (numpy float32; y = x W + b), initialised as stable-baselines3 does
    (orthogonal: gain sqrt(2) for the hidden layers, 0.01 for the action layer, 1 for the value layer; zero
    biases) from a generator of ``seed``, and the log std."""
    rng = np.random.default_rng([seed, 1])  # the network's stream, apart from JAX's keys of the seed

    def dense(a: int, b: int, gain: float) -> dict[str, np.ndarray]:
        return {"w": orthogonal(rng, (a, b), gain), "b": np.zeros(b, np.float32)}

    def layers(widths):
        sizes = [n_obs, *widths]
        return [dense(a, b, math.sqrt(2)) for a, b in zip(sizes[:-1], sizes[1:], strict=True)]

    pi, vf = layers(pi_arch), layers(vf_arch)
    return {"pi": pi, "vf": vf, "mu": dense(([n_obs, *pi_arch])[-1], n_act, 0.01),
            "v": dense(([n_obs, *vf_arch])[-1], 1, 1.0), "log_std": np.full(n_act, log_std_init, np.float32)}


def _mlp(layers, x, activation):
    for layer in layers:
        x = activation(x @ layer["w"] + layer["b"])
    return x


def forward(params, obs, activation=jnp.tanh):
    """The action's mean (..., n_act) and the value (...) of normalised observations ``obs`` (..., n_obs)."""
    mean = _mlp(params["pi"], obs, activation) @ params["mu"]["w"] + params["mu"]["b"]
    value = (_mlp(params["vf"], obs, activation) @ params["v"]["w"] + params["v"]["b"])[..., 0]
    return mean, value


def log_prob(mean, log_std, action):
    """The diagonal Gaussian's log density of ``action`` (summed over the action's entries)."""
    z = (action - mean) / jnp.exp(log_std)
    return jnp.sum(-0.5 * z * z - log_std - 0.5 * math.log(2 * math.pi), axis=-1)


def entropy(log_std):
    """The diagonal Gaussian's entropy (summed over the action's entries)."""
    return jnp.sum(log_std + 0.5 * math.log(2 * math.pi * math.e))


# -- GAE and the loss ------------------------------------------------------------------------------------------


def gae(rewards, values, dones, last_value, gamma: float, gae_lambda: float):
    """Advantages and returns (T, ...) of a rollout as stable-baselines3's ``RolloutBuffer`` computes them:
    ``rewards``, ``values`` and ``dones`` (T, ...) (done: the episode ended at that step; the next value then
    does not count), ``last_value`` (...) of the observation after the last step."""
    def back(carry, step):
        next_value, advantage = carry
        reward, value, done = step
        live = 1.0 - done
        delta = reward + gamma * next_value * live - value
        advantage = delta + gamma * gae_lambda * live * advantage
        return (value, advantage), advantage

    _, advantages = jax.lax.scan(back, (last_value, jnp.zeros_like(last_value)), (rewards, values, dones),
                                 reverse=True)
    return advantages, advantages + values


class Batch(NamedTuple):
    """Transitions of a rollout: normalised observations, actions (unclipped samples), their log-probabilities
    and values at the time, the advantages and returns."""

    obs: Any
    action: Any
    log_prob: Any
    value: Any
    advantage: Any
    returns: Any


def ppo_loss(params, batch: Batch, clip_range: float, ent_coef: float, vf_coef: float, activation=jnp.tanh):
    """stable-baselines3's PPO loss of a minibatch: the clipped surrogate on advantages normalised over the
    minibatch (std with ddof 1, + 1e-8), the value's mean squared error (unclipped) and the entropy; returns the
    loss and its three parts."""
    mean, value = forward(params, batch.obs, activation)
    advantage = batch.advantage
    if advantage.shape[0] > 1:
        advantage = (advantage - advantage.mean()) / (advantage.std(ddof=1) + 1e-8)
    ratio = jnp.exp(log_prob(mean, params["log_std"], batch.action) - batch.log_prob)
    policy = -jnp.minimum(advantage * ratio, advantage * jnp.clip(ratio, 1 - clip_range, 1 + clip_range)).mean()
    value_loss = jnp.mean((batch.returns - value) ** 2)
    entropy_loss = -entropy(params["log_std"])
    return policy + ent_coef * entropy_loss + vf_coef * value_loss, (policy, value_loss, entropy_loss)


# -- running statistics ----------------------------------------------------------------------------------------


class Stats(NamedTuple):
    """RunningMeanStd: mean, variance and count."""

    mean: Any
    var: Any
    count: Any


def new_stats(shape) -> Stats:
    return Stats(jnp.zeros(shape), jnp.ones(shape), jnp.asarray(COUNT_START))


def update_stats(stats: Stats, x) -> Stats:
    """RunningMeanStd.update with the batch ``x`` (rows along the first axis)."""
    mean, var, n = x.mean(0), x.var(0), x.shape[0]
    delta, total = mean - stats.mean, stats.count + n
    new_mean = stats.mean + delta * n / total
    m2 = stats.var * stats.count + var * n + delta**2 * stats.count * n / total
    return Stats(new_mean, m2 / total, total)


# -- training --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Setting:
    """The static part of a training: the configuration's numbers the compiled functions take as constants."""

    n_envs: int
    n_steps: int
    batch_size: int
    n_epochs: int
    gamma: float
    gae_lambda: float
    clip_range: float
    ent_coef: float
    vf_coef: float
    norm_obs: bool
    norm_reward: bool
    clip_obs: float
    activation: str

    @property
    def act(self):
        return {"tanh": jnp.tanh, "relu": jax.nn.relu}[self.activation]


class Runner(NamedTuple):
    """One seed's training state (under vmap: stacked over the seeds, the envs' along a second axis)."""

    params: Any
    opt_state: Any
    obs_stats: Stats
    ret_stats: Stats
    returns: Any  # (E,) VecNormalize's discounted returns
    env_state: Any
    obs: Any  # (E, n_obs) raw
    key: Any


def setting_of(config) -> Setting:
    return Setting(config.n_envs, config.n_steps, config.batch_size, config.n_epochs, config.gamma, config.gae_lambda,
                   config.clip_range, float(config.ent_coef), config.vf_coef, config.norm_obs, config.norm_reward,
                   config.clip_obs, config.activation)


def optimizer(config, updates_total: int):
    """Adam (eps 1e-5) after clipping the gradient's global norm; the learning rate constant or, ``linear``, that
    of stable-baselines3 at each update: ``lr * (1 - steps after its rollout / total_timesteps)``."""
    minibatches = config.n_epochs * -(-config.n_steps * config.n_envs // config.batch_size)
    rollout = config.n_steps * config.n_envs

    def rate(count):
        if config.lr_schedule == "constant":
            return config.learning_rate
        update = count // minibatches
        return config.learning_rate * jnp.maximum(1.0 - (update + 1) * rollout / config.total_timesteps, 0.0)

    return optax.chain(optax.clip_by_global_norm(config.max_grad_norm), optax.adam(rate, eps=ADAM_EPS))


def normalize(stats: Stats, obs, s: Setting):
    if not s.norm_obs:
        return obs
    return jnp.clip((obs - stats.mean) / jnp.sqrt(stats.var + OBS_EPSILON), -s.clip_obs, s.clip_obs)


def reset_envs(keys, params: jax_env.EnvParams):
    """Envs reset from ``keys`` (E,): their observations (E, n_obs) and states."""
    return jax.vmap(jax_env.reset, (0, None))(keys, params)


def start_runner(network, key, obs, env_state, opt, s: Setting) -> Runner:
    """A seed's first state: its ``network``, its optimizer's state, its envs just reset (``obs``, ``env_state``;
    the statistics updated with their first observations, as VecNormalize's reset does)."""
    obs_stats = update_stats(new_stats(obs.shape[1:]), obs) if s.norm_obs else new_stats(obs.shape[1:])
    return Runner(network, opt.init(network), obs_stats, new_stats(()), jnp.zeros(s.n_envs), env_state, obs, key)


def make_update(opt, s: Setting, max_steps: int):
    """The update of one seed's :class:`Runner` on the env of params ``params``: a rollout of ``n_steps`` x
    ``n_envs``, GAE, ``n_epochs`` of minibatch updates; the envs that end (all together: every episode lasts
    ``max_steps``) start the episodes of ``fresh`` (observations and states of envs reset, :data:`fresh_resets`
    per env); returns the runner and the mean loss parts (policy, value, entropy)."""
    step_all = jax.vmap(jax_env.step, (0, 0, 0, None))

    def update(runner: Runner, fresh, params: jax_env.EnvParams):
        def env_step(carry, _):
            runner, used = carry
            key, k_act, k_step = jax.random.split(runner.key, 3)
            obs = normalize(runner.obs_stats, runner.obs, s)
            mean, value = forward(runner.params, obs, s.act)
            action = mean + jnp.exp(runner.params["log_std"]) * jax.random.normal(k_act, mean.shape)
            logp = log_prob(mean, runner.params["log_std"], action)
            final, env_state, reward, done, _ = step_all(jax.random.split(k_step, s.n_envs), runner.env_state,
                                                         jnp.clip(action, -1.0, 1.0), params)
            done = done.astype(jnp.float32)
            ended = jnp.all(env_state.k >= max_steps)
            next_obs, next_state = jax.lax.cond(
                ended, lambda: jax.tree.map(lambda a: a[used], fresh), lambda: (final, env_state))
            obs_stats = update_stats(runner.obs_stats, next_obs) if s.norm_obs else runner.obs_stats
            ret_stats, returns = runner.ret_stats, runner.returns
            if s.norm_reward:
                returns = returns * s.gamma + reward
                ret_stats = update_stats(ret_stats, returns)
                reward = jnp.clip(reward / jnp.sqrt(ret_stats.var + OBS_EPSILON), -CLIP_REWARD, CLIP_REWARD)
                returns = returns * (1.0 - done)
            # a truncated episode's last reward bootstraps the value of its final observation
            _, final_value = forward(runner.params, normalize(obs_stats, final, s), s.act)
            reward = reward + s.gamma * final_value * done
            runner = runner._replace(obs_stats=obs_stats, ret_stats=ret_stats, returns=returns,
                                     env_state=next_state, obs=next_obs, key=key)
            return (runner, used + ended.astype(jnp.int32)), (obs, action, logp, value, reward, done)

        (runner, _), (obs, action, logp, value, reward, done) = jax.lax.scan(
            env_step, (runner, jnp.zeros((), jnp.int32)), None, s.n_steps)
        _, last_value = forward(runner.params, normalize(runner.obs_stats, runner.obs, s), s.act)
        advantage, returns = gae(reward, value, done, last_value, s.gamma, s.gae_lambda)
        flat = jax.tree.map(lambda a: a.reshape(-1, *a.shape[2:]),
                            Batch(obs, action, logp, value, advantage, returns))
        size = flat.obs.shape[0]
        n_full, rest = divmod(size, s.batch_size)
        grad = jax.value_and_grad(ppo_loss, has_aux=True)

        def minibatch(carry, rows):
            network, opt_state = carry
            (_, parts), grads = grad(network, jax.tree.map(lambda a: a[rows], flat), s.clip_range, s.ent_coef,
                                     s.vf_coef, s.act)
            changes, opt_state = opt.update(grads, opt_state, network)
            return (optax.apply_updates(network, changes), opt_state), jnp.stack(parts)

        def epoch(carry, key):
            order = jax.random.permutation(key, size)
            carry, parts = jax.lax.scan(minibatch, carry, order[: n_full * s.batch_size].reshape(n_full, -1))
            if rest:
                carry, last = minibatch(carry, order[n_full * s.batch_size:])
                parts = jnp.concatenate([parts, last[None]])
            return carry, parts.mean(0)

        key, k_epochs = jax.random.split(runner.key)
        (network, opt_state), parts = jax.lax.scan(epoch, (runner.params, runner.opt_state),
                                                   jax.random.split(k_epochs, s.n_epochs))
        return runner._replace(params=network, opt_state=opt_state, key=key), parts.mean(0)

    return update


def fresh_resets(n_steps: int, max_steps: int) -> int:
    """Most episode ends of one env in a rollout of ``n_steps``: the fresh episodes an update needs per env."""
    return n_steps // max_steps + 1


class HeldOut(NamedTuple):
    """The held-out episodes' start (their observation and state, (M, ...)), the sensors' normals per step
    (max_steps, M, n_x + 2) and their params."""

    obs: Any
    state: Any
    normals: Any
    params: Any


def held_out(settings: EnvSettings, n_episodes: int, first_seed: int) -> HeldOut:
    """The episodes of seeds ``first_seed + i`` (i < ``n_episodes``) as the numpy env draws them, to replay."""
    from gymnasium.utils import seeding

    episodes = draw_episodes(settings, [seeding.np_random(first_seed + i)[0] for i in range(n_episodes)], None)
    params = jax_env.params_of(settings, [e.setup for e in episodes])
    phase = np.zeros((n_episodes, params.components), np.float32)
    for i, e in enumerate(episodes):
        phase[i, : e.phase_rad.size] = e.phase_rad
    index = jnp.arange(n_episodes, dtype=jnp.int32)
    errors = np.stack([np.zeros((params.max_steps + 2, params.n_x + 2), np.float32) if e.sensor_errors is None
                       else e.sensor_errors for e in episodes], axis=1)  # (max_steps + 2, M, n_x + 2)

    @jax.jit
    def begin(params, phase, normals):
        record, initial = jax.vmap(jax_env.synthesise, (None, 0, 0))(params, index, phase)
        return jax.vmap(jax_env.start, (None, 0, 0, 0, 0))(params, index, record, initial, normals)

    obs, state = begin(params, jnp.asarray(phase), jnp.asarray(errors[:2].swapaxes(0, 1)))
    return HeldOut(obs, state, jnp.asarray(errors[2:]), params)


def make_evaluate(s: Setting):
    """The total rewards (M,) of the held-out ``episodes`` under one seed's deterministic policy (the action's
    mean, clipped) with its observation statistics, as EvalCallback scores them."""
    advance = jax.vmap(jax_env.advance, (None, 0, 0, 0))

    def evaluate(network, obs_stats, episodes: HeldOut):
        def one(carry, normals):
            obs, state, total = carry
            mean, _ = forward(network, normalize(obs_stats, obs, s), s.act)
            obs, state, reward, _ = advance(episodes.params, state, jnp.clip(mean, -1.0, 1.0), normals)
            return (obs, state, total + reward), None

        (_, _, total), _ = jax.lax.scan(one, (episodes.obs, episodes.state, jnp.zeros(episodes.obs.shape[0])),
                                        episodes.normals)
        return total

    return evaluate


# -- the run folders -------------------------------------------------------------------------------------------


def torch_policy(config, network: dict[str, Any], observation_space, action_space):
    """The stable-baselines3 ``ActorCriticPolicy`` of ``config``'s layers with the weights of the JAX ``network``
    (one seed's): each layer's kernel transposed into a linear layer's weight. Its deterministic actions are the JAX
    policy's to float32 rounding (tests/integration/test_jax_ppo.py)."""
    import torch

    policy = config.policy_class()(observation_space, action_space, lambda _: 0.0, **config.policy_kwargs())
    extractor = policy.mlp_extractor
    pairs = [*zip([m for m in extractor.policy_net if isinstance(m, torch.nn.Linear)], network["pi"], strict=True),
             *zip([m for m in extractor.value_net if isinstance(m, torch.nn.Linear)], network["vf"], strict=True),
             (policy.action_net, network["mu"]), (policy.value_net, network["v"])]
    with torch.no_grad():
        for layer, dense in pairs:
            layer.weight.copy_(torch.from_numpy(np.array(dense["w"]).T))
            layer.bias.copy_(torch.from_numpy(np.array(dense["b"])))
        policy.log_std.copy_(torch.from_numpy(np.array(network["log_std"])))
    policy.set_training_mode(False)
    return policy


def normalization_of(config, obs_stats: Stats, ret_stats: Stats):
    """The :class:`~agents.runs.normalization.Normalization` of one seed's statistics (float64, as VecNormalize's)."""
    from ..runs.normalization import Normalization

    return Normalization(np.asarray(obs_stats.mean, float), np.asarray(obs_stats.var, float),
                         float(obs_stats.count), 0.0, float(ret_stats.var), float(ret_stats.count), config.clip_obs,
                         CLIP_REWARD, OBS_EPSILON, config.gamma, config.norm_obs, config.norm_reward)


def save_seed(folder: Path, config, runner: Runner, spaces_, status: str, **status_fields) -> None:
    """One seed's run folder (its policy, statistics and ``status.json``, written last)."""
    from ..runs import run_folder

    folder.mkdir(parents=True, exist_ok=True)
    policy = torch_policy(config, runner.params, *spaces_)
    run_folder.save_policy(folder, "PPO", policy, normalized=config.norm_obs)
    run_folder.save_normalization(folder, normalization_of(config, runner.obs_stats, runner.ret_stats))
    run_folder.write_status(folder, status, **status_fields)


def _seed_runner(runners: Runner, i: int) -> Runner:
    """Seed ``i``'s network and statistics (on the host)."""
    network, obs_stats, ret_stats = jax.device_get((runners.params, runners.obs_stats, runners.ret_stats))
    return jax.tree.map(lambda a: a[i], runners._replace(params=network, opt_state=None, obs_stats=obs_stats,
                                                         ret_stats=ret_stats, returns=None, env_state=None, obs=None,
                                                         key=None))


def train_seeds(config, seeds: list[int], folders: list[Path], progress: bool = True,
                time_budget_s: float | None = None, bank_size: int | None = None,
                after_eval: Callable[[int, np.ndarray], bool] | None = None) -> list[dict[str, Any]]:
    """Train ``config`` (``library: jax``) from each of ``seeds`` at once into the prepared and locked run folders
    ``folders`` (one each; see the module docstring); returns each seed's final network (numpy).

    ``after_eval(steps, mean_rewards)``: called after each evaluation during training with the steps done and each
    seed's mean episode reward (S,) on the held-out episodes; returning False stops the run, saved complete with
    ``stopped_by: after_eval`` (e.g. a pruned trial of :mod:`agents.training.tune`)."""
    import gymnasium as gym
    import yaml
    from stable_baselines3.common.running_mean_std import RunningMeanStd  # noqa: F401  (the train extra)

    from aalc_gym.envs.jeffb import env_spaces

    from ..common.files import atomic_path, replace_folder, temporary_folder, write_text
    from ..common.machine import cores, cpu_model
    from ..common.progress import ProgressLog
    from ..runs import run_folder
    from ..runs.config import EVAL_SEED_OFFSET
    from .callbacks import StopOnSignal
    from .learning_curve import episode_steps, write_learning_curve

    settings = EnvSettings.from_arguments({**gym.spec(config.env_id).kwargs, **config.make_env_kwargs()})
    spaces_ = env_spaces(settings)[::-1]  # (observation, action)
    texts = [yaml.safe_dump({"seed": seed, **config.to_dict()}, sort_keys=False) for seed in seeds]
    for folder, text in zip(folders, texts, strict=True):
        run_folder.write_status(folder, "running", timesteps=0, total_timesteps=config.total_timesteps)
        write_text(folder / run_folder.CONFIG_FILE, text)
    load_start = os.getloadavg()
    started = time.perf_counter()
    clock = lambda: time.perf_counter() - started  # noqa: E731
    params = jax_env.make_params(settings, bank_size=bank_size, seed=0)
    episodes = held_out(settings, config.n_eval_episodes, EVAL_SEED_OFFSET)
    s = setting_of(config)
    rollout = config.n_steps * config.n_envs
    n_updates = -(-config.total_timesteps // rollout)
    opt = optimizer(config, n_updates)
    pi_arch = config.net_arch if config.pi_net_arch is None else config.pi_net_arch
    n_obs, n_act = spaces_[0].shape[0], spaces_[1].shape[0]

    draw_seconds = clock()
    fresh = fresh_resets(config.n_steps, params.max_steps)
    seed_keys = jax.vmap(jax.random.key)(jnp.asarray(seeds, jnp.uint32))
    reset_keys = jax.vmap(lambda k: jax.random.fold_in(k, 2))(seed_keys)
    networks = jax.tree.map(lambda *a: jnp.stack(a), *[
        init_network(seed, n_obs, n_act, tuple(pi_arch), tuple(config.net_arch), config.log_std_init)
        for seed in seeds])

    def resets(seed_keys, count, params):  # (S, fresh, E) envs reset, from the seeds' keys and the count
        keys = jax.vmap(lambda k: jax.random.split(jax.random.fold_in(k, count), (fresh, s.n_envs)))(seed_keys)
        return jax.vmap(jax.vmap(reset_envs, (0, None)), (0, None))(keys, params)

    def begin(networks, seed_keys, params):  # the seeds' runners, their envs reset
        obs, env_state = jax.tree.map(lambda a: a[:, 0], resets(seed_keys, 0, params))
        keys = jax.vmap(lambda k: jax.random.fold_in(k, 1))(seed_keys)
        return jax.vmap(lambda n, k, o, e: start_runner(n, k, o, e, opt, s))(networks, keys, obs, env_state)

    begin_ = jax.jit(begin).lower(networks, seed_keys, params)
    resets_ = jax.jit(resets).lower(reset_keys, 0, params)
    runners_shape = jax.eval_shape(begin, networks, seed_keys, params)
    update_ = jax.jit(jax.vmap(make_update(opt, s, params.max_steps), (0, 0, None)), donate_argnums=0).lower(
        runners_shape, jax.eval_shape(resets, reset_keys, 0, params), params)
    evaluate_ = jax.jit(jax.vmap(make_evaluate(s), (0, 0, None))).lower(
        runners_shape.params, runners_shape.obs_stats, episodes)
    with ThreadPoolExecutor(len(os.sched_getaffinity(0))) as pool:  # XLA compiles each on one thread
        begin_, resets, update, evaluate = pool.map(lambda lowered: lowered.compile(),
                                                    (begin_, resets_, update_, evaluate_))
    compile_seconds = clock() - draw_seconds
    runners = begin_(networks, seed_keys, params)
    evaluations: dict[str, list] = {"timesteps": [], "results": [], "ep_lengths": [], "train_seconds": []}
    log = ProgressLog("train", config.total_timesteps, "steps", show=progress,
                      seconds_left=None if time_budget_s is None else lambda: time_budget_s - clock())
    stop, held, done, stopped_by = StopOnSignal(), "", 0, None
    status_common = {"total_timesteps": config.total_timesteps, "seeds_together": len(seeds),
                     "draw_seconds": round(draw_seconds, 3), "compile_seconds": round(compile_seconds, 3)}
    next_eval, next_checkpoint = config.eval_freq_steps, config.checkpoint_freq_steps
    with stop.installed():
        while done < config.total_timesteps and stop.signal is None:
            runners, _ = update(runners, resets(reset_keys, done // rollout, params), params)
            done += rollout
            if done >= next_eval:
                next_eval += config.eval_freq_steps * -(-(done - next_eval + 1) // config.eval_freq_steps)
                totals = np.asarray(evaluate(runners.params, runners.obs_stats, episodes), float)
                seconds = round(clock(), 3)
                evaluations["timesteps"].append(done)
                evaluations["results"].append(totals)
                evaluations["ep_lengths"].append(np.full(totals.shape, params.max_steps))
                evaluations["train_seconds"].append(seconds)
                for i, folder in enumerate(folders):
                    with atomic_path(folder / run_folder.EVALUATIONS_FILE) as tmp:
                        np.savez(tmp, timesteps=evaluations["timesteps"],
                                 results=[r[i] for r in evaluations["results"]],
                                 ep_lengths=[r[i] for r in evaluations["ep_lengths"]],
                                 train_seconds=evaluations["train_seconds"])
                costs = -totals.mean(1) / params.max_steps
                held = (f"held-out cost {', '.join(f'{c:.3f}' for c in costs)}/step (at {done:,} steps)")
                if after_eval is not None and not after_eval(done, totals.mean(1)):
                    stopped_by = "after_eval"
            if done >= next_checkpoint:
                next_checkpoint += config.checkpoint_freq_steps * -(
                    -(done - next_checkpoint + 1) // config.checkpoint_freq_steps)
                seconds = clock()
                for i, (folder, text) in enumerate(zip(folders, texts, strict=True)):
                    (folder / run_folder.CHECKPOINTS_DIR).mkdir(exist_ok=True)
                    checkpoint = folder / run_folder.CHECKPOINTS_DIR / f"{done:09d}"
                    with temporary_folder(checkpoint) as tmp:
                        write_text(tmp / run_folder.CONFIG_FILE, text)
                        save_seed(tmp, config, _seed_runner(runners, i), spaces_, "checkpoint", timesteps=done,
                                  train_seconds=seconds, **status_common)
                        replace_folder(tmp, checkpoint)
            log.update(min(done, config.total_timesteps), held)
            if stopped_by is None and time_budget_s is not None and clock() >= time_budget_s:
                stopped_by = "time_budget"
            if stopped_by is not None:
                break
    seconds = clock()
    stop_fields: dict[str, Any] = {} if time_budget_s is None else {"time_budget_s": time_budget_s}
    if stopped_by is not None:
        stop_fields["stopped_by"] = stopped_by
    status = "complete" if stop.signal is None else "interrupted"
    steps_per_episode = episode_steps(config)
    final = [_seed_runner(runners, i) for i in range(len(seeds))]
    for runner, folder in zip(final, folders, strict=True):
        save_seed(folder, config, runner, spaces_, status, timesteps=done, train_seconds=seconds,
                  loadavg_start=[round(x, 2) for x in load_start], loadavg_end=[round(x, 2) for x in os.getloadavg()],
                  cpu=cpu_model(), cpu_cores=cores(), **status_common, **stop_fields)
        write_learning_curve(folder, steps_per_episode, "PPO")
    if stop.signal is not None:
        raise KeyboardInterrupt(f"interrupted by {signal.Signals(stop.signal).name}: {', '.join(map(str, folders))} "
                                f"saved after {done} steps, marked interrupted")
    return [runner.params for runner in final]
