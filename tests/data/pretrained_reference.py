"""Write a shipped policy's reference (``pretrained_reference.npz`` by default): observations from rollouts
of the policy and the actions the run folder it was shipped from gives for them (the training run's folder
as train.py wrote it, or an original pickled folder, SB3 ``model.zip`` + ``vecnormalize.pkl``, trusted: it
is unpickled), so that the shipped folder can be checked to act as it did (to float32 rounding:
tests/data/README.md).

    python tests/data/pretrained_reference.py RUN_DIR                 # agents/pretrained
    python tests/data/pretrained_reference.py RUN_DIR pretrained_imitation_ppo_reference.npz
"""

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import aalc_gym
from agents.controllers.policy import SB3Policy


def main(run_dir: str, name: str = "pretrained_reference.npz") -> None:
    policy = SB3Policy.from_run(run_dir, trust_pickle=True)
    env = gym.make(aalc_gym.ENV_IDS[1], **policy.env_kwargs)
    observations, actions = [], []
    for seed in range(4):
        obs, _ = env.reset(seed=seed)
        for _ in range(100):
            action = policy.act(obs, env)
            observations.append(obs)
            actions.append(action)
            obs, *_ = env.step(action)
    # and observations far from the training data, where the normalisation clips
    rng = np.random.default_rng(0)
    for obs in rng.uniform(-10, 10, (100, env.observation_space.shape[0])).astype(np.float32):
        observations.append(obs)
        actions.append(policy.act(obs, env))
    np.savez(Path(__file__).with_name(name), observations=np.array(observations), actions=np.array(actions))


if __name__ == "__main__":
    main(*sys.argv[1:3])
