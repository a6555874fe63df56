"""The bound-normalised score of rollouts: the passive craft scores 0, the bound 1, a replay of the bound's
commands 1 to the solver's tolerance, and an entry with more authority than the bound's plant (the bound's
plan for a craft of twice the compartment pressure, which knows the future waves) is refused, by the score and
by the comparison; the reference costs agree with a fresh solve."""

import re

import numpy as np
import pytest

from aalc_gym.score import TOLERANCE, bound_normalised_score, reference
from agents.cli.evaluate import main as evaluate
from agents.common.plants import PLANTS
from agents.controllers.clairvoyant import ESTIMATE_NAME, Clairvoyant, plan_episode
from agents.controllers.controller import Controller, Passive
from agents.controllers.lqr import ProbeLQR
from agents.evaluation.comparison import EvaluationError, compare
from agents.evaluation.reports import to_json
from agents.evaluation.rollouts import run_episodes, table2_conditions

ROW_3 = table2_conditions()[2]
SEEDS = [11, 12]
EPISODE_S = 10.0

REFERENCE_RTOL = 1e-9
"""A fresh solve against the recorded references: the costs are float64 means of 1200 steps, which another
summation order moves by about 1e-13 relative, and PIQP's plan of one episode moves its cost by up to 6e-13
between set-ups; 1e-9 covers both and moves a score by 1e-9 at most, 1000 times below its tolerance."""


class Replay(Controller):
    """Plans the clairvoyant commands of each episode at reset and replays them, one env at a time (not the
    bound's batched path)."""

    name = "replay"

    def reset(self, env):
        self.commands = iter(plan_episode(env).commands)

    def act(self, obs, env):
        return next(self.commands)


class MoreAuthority(Clairvoyant):
    """The bound's plan and replay on a craft whose compartments reach twice the pressure: it knows the future
    waves and has more authority than the plant it is scored on."""

    env_kwargs = {"max_pressure_ratio": 0.4}

    def __init__(self):
        super().__init__()
        self.name, self.bound = "more authority", False


def costs(controller, plant):
    return run_episodes(controller, ROW_3, SEEDS, EPISODE_S, plant=PLANTS[plant]).episode_quadratic_costs()


@pytest.mark.parametrize("plant", ["ideal", "valve"])
def test_passive_scores_zero_the_bound_one_and_the_replay_of_its_commands_one(plant):
    passive, bound = costs(Passive(), plant), costs(Clairvoyant(), plant)
    np.testing.assert_array_equal(bound_normalised_score(passive, passive, bound), 0.0)
    np.testing.assert_array_equal(bound_normalised_score(bound, passive, bound), 1.0)
    replay = bound_normalised_score(costs(Replay(), plant), passive, bound)
    np.testing.assert_allclose(replay, 1.0, rtol=0, atol=TOLERANCE)
    probe = bound_normalised_score(costs(ProbeLQR(), plant), passive, bound)
    assert np.all((probe > 0.3) & (probe < 1 - 1e-3))  # a causal controller: between passive and the bound


def test_an_entry_with_more_authority_beats_the_bound_and_is_refused():
    passive, bound = costs(Passive(), "ideal"), costs(Clairvoyant(), "ideal")
    leaky = costs(MoreAuthority(), "ideal")
    assert np.all(leaky < bound - 0.01)  # it truly beats the bound's cost, by more than rounding
    with pytest.raises(ValueError, match="above 1 \\+ the bound solver's tolerance 1e-06"):
        bound_normalised_score(leaky, passive, bound)
    message = re.escape(f"row 3 ({ROW_3.label}), more authority: a bound-normalised score of 1.")
    with pytest.raises(EvaluationError, match=message):
        compare([Passive(), MoreAuthority(), Clairvoyant()], [ROW_3], sea_time_s=EPISODE_S)


def test_comparison_reports_each_entrys_score_per_episode_beside_the_cut_share():
    comp = compare([Passive(), ProbeLQR(), Clairvoyant()], [ROW_3], sea_time_s=EPISODE_S)
    doc = to_json(comp)["conditions"][0]
    scores = doc["bound_normalised_score"]
    assert scores["passive"] == {"mean": 0.0, "episodes": [0.0]}
    assert scores["clairvoyant"] == {"mean": 1.0, "episodes": [1.0]}
    probe = scores["probe_lqr"]
    assert 0.3 < probe["mean"] < 1 and probe["episodes"] == [probe["mean"]]
    # over one episode the pooled cut share is the same share of the same costs
    assert probe["mean"] == pytest.approx(doc["achievable_cut_share"]["probe_lqr"], rel=1e-12)
    assert doc["best_classical"]["bound_normalised_score"] == probe


def test_no_score_without_a_bound():
    """On the orifice valve the clairvoyant plan is an estimate, not a bound: no score."""
    comp = compare([Passive(), Clairvoyant(linearised=True)], [ROW_3], sea_time_s=EPISODE_S,
                   plant="valve_nonlinear")
    assert to_json(comp)["conditions"][0]["bound_normalised_score"] == {"passive": None, ESTIMATE_NAME: None}


@pytest.mark.parametrize(("plant", "row", "seed"), [("ideal", 3, 1_000_000), ("valve", 1, 1_000_009)])
def test_reference_costs_agree_with_a_fresh_solve(plant, row, seed):
    ref = reference(plant, row, seed)
    condition = table2_conditions()[row - 1]
    fresh = [run_episodes(c, condition, [seed], 60.0, plant=PLANTS[plant]).episode_quadratic_costs()[0]
             for c in (Passive(), Clairvoyant())]
    np.testing.assert_allclose(fresh, [ref.passive_cost, ref.bound_cost], rtol=REFERENCE_RTOL)


def test_evaluate_compare_stops_on_an_entry_above_the_bound_and_writes_nothing(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr("agents.evaluation.comparison.default_controllers",
                        lambda *args, **kwargs: [Passive(), MoreAuthority(), Clairvoyant()])
    out = tmp_path / "report"
    with pytest.raises(SystemExit) as stop:
        evaluate(["compare", "--out", str(out), "--sea-time", str(EPISODE_S), "--condition", "30/1.98/7.02"])
    assert stop.value.code == 1
    assert "evaluation error: row 1 (30 kn Hs 1.98 m Tp 7.02 s design), more authority: a bound-normalised " \
           "score of 1." in capsys.readouterr().err
    assert not out.exists() or not any(out.iterdir())
