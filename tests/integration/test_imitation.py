"""Imitation of the probe LQR (agents.training.imitation) and PPO started from its policy (train --init-from)."""

import json

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml

from agents.controllers.lqr import ProbeLQR
from agents.controllers.mpc import ProbeMPC
from agents.controllers.policy import SB3Policy
from agents.evaluation.comparison import default_controllers
from agents.runs.config import DEFAULT_CONFIG, TrainConfig
from agents.runs.run_folder import load_run
from agents.training.imitation import imitate, teacher_for
from agents.training.train import train


def tiny_config(**fields) -> TrainConfig:
    data = yaml.safe_load(DEFAULT_CONFIG.read_text())
    data.update(env_kwargs={**data["env_kwargs"], "max_duration_seconds": 5.0}, n_envs=2, n_steps=64,
                batch_size=64, n_epochs=2, eval_freq_steps=10**6, checkpoint_freq_steps=10**6, **fields)
    return TrainConfig.from_mapping(data, "tiny")


@pytest.fixture(scope="module")
def imitated(tmp_path_factory):
    return imitate(tiny_config(), 0, tmp_path_factory.mktemp("imitation") / "run", rounds=2, episodes=4,
                   epochs=10, progress=False)


def test_imitation_folder_opens_safely_and_is_named_for_its_method(imitated):
    log = json.loads((imitated / "imitation.json").read_text())
    assert log["teacher"] == "probe_lqr" and [r["samples"] for r in log["log"]] == [400, 800]
    assert load_run(imitated).status["status"] == "complete"
    assert [c.name for c in default_controllers([imitated])][-2] == "imitation"  # the learned entry, before the bound


def test_the_teacher_is_a_classical_design_of_the_configurations_plant(tmp_path):
    slow = TrainConfig.from_yaml(DEFAULT_CONFIG.with_name("valve_slow.yaml"))
    assert slow.plant() == "valve_slow" and tiny_config().plant() == "ideal"
    mpc = teacher_for(slow, "probe_mpc")
    assert isinstance(mpc, ProbeMPC) and teacher_for(slow, "rate_probe_lqr").rate_weight == 0.3  # slow's weights
    with pytest.raises(ValueError, match="classical design of plant 'valve_slow' .*probe_mpc.*, got 'pid'"):
        imitate(slow, 0, tmp_path / "run", teacher="pid")
    assert not (tmp_path / "run").exists()  # refused before the folder is made


def test_student_follows_the_teacher_on_new_episodes(imitated):
    """On episodes it was not fitted on, the student's commands explain most of the teacher's variance."""
    student = SB3Policy.from_run(imitated)
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=5.0, **student.env_kwargs)
    teacher, pairs = ProbeLQR(), []
    for seed in (11, 12):
        obs, _ = env.reset(seed=seed)
        teacher.reset(env)
        student.reset(env)
        for _ in range(100):
            u, a = teacher.act(obs, env), student.act(obs, env)
            pairs.append((u, a))
            obs = env.step(u)[0]
    u, a = (np.array(x) for x in zip(*pairs, strict=True))
    explained = 1 - ((u - a) ** 2).sum() / ((u - u.mean(0)) ** 2).sum()
    assert explained > 0.6, explained  # a zero command explains none (0), the teacher all (1)


def test_imitation_is_reproducible(imitated, tmp_path):
    again = imitate(tiny_config(), 0, tmp_path / "again", rounds=2, episodes=4, epochs=10, progress=False)
    assert (again / "policy.safetensors").read_bytes() == (imitated / "policy.safetensors").read_bytes()


def actor_and_critic(folder):
    policy = load_run(folder).policy
    obs = torch.as_tensor(np.random.default_rng(0).normal(size=(32,) + policy.observation_space.shape),
                          dtype=torch.float32)
    with torch.no_grad():
        return policy.get_distribution(obs).distribution.mean.numpy(), policy.predict_values(obs).numpy()


@pytest.mark.parametrize("warmup", [0, 10**6])
def test_ppo_starts_from_the_imitated_policy(imitated, warmup, tmp_path):
    """With --init-from the run starts at the imitated actor; during the critic warm-up only the critic learns."""
    out = train(tiny_config(total_timesteps=256, critic_warmup_steps=warmup), 0, tmp_path / "ppo", progress=False,
                init_from=imitated)
    (actor0, critic0), (actor1, critic1) = actor_and_critic(imitated), actor_and_critic(out)
    assert not np.allclose(critic0, critic1)
    assert np.array_equal(actor0, actor1) == bool(warmup)
    assert json.loads((out / "status.json").read_text())["init_from"] == str(imitated)
    stats = load_run(out).normalization
    np.testing.assert_array_equal(stats.obs_mean, load_run(imitated).normalization.obs_mean)  # kept fixed


def test_init_from_a_policy_of_another_layout_is_refused(imitated, tmp_path):
    config = tiny_config()
    other = TrainConfig.from_mapping({**config.to_dict(), "env_kwargs": {**config.env_kwargs, "history_steps": 3}},
                                     "other")
    with pytest.raises(ValueError, match=r"--init-from .*observations \(29,\).*\(15,\)"):
        train(other, 0, tmp_path / "ppo", progress=False, init_from=imitated)
    with pytest.raises(ValueError, match="network differs"):
        train(tiny_config(net_arch=[16]), 0, tmp_path / "ppo2", progress=False, init_from=imitated)


def test_a_resumed_run_of_an_imitated_policy_keeps_its_statistics_and_record(imitated, tmp_path):
    """Resuming a run started from another policy keeps that policy's observation statistics fixed and the
    run's ``init_from`` record, so a later resume does too."""
    out = train(tiny_config(total_timesteps=256), 0, tmp_path / "ppo", progress=False, init_from=imitated)
    for total in (512, 768):
        config = TrainConfig.from_mapping({**tiny_config().to_dict(), "total_timesteps": total}, "resumed")
        train(config, 0, out, progress=False, resume=True)
        status = json.loads((out / "status.json").read_text())
        assert status["init_from"] == str(imitated) and status["timesteps"] >= total
        np.testing.assert_array_equal(load_run(out).normalization.obs_mean,
                                      load_run(imitated).normalization.obs_mean)


def test_finetune_configuration_is_the_default_but_for_its_marked_settings():
    """agents/finetune.yaml continues a policy of agents/ppo.yaml: the env, network and rollouts stay the same."""
    default = TrainConfig.from_yaml(DEFAULT_CONFIG).to_dict()
    finetune = TrainConfig.from_yaml(DEFAULT_CONFIG.with_name("finetune.yaml")).to_dict()
    changed = {k for k in default if default[k] != finetune[k]}
    assert changed == {"total_timesteps", "learning_rate", "log_std_init", "critic_warmup_steps"}


def test_the_command_imitates_on_the_env_id_it_is_given(tmp_path, capsys):
    """``--env-id`` replaces the configuration's id: the folder's configuration names it and the teacher is a
    design of that id's plant; an unknown id is refused with one line before any folder is made."""
    from agents.training.imitation import main

    out = tmp_path / "valve"
    main(["--env-id", "aalc_gym/JeffBValveRandom-v1", "--teacher", "rate_probe_lqr", "--rounds", "1",
          "--episodes", "1", "--epochs", "1", "--out", str(out), "--compare-seconds", "0"])
    recorded = yaml.safe_load((out / "config.yaml").read_text())
    assert recorded.pop("seed") == 0 and recorded["env_id"] == "aalc_gym/JeffBValveRandom-v1"
    assert TrainConfig.from_mapping(recorded, "recorded").plant() == "valve"
    assert json.loads((out / "imitation.json").read_text())["teacher"] == "rate_probe_lqr"
    with pytest.raises(SystemExit):
        main(["--env-id", "aalc_gym/NoSuch-v1", "--out", str(tmp_path / "bad")])
    assert "NoSuch-v1" in capsys.readouterr().err.splitlines()[-1] and not (tmp_path / "bad").exists()
