"""``train.py`` for each algorithm on a tiny budget: the run folder opens without pickles, acts as the trained
model does and compares; a budget of wall time stops a run, saved complete."""

import csv
import json
import math

import gymnasium as gym
import numpy as np
import pytest
import yaml

from agents.cli import evaluate
from agents.cli import train as train_cli
from agents.controllers.policy import SB3Policy
from agents.runs.config import ALGO_FIELDS, ALGOS, ON_POLICY, TrainConfig, config_path
from agents.training import train as training


def tiny(algo: str, **fields) -> dict:
    """The shipped configuration of ``algo`` on 2 envs of 5 s episodes, 256 steps, small batches."""
    data = yaml.safe_load(config_path(algo).read_text())
    data.update(env_kwargs={**data["env_kwargs"], "max_duration_seconds": 5.0}, n_envs=2, total_timesteps=256,
                batch_size=64, eval_freq_steps=128, n_eval_episodes=1, checkpoint_freq_steps=256)
    data.update({"n_steps": 64, "n_epochs": 2} if algo in ON_POLICY else {"learning_starts": 64, "buffer_size": 1000})
    return {**data, **fields}


def test_shipped_configurations_name_their_algorithm_and_take_its_fields_only():
    for algo in ALGOS:
        data = yaml.safe_load(config_path(algo).read_text())
        assert data["algo"] == algo and set(data) <= set(ALGO_FIELDS[algo])
        config = TrainConfig.from_mapping(data, algo)
        assert set(config.to_dict()) == set(ALGO_FIELDS[algo])
        assert config.policy_class() in config.algorithm_class().policy_aliases.values()


@pytest.mark.parametrize("algo", sorted(ALGOS))
def test_each_algorithm_trains_into_a_run_folder_that_acts_as_the_model(algo, tmp_path, monkeypatch):
    saved = {}
    save_run = training.run_folder.save_run

    def keep_final(folder, model, venv, status, **kwargs):  # the model as train() saves it at the end
        if status == "complete":
            saved.update(model=model, venv=venv)
        save_run(folder, model, venv, status, **kwargs)

    monkeypatch.setattr(training.run_folder, "save_run", keep_final)
    out = training.train(TrainConfig.from_mapping(tiny(algo), algo), 0, tmp_path / "run", progress=False)
    status = json.loads((out / "status.json").read_text())
    assert status["status"] == "complete" and status["timesteps"] == 256 and "stopped_by" not in status
    assert len(status["loadavg_start"]) == len(status["loadavg_end"]) == 3 and status["train_seconds"] > 0
    assert not list(out.rglob("*.pkl")) and not list(out.rglob("*.zip"))
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == ["000000256"]

    policy = SB3Policy.from_run(out)
    assert policy.algorithm == ALGOS[algo] and policy.recurrent == (algo == "ppo_lstm")
    model, venv = saved["model"], saved["venv"]
    env = gym.make("aalc_gym/JeffB-v1", **policy.env_kwargs)
    obs, _ = env.reset(seed=1)
    policy.reset(env)
    state, start = None, np.array([True])
    for _ in range(20):
        action = policy.act(obs, env)
        expected, state = model.predict(venv.normalize_obs(obs[None]), state=state, episode_start=start,
                                        deterministic=True)
        np.testing.assert_allclose(action, np.clip(expected[0], -1, 1), rtol=0, atol=1e-6)
        start = np.array([False])
        obs = env.step(action)[0]

    evaluate.main(["compare", "--run", str(out), "--condition", "35/1.2/8", "--sea-time", "2",
                   "--out", str(tmp_path / "compare")])
    results = json.loads((tmp_path / "compare" / "comparison.json").read_text())["conditions"][0]["results"]
    assert results[algo]["rms_command"] > 0  # named after its algorithm, and it acts


def test_a_time_budget_stops_the_run_complete(tmp_path, capsys):
    (tmp_path / "sac.yaml").write_text(yaml.safe_dump(tiny("sac", checkpoint_freq_steps=10**6, eval_freq_steps=16)))
    out = tmp_path / "run"
    train_cli.main(["--config", str(tmp_path / "sac.yaml"), "--timesteps", str(10**8), "--time-budget", "2",
                    "--out", str(out), "--no-progress", "--compare-seconds", "0"])
    status = json.loads((out / "status.json").read_text())
    assert status["status"] == "complete" and status["stopped_by"] == "time_budget"
    assert status["time_budget_s"] == 2.0 and status["train_seconds"] >= 2.0  # stops once the clock reads 2 s
    assert 0 < status["timesteps"] < 10**8 == status["total_timesteps"]
    assert f"trained {status['timesteps']} steps" in capsys.readouterr().out
    with open(out / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    seconds = [float(r["train_seconds"]) for r in rows]
    assert rows and seconds == sorted(seconds) and all(0 <= s <= status["train_seconds"] for s in seconds)
    assert [int(r["timesteps"]) for r in rows] == list(range(16, 16 * len(rows) + 1, 16))


def test_a_resumed_run_counts_its_sessions_against_the_budget(tmp_path):
    config = TrainConfig.from_mapping(tiny("ppo", total_timesteps=128, checkpoint_freq_steps=128), "ppo")
    out = training.train(config, 0, tmp_path / "run", progress=False)
    status = json.loads((out / "status.json").read_text())
    # the first session as if it had taken 2 s at least: its seconds are rounded to 0.1 s, and 128 steps can
    # take less than 0.05 s, which leaves no budget below it
    first = status["train_seconds"] = max(status["train_seconds"], 2.0)
    (out / "status.json").write_text(json.dumps(status))
    longer = TrainConfig.from_mapping({**config.to_dict(), "total_timesteps": 10**5}, "ppo")
    with pytest.raises(ValueError, match="--time-budget above"):
        training.train(longer, 0, out, progress=False, resume=True, time_budget_s=first / 2)
    training.train(longer, 0, out, progress=False, resume=True, time_budget_s=first + 1.0)
    status = json.loads((out / "status.json").read_text())
    assert status["stopped_by"] == "time_budget" and status["train_seconds"] >= first + 1.0
    assert 128 < status["timesteps"] < 10**5


def test_off_policy_runs_refuse_resume_and_init_from(tmp_path):
    config = TrainConfig.from_mapping(tiny("sac"), "sac")
    with pytest.raises(ValueError, match="replay buffer is not saved"):
        training.train(config, 0, tmp_path / "run", resume=True)
    with pytest.raises(ValueError, match="--init-from starts PPO"):
        training.train(config, 0, tmp_path / "run", init_from=tmp_path)
    assert not (tmp_path / "run").exists()


def test_evaluations_without_seconds_still_make_a_curve(tmp_path):
    np.savez(tmp_path / "evaluations.npz", timesteps=[100, 200], results=[[-50.0], [-40.0]], ep_lengths=[[100], [100]])
    training.write_learning_curve(tmp_path, 100)
    with open(tmp_path / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["train_seconds"] for r in rows] == ["", ""]
    assert [float(r["mean_cost_per_step"]) for r in rows] == [0.5, 0.4]
    assert not math.isnan(float(rows[0]["std_cost_per_step"]))
