"""``python train.py`` end to end on a tiny budget: the run folder it writes loads and compares."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

from agents.config import DEFAULT_CONFIG, TrainConfig
from agents.policy import PPOPolicy

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A 512-step run on 2 envs of 5 s episodes with an evaluation every 256 steps, compared over 3 s."""
    tmp = tmp_path_factory.mktemp("train")
    config = yaml.safe_load(DEFAULT_CONFIG.read_text())
    config.update(env_kwargs={**config["env_kwargs"], "max_duration_seconds": 5.0}, n_steps=128, batch_size=64,
                  n_epochs=2, eval_freq_steps=256, n_eval_episodes=1, checkpoint_freq_steps=256)
    (tmp / "tiny.yaml").write_text(yaml.safe_dump(config))
    out = tmp / "run"
    subprocess.run([sys.executable, "train.py", "--config", str(tmp / "tiny.yaml"), "--timesteps", "512",
                    "--n-envs", "2", "--seed", "3", "--out", str(out), "--compare-seconds", "3", "--no-progress"],
                   cwd=ROOT, check=True, capture_output=True, text=True)
    return out


def test_run_folder(run):
    for name in ("config.yaml", "model.zip", "vecnormalize.pkl", "learning_curve.csv", "learning_curve.png",
                 "comparison.md", "comparison.csv", "comparison.json", "reductions.png"):
        assert (run / name).stat().st_size > 0, name
    config = yaml.safe_load((run / "config.yaml").read_text())
    assert config["seed"] == 3 and config["total_timesteps"] == 512 and config["n_envs"] == 2
    with open(run / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["timesteps"]) for r in rows] == [256, 512]
    assert all(float(r["mean_cost_per_step"]) > 0 for r in rows)
    assert list(json.loads((run / "comparison.json").read_text())["conditions"][0]["results"]) == [
        "passive", "lqr", "probe_lqr", "ppo"]


def test_run_loads_and_acts(run):
    policy = PPOPolicy(run)
    env = gym.make("aalc_gym/JeffB-v1")
    obs, _ = env.reset(seed=0)
    policy.reset(env)
    assert np.all(np.abs(policy.act(obs, env)) <= 1)


def test_evaluate_compare_on_the_run(run, tmp_path):
    args = [sys.executable, "evaluate.py", "compare", "--run", str(run), "--condition", "35/1.2/8",
            "--sea-time", "2", "--out"]
    first = subprocess.run([*args, str(tmp_path / "a")], cwd=ROOT, check=True, capture_output=True, text=True)
    subprocess.run([*args, str(tmp_path / "b")], cwd=ROOT, check=True, capture_output=True, text=True)
    assert "35 kn Hs 1.2 m Tp 8 s design" in first.stdout
    assert (tmp_path / "a" / "comparison.json").read_text() == (tmp_path / "b" / "comparison.json").read_text()


def test_config_rejects_unknown_keys(tmp_path):
    (tmp_path / "bad.yaml").write_text("learning_rat: 0.001\n")
    with pytest.raises(ValueError, match="unknown hyperparameter"):
        TrainConfig.from_yaml(tmp_path / "bad.yaml")


def test_config_rejects_bad_values():
    with pytest.raises(ValueError, match="n_envs"):
        TrainConfig(n_envs=0)
    with pytest.raises(ValueError, match="vec_env"):
        TrainConfig(vec_env="ray")
    with pytest.raises(ValueError, match="lr_schedule"):
        TrainConfig(lr_schedule="cosine")


def test_learning_rate_schedules():
    assert TrainConfig(learning_rate=1e-3).learning_rate_schedule() == 1e-3
    linear = TrainConfig(learning_rate=1e-3, lr_schedule="linear").learning_rate_schedule()
    assert linear(1.0) == 1e-3 and linear(0.25) == 2.5e-4
