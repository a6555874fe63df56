"""The learning curves of the benchmark's runs: checkpoints scored from the stored references as a comparison
scores them with the bound solved, and the curve's first crossing of BNS 0.9."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from agents.controllers.controller import Passive
from agents.controllers.policy import PRETRAINED_DIR, SB3Policy
from agents.evaluation.comparison import compare
from agents.evaluation.episodes import episode_rows
from agents.evaluation.rollouts import table2_conditions
from tests.scripts import benchmark_script

ROOT = Path(__file__).resolve().parents[2]


def learning_curves():
    return benchmark_script("learning_curves")


def test_a_policy_scores_from_the_references_as_the_comparison_scores_it_with_the_bound():
    from agents.controllers.clairvoyant import Clairvoyant

    lc = learning_curves()
    rows = lc.score_rows("ideal", {"ppo": [PRETRAINED_DIR]}, episodes=1, progress=False)
    comp = compare([Passive(), SB3Policy.from_run(PRETRAINED_DIR, name="ppo"), Clairvoyant()], table2_conditions(),
                   60.0)
    solved = {int(r["row"]): float(r["bns"]) for r in episode_rows(comp) if r["controller"] == "ppo"}
    assert [r["row"] for r in rows] == [1, 2, 3, 4, 5]
    # the references hold the bound's cost to every digit; the bound solved again agrees to its solver's rounding
    np.testing.assert_allclose([r["bns"] for r in rows], [solved[k] for k in range(1, 6)], rtol=1e-9)


def test_the_curve_is_the_iqm_over_seeds_at_the_steps_every_seed_reached():
    lc = learning_curves()

    def rows(run, steps, score):
        return [{"algo": "x", "run": run, "timesteps": steps, "train_seconds": steps / 1000, "row": k, "bns": score}
                for k in range(1, 6)]

    data = rows("a", 100, 0.8) + rows("b", 100, 0.8) + rows("a", 200, 0.95) + rows("b", 200, 0.93)
    (points,) = lc.curves(data, reps=50).values()
    assert [p.timesteps for p in points] == [100, 200] and points[0].seconds == pytest.approx(0.1)
    assert points[0].score.estimate == pytest.approx(0.8) and points[1].score.estimate == pytest.approx(0.94)
    assert lc.time_to(points) is points[1] and lc.reached(points) == "0.00M steps, 0 s"
    assert lc.reached(points, 0.96) == "not reached (best 0.940)"
    # runs stopped by a time budget at different steps: the common checkpoint, then their final policies
    (points,) = lc.curves(rows("a", 100, 0.8) + rows("b", 100, 0.8) + rows("a", 150, 0.9) + rows("b", 170, 0.9),
                          reps=50).values()
    assert [p.timesteps for p in points] == [100, 160] and points[1].score.estimate == pytest.approx(0.9)


def test_a_run_started_from_another_counts_its_steps_and_seconds_and_starts_its_curve_there(tmp_path):
    from agents.runs.run_folder import write_status

    lc = learning_curves()
    first, run = tmp_path / "dagger_seed0", tmp_path / "imitation_ppo_seed0"
    for folder in (first, run, run / "checkpoints" / "000000100"):
        folder.mkdir(parents=True)
    write_status(first, "complete", timesteps=300, train_seconds=120.0)
    write_status(run, "complete", timesteps=200, train_seconds=80.0, init_from=str(first))
    write_status(run / "checkpoints" / "000000100", "complete", timesteps=100, train_seconds=40.0)
    assert lc.prior(run) == first and lc.prior(first) is None
    assert lc.spent(run) == (500, 200.0) and lc.spent(first) == (300, 120.0)
    assert lc.checkpoints(run) == [first, run / "checkpoints" / "000000100", run]
    write_status(run, "complete", timesteps=200, train_seconds=80.0, init_from=str(tmp_path / "gone"))
    assert lc.prior(run) is None and lc.spent(run) == (200, 80.0)  # not stored: only the run's own


def test_the_figure_redrawn_from_the_stored_csv_reads_back_the_rows_it_was_drawn_from(tmp_path):
    lc = learning_curves()
    rows = [{"algo": algo, "run": f"{algo}_seed0", "timesteps": steps, "train_seconds": steps / 1000, "row": k,
             "bns": 0.8 + steps / 1e4} for algo in ("ppo", "tqc_tuned", "dagger") for steps in (100, 200)
            for k in range(1, 6)]
    lc.write(rows, lc.curves(rows, reps=20), tmp_path, "ideal")
    assert lc.read_rows(tmp_path / "learning_curves_ideal.csv") == rows
    assert [lc.family(a) for a in ("ppo_lstm_tuned", "sac", "tqc_tuned_sbx", "crossq", "imitation_ppo", "other")] \
        == [0, 1, 1, 2, 2, 2]
    assert lc.main(["--from-csv", str(tmp_path / "learning_curves_ideal.csv"), "--out", str(tmp_path / "again")]) == 0
    assert (tmp_path / "again" / "learning_curves_ideal.png").stat().st_size > 0


def test_stored_rows_are_read_only_where_they_score_exactly_the_stored_checkpoints(tmp_path):
    from agents.runs.run_folder import write_status

    lc = learning_curves()
    run = tmp_path / "ppo_seed0"
    (run / "checkpoints" / "000000100").mkdir(parents=True)
    write_status(run, "complete", timesteps=200, train_seconds=80.04)
    write_status(run / "checkpoints" / "000000100", "complete", timesteps=100, train_seconds=40.0)
    rows = [{"algo": "ppo", "run": run.name, "timesteps": steps, "train_seconds": seconds, "row": k, "bns": 0.9}
            for steps, seconds in ((100, 40.0), (200, 80.04)) for k in range(1, 6)]
    lc.write(rows, lc.curves(rows, reps=20), tmp_path / "curves", "ideal")
    stored = tmp_path / "curves" / "learning_curves_ideal.csv"
    assert lc.stored_rows(stored, {"ppo": [run]}) == lc.read_rows(stored)
    (run / "checkpoints" / "000000150").mkdir()  # a checkpoint the stored rows never scored
    write_status(run / "checkpoints" / "000000150", "complete", timesteps=150, train_seconds=60.0)
    with pytest.raises(ValueError, match=r"5 missing \(first: \[\('ppo', 'ppo_seed0', 150, 60.0, 1\)\]\), 0 not"):
        lc.stored_rows(stored, {"ppo": [run]})
    shutil.rmtree(run / "checkpoints" / "000000150")
    lc.write(rows[:-1], lc.curves(rows[:-1], reps=20), tmp_path / "curves", "ideal")  # a row short
    with pytest.raises(ValueError, match=r"1 missing \(first: \[\('ppo', 'ppo_seed0', 200, 80.0, 5\)\]\)"):
        lc.stored_rows(stored, {"ppo": [run]})


def test_stored_and_new_reads_the_entries_the_csv_scores_and_returns_the_others(tmp_path):
    from agents.runs.run_folder import write_status

    lc = learning_curves()
    runs = {}
    for algo in ("ppo", "ppo_jax"):
        run = tmp_path / f"{algo}_seed0"
        run.mkdir()
        write_status(run, "complete", timesteps=200, train_seconds=80.0)
        runs[algo] = [run]
    rows = [{"algo": "ppo", "run": "ppo_seed0", "timesteps": 200, "train_seconds": 80.0, "row": k, "bns": 0.9}
            for k in range(1, 6)]
    lc.write(rows, lc.curves(rows, reps=20), tmp_path / "curves", "ideal")
    stored = tmp_path / "curves" / "learning_curves_ideal.csv"
    points, new = lc.stored_and_new(stored, runs)
    assert points == lc.read_rows(stored) and new == {"ppo_jax": runs["ppo_jax"]}
    with pytest.raises(ValueError, match="not stored"):  # an entry the CSV scores that is no longer stored
        lc.stored_and_new(stored, {"ppo_jax": runs["ppo_jax"]})
