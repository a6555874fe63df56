"""Training speed of the algorithms at equal wall time: env steps/s of SAC at 1 and 2 torch threads,
stable-baselines3 (torch) against SBX (JAX) for SAC and PPO, and PPO compiled end to end on the JAX env
(``library: jax``), one training at a time, back to back in one run; and with ``--bns``, the seconds each PPO takes
to a BNS of 0.9.

    python benchmarks/algorithm_speed.py                  # ~60 s per training, 6 trainings
    python benchmarks/algorithm_speed.py --seconds 20 --only threads
    python benchmarks/algorithm_speed.py --only ppo --bns --out /tmp/speed   # + SB3 PPO and the jitted PPO to BNS 0.9

Each training runs on ``aalc_gym/JeffBTrain-v1`` (its registered settings) with the hyperparameters of
``agents/sac.yaml`` or ``agents/ppo.yaml`` (the same for both libraries: learning rate, buffer, batch, gamma,
tau, train frequency, gradient steps, entropy coefficient, network widths and activation; PPO: rollout, epochs,
clip, GAE), behind the same VecNormalize envs, and stops after ``--seconds`` of wall time (a callback). It
prints the steps done, the steps/s over the whole training (JAX's compilation included) and over its second half,
and the load average before each training: on a shared machine other load slows a training down.

The jitted PPO (:mod:`agents.training.jax_ppo`) trains with a time budget of ``--seconds``, everything included
(the bank of episode set-ups drawn by the numpy env, the compilation, the evaluations, the checkpoints); it prints
the seconds of the draws and of the compilation, the steps/s overall and after the compilation.

``--bns`` then trains SB3's PPO and the jitted PPO for ``agents/ppo.yaml``'s steps (at most ``--bns-seconds`` each)
into ``OUT/sb3_ppo`` and ``OUT/jax_ppo``, scores their checkpoints on the Table 2 rows
(:mod:`learning_curves`, ``--episodes`` per row) and prints each curve and its steps and seconds to BNS 0.9.

SBX (extra ``sbx``) trains SAC and TQC in ``train.py`` with ``--library sbx`` (:mod:`agents.runs.sbx_models`: the run
folder holds the torch policy of the same networks); its PPO is measured here only. XLA sizes its own thread pool
for SBX and the jitted PPO alike: one thread per operation (:func:`agents.training.jax_ppo.set_xla_threads`, unless
``XLA_FLAGS`` is set); torch's threads are set per training.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import torch
from stable_baselines3.common.callbacks import BaseCallback

from agents.runs import run_folder, sbx_models
from agents.runs.config import TrainConfig, config_path
from agents.training.jax_ppo import set_xla_threads
from agents.training.train import normalized_env, train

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


def measure_jax(seconds: float) -> dict:
    """One training of the jitted PPO with a time budget of ``seconds``; prints and returns its figures."""
    cfg = TrainConfig.from_mapping({**config("ppo").to_dict(), "library": "jax"}, "ppo.yaml")
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        train(cfg, 0, Path(tmp) / "run", progress=False, time_budget_s=seconds)
        status = run_folder.read_status(Path(tmp) / "run") or {}
    steps, elapsed = status["timesteps"], status["train_seconds"]
    ready = status["draw_seconds"] + status["compile_seconds"]
    row = {"label": "jitted PPO (JAX env)", "steps": steps, "seconds": elapsed, "rate": steps / elapsed,
           "second_half_rate": steps / (elapsed - ready), "load": load}
    print(f"{row['label']:<34} {steps:>9,} steps in {elapsed:5.1f} s: {row['rate']:7.0f} steps/s overall, "
          f"{row['second_half_rate']:7.0f} after {status['draw_seconds']:.1f} s of episode draws and "
          f"{status['compile_seconds']:.1f} s of compilation   (load average before: {load[0]:.2f} {load[1]:.2f} "
          f"{load[2]:.2f})", flush=True)
    return row


def to_bns(out: Path, seconds: float, episodes: int) -> None:
    """SB3's PPO and the jitted PPO, ``agents/ppo.yaml``'s steps on :data:`ENV_ID` (at most ``seconds`` each), into
    ``out``; their checkpoints' BNS and the steps and seconds to 0.9."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import learning_curves

    cfg = TrainConfig.from_yaml(config_path("ppo"), env_id=ENV_ID, env_kwargs={})
    runs = {}
    for name, library in (("sb3_ppo", "sb3"), ("jax_ppo", "jax")):
        load = os.getloadavg()
        folder = train(TrainConfig.from_mapping({**cfg.to_dict(), "library": library}, "ppo.yaml"), 0, out / name,
                       progress=False, overwrite=True, time_budget_s=seconds)
        status = run_folder.read_status(folder) or {}
        print(f"{name}: {status['timesteps']:,} steps in {status['train_seconds']:.1f} s (load average before: "
              f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f}, after: {' '.join(map(str, status['loadavg_end']))})",
              flush=True)
        runs[name] = [folder]
    rows = learning_curves.score_rows("ideal", runs, episodes, progress=False)
    for name, points in learning_curves.curves(rows).items():
        curve = ", ".join(f"{p.timesteps / 1e6:.2f}M {p.seconds:.0f} s {p.score.estimate:.3f}" for p in points)
        print(f"{name}: BNS (IQM of the rows) at each checkpoint: {curve}")
        print(f"{name}: to BNS {learning_curves.TARGET}: {learning_curves.reached(points)}", flush=True)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=60.0, help="wall time of each training, s (default: 60)")
    p.add_argument("--only", choices=("threads", "sbx", "ppo"), help="only the torch threads, only SB3 against SBX, or "
                   "only the PPOs (SB3, SBX, jitted)")
    p.add_argument("--bns", action="store_true", help="also train SB3's PPO and the jitted PPO to agents/ppo.yaml's "
                   "steps and report their seconds to BNS 0.9")
    p.add_argument("--bns-seconds", type=float, default=600.0, help="most wall time of each --bns training, s")
    p.add_argument("--episodes", type=int, default=4, help="episodes per Table 2 row scoring each --bns checkpoint")
    p.add_argument("--out", type=Path, default=Path("runs/algorithm_speed"), help="run folders of --bns")
    args = p.parse_args(argv)
    set_xla_threads()
    if not args.seconds > 0:
        p.error(f"--seconds must be > 0, got {args.seconds}")
    print(f"{ENV_ID}, {args.seconds:g} s per training, one at a time; {os.cpu_count()} CPUs")
    rows = {}
    if args.only in (None, "threads"):
        for threads in (2, 1):
            rows[f"sac{threads}"] = measure(f"SB3 SAC, {threads} torch thread(s)", "sac", "sb3", args.seconds, threads)
        one, two = rows["sac1"], rows["sac2"]
        print(f"SAC at 1 torch thread / 2: {one['rate'] / two['rate']:.2f} x the steps/s overall, "
              f"{one['second_half_rate'] / two['second_half_rate']:.2f} x in the second half")
    if args.only in (None, "sbx"):
        if "sac1" not in rows:
            rows["sac1"] = measure("SB3 SAC, 1 torch thread", "sac", "sb3", args.seconds, 1)
        rows["sbx_sac"] = measure("SBX SAC", "sac", "sbx", args.seconds, 1)
    if args.only in (None, "sbx", "ppo"):
        rows["ppo"] = measure("SB3 PPO, 1 torch thread", "ppo", "sb3", args.seconds, 1)
        rows["sbx_ppo"] = measure("SBX PPO", "ppo", "sbx", args.seconds, 1)
    if args.only in (None, "ppo"):
        rows["jax_ppo"] = measure_jax(args.seconds)
    for algo in ("sac", "ppo"):
        sb3, jax = rows.get("sac1" if algo == "sac" else "ppo"), rows.get(f"sbx_{algo}")
        if sb3 and jax:
            print(f"{algo.upper()}: SBX / SB3 = {jax['rate'] / sb3['rate']:.2f} x the steps/s overall, "
                  f"{jax['second_half_rate'] / sb3['second_half_rate']:.2f} x in the second half")
    if "jax_ppo" in rows:
        jit, sb3 = rows["jax_ppo"], rows["ppo"]
        print(f"PPO: jitted / SB3 = {jit['rate'] / sb3['rate']:.2f} x the steps/s overall (compilation and draws "
              f"included), {jit['second_half_rate'] / sb3['second_half_rate']:.2f} x after them (SB3: its second "
              f"half)")
    if args.bns:
        to_bns(args.out, args.bns_seconds, args.episodes)


if __name__ == "__main__":
    main()
