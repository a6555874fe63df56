"""The run folder format: opening a folder never unpickles, poisoned pickles are refused without running their
payload, trusted pickled folders load and convert, the shipped policy acts as the pickled original did."""

import base64
import json
import os
import pickle
import shlex
import subprocess
import sys
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import aalc_gym
from agents.controllers.policy import PRETRAINED_DIR, PRETRAINED_IMITATION_PPO_DIR, SB3Policy
from agents.runs import run_folder
from agents.runs.run_folder import PickledRunError, convert_pickled_run, load_run, save_run
from tests.references import assert_float32_close

ROOT = Path(__file__).resolve().parents[2]


class Payload:
    """Unpickling it runs a shell command that creates ``marker``."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {shlex.quote(str(self.marker))}",)


def tiny_model(algorithm=PPO, norm_obs=True, **kwargs):
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(aalc_gym.ENV_IDS[0], max_duration_seconds=1.0)]),
                        norm_obs=norm_obs)
    extra = {"n_steps": 16, "batch_size": 16} if algorithm is PPO else {"learning_starts": 8, "buffer_size": 64}
    policy_kwargs = {"net_arch": [8], **kwargs.pop("policy_kwargs", {})}
    model = algorithm("MlpPolicy", venv, seed=0, policy_kwargs=policy_kwargs, **extra, **kwargs)
    model.learn(32)
    return model, venv


@pytest.fixture(scope="module")
def pickled_run(tmp_path_factory):
    """A genuine SB3 run folder of pickles (model.zip, vecnormalize.pkl), as the old train.py wrote it."""
    folder = tmp_path_factory.mktemp("pickled")
    model, venv = tiny_model()
    model.save(folder / "model.zip")
    venv.save(folder / "vecnormalize.pkl")
    return folder


def poisoned_stats(folder: Path, marker: Path) -> Path:
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(Payload(marker)))
    return folder


def poisoned_model(source: Path, folder: Path, marker: Path) -> Path:
    """``source``'s model.zip with a pickled observation space in its data entry that runs the payload."""
    with zipfile.ZipFile(source / "model.zip") as zin, zipfile.ZipFile(folder / "model.zip", "w") as zout:
        for item in zin.infolist():
            content = zin.read(item)
            if item.filename == "data":
                data = json.loads(content)
                data["observation_space"][":serialized:"] = base64.b64encode(pickle.dumps(Payload(marker))).decode()
                content = json.dumps(data).encode()
            zout.writestr(item, content)
    return folder


@pytest.mark.parametrize("poison", ["stats", "model"])
def test_poisoned_folders_are_refused_without_running_the_payload(poison, pickled_run, tmp_path):
    marker = tmp_path / "payload-ran"
    folder = tmp_path / "run"
    folder.mkdir()
    if poison == "stats":
        (folder / "model.zip").write_bytes((pickled_run / "model.zip").read_bytes())
        poisoned_stats(folder, marker)
    else:
        (folder / "vecnormalize.pkl").write_bytes((pickled_run / "vecnormalize.pkl").read_bytes())
        poisoned_model(pickled_run, folder, marker)
    with pytest.raises(PickledRunError, match=r"holds pickles.*--trust-pickle"):
        load_run(folder)
    run = subprocess.run([sys.executable, "evaluate.py", "compare", "--run", str(folder), "--sea-time", "1",
                          "--out", str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 2 and "refused" in run.stderr and "Traceback" not in run.stderr
    assert not marker.exists()
    assert not (tmp_path / "out").exists()
    # the poison is real: trusting the folder runs it
    with pytest.raises(Exception):  # noqa: B017  (the payload's return value is no model nor VecNormalize)
        load_run(folder, trust_pickle=True)
    assert marker.exists()


def test_pickles_beside_a_safe_folder_are_never_opened(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    for path in PRETRAINED_DIR.iterdir():
        (folder / path.name).write_bytes(path.read_bytes())
    marker = tmp_path / "payload-ran"
    poisoned_stats(folder, marker)
    (folder / "model.zip").write_bytes(pickle.dumps(Payload(marker)))
    SB3Policy.from_run(folder, trust_pickle=True)
    assert not marker.exists()


@pytest.mark.parametrize("folder, reference", [
    (PRETRAINED_DIR, "pretrained_reference.npz"),
    (PRETRAINED_IMITATION_PPO_DIR, "pretrained_imitation_ppo_reference.npz")])
def test_shipped_policy_loads_without_unpickling_and_acts_as_its_run(folder, reference, monkeypatch):
    """The reference actions come from the run folder it was shipped from, on another machine
    (tests/data/README.md): they are met to float32 rounding."""
    def refuse(*args, **kwargs):
        raise AssertionError("unpickled")

    class Refused(pickle.Unpickler):  # a class, which modules imported on the way (torch._dynamo) subclass
        __init__ = refuse

    for name in ("load", "loads"):
        monkeypatch.setattr(pickle, name, refuse)
    monkeypatch.setattr(pickle, "Unpickler", Refused)
    monkeypatch.setattr(torch, "load", refuse)
    policy = SB3Policy.from_run(folder)
    assert not any(folder.glob("*.pkl")) and not any(folder.glob("*.zip"))
    reference = np.load(ROOT / "tests" / "data" / reference)
    env = gym.make(aalc_gym.ENV_IDS[1], **policy.env_kwargs)
    actions = np.array([policy.act(obs, env) for obs in reference["observations"]])
    assert_float32_close(actions, reference["actions"])
    assert np.abs(actions).max() > 0.5  # a policy that acts, not a constant


def test_the_reference_actions_are_met_to_float32_rounding_only():
    reference = np.load(ROOT / "tests" / "data" / "pretrained_reference.npz")["actions"]
    assert_float32_close(reference * np.float32(1 + 1e-6), reference)
    changed = reference.copy()
    changed[123, 1] += 1e-3
    with pytest.raises(AssertionError):
        assert_float32_close(changed, reference)


def test_trusted_pickled_folder_loads_and_converts_to_identical_actions(pickled_run, tmp_path):
    """All three act in this process, on this machine: their actions are equal, not close."""
    legacy = SB3Policy.from_run(pickled_run, trust_pickle=True)
    convert_pickled_run(pickled_run, tmp_path / "safe")
    assert {p.name for p in (tmp_path / "safe").iterdir()} == {"policy.json", "policy.safetensors",
                                                               "vecnormalize.json"}
    safe = SB3Policy.from_run(tmp_path / "safe")
    model = PPO.load(pickled_run / "model.zip", device="cpu")
    stats = VecNormalize.load(pickled_run / "vecnormalize.pkl", DummyVecEnv([lambda: gym.make(aalc_gym.ENV_IDS[0])]))
    env = gym.make(aalc_gym.ENV_IDS[0])
    rng = np.random.default_rng(1)
    for obs in rng.uniform(-10, 10, (50,) + env.observation_space.shape).astype(np.float32):
        expected, _ = model.predict(stats.normalize_obs(obs), deterministic=True)
        np.testing.assert_array_equal(legacy.act(obs, env), np.clip(expected, -1, 1))
        np.testing.assert_array_equal(safe.act(obs, env), legacy.act(obs, env))


@pytest.mark.parametrize("algorithm", [PPO, SAC])
def test_round_trip_of_any_sb3_algorithm(algorithm, tmp_path):
    """The saved and the trained policy act in this process: equal actions."""
    model, venv = tiny_model(algorithm)
    save_run(tmp_path, model, venv, "complete", total_timesteps=32)
    run = load_run(tmp_path)
    assert run.algorithm == algorithm.__name__ and type(run.policy) is type(model.policy)
    assert run.status == {"status": "complete", "timesteps": model.num_timesteps, "total_timesteps": 32}
    obs = np.random.default_rng(0).normal(size=(20,) + venv.observation_space.shape).astype(np.float32)
    np.testing.assert_array_equal(run.normalization.normalize_obs(obs), venv.normalize_obs(obs))
    for o in run.normalization.normalize_obs(obs):
        np.testing.assert_array_equal(run.policy.predict(o, deterministic=True)[0],
                                      model.predict(o, deterministic=True)[0])


@pytest.mark.parametrize("activation", [torch.nn.Tanh, torch.nn.ReLU, torch.nn.ELU])
def test_the_plain_actor_gives_the_module_calls_floats(activation):
    """A PPO actor of Linear, Tanh and ReLU modules runs as their functional calls, with the floats of the module
    path (this process: equal); another activation (ELU) keeps the module path, and acts as SB3's predict."""
    from agents.controllers.policy import deterministic_forward, plain_actor

    model, venv = tiny_model(policy_kwargs={"net_arch": [8, 8], "activation_fn": activation})
    policy = model.policy
    policy.set_training_mode(False)
    obs = torch.as_tensor(np.random.default_rng(2).normal(size=(30,) + venv.observation_space.shape),
                          dtype=torch.float32)
    assert (plain_actor(policy) is None) == (activation is torch.nn.ELU)
    with torch.no_grad():
        for row in obs:
            expected = policy.action_net(policy.mlp_extractor.forward_actor(policy.extract_features(row[None])))
            np.testing.assert_array_equal(deterministic_forward(policy)(row[None]), expected)
    actions = SB3Policy(policy, name="tiny").predict(obs.numpy())
    expected = [model.predict(row, deterministic=True)[0] for row in obs.numpy()]
    np.testing.assert_array_equal(actions, np.clip(expected, -1, 1))


def test_round_trip_of_a_run_normalising_only_its_rewards(tmp_path):
    """VecNormalize(norm_obs=False) keeps no observation statistics: the policy takes raw observations and
    the saved return statistics set a resumed run's."""
    model, venv = tiny_model(norm_obs=False)
    save_run(tmp_path, model, venv, "complete", total_timesteps=32)
    assert load_run(tmp_path).normalization is None
    fresh = VecNormalize(DummyVecEnv([lambda: gym.make(aalc_gym.ENV_IDS[0], max_duration_seconds=1.0)]),
                         norm_obs=False)
    run_folder.load_normalization(tmp_path / run_folder.STATS_FILE).apply_to(fresh)
    assert fresh.ret_rms.var == pytest.approx(venv.ret_rms.var) and fresh.ret_rms.count == venv.ret_rms.count
    assert venv.ret_rms.count > 1  # the statistics compared are learned ones, not the defaults


def test_an_interrupted_run_opens_with_a_warning(tmp_path):
    model, venv = tiny_model()
    save_run(tmp_path, model, venv, "interrupted", total_timesteps=1000)
    with pytest.warns(UserWarning, match=r"unfinished run \(interrupted after 32 of 1000 steps\)"):
        SB3Policy.from_run(tmp_path)


def test_saves_are_atomic(tmp_path, monkeypatch):
    """A save that fails half-way leaves the previous file, not a truncated one."""
    model, venv = tiny_model()
    save_run(tmp_path, model, venv, "complete")
    before = (tmp_path / "policy.safetensors").read_bytes()

    def broken(module, filename, *args, **kwargs):
        Path(filename).write_bytes(b"half")
        raise OSError("disk full")

    monkeypatch.setattr(run_folder.safetensors.torch, "save_model", broken)
    with pytest.raises(OSError, match="disk full"):
        save_run(tmp_path, model, venv, "complete")
    assert (tmp_path / "policy.safetensors").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["optimizer.pt", "policy.json", "policy.safetensors", "status.json", "vecnormalize.json"])
