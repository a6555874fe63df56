"""``python train.py`` end to end on a tiny budget: the run folder it writes loads and compares."""

import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

from agents.common.machine import cores, cpu_model
from agents.controllers.classical import classical_controllers
from agents.controllers.policy import SB3Policy
from agents.runs.config import DEFAULT_CONFIG, TrainConfig

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A 512-step run on 2 envs of 5 s episodes with an evaluation every 256 steps, compared over 3 s."""
    tmp = tmp_path_factory.mktemp("train")
    config = yaml.safe_load(DEFAULT_CONFIG.read_text())
    config.update(env_kwargs={**config["env_kwargs"], "max_duration_seconds": 5.0}, n_steps=128, batch_size=64,
                  n_epochs=2, eval_freq_steps=256, n_eval_episodes=1, checkpoint_freq_steps=256)
    (tmp / "tiny.yaml").write_text(yaml.safe_dump(config))
    out = tmp / "run"
    (tmp / "tmp").mkdir()
    done = subprocess.run([sys.executable, "train.py", "--config", str(tmp / "tiny.yaml"), "--timesteps", "512",
                           "--n-envs", "2", "--seed", "3", "--out", str(out), "--compare-seconds", "3",
                           "--no-progress"], cwd=ROOT, check=True, capture_output=True, text=True,
                          env={**os.environ, "TMPDIR": str(tmp / "tmp")})
    (tmp / "stdout.txt").write_text(done.stdout)
    return out


def train(*args, **kwargs):
    return subprocess.run([sys.executable, "train.py", "--no-progress", "--compare-seconds", "0", *map(str, args)],
                          cwd=ROOT, capture_output=True, text=True, **kwargs)


def test_run_folder(run):
    for name in ("config.yaml", "policy.json", "policy.safetensors", "vecnormalize.json", "optimizer.pt",
                 "learning_curve.csv", "learning_curve.png", "comparison.md", "comparison.csv", "comparison.json",
                 "reductions.png"):
        assert (run / name).stat().st_size > 0, name
    assert not list(run.rglob("*.pkl")) and not list(run.rglob("*.zip")) and not list(run.rglob(".*.tmp*"))
    status = json.loads((run / "status.json").read_text())
    assert status["status"] == "complete"
    assert status["cpu"] == cpu_model() != "" and status["cpu_cores"] == cores() >= 1  # what the budget bought
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == ["000000256", "000000512"]
    assert not list((run.parent / "tmp").glob("SB3-*"))  # SB3's logger left no folder in the temp directory
    config = yaml.safe_load((run / "config.yaml").read_text())
    assert config["seed"] == 3 and config["total_timesteps"] == 512 and config["n_envs"] == 2
    with open(run / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["timesteps"]) for r in rows] == [256, 512]
    assert all(float(r["mean_cost_per_step"]) > 0 for r in rows)
    classical = [c.name for c in classical_controllers()]
    assert list(json.loads((run / "comparison.json").read_text())["conditions"][0]["results"]) == [
        "passive", *classical, "ppo", "clairvoyant"]
    assert re.search(r"trained 512 steps in \d+ s \(\d+ steps/s\)", (run.parent / "stdout.txt").read_text())


def test_run_loads_and_acts(run):
    """The folder's policy is the trained one: the last checkpoint's, not the first's."""
    final = SB3Policy.from_run(run)
    with pytest.warns(UserWarning, match="unfinished run"):
        last, first = (SB3Policy.from_run(run / "checkpoints" / name) for name in ("000000512", "000000256"))
    assert final.env_kwargs["history_steps"] > 0  # a checkpoint runs in an env of the run's layout
    assert last.env_kwargs == first.env_kwargs == final.env_kwargs
    env = gym.make("aalc_gym/JeffB-v1", **final.env_kwargs)
    obs, _ = env.reset(seed=0)
    final.reset(env)
    observations = [obs]
    for _ in range(50):
        observations.append(env.step(final.act(observations[-1], env))[0])
    actions = np.array([final.act(o, env) for o in observations])
    np.testing.assert_array_equal(actions, [last.act(o, env) for o in observations])
    assert not np.array_equal(actions, [first.act(o, env) for o in observations])
    assert np.ptp(actions, axis=0).min() > 0  # it responds to the observations


def test_evaluate_compare_on_the_run(run, tmp_path):
    args = [sys.executable, "evaluate.py", "compare", "--run", str(run), "--condition", "35/1.2/8",
            "--sea-time", "2", "--out"]
    first = subprocess.run([*args, str(tmp_path / "a")], cwd=ROOT, check=True, capture_output=True, text=True)
    subprocess.run([*args, str(tmp_path / "b")], cwd=ROOT, check=True, capture_output=True, text=True)
    assert "35 kn Hs 1.2 m Tp 8.00 s design" in first.stdout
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


def test_output_folder_is_never_mixed_or_escaped(run, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "stale.txt").write_text("an older run")
    refused = train("--config", run.parent / "tiny.yaml", "--timesteps", 256, "--out", out)
    assert refused.returncode == 2 and "Traceback" not in refused.stderr
    assert "is not empty: pass --overwrite" in refused.stderr.splitlines()[-1]
    refused = train("--config", run.parent / "tiny.yaml", "--timesteps", 256, "--out", out, "--overwrite")
    assert refused.returncode == 2 and "not a run folder ('stale.txt')" in refused.stderr  # not a run's: kept
    assert (out / "stale.txt").exists()
    (out / "stale.txt").unlink()
    (out / "status.json").write_text('{"status": "running"}')  # a run folder: --overwrite clears it
    outside = tmp_path / "outside"
    outside.mkdir()
    (out / "checkpoints").symlink_to(outside)
    refused = train("--config", run.parent / "tiny.yaml", "--timesteps", 256, "--out", out, "--overwrite")
    assert refused.returncode == 0, refused.stderr  # --overwrite removes the link itself, never its target
    assert not (out / "checkpoints").is_symlink()
    assert not list(outside.iterdir())
    (out / "evaluations.npz").unlink()
    (out / "evaluations.npz").symlink_to(outside / "victim.npz")
    refused = train("--out", out, "--resume", "--timesteps", 512)
    assert refused.returncode == 2 and "symbolic links that lead out of it" in refused.stderr
    assert not list(outside.iterdir())


def interrupted_run(run, out, signum):
    """Start a long tiny-config run into ``out``, send ``signum`` once it is training; its stderr and status."""
    proc = subprocess.Popen([sys.executable, "train.py", "--config", run.parent / "tiny.yaml",
                             "--timesteps", str(10**6), "--out", str(out), "--no-progress", "--compare-seconds", "0"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not ((out / "status.json").exists() and (out / "evaluations.npz").exists()):  # training is under way
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.1)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    return stderr, json.loads((out / "status.json").read_text())


def test_sigterm_saves_the_run_marked_interrupted(run, tmp_path):
    stderr, saved = interrupted_run(run, tmp_path / "run", signal.SIGTERM)
    assert "SIGTERM" in stderr and saved["status"] == "interrupted" and 256 <= saved["timesteps"] < 10**6
    with pytest.warns(UserWarning, match="interrupted after"):
        SB3Policy.from_run(tmp_path / "run")


def test_interrupted_run_opens_and_resumes(run, tmp_path):
    """SIGINT saves the run marked interrupted; compare opens it; --resume completes it."""
    out = tmp_path / "run"
    stderr, saved = interrupted_run(run, out, signal.SIGINT)
    status = out / "status.json"
    assert saved["status"] == "interrupted" and 256 <= saved["timesteps"] < 10**6
    assert "continue with: python train.py --resume" in stderr
    compared = subprocess.run([sys.executable, "evaluate.py", "compare", "--run", str(out), "--condition", "35/1.2/8",
                               "--sea-time", "1", "--out", str(tmp_path / "cmp")], cwd=ROOT, capture_output=True,
                              text=True, check=True)
    assert "unfinished run (interrupted after" in compared.stderr and "| ppo |" in compared.stdout
    resumed = train("--resume", "--out", out, "--timesteps", saved["timesteps"] + 512)
    assert resumed.returncode == 0, resumed.stderr
    done = json.loads(status.read_text())
    assert done["status"] == "complete" and done["timesteps"] >= saved["timesteps"] + 512
    with open(out / "learning_curve.csv") as f:
        steps = [int(r["timesteps"]) for r in csv.DictReader(f)]
    assert steps == list(range(256, steps[-1] + 1, 256)) and steps[-1] >= saved["timesteps"] + 512
    again = train("--resume", "--out", out)
    assert again.returncode == 2 and "already" in again.stderr


def test_a_run_killed_without_saving_resumes_from_its_last_checkpoint(run, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(run, out)
    (out / "status.json").write_text(json.dumps({"status": "running", "timesteps": 700, "total_timesteps": 1024}))
    (out / "optimizer.pt").unlink()  # as if killed (SIGKILL, power cut) before the final save
    resumed = train("--resume", "--out", out, "--timesteps", 1024)
    assert resumed.returncode == 0, resumed.stderr
    done = json.loads((out / "status.json").read_text())
    assert done["status"] == "complete" and done["timesteps"] == 1024
    with open(out / "learning_curve.csv") as f:
        assert [int(r["timesteps"]) for r in csv.DictReader(f)] == [256, 512, 768, 1024]
