"""Sweeps on Ray Tune: one run folder per seed and grid point, failures reported, finished runs kept, on this
machine and on a cluster of two nodes."""

import argparse
import csv
import dataclasses
import json
import logging
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml

from agents.runs.config import DEFAULT_CONFIG, TrainConfig
from agents.runs.run_folder import SWEEP_RESULT_FILE
from agents.training.sweep import SUMMARY_FILE, Trial, apply, grid_item, run_trial, trials

ROOT = Path(__file__).resolve().parents[2]


def test_trials_cover_the_grid_for_every_seed():
    grid = dict([grid_item("gamma=[0.9, 0.95]"), grid_item("env_kwargs.motion_weight=[1, 2]")])
    names = [t.name for t in trials([0, 1], grid)]
    assert len(names) == len(set(names)) == 8
    assert names[:2] == ["gamma=0.9,motion_weight=1/seed_0", "gamma=0.9,motion_weight=1/seed_1"]
    assert [t.name for t in trials([3])] == ["seed_3"]
    with pytest.raises(ValueError, match="distinct"):
        trials([1, 1])


def test_apply_sets_training_and_env_settings():
    config = TrainConfig.from_yaml(DEFAULT_CONFIG)
    trial = Trial("x", 0, (("gamma", 0.9), ("env_kwargs.motion_weight", 1.0), ("net_arch", [32, 32])))
    changed = apply(config, trial.overrides)
    assert changed.gamma == 0.9 and changed.net_arch == (32, 32)
    assert changed.env_kwargs == {**config.env_kwargs, "motion_weight": 1.0}
    assert "motion_weight" not in config.env_kwargs  # the original is untouched


@pytest.mark.parametrize("bad", ["gama=[0.9]", "gamma=0.9", "gamma=[]", "gamma", "env_kwargs.=[1]"])
def test_bad_grid_items_are_refused(bad):
    with pytest.raises(argparse.ArgumentTypeError):
        grid_item(bad)


def train_sweep(out: Path, *args: str) -> subprocess.CompletedProcess:
    config = yaml.safe_load(DEFAULT_CONFIG.read_text())
    config.update(n_steps=128, batch_size=128, n_epochs=1, eval_freq_steps=1024, n_eval_episodes=1,
                  env_kwargs={**config["env_kwargs"], "max_duration_seconds": 5.0})
    (out.parent / "tiny.yaml").write_text(yaml.safe_dump(config))
    return subprocess.run([sys.executable, "train.py", "--config", str(out.parent / "tiny.yaml"), "--timesteps",
                           "2048", "--compare-seconds", "0", "--out", str(out), *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


@pytest.mark.slow  # about 30 s, most of it Ray's start-up
def test_seed_sweep_makes_run_folders_reports_failures_and_resumes(tmp_path):
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "seed_1").write_text("a file where the run folder should go")  # makes seed 1's trial fail
    first = train_sweep(out, "--seeds", "0", "1")
    assert first.returncode == 1, first.stderr
    with open(out / SUMMARY_FILE) as f:
        status = {row["trial"]: (row["status"], row["error"]) for row in csv.DictReader(f)}
    assert status["seed_0"] == ("trained", "")
    assert status["seed_1"][0] == "failed" and "Error" in status["seed_1"][1]
    run = out / "seed_0"
    assert yaml.safe_load((run / "config.yaml").read_text())["seed"] == 0
    assert (run / "policy.safetensors").is_file() and (run / "learning_curve.csv").is_file()
    assert json.loads((run / "status.json").read_text())["status"] == "complete"
    result = json.loads((run / SWEEP_RESULT_FILE).read_text())
    assert result["seed"] == 0 and result["settings"] == {} and 0 < result["final_cost_per_step"]
    model = (run / "policy.safetensors").stat().st_mtime_ns

    (out / "seed_1").unlink()
    again = train_sweep(out, "--seeds", "0", "1")  # the rerun keeps seed 0 and trains seed 1
    assert again.returncode == 0, again.stderr
    with open(out / SUMMARY_FILE) as f:
        assert [(r["trial"], r["status"]) for r in csv.DictReader(f)] == [("seed_0", "kept"), ("seed_1", "trained")]
    assert (run / "policy.safetensors").stat().st_mtime_ns == model
    assert yaml.safe_load((out / "seed_1" / "config.yaml").read_text())["seed"] == 1


def test_an_interrupted_trial_resumes_and_a_stray_folder_restarts(tmp_path):
    """Without Ray: run_trial continues an interrupted trial's run folder, restarts a run killed before it
    saved and keeps a folder that is not a run's, failing that trial."""
    config = TrainConfig.from_yaml(DEFAULT_CONFIG, total_timesteps=256, n_envs=2, n_steps=64, batch_size=64,
                                   n_epochs=1, eval_freq_steps=128, n_eval_episodes=1, checkpoint_freq_steps=10**6,
                                   env_kwargs={"max_duration_seconds": 2.0})
    folder = tmp_path / "seed_0"
    folder.mkdir()
    (folder / "stale.txt").write_text("not a run")
    with pytest.raises(ValueError, match="not a run folder"):
        run_trial(config, Trial("seed_0", 0), tmp_path)
    (folder / "stale.txt").unlink()
    (folder / "status.json").write_text('{"status": "running"}')  # a run killed before any save
    assert run_trial(config, Trial("seed_0", 0), tmp_path)["status"] == "trained"
    (folder / SWEEP_RESULT_FILE).unlink()
    saved = json.loads((folder / "status.json").read_text())
    (folder / "status.json").write_text(json.dumps({**saved, "status": "interrupted"}))
    longer = dataclasses.replace(config, total_timesteps=512)
    assert run_trial(longer, Trial("seed_0", 0), tmp_path)["status"] == "trained"
    done = json.loads((folder / "status.json").read_text())
    assert done["status"] == "complete" and done["timesteps"] == 512
    with open(folder / "learning_curve.csv") as f:
        assert [int(r["timesteps"]) for r in csv.DictReader(f)] == [128, 256, 384, 512]  # continued, not restarted



def test_an_interrupted_off_policy_trial_starts_again():
    """SAC's replay buffer is not saved, so its run cannot continue: a rerun trains the trial afresh."""
    config = TrainConfig.from_yaml(DEFAULT_CONFIG.with_name("sac.yaml"), total_timesteps=200, n_envs=1,
                                   learning_starts=50, eval_freq_steps=100, n_eval_episodes=1,
                                   checkpoint_freq_steps=10**6, env_kwargs={"max_duration_seconds": 2.0})
    with tempfile.TemporaryDirectory() as out:
        folder = Path(out) / "seed_0"
        assert run_trial(config, Trial("seed_0", 0), Path(out))["status"] == "trained"
        (folder / SWEEP_RESULT_FILE).unlink()
        saved = json.loads((folder / "status.json").read_text())
        (folder / "status.json").write_text(json.dumps({**saved, "status": "interrupted", "timesteps": 100}))
        longer = dataclasses.replace(config, total_timesteps=300)
        assert run_trial(longer, Trial("seed_0", 0), Path(out))["status"] == "trained"
        done = json.loads((folder / "status.json").read_text())
        assert done["status"] == "complete" and done["timesteps"] == 300
        with open(folder / "learning_curve.csv") as f:
            assert [int(r["timesteps"]) for r in csv.DictReader(f)] == [100, 200, 300]  # one run, from the start


RAY_NODE = ["--node-ip-address", "127.0.0.1", "--num-cpus", "1", "--object-store-memory", str(100 * 10**6),
            "--disable-usage-stats", "--block"]
"""A node of one CPU on the loopback, reporting nothing to the network; ``--block`` keeps ``ray start`` running
and stops the node when it ends."""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(ready, what: str, seconds: float = 120.0) -> None:
    deadline = time.monotonic() + seconds
    while not ready():
        assert time.monotonic() < deadline, f"no {what} within {seconds:.0f} s"
        time.sleep(0.5)


@pytest.fixture
def two_node_cluster():
    """The address of a Ray cluster of two nodes on this machine, ``ray start --head`` and ``ray start --address``
    as in the README, with this process connected to it; both nodes are stopped at the end, whatever happens."""
    import ray

    ray_cli = Path(sys.executable).with_name("ray")
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")  # short: Ray's socket paths must stay below 108 characters
    port = free_port()
    address = f"127.0.0.1:{port}"
    nodes: list[subprocess.Popen] = []
    try:
        nodes.append(subprocess.Popen([ray_cli, "start", "--head", "--port", str(port), "--include-dashboard", "false",
                                       "--temp-dir", temp, *RAY_NODE], stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL))

        def head_listens() -> bool:
            assert nodes[0].poll() is None, "ray start --head ended"
            with socket.socket() as s:
                return s.connect_ex(("127.0.0.1", port)) == 0

        wait_for(head_listens, "head node")
        nodes.append(subprocess.Popen([ray_cli, "start", "--address", address, *RAY_NODE], stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL))
        ray.init(address=address, log_to_driver=False, logging_level=logging.ERROR)
        wait_for(lambda: sum(n["Alive"] for n in ray.nodes()) == 2, "second node")
        yield address
    finally:
        ray.shutdown()
        for node in nodes:
            node.terminate()
        for node in nodes:
            node.wait(timeout=60)
        shutil.rmtree(temp, ignore_errors=True)


@pytest.mark.slow  # one to two minutes: two nodes start, then each trains a trial
def test_seed_sweep_on_a_two_node_cluster(two_node_cluster, tmp_path):
    """``train.py --seeds 0 1 --ray-address HOST:PORT`` trains both trials into the folder asked for, one on each
    node (a trial takes the one CPU of a node)."""
    import ray
    from ray._private import state  # the public state API needs the dashboard, which this cluster does not run

    out = tmp_path / "sweep"
    done = train_sweep(out, "--seeds", "0", "1", "--ray-address", two_node_cluster)
    assert done.returncode == 0, done.stderr
    with open(out / SUMMARY_FILE) as f:
        assert [(r["trial"], r["status"]) for r in csv.DictReader(f)] == [("seed_0", "trained"), ("seed_1", "trained")]
    for seed in (0, 1):
        run = out / f"seed_{seed}"
        assert json.loads((run / "status.json").read_text())["status"] == "complete"
        assert yaml.safe_load((run / "config.yaml").read_text())["seed"] == seed
        assert json.loads((run / SWEEP_RESULT_FILE).read_text())["seed"] == seed
    nodes = {n["NodeID"] for n in ray.nodes() if n["Alive"]}
    trials_on = [a["Address"]["NodeID"] for a in state.actors().values() if a["ActorClassName"] == "ImplicitFunc"]
    assert len(nodes) == 2 and len(trials_on) == 2 and set(trials_on) == nodes
