"""Training of a ride-control policy by PPO, RecurrentPPO, SAC, TQC or CrossQ (stable-baselines3, sb3-contrib:
the configuration's ``algo``; SAC and TQC also by SBX, ``library: sbx``; PPO also compiled end to end on the JAX
env, ``library: jax``, :mod:`agents.training.jax_ppo`), writing a self-contained run folder.

A run folder (:mod:`agents.runs.run_folder`) holds ``config.yaml`` (hyperparameters, seed, env), the policy
(``policy.json``, ``policy.safetensors``) and its observation normalisation (``vecnormalize.json``), opened
without unpickling, ``optimizer.pt`` (to resume), ``status.json`` (``running``, ``interrupted`` or
``complete``, with the steps done, the seconds of training, the load average at its start and end and
``init_from``, the run folder a run started from, if any), ``evaluations.npz`` and ``learning_curve.csv``/``.png``
(evaluation on held-out seeds during training, against steps and seconds), ``checkpoints/`` (each a run folder)
and, if asked, the comparison table. A budget of wall time stops training when it is spent: the run is complete
after the steps it took (``stopped_by: time_budget`` in ``status.json``).

A run of PPO or RecurrentPPO can be continued (``resume``); one of SAC, TQC or CrossQ cannot: its replay buffer is
not saved, and training on from a fresh buffer would not be the same run; nor one of ``library: jax`` (no optimizer
state is saved).

Training refuses a non-empty folder unless told to clear it (``overwrite``, only a run folder: one that holds
``status.json`` and nothing but the files a run writes) or to continue its run (``resume``, from the newest
complete save: the folder's own or a checkpoint's, skipping any that cannot be read). It holds the folder's lock
(:mod:`agents.runs.lock`) while it writes, so a second writer is refused; writes every file atomically, each checkpoint
as a whole folder, never through a symbolic link. A full disk stops it with :class:`~agents.common.files.DiskFullError`,
the checkpoints already written intact. SIGINT or SIGTERM stops it at the next step and saves the run marked
``interrupted``; a second signal stops it at once without saving.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import Logger, configure
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecMonitor, VecNormalize

import aalc_gym  # noqa: F401  (registers the env ids)
from aalc_gym.envs.sb3 import SB3VecEnv
from aalc_gym.validation import real

from ..common.files import (
    check_apart,
    check_no_escaping_links,
    check_output_folder,
    clear_folder,
    write_text,
)
from ..common.machine import cores, cpu_model
from ..runs import normalization, run_folder
from ..runs.config import EVAL_SEED_OFFSET, MAX_TIME_BUDGET_S, TrainConfig
from ..runs.lock import LOCK_FILE, locked
from ..runs.run_folder import CHECKPOINTS_DIR, CONFIG_FILE, CURVE_FILE, EVALUATIONS_FILE, SWEEP_RESULT_FILE
from .callbacks import (
    Checkpoints,
    CriticWarmup,
    HeldOutEvalCallback,
    ProgressLines,
    StopOnSignal,
    TimeBudget,
    WallClock,
)
from .learning_curve import episode_steps, write_learning_curve


class FixedStats(RunningMeanStd):
    """Observation statistics that training does not update (those a policy was fitted with)."""

    def update(self, arr: np.ndarray) -> None:
        pass


def make_env(config: TrainConfig, n_envs: int, seed: int, vec_env: str = "dummy"):
    """``n_envs`` training envs seeded ``seed + rank``: one batched :class:`~aalc_gym.envs.vector.JeffBVectorEnv`
    behind the SB3 adapter (``batched``), or SB3's DummyVecEnv / SubprocVecEnv of single envs."""
    if vec_env == "batched":
        envs = gym.make_vec(config.env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                            **config.make_env_kwargs())
        venv = VecMonitor(SB3VecEnv(envs))
        venv.seed(seed)
        return venv
    cls = SubprocVecEnv if vec_env == "subproc" else DummyVecEnv
    return make_vec_env(config.env_id, n_envs=n_envs, seed=seed, vec_env_cls=cls,
                        env_kwargs=config.make_env_kwargs())


def normalized_env(config: TrainConfig, n_envs: int, seed: int, vec_env: str = "dummy") -> VecNormalize:
    """The training envs of :func:`make_env` behind VecNormalize with the configuration's normalisation."""
    return VecNormalize(make_env(config, n_envs, seed, vec_env), norm_obs=config.norm_obs,
                        norm_reward=config.norm_reward, clip_obs=config.clip_obs, gamma=config.gamma)


RUN_FILES = (CONFIG_FILE, run_folder.POLICY_SPEC_FILE, run_folder.WEIGHTS_FILE, run_folder.STATS_FILE,
             run_folder.STATUS_FILE, run_folder.OPTIMIZER_FILE, run_folder.IMITATION_FILE, EVALUATIONS_FILE, CURVE_FILE,
             "learning_curve.png", CHECKPOINTS_DIR, "tensorboard", LOCK_FILE)
"""What a run folder holds besides the comparison's outputs (:data:`agents.evaluation.reports.OUTPUT_FILES`), a
sweep's result (:data:`~agents.runs.run_folder.SWEEP_RESULT_FILE`) and the temporary files of writes under way
(hidden, ``.tmp`` in their names)."""


def foreign_entries(folder: Path) -> list[str]:
    """The names in ``folder`` that no run writes: a folder with any of them is not a run folder."""
    from ..evaluation.reports import OUTPUT_FILES

    return sorted(p.name for p in folder.iterdir() if p.name not in (*RUN_FILES, *OUTPUT_FILES, SWEEP_RESULT_FILE)
                  and not (p.name.startswith(".") and ".tmp" in p.name))


def run_output_folder(out: str | Path, resume: bool = False) -> Path:
    """The folder ``out`` to train into, checked (:func:`~agents.common.files.check_output_folder`) and, unless
    ``resume`` (which needs a run there), created."""
    out = check_output_folder(out)
    if resume:
        saved_status(out)
    out.mkdir(parents=True, exist_ok=True)
    return out


@contextlib.contextmanager
def writing(out: str | Path, overwrite: bool = False, resume: bool = False) -> Iterator[Path]:
    """The run folder ``out`` checked, created, locked (:mod:`agents.runs.lock`) and prepared (:func:`prepare_folder`)
    for the block, which writes ``status.json`` first: a folder a run has started in is a run folder."""
    folder = run_output_folder(out, resume)
    with locked(folder):
        prepare_folder(folder, overwrite, resume)
        yield folder


def prepare_folder(out: Path, overwrite: bool = False, resume: bool = False) -> None:
    """Make the locked folder ``out`` ready for a run: a non-empty one only to be cleared (``overwrite``: only a
    run folder) or continued (``resume``). Refuses folders with symbolic links that lead out of them."""
    if overwrite and resume:
        raise ValueError("overwrite and resume exclude each other")
    if resume:
        saved_status(out)
    elif any(p.name != LOCK_FILE for p in out.iterdir()):
        if not overwrite:
            raise FileExistsError(f"--out {out} is not empty: pass --overwrite to replace what it holds or "
                                  f"--resume to continue its run")
        foreign = foreign_entries(out)
        if foreign or not (out / run_folder.STATUS_FILE).is_file():
            held = ", ".join(repr(name)[:60] for name in foreign[:5]) or f"no {run_folder.STATUS_FILE}"
            raise ValueError(f"--overwrite: {out} is not a run folder ({held}{', ...' if len(foreign) > 5 else ''}"
                             f"): refusing to delete it; choose another --out or empty it yourself")
        clear_folder(out, keep=(LOCK_FILE,))
    check_no_escaping_links(out)


def saved_status(folder: Path) -> dict[str, Any]:
    """``status.json`` of the run in ``folder``, to continue it (FileNotFoundError if there is none)."""
    status = run_folder.read_status(folder)
    if status is None:
        raise FileNotFoundError(f"--resume: {folder} holds no run to continue (no {run_folder.STATUS_FILE})")
    return status


def resume_point(out: Path) -> Path:
    """The run folder to continue from: the newest complete save, ``out`` itself if it was saved (interrupted or
    complete), else its newest checkpoint (a run killed without saving); one that cannot be read is skipped with
    a note on stderr."""
    status = saved_status(out)
    saved = [out] if status["status"] in ("interrupted", "complete") else []
    checkpoints = sorted((out / CHECKPOINTS_DIR).glob("[0-9]" * 9), reverse=True)
    for folder in saved + checkpoints:
        problem = unreadable_save(folder)
        if problem is None:
            return folder
        print(f"--resume: skipping {folder}: {problem}", file=sys.stderr)
    raise FileNotFoundError(f"--resume: {out} was not saved ({status['status']}) and has no complete checkpoint")


def unreadable_save(folder: Path) -> str | None:
    """Why the saved run in ``folder`` cannot be continued (None if it can): its status, policy, statistics or
    optimizer state unreadable or missing."""
    try:
        status = saved_status(folder)
        if status["status"] == "running" or "timesteps" not in status:
            return f"its {run_folder.STATUS_FILE} says {status['status']}, without the steps done"
        run_folder.load_run(folder)
        states = torch.load(folder / run_folder.OPTIMIZER_FILE, map_location="cpu", weights_only=True)
        if not isinstance(states, dict):
            return f"{run_folder.OPTIMIZER_FILE} holds no optimizer state"
    except (OSError, ValueError, RuntimeError, EOFError, pickle.UnpicklingError) as err:
        return f"{type(err).__name__}: {str(err)[:200]}"
    return None


def read_run_config(out: Path, **overrides) -> tuple[TrainConfig, int]:
    """The configuration and seed of the run in ``out`` (``config.yaml``), with ``overrides`` applied."""
    saved_status(out)
    data = run_folder.read_config(out)
    if "seed" not in data:
        raise ValueError(f"{out / CONFIG_FILE}: no seed")
    seed = data.pop("seed")
    return TrainConfig.from_mapping(data, out / CONFIG_FILE, **overrides), seed


def train(config: TrainConfig, seed: int, out: str | Path, progress: bool = True, tensorboard: bool = False,
          overwrite: bool = False, resume: bool = False, init_from: str | Path | None = None,
          time_budget_s: float | None = None, after_eval: BaseCallback | None = None) -> Path:
    """Train ``config.algo`` with ``config`` from ``seed`` into the run folder ``out`` (see the module docstring; with
    ``resume`` the folder's own run continues to ``config.total_timesteps``); returns the folder.

    ``progress``: SB3's progress bar if stdout is a terminal, else progress lines
    (:class:`~agents.training.callbacks.ProgressLines`).

    ``init_from``: a run folder whose policy (e.g. one of :mod:`agents.training.imitation`) PPO starts from, with its
    weights and observation statistics, which stay fixed; the exploration std restarts at ``log_std_init``.

    ``time_budget_s``: wall time of training, s (the sessions of a resumed run counted together), after which the
    run stops and is saved complete; ``config.total_timesteps`` stays the cap.

    ``after_eval``: called after each evaluation during training (SB3's ``callback_after_eval``: its ``parent`` is
    the evaluation, with ``last_mean_reward``); returning False stops the run, saved complete (e.g. a pruned
    trial of :mod:`agents.training.tune`).
    """
    if config.library == "jax":
        if resume or init_from is not None or tensorboard or after_eval is not None:
            raise ValueError("library jax: a run starts afresh (no --resume, no --init-from) and logs no tensorboard "
                             "nor evaluation callback")
        return train_jax(config, [seed], [out], progress, overwrite, time_budget_s)[0]
    if init_from is not None and resume:
        raise ValueError("--init-from starts a new run: a resumed run continues from its own weights")
    if init_from is not None and config.algo != "ppo":
        raise ValueError(f"--init-from starts PPO from a learned policy; the configuration's algo is {config.algo}")
    if resume and not config.on_policy:
        raise ValueError(f"--resume: a {config.algorithm_class().__name__} run cannot be continued (its replay "
                         f"buffer is not saved); only PPO and RecurrentPPO runs resume")
    if time_budget_s is not None:
        real("--time-budget", time_budget_s, 0, MAX_TIME_BUDGET_S, low_open=True, unit="s")
    if init_from is not None:
        check_apart(init_from, out, "--init-from", "--out")
    init = run_folder.load_run(init_from) if init_from is not None else None
    with writing(out, overwrite, resume) as folder:
        return _train(config, seed, folder, progress, tensorboard, resume, init, init_from, time_budget_s, after_eval)


def train_jax(config: TrainConfig, seeds: list[int], outs: Sequence[str | Path], progress: bool = True,
              overwrite: bool = False, time_budget_s: float | None = None,
              after_eval: Callable[[int, np.ndarray], bool] | None = None) -> list[Path]:
    """Train ``config`` (``library: jax``) from each of ``seeds`` at once, vmapped (:mod:`agents.training.jax_ppo`),
    into the run folders ``outs`` (one per seed, each checked, created and locked as :func:`train` does); returns
    them. ``after_eval(steps, mean_rewards)``: as :func:`~agents.training.jax_ppo.train_seeds`'s."""
    if len(set(seeds)) != len(seeds) or len(seeds) != len(outs):
        raise ValueError(f"one run folder per distinct seed: seeds {seeds}, {len(outs)} folders")
    if time_budget_s is not None:
        real("--time-budget", time_budget_s, 0, MAX_TIME_BUDGET_S, low_open=True, unit="s")
    from .jax_ppo import train_seeds

    with contextlib.ExitStack() as stack:
        folders = [stack.enter_context(writing(out, overwrite)) for out in outs]
        train_seeds(config, seeds, folders, progress, time_budget_s, after_eval=after_eval)
        return folders


def _train(config: TrainConfig, seed: int, out: Path, progress: bool, tensorboard: bool, resume: bool,
           init: run_folder.Run | None, init_from: str | Path | None, time_budget_s: float | None,
           after_eval: BaseCallback | None = None) -> Path:
    """:func:`train` in the prepared and locked folder ``out``."""
    start_from = resume_point(out) if resume else None
    if start_from is None:
        run_folder.write_status(out, "running", timesteps=0, total_timesteps=config.total_timesteps)
    torch.set_num_threads(config.torch_threads)
    config_text = yaml.safe_dump({"seed": seed, **config.to_dict()}, sort_keys=False)
    write_text(out / CONFIG_FILE, config_text)

    done, seconds = 0, 0.0
    started_from: dict[str, Any] = {"init_from": str(init_from)} if init_from is not None else {}  # for status.json
    if start_from is not None:
        saved = saved_status(start_from)
        done, seconds = saved["timesteps"], float(saved.get("train_seconds", 0.0))
        started_from = {"init_from": saved["init_from"]} if "init_from" in saved else {}
        if done >= config.total_timesteps:
            raise ValueError(f"--resume: {out} has trained {done} of {config.total_timesteps} steps already; "
                             f"give --timesteps above {done} to train on")
        if time_budget_s is not None and seconds >= time_budget_s:
            raise ValueError(f"--resume: {out} has trained {seconds:.0f} s already; give --time-budget above that "
                             f"to train on")
    clock = WallClock(seconds)
    # a resumed run's training envs start from fresh seeds drawn from (seed, steps done)
    env_seed = seed if done == 0 else int(np.random.SeedSequence([seed, done]).generate_state(1)[0] >> 1)
    env = normalized_env(config, config.n_envs, env_seed, config.vec_env)
    eval_vec_env = "batched" if config.vec_env == "batched" else "dummy"  # wrapped as the training env
    eval_env = VecNormalize(make_env(config, 1, seed + EVAL_SEED_OFFSET, eval_vec_env), norm_obs=config.norm_obs,
                            norm_reward=False, clip_obs=config.clip_obs, training=False)
    per_env = lambda steps: max(steps // config.n_envs, 1)  # noqa: E731  (callbacks count vector steps)
    evaluation = HeldOutEvalCallback(eval_env, seed + EVAL_SEED_OFFSET, clock,
                                     n_eval_episodes=config.n_eval_episodes, eval_freq=per_env(config.eval_freq_steps),
                                     log_path=str(out), verbose=0, callback_after_eval=after_eval)
    stop = StopOnSignal()
    budget = TimeBudget(time_budget_s, clock) if time_budget_s is not None else None
    callbacks = [evaluation, Checkpoints(per_env(config.checkpoint_freq_steps), out / CHECKPOINTS_DIR,
                                         config.total_timesteps, config_text, started_from, clock), stop,
                 *([budget] if budget is not None else [])]
    if config.critic_warmup_steps:
        callbacks.insert(0, CriticWarmup(config.critic_warmup_steps))
    bar = progress and sys.stdout.isatty()
    if progress and not bar:
        callbacks.append(ProgressLines(config.total_timesteps, evaluation, budget))
    model = build_model(config, env, seed)
    # SB3's default logger makes a folder in the system's temp directory: log into the run folder or nowhere
    model.set_logger(configure(str(out / "tensorboard"), ["tensorboard"]) if tensorboard
                     else Logger(folder=None, output_formats=[]))
    if init is not None:  # PPO (train checked)
        assert isinstance(model, PPO)
        start_with(model, env, init, config.log_std_init, Path(str(init_from)))
    if start_from is not None:
        restore(model, env, start_from)
        for callback in callbacks:  # the evaluation and checkpoint steps of an uninterrupted run
            callback.n_calls = done // config.n_envs
        if (out / EVALUATIONS_FILE).exists():
            evaluation.continue_from(out / EVALUATIONS_FILE, done)
    run_folder.write_status(out, "running", timesteps=done, total_timesteps=config.total_timesteps, **started_from)

    load_start = os.getloadavg()
    clock.start()
    with stop.installed():
        try:
            model.learn(config.total_timesteps - done, callback=callbacks, progress_bar=bar,
                        reset_num_timesteps=start_from is None)
        except Exception:
            if stop.signal is None:  # a subprocess env dying of the same signal is an interruption
                raise
    status = "complete" if stop.signal is None else "interrupted"
    budget_fields: dict[str, Any] = {} if budget is None else {"time_budget_s": time_budget_s,
                                                **({"stopped_by": "time_budget"} if budget.spent else {})}
    run_folder.save_run(out, model, env, status, total_timesteps=config.total_timesteps,
                        train_seconds=clock.seconds(), loadavg_start=[round(x, 2) for x in load_start],
                        loadavg_end=[round(x, 2) for x in os.getloadavg()], cpu=cpu_model(), cpu_cores=cores(),
                        **budget_fields, **started_from)
    env.close()
    eval_env.close()
    write_learning_curve(out, episode_steps(config), config.algorithm_class().__name__)
    if stop.signal is not None:
        raise KeyboardInterrupt(f"interrupted by {signal.Signals(stop.signal).name}: {out} saved after "
                                f"{model.num_timesteps} steps, marked interrupted")
    return out


def build_model(config: TrainConfig, env: VecNormalize, seed: int) -> BaseAlgorithm:
    """The algorithm of ``config`` on ``env``: stable-baselines3 / sb3-contrib's, or SBX's for ``library: sbx``."""
    if config.library == "sbx":
        from ..runs.sbx_models import sbx_model

        return sbx_model(config, env, seed)
    return config.algorithm_class()(config.policy_class(), env, seed=seed, verbose=0, **config.algorithm_kwargs())


def start_with(model: PPO, env: VecNormalize, init: run_folder.Run, log_std: float, folder: Path) -> None:
    """Set ``model``'s policy to the policy of the run ``init`` (opened from ``folder``) and ``env``'s observation
    statistics to its, fixed; the log std to ``log_std``."""
    if init.algorithm != "PPO" or init.policy.observation_space.shape != env.observation_space.shape or \
            init.policy.action_space.shape != env.action_space.shape:
        raise ValueError(f"--init-from {folder}: a {init.algorithm} policy for observations "
                         f"{init.policy.observation_space.shape} and actions {init.policy.action_space.shape}; this "
                         f"run trains PPO on {env.observation_space.shape} and {env.action_space.shape}")
    try:
        model.policy.load_state_dict(init.policy.state_dict())
    except RuntimeError as err:
        raise ValueError(f"--init-from {folder}: its network differs from the configuration's "
                         f"(net_arch, pi_net_arch, activation): {str(err).splitlines()[0]}") from None
    with torch.no_grad():
        model.policy.log_std.fill_(log_std)
    if (init.normalization is not None) != bool(env.norm_obs):
        raise ValueError(f"--init-from {folder}: its policy takes {'normalised' if init.normalization else 'raw'} "
                         f"observations; the configuration's norm_obs is {env.norm_obs}")
    if init.normalization is not None:
        stats = init.normalization
        fix_observation_statistics(env, stats.obs_mean.copy(), stats.obs_var.copy(), stats.obs_count)


def fix_observation_statistics(env: VecNormalize, mean: np.ndarray, var: np.ndarray, count: float) -> None:
    """Give ``env`` these observation statistics, which training does not update (:class:`FixedStats`)."""
    stats = FixedStats(shape=normalization.observation_shape(env))
    stats.mean, stats.var, stats.count = mean, var, count
    env.obs_rms = stats  # type: ignore[assignment]  # SB3 types obs_rms by its first assignment, a Dict space's dict


def restore(model: BaseAlgorithm, env: VecNormalize, folder: Path) -> None:
    """Set ``model`` and ``env`` to the saved run in ``folder``: weights, optimizer, steps, statistics."""
    saved, status = run_folder.load_run(folder), saved_status(folder)
    try:
        model.policy.load_state_dict(saved.policy.state_dict())
    except RuntimeError as err:
        raise ValueError(f"--resume: the policy saved in {folder} differs from the one its config.yaml builds "
                         f"(net_arch, pi_net_arch, activation): {' '.join(str(err).split())[:300]}") from None
    run_folder.restore_optimizers(model.policy, folder)
    model.num_timesteps = status["timesteps"]
    stats = folder / run_folder.STATS_FILE  # also the return statistics of a policy taking raw observations
    if stats.exists():
        run_folder.load_normalization(stats).apply_to(env)
    if "init_from" in status and env.norm_obs:  # a run started from a learned policy keeps its statistics
        obs = normalization.observation_stats(env)
        fix_observation_statistics(env, obs.mean, obs.var, obs.count)
