"""Hyperparameter tuning (agents.training.tune): the first trial is the configuration as it stands, the objective is the
relative cost the single env measures too, the best trial's configuration is written for train.py and rl-zoo3,
pruning stops a run, and bad requests are refused before any training."""

from pathlib import Path

import numpy as np
import optuna
import pytest
import yaml

from agents.controllers.controller import Passive
from agents.controllers.policy import SB3Policy
from agents.evaluation.rollouts import EPISODE_S, run_episodes, table2_conditions
from agents.runs.config import TUNE_SEED, TrainConfig
from agents.runs.run_folder import read_status
from agents.training import tune

ROOT = Path(__file__).resolve().parents[2]
SMALL = {"total_timesteps": 2048, "n_envs": 8, "n_steps": 64, "batch_size": 128, "n_epochs": 5,
         "eval_freq_steps": 1024, "n_eval_episodes": 1, "checkpoint_freq_steps": 10**6}


def small_config(tmp_path: Path, **changes) -> Path:
    data = {**TrainConfig.from_yaml(ROOT / "agents" / "ppo.yaml").to_dict(), **SMALL, **changes}
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture(scope="module")
def study_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    assert tune.main(["--config", str(small_config(folder)), "--trials", "2", "--time-budget", "600",
                      "--out", str(folder / "out")]) == 0
    return folder / "out"


def test_the_first_trial_is_the_configuration_and_the_best_is_written_for_train_and_rl_zoo3(study_folder):
    rows = (study_folder / "trials.csv").read_text().splitlines()
    assert len(rows) == 3 and rows[1].startswith("0,COMPLETE,")
    first = yaml.safe_load((study_folder / "trials" / "0" / "config.yaml").read_text())
    for name, value in SMALL.items():  # trial 0 trained the given configuration
        assert first[name] == value, name
    tuned = TrainConfig.from_yaml(study_folder / "tuned.yaml")
    header = (study_folder / "tuned.yaml").read_text().splitlines()[0]
    assert header.startswith("# Tuned by: python -m agents.training.tune --config")
    costs = {int(r.split(",")[0]): float(r.split(",")[2]) for r in rows[1:]}
    best = min(costs, key=costs.get)
    trained = yaml.safe_load((study_folder / "trials" / str(best) / "config.yaml").read_text())
    for name in tune.SPACES["ppo"]:
        value = trained[name]
        assert getattr(tuned, name) == (tuple(value) if name == "net_arch" else value), name
    zoo = yaml.safe_load((study_folder / "tuned.yml").read_text())
    assert zoo == tune.zoo_hyperparameters(tuned)


def test_the_objective_is_the_relative_cost_the_single_env_measures(study_folder):
    rows = (study_folder / "trials.csv").read_text().splitlines()
    recorded = float(rows[1].split(",")[2])
    policy = SB3Policy.from_run(study_folder / "trials" / "0")
    seeds = list(range(TUNE_SEED, TUNE_SEED + tune.EPISODES))
    relative = []
    for c in table2_conditions():  # one episode after the other in the single env, not the vector env
        j = run_episodes(policy, c, seeds, EPISODE_S, batched=False).episode_quadratic_costs()
        j0 = run_episodes(Passive(), c, seeds, EPISODE_S, batched=False).episode_quadratic_costs()
        relative.append(np.mean(j / j0))
    assert 0 < recorded < 2
    np.testing.assert_allclose(recorded, np.mean(relative), rtol=1e-6)  # float32 network, batched vs single


def test_a_pruned_trial_stops_its_run(tmp_path):
    config = TrainConfig.from_yaml(small_config(tmp_path, total_timesteps=8192))
    result = tune.study(config, tmp_path / "out", 1, 600.0, pruner=optuna.pruners.ThresholdPruner(upper=0.0),
                        log=lambda line: None)
    (trial,) = result.trials
    assert trial.state == optuna.trial.TrialState.PRUNED
    status = read_status(tmp_path / "out" / "trials" / "0")
    assert status["status"] == "complete" and 1024 <= status["timesteps"] < 8192


def test_jax_trials_train_compiled_and_write_a_jax_configuration(tmp_path):
    assert tune.main(["--config", str(small_config(tmp_path)), "--library", "jax", "--trials", "1",
                      "--time-budget", "600", "--out", str(tmp_path / "out")]) == 0
    rows = (tmp_path / "out" / "trials.csv").read_text().splitlines()
    assert rows[1].startswith("0,COMPLETE,") and 0 < float(rows[1].split(",")[2]) < 2
    status = read_status(tmp_path / "out" / "trials" / "0")
    assert status["status"] == "complete" and status["timesteps"] >= SMALL["total_timesteps"]
    assert "compile_seconds" in status  # trained by the jitted PPO
    assert TrainConfig.from_yaml(tmp_path / "out" / "tuned.yaml").library == "jax"


def test_a_pruned_jax_trial_stops_at_its_evaluation(tmp_path):
    config = TrainConfig.from_yaml(small_config(tmp_path, total_timesteps=8192, library="jax"))
    result = tune.study(config, tmp_path / "out", 1, 600.0, pruner=optuna.pruners.ThresholdPruner(upper=0.0),
                        log=lambda line: None)
    (trial,) = result.trials
    assert trial.state == optuna.trial.TrialState.PRUNED
    assert list(trial.intermediate_values) == [1024]  # its one evaluation
    status = read_status(tmp_path / "out" / "trials" / "0")
    assert status["status"] == "complete" and status["stopped_by"] == "after_eval"
    assert status["timesteps"] == 1024


def test_every_algorithm_has_a_search_space_holding_its_shipped_configuration():
    from agents.runs.config import ALGOS

    assert set(tune.SPACES) == set(ALGOS)
    for algo, space in tune.SPACES.items():  # the first trial of a study of the shipped file
        config = TrainConfig.from_yaml(ROOT / "agents" / f"{algo}.yaml")
        assert TrainConfig.from_mapping({**config.to_dict(), **tune.fields(tune.starting_point(config, space))},
                                        algo) == config


def test_the_default_pruner_waits_for_its_warm_up():
    """Past 4 complete trials, a trial far worse than their median is pruned from its warm-up step on only."""
    study = optuna.create_study(pruner=tune.median_pruner(cap=1000))  # warm-up: 250 steps
    for _ in range(tune.PRUNE_AFTER):
        trial = study.ask()
        for step in (100, 300):
            trial.report(1.0, step)
        study.tell(trial, 1.0)
    trial = study.ask()
    trial.report(10.0, 100)
    assert not trial.should_prune()
    trial.report(10.0, 300)
    assert trial.should_prune()


@pytest.mark.parametrize("args, message", [
    (["--trials", "0"], "--trials"),
    (["--time-budget", "-1"], "--time-budget"),
    (["--config", "CONFIG_N_STEPS"], "outside the search space"),
    (["--prune-warmup", "-1"], "--prune-warmup"),
    (["--algo", "ppo", "--env-id", "aalc_gym/Nope-v1"], "Nope"),
])
def test_bad_requests_are_refused_before_training(tmp_path, capsys, args, message):
    args = [str(small_config(tmp_path, n_steps=100)) if a == "CONFIG_N_STEPS" else a for a in args]
    with pytest.raises(SystemExit) as exit_info:
        tune.main([*args, "--out", str(tmp_path / "out")])
    assert exit_info.value.code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_non_empty_out_is_refused(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "x").write_text("")
    with pytest.raises(SystemExit):
        tune.main(["--trials", "1", "--out", str(tmp_path / "out")])
    assert "not empty" in capsys.readouterr().err


@pytest.mark.parametrize("algo", ["ppo", "sac", "tqc", "crossq", "ppo_lstm"])
def test_the_shipped_tuned_files_are_a_study_s_result_for_train_and_rl_zoo3(algo):
    path = ROOT / "agents" / "tuned" / f"{algo}.yaml"
    config = TrainConfig.from_yaml(path)
    header = [line for line in path.read_text().splitlines() if line.startswith("# ")]
    # the shipped studies ran before the module moved to agents/training/: their header records agents.tune
    commands = tuple(f"# Tuned by: python -m {m} --algo {algo} " for m in ("agents.tune", "agents.training.tune"))
    assert config.algo == algo and header[0].startswith(commands)
    assert any(line.startswith("# Objective: relative cost") for line in header)
    assert yaml.safe_load((ROOT / "agents" / "zoo" / f"{algo}_tuned.yml").read_text()) == tune.zoo_hyperparameters(
        config)


def test_without_optuna_the_command_names_the_tune_extra(tmp_path):
    import subprocess
    import sys

    code = ("import runpy, sys\nsys.modules['optuna'] = None\nsys.argv = ['agents.training.tune', '--out', 'x']\n"
            "runpy.run_module('agents.training.tune', run_name='__main__')\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    line = result.stderr.strip()
    assert result.returncode == 1 and "\n" not in line and 'pip install "aalc-gym[tune]"' in line, result.stderr
