"""A model-informed learned controller: a classical design imitated by DAgger into the PPO policy network of a
training configuration, acting on the observation alone (the sensors and their history).

    python -m agents.training.imitation --out runs/imitation          # 2-3 minutes on one core, then the comparison
    python evaluate.py compare --run runs/imitation          # the comparison again (its row: imitation)
    python -m agents.training.imitation --config agents/valve_slow.yaml --teacher probe_mpc --out runs/im_mpc
    python -m agents.training.imitation --env-id aalc_gym/JeffBValveRandom-v1 --teacher probe_mpc --out runs/im_valve

The teacher is one of the classical designs of the configuration's plant (:func:`agents.controllers.classical.
classical_controllers`, with the weights tuned for that plant), by default the probe LQR
(:class:`~agents.controllers.lqr.ProbeLQR`: full state, bow probe, the sea's Hs and Tp, the nominal craft model); the
student is the actor of the PPO policy ``train.py`` would build from the same configuration (network,
observation layout, normalisation), so the run folder is an ordinary one: ``evaluate.py compare --run``
opens it and ``train.py`` could continue from its weights. DAgger (Ross et al. 2011): in round 0 the
teacher drives the craft; in every later round the student drives and the teacher labels each step with its
command (within the plant's command bounds and slew); after each round the student's mean action is fitted
by least squares (Adam, minibatches) to the labels of all the rounds so far. Episodes are drawn from the
configuration's env (its speeds, seas and loadings), seeded from (seed, round, episode).

The folder holds ``config.yaml`` (the configuration and seed), the policy and ``vecnormalize.json`` (the
observation statistics of round 0's data), ``imitation.json`` (the rounds, episodes, epochs and each
round's samples and fit loss) and ``status.json``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from aalc_gym.validation import argument_number, integer, real

from ..common.files import write_text
from ..common.progress import ProgressLog
from ..controllers.controller import Controller
from ..runs import normalization, run_folder
from ..runs.config import DEFAULT_CONFIG, TrainConfig
from ..runs.run_folder import CONFIG_FILE
from .train import normalized_env, writing

LEARNING_RATE = 1e-3
"""Adam's step size of the fit."""
BATCH_SIZE = 256
ROUNDS, EPISODES, EPOCHS = 8, 64, 20
"""Default DAgger rounds, episodes per round and passes over the data after each round (4 x 32 episodes
ended up to 7.4% above the probe LQR on one of three seeds, 8 x 64 within 1.9% on all three)."""


DEFAULT_TEACHER = "probe_lqr"


def teacher_for(config: TrainConfig, name: str = DEFAULT_TEACHER) -> Controller:
    """A fresh classical design ``name`` for the plant of ``config``'s env (:meth:`TrainConfig.plant`), with
    that plant's weights; ValueError naming the designs there are."""
    from ..controllers.classical import classical_controllers

    plant = config.plant()
    designs = {c.name: c for c in classical_controllers(plant)}
    if name not in designs:
        raise ValueError(f"teacher must be a classical design of plant {plant!r} ({', '.join(designs)}), "
                         f"got {name!r}")
    return designs[name]


def imitate(config: TrainConfig, seed: int, out: str | Path, rounds: int = ROUNDS, episodes: int = EPISODES,
            epochs: int = EPOCHS, overwrite: bool = False, progress: bool = True,
            teacher: str = DEFAULT_TEACHER) -> Path:
    """DAgger of the classical design ``teacher`` (:func:`teacher_for`) into the policy of ``config`` (see the
    module docstring); returns the folder. ``progress``: progress lines (:class:`~agents.common.progress.ProgressLog`),
    one at least after each round's fit."""
    rounds, episodes, epochs = (integer(name, value, 1, high) for name, value, high in
                                (("rounds", rounds, 100), ("episodes", episodes, 10_000), ("epochs", epochs, 1000)))
    design = teacher_for(config, teacher)  # before the folder is touched
    with writing(out, overwrite) as folder:
        run_folder.write_status(folder, "running", timesteps=0)
        return _imitate(config, seed, folder, rounds, episodes, epochs, progress, design)


def _imitate(config: TrainConfig, seed: int, out: Path, rounds: int, episodes: int, epochs: int,
             progress: bool, teacher: Controller) -> Path:
    """:func:`imitate` in the prepared and locked folder ``out``."""
    torch.set_num_threads(config.torch_threads)
    write_text(out / CONFIG_FILE, yaml.safe_dump({"seed": seed, **config.to_dict()}, sort_keys=False))
    stats = normalized_env(config, 1, seed)
    # PPO builds the policy network train.py would (its rollout settings are not used here)
    model = PPO("MlpPolicy", stats, n_steps=config.n_steps, batch_size=min(config.batch_size, config.n_steps),
                gamma=config.gamma, seed=seed, policy_kwargs=config.policy_kwargs())
    policy = model.policy
    optimizer = torch.optim.Adam(policy.parameters(), lr=LEARNING_RATE)
    env = gym.make(config.env_id, **config.make_env_kwargs())
    observations: list[np.ndarray] = []
    commands: list[np.ndarray] = []
    log = []
    lines = ProgressLog("imitation", rounds * episodes, "episodes", show=progress)
    started = time.perf_counter()
    for r in range(rounds):
        driver = None if r == 0 else lambda obs: student_action(policy, stats, obs)
        for i in range(episodes):
            episode_seed = int(np.random.SeedSequence([seed, r, i]).generate_state(1)[0] >> 1)
            seen, labels = labelled_episode(env, teacher, episode_seed, act=driver)
            observations += seen
            commands += labels
            lines.advance(note=f"round {r + 1}/{rounds}")
        data = np.array(observations)
        if r == 0 and config.norm_obs:
            obs = normalization.observation_stats(stats)
            obs.mean, obs.var, obs.count = data.mean(0), data.var(0), float(len(data))
        loss = fit(policy, torch.as_tensor(stats.normalize_obs(data), dtype=torch.float32),
                   torch.as_tensor(np.array(commands)), optimizer, epochs)
        log.append({"round": r, "samples": len(data), "loss": loss})
        lines.update(lines.done, f"round {r + 1}/{rounds} fitted: {len(data)} samples, mean squared command error "
                     f"{loss:.4f}", force=True)
    env.close()
    model.num_timesteps = len(observations)
    run_folder.save_run(out, model, stats, "complete", optimizer=False, total_timesteps=len(observations),
                        train_seconds=round(time.perf_counter() - started, 1))
    run_folder.write_json(out / run_folder.IMITATION_FILE, {"teacher": teacher.name, "rounds": rounds,
                                                            "episodes": episodes, "epochs": epochs, "log": log})
    return out


def labelled_episode(env: gym.Env, teacher: Controller, seed: int, options: dict | None = None,
                     act: Callable[[np.ndarray], np.ndarray] | None = None,
                     label: Callable[[np.ndarray, gym.Env], np.ndarray] | None = None) -> tuple[list, list]:
    """One episode of ``env`` from ``seed`` (and reset ``options``): its observations and the teacher's commands
    at every step (``teacher.act``, or ``label(obs, env)``: e.g. the probe LQR's ``law`` before clipping). The
    teacher drives (its commands clipped to [-1, 1]) unless ``act`` (observation -> action) is given."""
    label = teacher.act if label is None else label
    obs, _ = env.reset(seed=seed, options=options)
    teacher.reset(env)
    observations, commands = [], []
    done = False
    while not done:
        command = label(obs, env)
        observations.append(obs)
        commands.append(command)
        action = np.clip(command, -1.0, 1.0).astype(np.float32) if act is None else act(obs)
        obs, _, terminated, truncated, _ = env.step(action)
        done = terminated or truncated
    return observations, commands


def mean_action(policy, obs: torch.Tensor) -> torch.Tensor:
    """The actor's mean action (before clipping) of normalised observations ``obs`` (batch, n_obs)."""
    features = policy.extract_features(obs, policy.pi_features_extractor)
    return policy.action_net(policy.mlp_extractor.forward_actor(features))


def student_action(policy, stats: VecNormalize, obs: np.ndarray) -> np.ndarray:
    with torch.no_grad():
        z = torch.as_tensor(stats.normalize_obs(obs[None]), dtype=torch.float32)
        return np.clip(mean_action(policy, z).numpy()[0], -1.0, 1.0)


def fit(policy, obs: torch.Tensor, target: torch.Tensor, optimizer: torch.optim.Optimizer, epochs: int) -> float:
    """Minimise the mean squared difference of the actor's mean action and ``target``; returns the last
    epoch's mean loss."""
    n = len(obs)
    for _ in range(epochs):
        total = 0.0
        for batch in torch.randperm(n).split(BATCH_SIZE):
            loss = ((mean_action(policy, obs[batch]) - target[batch]) ** 2).mean()
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(batch)
    return total / n


def main(argv=None) -> None:
    from ..evaluation.comparison import DEFAULT_SEA_TIME_S, MAX_SEA_TIME_S, MIN_SEA_TIME_S
    from ..evaluation.reports import compare_to_files

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", default=str(DEFAULT_CONFIG), help="training configuration: env, network, "
                   "normalisation (default: agents/ppo.yaml)")
    p.add_argument("--env-id", help="Gymnasium id to imitate on (default: from the config)")
    p.add_argument("--teacher", default=DEFAULT_TEACHER, help="the classical design imitated, with its weights "
                   "for the configuration's plant (default: %(default)s; e.g. rate_probe_lqr, probe_mpc)")
    p.add_argument("--seed", type=argument_number, default=0, help="seed (default: 0)")
    p.add_argument("--rounds", type=argument_number, default=ROUNDS, help="DAgger rounds (default: %(default)s)")
    p.add_argument("--episodes", type=argument_number, default=EPISODES,
                   help="episodes per round (default: %(default)s)")
    p.add_argument("--epochs", type=argument_number, default=EPOCHS,
                   help="passes over the data after each round (default: %(default)s)")
    p.add_argument("--out", default="runs/imitation", help="run folder (default: %(default)s)")
    p.add_argument("--overwrite", action="store_true", help="clear a non-empty --out first")
    p.add_argument("--compare-seconds", type=argument_number, default=DEFAULT_SEA_TIME_S,
                   help="sea time per condition of the final comparison, s (default: %(default)s; 0 skips it)")
    args = p.parse_args(argv)
    try:
        if args.compare_seconds != 0:  # checked before the imitation, which takes minutes
            real("--compare-seconds", args.compare_seconds, MIN_SEA_TIME_S, MAX_SEA_TIME_S, unit="s")
        config = TrainConfig.from_yaml(args.config, env_id=args.env_id)
        out = imitate(config, args.seed, args.out, args.rounds, args.episodes, args.epochs, args.overwrite,
                      teacher=args.teacher)
    except (OSError, TypeError, ValueError) as err:
        p.error(str(err))
    print(f"imitation of {args.teacher} -> {out}")
    if args.compare_seconds > 0:
        print(compare_to_files(out, [out], sea_time_s=args.compare_seconds, progress=True, plant=config.plant()))


if __name__ == "__main__":
    main()
