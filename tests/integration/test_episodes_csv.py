"""The comparison's per-episode rows (episodes.csv, agents.evaluation.episodes): written by evaluate.py compare, read
back,
each score recomputed from its costs, the passive and bound costs those of the recorded references, and the
statistics (agents.evaluation.stats) read from it."""

import json
import math

import numpy as np
import pytest

import aalc_gym
from aalc_gym.score import bound_normalised_score, reference
from agents.cli.evaluate import main as evaluate
from agents.controllers.clairvoyant import Clairvoyant
from agents.controllers.controller import Passive
from agents.controllers.lqr import LQR, ProbeLQR
from agents.controllers.policy import PRETRAINED_DIR, SB3Policy
from agents.evaluation import stats
from agents.evaluation.comparison import compare
from agents.evaluation.episodes import COLUMNS, FILE, read_episodes
from agents.evaluation.reports import write_outputs
from agents.evaluation.rollouts import table2_conditions

REFERENCE_RTOL = 1e-9
"""As tests/integration/test_score_rollouts.py: a fresh solve's costs against the recorded references."""


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    """Row 3 of Table 2, the first reference episode (60 s): passive, the probe LQR, the bound."""
    out = tmp_path_factory.mktemp("compare")
    write_outputs(compare([Passive(), ProbeLQR(), Clairvoyant()], table2_conditions()[2:3], sea_time_s=60.0), out)
    return read_episodes(out / FILE)


@pytest.fixture
def short_episodes(monkeypatch):
    """Comparison episodes of 2 s, so that a few seconds of sea time make several."""
    monkeypatch.setattr("agents.evaluation.comparison.EPISODE_S", 2.0)


def test_one_row_per_controller_and_episode_with_its_provenance(tmp_path, short_episodes):
    entries = [Passive(), ProbeLQR(), SB3Policy.from_run(PRETRAINED_DIR, name="ppo")]
    write_outputs(compare(entries, table2_conditions()[2:3], sea_time_s=2.0), tmp_path)
    rows = read_episodes(tmp_path / FILE)
    assert [r["controller"] for r in rows] == ["passive", "probe_lqr", "ppo"]
    first = rows[0]
    assert (first["env_id"], first["env_version"], first["plant"], first["plant_kwargs"]) == \
        ("aalc_gym/JeffB-v1", "v1", "ideal", "{}")
    assert first["aalc_gym_version"] == aalc_gym.__version__ and first["numpy_version"] == np.__version__
    assert all(r[f"{lib}_version"] for r in rows for lib in ("scipy", "gymnasium", "stable_baselines3", "torch"))
    assert [r["training_seed"] for r in rows] == ["", "", "0"]  # agents/pretrained/config.yaml: seed 0
    assert {(r["row"], r["speed_kn"], r["hs_m"], r["loading"], r["episode_seed"]) for r in rows} == \
        {("3", "30.0", "1.98", "design", "1000000")}


def test_scores_recompute_from_the_costs_and_the_references_are_the_recorded_ones(rows):
    ref = reference("ideal", 3, 1_000_000)
    for r in rows:
        passive, bound, quad = float(r["j_passive"]), float(r["j_bound"]), float(r["j_quad"])
        assert bound_normalised_score(quad, passive, bound) == float(r["bns"])  # repr reads back exactly
        np.testing.assert_allclose([passive, bound], [ref.passive_cost, ref.bound_cost], rtol=REFERENCE_RTOL)
        assert float(r["j"]) >= quad and 0 <= float(r["contact_fraction"]) <= 1
    assert [r["controller"] for r in rows] == ["passive", "probe_lqr", "clairvoyant"]
    by_name = {r["controller"]: r for r in rows}
    assert by_name["passive"]["j_quad"] == by_name["passive"]["j_passive"] and by_name["passive"]["bns"] == "0.0"
    assert by_name["clairvoyant"]["j_quad"] == by_name["clairvoyant"]["j_bound"]
    assert by_name["passive"]["rms_command"] == "0.0" and float(by_name["probe_lqr"]["rms_command"]) > 0.1
    assert 0.3 < float(by_name["probe_lqr"]["bns"]) < 1


def test_the_per_episode_costs_average_to_the_comparison_table(tmp_path, short_episodes):
    comp = compare([Passive(), LQR()], table2_conditions()[:1], sea_time_s=4.0, first_seed=3)  # two episodes
    write_outputs(comp, tmp_path)
    rows = read_episodes(tmp_path / FILE)
    assert [(r["controller"], r["episode_seed"]) for r in rows] == \
        [("passive", "3"), ("passive", "4"), ("lqr", "3"), ("lqr", "4")]
    assert all(r["j_bound"] == r["bns"] == "" for r in rows)  # no bound in the comparison
    lqr = [r for r in rows if r["controller"] == "lqr"]
    passive = [r for r in rows if r["controller"] == "passive"]
    ratio = np.mean([float(r["j"]) for r in lqr]) / np.mean([float(r["j"]) for r in passive])
    assert ratio == pytest.approx(comp.results[0]["lqr"]["cost"], rel=1e-12)
    rms = math.sqrt(np.mean([float(r["rms_command"]) ** 2 for r in lqr]))
    assert rms == pytest.approx(comp.results[0]["lqr"]["rms_command"], rel=1e-12)
    with pytest.raises(ValueError, match="no bound-normalised score"):
        stats.score_matrices(rows)


def test_evaluate_compare_writes_episodes_csv_and_the_statistics_read_it(monkeypatch, tmp_path, capsys,
                                                                        short_episodes):
    monkeypatch.setattr("agents.evaluation.comparison.default_controllers",
                        lambda *args, **kwargs: [Passive(), LQR(), ProbeLQR(), Clairvoyant()])
    out = tmp_path / "report"
    evaluate(["compare", "--out", str(out), "--sea-time", "6", "--condition", "35/1.2/8", "--condition",
              "45/0.8/6/overweight"])
    rows = read_episodes(out / FILE)
    assert len(rows) == 4 * 2 * 3  # entries x conditions x episode seeds
    assert json.loads((out / "comparison.json").read_text())["seeds"] == sorted({int(r["episode_seed"]) for r in rows})
    capsys.readouterr()
    stats.main([str(out / FILE), "--against", "probe_lqr", "--out", str(out), "--reps", "50"])
    table = capsys.readouterr().out
    assert "2 conditions; 95% stratified-bootstrap intervals (50 resamples, seed 0)" in table
    assert "| clairvoyant | 3 | 1.000 [1.000, 1.000] | 0.000 [0.000, 0.000] | 1.000 [1.000, 1.000] |" in table
    assert "| probe_lqr | 3 |" in table and (out / stats.PROFILE_FILE).read_bytes()[:4] == b"\x89PNG"


def test_a_file_that_is_not_episodes_csv_is_refused(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("controller,bns\nlqr,0.5\n")
    with pytest.raises(ValueError, match="not an episodes.csv of this version: the header must be env_id, "):
        read_episodes(bad)
    bad.write_text(",".join(COLUMNS) + "\n1,2\n")
    with pytest.raises(ValueError, match=f"line 2: 2 fields, the header has {len(COLUMNS)}"):
        read_episodes(bad)
    with pytest.raises(SystemExit) as stop:
        stats.main([str(bad)])
    assert stop.value.code == 2
