"""Training speed of the algorithms at equal wall time: env steps/s of SAC at 1 and 2 torch threads, and
stable-baselines3 (torch) against SBX (JAX) for SAC and PPO, one training at a time, back to back.

    python benchmarks/algorithm_speed.py                  # ~60 s per training, 5 trainings
    python benchmarks/algorithm_speed.py --seconds 20 --only threads

Each training runs on ``aalc_gym/JeffBTrain-v1`` (its registered settings) with the hyperparameters of
``agents/sac.yaml`` or ``agents/ppo.yaml`` (the same for both libraries: learning rate, buffer, batch, gamma,
tau, train frequency, gradient steps, entropy coefficient, network widths and activation; PPO: rollout, epochs,
clip, GAE), behind the same VecNormalize envs, and stops after ``--seconds`` of wall time (a callback). It
prints the steps done, the steps/s over the whole training (JAX's compilation included) and over its second half,
and the load average before each training: on a shared machine other load slows a training down.

SBX (extra ``sbx``) trains SAC and TQC in ``train.py`` with ``--library sbx`` (:mod:`agents.runs.sbx_models`: the run
folder holds the torch policy of the same networks); its PPO is measured here only. XLA sizes its own thread pool
(all cores); torch's threads are set per training.
"""

from __future__ import annotations

import argparse
import os
import time

import torch
from stable_baselines3.common.callbacks import BaseCallback

from agents.runs import sbx_models
from agents.runs.config import TrainConfig, config_path
from agents.training.train import normalized_env

ENV_ID = "aalc_gym/JeffBTrain-v1"
CAP = 10**9
"""Timestep cap of a training: never reached, the wall time stops it."""


class StopAfter(BaseCallback):
    """Stops training after ``seconds`` of wall time from its start; records the steps done at half time."""

    def __init__(self, seconds: float):
        super().__init__()
        self.seconds = seconds
        self.start = self.half_time = 0.0
        self.half_steps = 0

    def _on_training_start(self) -> None:
        self.start = time.perf_counter()

    def _on_step(self) -> bool:
        elapsed = time.perf_counter() - self.start
        if not self.half_steps and elapsed >= self.seconds / 2:
            self.half_time, self.half_steps = elapsed, self.num_timesteps
        return elapsed < self.seconds


def config(algo: str) -> TrainConfig:
    """The shipped configuration of ``algo`` on :data:`ENV_ID` with its registered settings."""
    return TrainConfig.from_yaml(config_path(algo), env_id=ENV_ID, env_kwargs={},
                                 total_timesteps=CAP, checkpoint_freq_steps=CAP)


def sb3_model(cfg: TrainConfig, env):
    return cfg.algorithm_class()(cfg.policy_class(), env, seed=0, device="cpu", **cfg.algorithm_kwargs())


def sbx_model(cfg: TrainConfig, env):
    """SBX's SAC (as ``train.py --library sbx`` builds it) or PPO with ``cfg``'s hyperparameters."""
    if cfg.algo == "sac":
        return sbx_models.sbx_model(cfg, env, seed=0)
    import flax.linen as nn
    import sbx

    kwargs = cfg.algorithm_kwargs()
    policy_kwargs = {"net_arch": kwargs.pop("policy_kwargs")["net_arch"], "log_std_init": cfg.log_std_init,
                     "ortho_init": True, "activation_fn": {"tanh": nn.tanh, "relu": nn.relu}[cfg.activation]}
    return sbx.PPO("MlpPolicy", env, seed=0, policy_kwargs=policy_kwargs, **kwargs)


def measure(label: str, algo: str, library: str, seconds: float, threads: int) -> dict:
    """One training of ``seconds``; prints and returns its figures."""
    cfg = config(algo)
    torch.set_num_threads(threads)
    env = normalized_env(cfg, cfg.n_envs, 0, cfg.vec_env)
    model = (sb3_model if library == "sb3" else sbx_model)(cfg, env)
    load = os.getloadavg()
    stop = StopAfter(seconds)
    model.learn(CAP, callback=stop)
    elapsed = time.perf_counter() - stop.start
    env.close()
    steps = int(model.num_timesteps)
    second_half = (steps - stop.half_steps) / (elapsed - stop.half_time) if stop.half_steps else float("nan")
    row = {"label": label, "steps": steps, "seconds": elapsed, "rate": steps / elapsed,
           "second_half_rate": second_half, "load": load}
    print(f"{label:<34} {steps:>9,} steps in {elapsed:5.1f} s: {row['rate']:7.0f} steps/s overall, "
          f"{second_half:7.0f} in its second half   (load average before: "
          f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f})", flush=True)
    return row


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=60.0, help="wall time of each training, s (default: 60)")
    p.add_argument("--only", choices=("threads", "sbx"), help="only the torch threads, or only SB3 against SBX")
    args = p.parse_args(argv)
    if not args.seconds > 0:
        p.error(f"--seconds must be > 0, got {args.seconds}")
    print(f"{ENV_ID}, {args.seconds:g} s per training, one at a time; {os.cpu_count()} CPUs")
    rows = {}
    if args.only != "sbx":
        for threads in (2, 1):
            rows[f"sac{threads}"] = measure(f"SB3 SAC, {threads} torch thread(s)", "sac", "sb3", args.seconds, threads)
        one, two = rows["sac1"], rows["sac2"]
        print(f"SAC at 1 torch thread / 2: {one['rate'] / two['rate']:.2f} x the steps/s overall, "
              f"{one['second_half_rate'] / two['second_half_rate']:.2f} x in the second half")
    if args.only != "threads":
        if "sac1" not in rows:
            rows["sac1"] = measure("SB3 SAC, 1 torch thread", "sac", "sb3", args.seconds, 1)
        rows["sbx_sac"] = measure("SBX SAC", "sac", "sbx", args.seconds, 1)
        rows["ppo"] = measure("SB3 PPO, 1 torch thread", "ppo", "sb3", args.seconds, 1)
        rows["sbx_ppo"] = measure("SBX PPO", "ppo", "sbx", args.seconds, 1)
        for algo in ("sac", "ppo"):
            sb3, jax = rows["sac1" if algo == "sac" else "ppo"], rows[f"sbx_{algo}"]
            print(f"{algo.upper()}: SBX / SB3 = {jax['rate'] / sb3['rate']:.2f} x the steps/s overall, "
                  f"{jax['second_half_rate'] / sb3['second_half_rate']:.2f} x in the second half")


if __name__ == "__main__":
    main()
