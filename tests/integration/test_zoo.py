"""rl-zoo3 and sb3-contrib: the shipped hyperparameter files train, and any algorithm's run folder compares."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import aalc_gym
from agents.controllers.classical import classical_controllers
from agents.controllers.policy import SB3Policy
from agents.runs import run_layouts
from agents.runs.run_layouts import algo_from_model, locate

ROOT = Path(__file__).resolve().parents[2]
ZOO = ROOT / "agents" / "zoo"


def zoo_train(algo: str, steps: int, out: Path, *params: str, file: str | None = None) -> Path:
    """A short ``python -m rl_zoo3.train`` with the shipped file (default ``ALGO.yml``); returns the run folder."""
    command = [sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", "aalc_gym/JeffBTrain-v1",
               "--gym-packages", "aalc_gym", "-conf", str(ZOO / (file or f"{algo}.yml")), "-n", str(steps),
               "--num-threads", "1", "--vec-env", "dummy", "--eval-freq", "-1", "-f", str(out), "--seed", "0"]
    if params:
        command += ["-params", *params]
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True, timeout=600)
    (run,) = (out / algo).iterdir()
    return run


@pytest.fixture(scope="module")
def zoo_runs(tmp_path_factory):
    logs = tmp_path_factory.mktemp("logs")
    return {"ppo": zoo_train("ppo", 4096, logs), "sac": zoo_train("sac", 600, logs, "learning_starts:200")}


def test_zoo_files_name_the_ids_and_the_project_gamma():
    for path in sorted(ZOO.glob("*.yml")):
        config = yaml.safe_load(path.read_text())
        assert set(config) <= set(aalc_gym.ENV_IDS), path.name
        for hyper in config.values():
            assert hyper["gamma"] == 0.99 and "normalize" in hyper, path.name
    untuned = {"ppo", "sac", "tqc", "ppo_lstm"}
    assert {p.stem for p in ZOO.glob("*.yml")} == untuned | {f"{algo}_tuned" for algo in (*untuned, "crossq")}


def test_zoo_ppo_matches_the_shipped_settings():
    hyper = yaml.safe_load((ZOO / "ppo.yml").read_text())["aalc_gym/JeffBTrain-v1"]
    shipped = yaml.safe_load((ROOT / "agents" / "pretrained" / "config.yaml").read_text())
    for key in ("n_envs", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range", "ent_coef",
                "vf_coef", "max_grad_norm"):
        assert hyper[key] == shipped[key], key
    assert hyper["n_timesteps"] == shipped["total_timesteps"]


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ppo", "sac", "tqc", "crossq", "ppo_lstm"])
def test_the_tuned_zoo_files_train(algo, tmp_path):
    params = ("learning_starts:200",) if algo in ("sac", "tqc", "crossq") else ()
    run = zoo_train(algo, 2048, tmp_path, *params, file=f"{algo}_tuned.yml")
    assert (run / "aalc_gym-JeffBTrain-v1.zip").stat().st_size > 0


@pytest.mark.slow  # with the next test: about 20 s (the two zoo trainings)
def test_zoo_run_folders_are_located(zoo_runs):
    for algo, run in zoo_runs.items():
        files = locate(run)
        assert (files.layout, files.algo) == ("rl-zoo3", algo)
        assert files.model.name == "aalc_gym-JeffBTrain-v1.zip" and files.stats.name == "vecnormalize.pkl"
    assert locate(zoo_runs["ppo"], algo="A2C").algo == "a2c"  # --algo wins


@pytest.mark.slow
def test_evaluate_compare_opens_zoo_runs(zoo_runs, tmp_path):
    """rl-zoo3's runs are pickles: refused in one line, opened with --trust-pickle."""
    command = [sys.executable, "evaluate.py", "compare", "--run", str(zoo_runs["ppo"]), "--run", str(zoo_runs["sac"]),
               "--condition", "40/0.67/7.5", "--sea-time", "2", "--out", str(tmp_path)]
    refused = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert refused.returncode == 2 and "Traceback" not in refused.stderr
    assert "holds pickles" in refused.stderr.strip().splitlines()[-1] and "--trust-pickle" in refused.stderr
    assert not (tmp_path / "comparison.json").exists()
    subprocess.run([*command, "--trust-pickle"], cwd=ROOT, check=True, capture_output=True, text=True, timeout=600)
    results = json.loads((tmp_path / "comparison.json").read_text())["conditions"][0]["results"]
    names = [f"ppo:{zoo_runs['ppo'].name}", f"sac:{zoo_runs['sac'].name}"]
    classical = [c.name for c in classical_controllers()]
    assert list(results) == ["passive", *classical, *names, "clairvoyant"]
    for name in names:
        assert results[name]["rms_command"] > 0  # the policy acts


@pytest.mark.parametrize("algo", sorted(run_layouts.ALGOS))
def test_algorithm_read_from_the_model_alone(algo, tmp_path):
    env = gym.make("aalc_gym/JeffB-v1")
    cls = run_layouts.algo_class(algo)
    policy = "MlpLstmPolicy" if algo == "ppo_lstm" else "MlpPolicy"
    kwargs = {"learning_starts": 0, "buffer_size": 100} if algo in ("sac", "td3", "ddpg", "tqc", "crossq") else {}
    cls(policy, env, device="cpu", **kwargs).save(tmp_path / "model.zip")
    assert algo_from_model(tmp_path / "model.zip") == algo
    assert locate(tmp_path).algo == algo  # a train.py-style folder without normalisation or config


def test_recurrent_state_carries_over_steps_and_restarts_at_reset():
    from sb3_contrib import RecurrentPPO
    from stable_baselines3 import PPO

    env = gym.make("aalc_gym/JeffB-v1")
    assert not SB3Policy(PPO("MlpPolicy", env, device="cpu").policy).recurrent
    policy = SB3Policy(RecurrentPPO("MlpLstmPolicy", env, device="cpu", seed=0).policy, name="ppo_lstm")
    assert policy.recurrent
    obs, _ = env.reset(seed=0)
    policy.reset(env)
    first, second = policy.act(obs, env), policy.act(obs, env)
    policy.reset(env)
    assert not np.allclose(first, second)  # the LSTM state moved on
    np.testing.assert_array_equal(policy.act(obs, env), first)


def test_bad_run_folders_are_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a run folder"):
        locate(tmp_path)
    (tmp_path / "model.zip").write_bytes(b"not a zip")
    (tmp_path / "config.yaml").write_text("norm_obs: true\n")
    with pytest.raises(FileNotFoundError, match="vecnormalize.pkl is missing"):
        locate(tmp_path)
    (tmp_path / "config.yaml").write_text("norm_obs: false\n")
    with pytest.raises(ValueError, match="not a stable-baselines3 model"):
        locate(tmp_path)
    with pytest.raises(ValueError, match="unknown algorithm 'dqn'"):
        locate(tmp_path, algo="dqn")
