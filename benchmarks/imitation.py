"""Does the policy's observation hold what the probe LQR needs? A linear map of it, fitted to the probe LQR.

    python benchmarks/imitation.py                     # history_steps 10 (the shipped layout), 600 s per row
    python benchmarks/imitation.py --history-steps 0 --sea-time 120

The probe LQR acts on the full state, the bow probe's last 1.5 s and the sea's Hs and Tp. For each Table 2
condition the probe LQR drives the craft for ``--fit-episodes`` 60-s episodes (seeds from 500, apart from the
comparison's) while the observation a learned policy gets (the env made with ``--history-steps``) and the
probe LQR's command before clipping are recorded. Least squares then fits u = clip(W [obs, 1]) twice: one W
per condition (``linear_row``) and one W for the five conditions pooled (``linear_pooled``, which knows
neither the sea nor the loading). Each is compared, on the comparison's seeds, with the probe LQR and the
passive craft; the table gives the cost (minus the env's default reward per step, passive = 1) and the
cost relative to the probe LQR's. Deterministic.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

from agents.common.progress import ProgressLog
from agents.controllers.controller import Controller, Passive
from agents.controllers.lqr import ProbeLQR
from agents.evaluation.comparison import compare
from agents.evaluation.rollouts import ENV_ID, EPISODE_S, Condition, table2_conditions
from agents.training.imitation import labelled_episode

FIT_SEED = 500


class LinearPolicy(Controller):
    """u = clip(W [obs, 1]) on the observation of an env with ``history_steps``."""

    def __init__(self, weights: np.ndarray, name: str, history_steps: int):
        self.weights, self.name, self.env_kwargs = weights, name, {"history_steps": history_steps}

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        return np.clip(np.append(obs, 1.0) @ self.weights, -1.0, 1.0).astype(np.float32)


def probe_records(condition: Condition, history_steps: int, episodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Observations (steps, n_obs) and the probe LQR's unclipped commands (steps, n) with the probe LQR driving."""
    env = gym.make(ENV_ID, max_duration_seconds=EPISODE_S, history_steps=history_steps)
    teacher, observations, commands = ProbeLQR(), [], []
    for seed in range(FIT_SEED, FIT_SEED + episodes):
        seen, labels = labelled_episode(env, teacher, seed, condition.reset_options, label=teacher.law)
        observations += seen
        commands += labels
    env.close()
    return np.array(observations, float), np.array(commands)


def fit(observations: np.ndarray, commands: np.ndarray) -> np.ndarray:
    design = np.hstack([observations, np.ones((len(observations), 1))])
    return np.linalg.lstsq(design, commands, rcond=None)[0]


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--history-steps", type=int, default=10, help="sensor history of the observation (default: 10)")
    p.add_argument("--fit-episodes", type=int, default=20, help="60-s episodes per condition to fit on (default: 20)")
    p.add_argument("--sea-time", type=float, default=600.0, help="comparison sea time per condition, s (default: 600)")
    args = p.parse_args(argv)
    if args.fit_episodes < 1:
        p.error(f"--fit-episodes must be >= 1, got {args.fit_episodes}")
    conditions = table2_conditions()
    progress = ProgressLog("probe records", len(conditions), "conditions")
    records = {}
    for c in conditions:
        records[c.row] = probe_records(c, args.history_steps, args.fit_episodes)
        progress.advance(note=f"row {c.row}", force=True)
    pooled = fit(np.vstack([o for o, _ in records.values()]), np.vstack([u for _, u in records.values()]))
    print(f"Linear maps of the observation (history_steps {args.history_steps}) fitted to the probe LQR's commands "
          f"({args.fit_episodes} x 60 s per condition); {args.sea_time:g} s of held-out sea per condition.\n")
    print("| Row | Condition | probe_lqr cost | linear_row cost (vs probe) | linear_pooled cost (vs probe) |")
    print("|---|---|---|---|---|")
    for c in conditions:
        controllers = [Passive(), ProbeLQR(), LinearPolicy(fit(*records[c.row]), "linear_row", args.history_steps),
                       LinearPolicy(pooled, "linear_pooled", args.history_steps)]
        result = compare(controllers, [c], args.sea_time, progress=True).results[0]
        probe = result["probe_lqr"]["cost"]
        cells = [f"{result[n]['cost']:.3f} ({100 * (result[n]['cost'] / probe - 1):+.1f}%)"
                 for n in ("linear_row", "linear_pooled")]
        print(f"| {c.row} | {c.label} | {probe:.3f} | {cells[0]} | {cells[1]} |", flush=True)


if __name__ == "__main__":
    main()
