"""The benchmark page's command: every entry of the plant in its table, the bound at 1, the passive craft at 0,
and per-episode files that read back."""

import json
from pathlib import Path

import pytest

from agents.controllers.classical import classical_controllers
from agents.evaluation.episodes import read_episodes
from tests.scripts import benchmark_script

ROOT = Path(__file__).resolve().parents[2]


def leaderboard():
    return benchmark_script("leaderboard")


def test_the_page_lists_every_entry_with_the_bound_at_one(tmp_path):
    board = leaderboard()
    (tmp_path / "none").mkdir()  # no run folders
    assert board.main(["--plants", "ideal", "--sea-time", "3", "--reps", "50", "--runs", str(tmp_path / "none"),
                       "--out", str(tmp_path)]) == 0
    page = (tmp_path / "benchmark.md").read_text()
    rows: dict[str, str] = {}  # the headline table's row of each entry (the per-condition table follows)
    for line in page.splitlines():
        if line.startswith("| "):
            rows.setdefault(line.split(" | ")[0].lstrip("| "), line)
    names = ["passive", *(c.name for c in classical_controllers("ideal")), "ppo (shipped)", "imitation_ppo (shipped)",
             "clairvoyant"]
    assert all(name in rows for name in names)
    assert "| 1.000 [1.000, 1.000] |" in rows["clairvoyant"] and "| 0.000 [0.000, 0.000] |" in rows["passive"]
    for suffix in ("", *board.VARIANTS):
        episodes = read_episodes(tmp_path / "benchmark" / f"episodes_ideal{suffix}.csv")
        assert {r["controller"] for r in episodes} == set(names)
        bound = [float(r["bns"]) for r in episodes if r["controller"] == "clairvoyant"]
        assert bound and all(abs(b - 1) < 1e-6 for b in bound), suffix  # with model error: the true craft's bound
    drawn = read_episodes(tmp_path / "benchmark" / "episodes_ideal_model_error.csv")
    assert {r["j_passive"] for r in drawn}.isdisjoint(r["j_passive"] for r in read_episodes(
        tmp_path / "benchmark" / "episodes_ideal.csv"))  # the same waves on other crafts
    held = read_episodes(tmp_path / "benchmark" / "episodes_ideal_heldout.csv")
    assert {float(r["speed_kn"]) for r in held} == {47.5, 50.0}
    assert (tmp_path / "benchmark" / "profile_ideal.png").stat().st_size > 0
    # the gaps to the causal reference: a row per entry; passive's quadratic cost is 1 by definition
    gaps = page[page.index(board.REFERENCE_NOTE):].splitlines()[2:]
    reference = [float(x) for x in gaps[2].strip("| ").split(" | ")[1:]]
    passive = [float(x.rstrip("%")) for x in gaps[3].strip("| ").split(" | ")[1:]]
    assert gaps[2].startswith("| causal reference") and gaps[3].startswith("| passive |") and len(reference) == 5
    assert all(0.05 < r < 0.2 for r in reference)
    for gap, r in zip(passive, reference, strict=True):  # within the printed digits' rounding
        assert abs(gap - 100 * (1 / r - 1)) <= 100 * 5e-5 / r**2 + 0.05
    assert {line.split(" | ")[0].lstrip("| ") for line in gaps[3:] if line.startswith("| ")} >= set(names)


def test_the_budget_column_says_which_cpus_the_runs_trained_on(tmp_path):
    board = leaderboard()
    runs = []
    for i, (steps, cpu) in enumerate([(100_000, None), (300_000, "AMD EPYC"), (200_000, "AMD EPYC")]):
        runs.append(tmp_path / f"ppo_seed{i}")
        runs[-1].mkdir()
        status = {"status": "complete", "timesteps": steps, "train_seconds": steps / 1e4}
        (runs[-1] / "status.json").write_text(json.dumps(status | ({"cpu": cpu} if cpu else {})))
    assert board.budget(runs[:1]) == "0.10M steps, 10 s, 2 CPU cores"  # runs from before the field: nothing said
    assert board.budget(runs) == "0.20M steps, 20 s, 2 CPU cores (AMD EPYC: 2; not recorded: 1)"


def test_dagger_retrains_the_imitation_stage_alone_and_imitation_ppo_continues_it(tmp_path, monkeypatch):
    board, commands = leaderboard(), []

    def run(command, **kwargs):  # what each stage would write: a complete run folder of its --out
        commands.append(command)
        out = Path(command[command.index("--out") + 1])
        out.mkdir(parents=True, exist_ok=True)
        (out / "status.json").write_text('{"status": "complete", "timesteps": 1000, "train_seconds": 100.0}')

    monkeypatch.setattr(board.subprocess, "run", run)
    board.retrain("dagger", "valve", [1], tmp_path, 300.0)
    assert len(commands) == 1 and commands[0][1:3] == ["-m", "agents.training.imitation"]
    assert commands[0][commands[0].index("--teacher") + 1] == board.DAGGER["valve"][1]
    board.retrain("imitation_ppo", "valve", [1], tmp_path, 300.0)
    ppo = commands[-1]
    assert len(commands) == 3 and ppo[1].endswith("train.py") and ppo[ppo.index("--time-budget") + 1] == "200.0"
    assert Path(ppo[ppo.index("--init-from") + 1]).name == "dagger_seed1"


def test_entry_arguments_name_the_configuration_plant_and_budget():
    """``ALGO_tuned`` trains the tuned file, ``ENTRY_long`` the entry with three times its configuration's cap of
    steps (the same learning-rate schedule, stretched) for the longer budget, ``ENTRY_sbx`` the entry by SBX and
    ``ENTRY_jax`` by the PPO compiled on the JAX env;
    ``_heldin`` only on the ideal plant."""
    board = leaderboard()
    assert board.train_arguments("ppo", "valve") == ["--algo", "ppo", "--env-id", "aalc_gym/JeffBValveRandom-v1"]
    tuned = board.train_arguments("tqc_tuned", "ideal")
    assert tuned == ["--config", str(ROOT / "agents" / "tuned" / "tqc.yaml"), "--env-id", "aalc_gym/JeffBTrain-v1"]
    assert board.train_arguments("tqc_tuned_long", "ideal") == [*tuned, "--timesteps", "3000000"]
    assert board.train_arguments("tqc_tuned_sbx", "ideal") == [*tuned, "--library", "sbx"]
    assert board.default_budget("tqc_tuned_sbx") == 300.0
    assert board.train_arguments("ppo_jax", "valve") == ["--algo", "ppo", "--env-id", "aalc_gym/JeffBValveRandom-v1",
                                                         "--library", "jax"]
    assert board.train_arguments("ppo_tuned_jax", "ideal") == [
        "--config", str(ROOT / "agents" / "tuned" / "ppo.yaml"), "--env-id", "aalc_gym/JeffBTrain-v1",
        "--library", "jax"]
    assert board.train_arguments("ppo_long", "ideal")[-2:] == ["--timesteps", "7200000"]  # agents/ppo.yaml: 2.4M
    assert (board.default_budget("ppo"), board.default_budget("ppo_long")) == (300.0, 600.0)
    with pytest.raises(ValueError, match="ideal plant only|the ideal plant"):
        board.train_arguments("ppo_heldin", "valve")
