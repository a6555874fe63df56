"""Aggregate statistics of score matrices (agents.evaluation.stats, rliable): hand values, the bootstrap's intervals
and their
seed, the probability of improvement's fixed points, the performance profile, and bad matrices refused by name."""

import numpy as np
import pytest

from agents.evaluation.stats import (
    aggregates,
    check_entries,
    improvement,
    performance_profile,
    pooled,
    probability_of_improvement,
    score_matrices,
)

KNOWN = np.arange(1.0, 9.0).reshape(4, 2) / 10  # 0.1 .. 0.8, 4 runs x 2 tasks
"""Its middle half is 0.3, 0.4, 0.5, 0.6: IQM 0.45; its shortfalls below 1 average 0.55."""

REPS = 500


def noisy(runs, tasks=3, seed=0):
    """(runs, tasks) scores about 0.6, 0.1 apart."""
    return 0.6 + 0.1 * np.random.default_rng(seed).standard_normal((runs, tasks))


def test_iqm_and_optimality_gap_of_a_known_matrix_are_the_hand_values():
    stats = aggregates({"known": KNOWN}, reps=REPS)["known"]
    assert stats.iqm.estimate == pytest.approx(0.45, abs=1e-15)
    assert stats.optimality_gap.estimate == pytest.approx(0.55, abs=1e-15)
    assert aggregates({"above one": np.full((3, 2), 1.2)}, reps=REPS)["above one"].optimality_gap.estimate == 0.0


def test_the_interval_holds_the_estimate_and_shrinks_with_more_runs():
    few, many = (aggregates({"x": noisy(runs)}, reps=REPS)["x"] for runs in (5, 80))
    for stats in (few, many):
        for interval in (stats.iqm, stats.optimality_gap):
            assert interval.low <= interval.estimate <= interval.high
            assert interval.low < interval.high
    assert many.iqm.high - many.iqm.low < 0.5 * (few.iqm.high - few.iqm.low)


def test_the_same_seed_gives_the_same_interval_and_leaves_the_global_generator_alone():
    np.random.seed(123)  # noqa: NPY002  (the global generator rliable draws from)
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    a, b = (aggregates({"x": noisy(10)}, seed=7, reps=REPS)["x"] for _ in range(2))
    assert a == b
    np.testing.assert_array_equal(np.random.get_state()[1], before)  # noqa: NPY002
    other = aggregates({"x": noisy(10)}, seed=8, reps=REPS)["x"]
    assert other.iqm.estimate == a.iqm.estimate and (other.iqm.low, other.iqm.high) != (a.iqm.low, a.iqm.high)


def test_probability_of_improvement_over_itself_is_one_half_and_over_a_beaten_entry_one():
    x = noisy(8)
    assert probability_of_improvement(x, x, reps=REPS).estimate == 0.5
    beaten = probability_of_improvement(x, x - 0.5, reps=REPS)  # x beats it on every run of every task
    assert (beaten.estimate, beaten.low, beaten.high) == (1.0, 1.0, 1.0)
    assert probability_of_improvement(x - 0.5, x, reps=REPS).estimate == 0.0
    uneven = probability_of_improvement(x[:3], x, reps=REPS)  # any numbers of runs
    assert uneven.low <= uneven.estimate <= uneven.high


def test_the_probability_of_improvement_is_rliables():
    from rliable import metrics

    rng = np.random.default_rng(5)
    x, y = rng.integers(0, 4, (6, 3)) / 4, rng.integers(0, 4, (4, 3)) / 4  # with ties
    for a, b in ((x, y), (y, x), (x, x), (x, x - 1)):
        assert improvement(a, b) == pytest.approx(metrics.probability_of_improvement(a, b), abs=1e-15)


def test_performance_profile_counts_the_scores_above_each_threshold(tmp_path):
    path = tmp_path / "profile.png"
    taus, profiles = performance_profile({"known": KNOWN, "half": KNOWN / 2}, path, taus=[0.0, 0.25, 0.55, 1.0],
                                         reps=REPS)
    np.testing.assert_array_equal(profiles["known"][0], [1.0, 6 / 8, 3 / 8, 0.0])
    np.testing.assert_array_equal(profiles["half"][0], [1.0, 3 / 8, 0.0, 0.0])
    assert np.all(profiles["known"][1] <= profiles["known"][0]) and np.all(profiles["known"][0] <= profiles["known"][2])
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(("scores", "message"), [
    ({"lqr": [[0.5, np.nan]]}, r"lqr: scores must be finite, got nan at run 0, task 1"),
    ({"lqr": [[0.5, np.inf], [np.inf, 0.2]]}, r"lqr: scores must be finite, got inf at run 0, task 1 \(2 such\)"),
    ({"lqr": np.empty((0, 3))}, r"lqr: the score matrix is empty \(shape \(0, 3\)\)"),
    ({"lqr": [0.5, 0.6]}, r"lqr: a score matrix is \(runs, tasks\), got shape \(2,\)"),
    ({"lqr": np.ones((3, 2)), "ppo": np.ones((3, 4))}, r"ppo: 4 tasks \(shape \(3, 4\)\), the other entries have 2"),
    ({}, "no entries"),
])
def test_bad_matrices_are_refused_naming_the_entry_and_value(scores, message):
    with pytest.raises(ValueError, match=message):
        check_entries(scores)
    with pytest.raises(ValueError, match=message):
        aggregates(scores, reps=REPS)


def test_bad_pairs_and_bootstrap_arguments_are_refused():
    with pytest.raises(ValueError, match=r"y: 2 tasks \(shape \(3, 2\)\), the other entries have 3"):
        probability_of_improvement(np.ones((3, 3)), np.ones((3, 2)))
    with pytest.raises(ValueError, match="x: scores must be finite, got nan"):
        probability_of_improvement([[np.nan]], [[1.0]])
    with pytest.raises(ValueError, match=r"reps must be an integer \[1, 20000\], got 0"):
        aggregates({"x": KNOWN}, reps=0)
    with pytest.raises(ValueError, match="seed must be an integer"):
        aggregates({"x": KNOWN}, seed=-1)
    with pytest.raises(ValueError, match="taus must be finite"):
        performance_profile({"x": KNOWN}, taus=[0.0, np.nan])


def row(controller, task, episode, bns, training=""):
    return {"controller": controller, "training_seed": training, "row": str(task), "speed_kn": "40.0",
            "hs_m": "0.67", "tp_s": "6.0", "loading": "design", "episode_seed": str(episode), "bns": bns}


def test_score_matrices_take_episode_seeds_as_runs_and_training_seeds_when_there_are_several():
    rows = [row("probe_lqr", t, e, repr(0.1 * t + 0.01 * e)) for t in (1, 2) for e in (0, 1, 2)]
    rows += [row(f"ppo:run{s}", t, e, repr(0.5 + 0.1 * s + 0.01 * e), training=str(s))
             for s in (0, 1) for t in (1, 2) for e in (0, 1, 2)]
    tasks, matrices = score_matrices(rows, {"ppo:run0": "ppo", "ppo:run1": "ppo"})
    assert tasks == ["row 1: 40 kn Hs 0.67 m Tp 6.00 s design", "row 2: 40 kn Hs 0.67 m Tp 6.00 s design"]
    np.testing.assert_allclose(matrices["probe_lqr"], [[0.1, 0.2], [0.11, 0.21], [0.12, 0.22]], rtol=1e-15)
    # the two runs of ppo, each its mean over the three episodes of a condition
    np.testing.assert_allclose(matrices["ppo"], [[0.51, 0.51], [0.61, 0.61]], rtol=1e-14)
    assert set(score_matrices(rows)[1]) == {"probe_lqr", "ppo:run0", "ppo:run1"}  # unpooled: one run each
    assert score_matrices(rows)[1]["ppo:run0"].shape == (3, 2)  # its episode seeds
    with pytest.raises(ValueError, match="probe_lqr in row 1: 40 kn .* no bound-normalised score"):
        score_matrices([row("probe_lqr", 1, 0, "")])
    with pytest.raises(ValueError, match="lqr: no scores in row 2"):
        score_matrices([row("probe_lqr", 1, 0, "0.5"), row("probe_lqr", 2, 0, "0.5"), row("lqr", 1, 0, "0.4")])


def test_entry_options_pool_controllers_and_refuse_a_malformed_or_repeated_one():
    assert pooled(["ppo=ppo:seed_0,ppo:seed_1", "imit=ppo:imitation_ppo_seed_0"]) == \
        {"ppo:seed_0": "ppo", "ppo:seed_1": "ppo", "ppo:imitation_ppo_seed_0": "imit"}
    for bad in (["ppo"], ["=a"], ["ppo="]):
        with pytest.raises(ValueError, match="expected NAME=CONTROLLER,CONTROLLER"):
            pooled(bad)
    with pytest.raises(ValueError, match="'a' is pooled twice \\('x', 'y'\\)"):
        pooled(["x=a", "y=a,b"])
