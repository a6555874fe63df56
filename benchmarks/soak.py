"""Soak benchmark: long random-action runs of the vector env and the single env, checked as they go.

    python benchmarks/soak.py                                 # 1e7 vector env-steps, 1e6 single-env steps
    python benchmarks/soak.py --vector-steps 1e6 --single-steps 1e5 --env-id aalc_gym/JeffB-v1

Each run steps uniformly random actions in [-1, 1] through whole episodes (autoreset in the vector env,
reset at truncation in the single env, so that every episode's waves are synthesised anew) and checks at
every step that observations, rewards and infos are finite and that observations stay within the
observation space's bounds. The process's resident memory (RSS) is sampled throughout; after a warm-up
(the first 10% of the steps, at least three episodes of every sub-env and enough episodes to fill the cache
of episode set-ups: a reset holds the old and the new episodes' records at once, allocator pools settle) it
must stay flat, growing by less than ``--max-growth-mb``. Prints the figures of each run and exits with status 1 if a
check fails.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import gymnasium as gym
import numpy as np

import aalc_gym
from aalc_gym.envs.episode import episode_setup
from agents.common.progress import ProgressLog

WARM_UP = 0.1
"""Fraction of each run before the memory baseline is taken..."""
WARM_UP_EPISODES = 3
"""... and episodes of every sub-env, and enough episodes to fill the cache of episode set-ups."""


def rss_mb() -> float:
    """Resident set size of this process now, MB (Linux: /proc/self/statm)."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


class Soak:
    """Running checks and figures of one run."""

    def __init__(self, name: str, total: int, bound: float, num_envs: int, max_steps: int, label: str):
        self.name, self.total, self.bound = name, total, bound
        self.progress = ProgressLog(label, total, "steps")
        cached = episode_setup.cache_info().maxsize  # episode set-ups: one per sub-env and episode until full
        episodes = max(WARM_UP_EPISODES, math.ceil(cached / num_envs) + 1)
        self.warm_up = max(WARM_UP * total, episodes * num_envs * max_steps)
        if self.warm_up >= 0.5 * total:
            raise ValueError(f"{name}: {total} steps leave too little after the warm-up ({self.warm_up:.0f} steps)")
        self.steps = 0
        self.failures: list[str] = []
        self.max_abs_obs = 0.0
        self.at_bound = 0
        self.obs_values = 0
        self.reward_min, self.reward_max, self.reward_sum = np.inf, -np.inf, 0.0
        self.contacts = 0
        self.rss: list[tuple[int, float]] = []
        self.baseline_mb: float | None = None
        self.start = time.perf_counter()

    def check(self, obs, reward, info, transitions: int) -> None:
        obs, reward = np.asarray(obs), np.asarray(reward)
        if not (np.isfinite(obs).all() and np.isfinite(reward).all()):
            self.fail(f"non-finite observation or reward at step {self.steps}")
        biggest = float(np.abs(obs).max())
        if biggest > self.bound:
            self.fail(f"observation {biggest} outside [-{self.bound}, {self.bound}] at step {self.steps}")
        self.max_abs_obs = max(self.max_abs_obs, biggest)
        self.at_bound += int(np.count_nonzero(np.abs(obs) >= self.bound))
        self.obs_values += obs.size
        for key in ("bow_accel_g", "rel_bow_motion_m", "heave_m", "pitch_deg", "pressures_pa"):
            if not np.isfinite(info[key]).all():
                self.fail(f"non-finite info {key} at step {self.steps}")
        if transitions:
            self.reward_min = min(self.reward_min, float(reward.min()))
            self.reward_max = max(self.reward_max, float(reward.max()))
            self.reward_sum += float(reward.sum())
            self.contacts += int(np.count_nonzero(info["contact"]))
        self.steps += transitions

    def sample_memory(self) -> None:
        """Also the moment for a progress line (every 1% of the steps)."""
        self.rss.append((self.steps, rss_mb()))
        self.progress.update(self.steps)
        if self.baseline_mb is None and self.steps >= self.warm_up:
            self.baseline_mb = self.rss[-1][1]

    def fail(self, message: str) -> None:
        if len(self.failures) < 10:
            self.failures.append(message)

    def report(self, max_growth_mb: float) -> bool:
        seconds = time.perf_counter() - self.start
        final = self.rss[-1][1]
        after = [mb for steps, mb in self.rss if steps >= self.warm_up]
        growth = max(after) - self.baseline_mb
        if growth > max_growth_mb:
            self.fail(f"memory grew by {growth:.1f} MB after the warm-up (limit {max_growth_mb:g} MB)")
        print(f"{self.name}")
        print(f"  steps               {self.steps:,} in {seconds:.1f} s ({self.steps / seconds:,.0f} steps/s, "
              f"checks included)")
        print(f"  observations        max |obs| {self.max_abs_obs:.3f} (bound {self.bound:g}); "
              f"{self.at_bound / self.obs_values:.2e} of the values at the bound")
        print(f"  reward per step     min {self.reward_min:.3f}, mean {self.reward_sum / self.steps:.4f}, "
              f"max {self.reward_max:.3f}; contact fraction {self.contacts / self.steps:.5f}")
        print(f"  memory (RSS)        {self.rss[0][1]:.1f} MB at the start, {self.baseline_mb:.1f} MB after the "
              f"warm-up ({self.warm_up:,.0f} steps), {final:.1f} MB at the end; largest growth after the warm-up "
              f"{growth:+.1f} MB ({len(after)} samples)")
        print(f"  checks              {'passed' if not self.failures else 'FAILED'}")
        for message in self.failures:
            print(f"    {message}")
        return not self.failures


def soak_vector(env_id: str, num_envs: int, total: int, seed: int) -> Soak:
    envs = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(seed)
    run = Soak(f"vector env {env_id}, {num_envs} sub-envs, random actions", total,
               float(envs.single_observation_space.high.max()), num_envs, envs.unwrapped.max_steps, "soak vector")
    obs, info = envs.reset(seed=seed)
    run.check(obs, np.zeros(num_envs), info, 0)
    run.sample_memory()
    samples = max(total // 100, 1)
    next_sample = samples
    autoreset = False
    while run.steps < total:
        actions = rng.uniform(-1, 1, envs.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = envs.step(actions)
        run.check(obs, reward, info, 0 if autoreset else num_envs)  # an autoreset step is no transition
        autoreset = bool(np.any(terminated | truncated))
        if run.steps >= next_sample:
            run.sample_memory()
            next_sample += samples
    run.sample_memory()
    envs.close()
    return run


def soak_single(env_id: str, total: int, seed: int) -> Soak:
    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    run = Soak(f"single env {env_id} (gymnasium.make), random actions", total,
               float(env.observation_space.high.max()), 1, env.unwrapped.max_steps, "soak single")
    obs, info = env.reset(seed=seed)
    run.sample_memory()
    samples = max(total // 100, 1)
    while run.steps < total:
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        run.check(obs, reward, info, 1)
        if terminated or truncated:
            obs, info = env.reset()
        if run.steps % samples == 0:
            run.sample_memory()
    run.sample_memory()
    env.close()
    return run


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--env-id", default=aalc_gym.ENV_IDS[1], help="env id (default: %(default)s)")
    p.add_argument("--vector-steps", type=float, default=1e7, help="vector env-steps (default: %(default)g)")
    p.add_argument("--num-envs", type=int, default=1024, help="sub-envs of the vector env (default: %(default)s)")
    p.add_argument("--single-steps", type=float, default=1e6, help="single-env steps (default: %(default)g)")
    p.add_argument("--seed", type=int, default=0, help="seed (default: %(default)s)")
    p.add_argument("--max-growth-mb", type=float, default=20.0,
                   help="largest RSS growth after the warm-up, MB (default: %(default)s)")
    args = p.parse_args(argv)
    for name in ("vector_steps", "single_steps"):
        if not 1 <= getattr(args, name) <= 1e10:
            p.error(f"--{name.replace('_', '-')} must be in [1, 1e10], got {getattr(args, name)!r}")
    print(f"aalc-gym soak, load average {', '.join(f'{x:.2f}' for x in os.getloadavg())} at the start\n")
    runs = [soak_vector(args.env_id, args.num_envs, int(args.vector_steps), args.seed),
            soak_single(args.env_id, int(args.single_steps), args.seed)]
    ok = [run.report(args.max_growth_mb) for run in runs]
    print(f"\nload average {', '.join(f'{x:.2f}' for x in os.getloadavg())} at the end")
    sys.exit(0 if all(ok) else 1)


if __name__ == "__main__":
    main()
