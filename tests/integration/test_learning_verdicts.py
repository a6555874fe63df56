"""benchmarks/learning.py's per-seed verdicts: each learned entry against the best classical design of each
condition, on a comparison whose "learned" entries are classical designs under other names."""

import pytest

from agents.controllers.controller import Passive
from agents.controllers.lqr import LQR, ProbeLQR
from agents.evaluation.comparison import compare
from agents.evaluation.rollouts import table2_conditions
from tests.scripts import benchmark_script

learning = benchmark_script("learning")


def renamed(controller, name):
    controller.name = name
    return controller


@pytest.fixture(scope="module")
def comp():
    """Rows 1 and 5, one 60 s episode each: LQR and the probe LQR as the classical entries; a copy of the probe
    LQR and a copy of LQR as two "learned" ones."""
    conditions = [c for c in table2_conditions() if c.row in (1, 5)]
    controllers = [Passive(), LQR(), ProbeLQR(), renamed(ProbeLQR(), "ppo_probe"), renamed(LQR(), "ppo_lqr")]
    comparison = compare(controllers, conditions, 60.0)
    comparison.classical = ["lqr", "probe_lqr"]
    return comparison


def test_the_verdict_reads_each_conditions_best_classical_design(comp):
    assert [comp.best_classical(i) for i in range(2)] == ["probe_lqr", "probe_lqr"]
    excess, row, best = learning.worst_cost_excess(comp, "ppo_probe")
    assert excess == pytest.approx(0.0, abs=1e-12) and best == "probe_lqr"
    excess, row, best = learning.worst_cost_excess(comp, "ppo_lqr")
    worst = max(comp.results[i]["lqr"]["cost"] / comp.results[i]["probe_lqr"]["cost"] - 1 for i in range(2))
    assert excess == pytest.approx(worst) and excess > 0.1


def test_verdicts_pass_the_copy_of_the_best_design_and_fail_the_worse_one(comp):
    lines = learning.verdicts(comp, ["ppo_probe", "ppo_lqr"], "valve")
    assert "ppo_probe: worst cost +0.0%" in lines[0] and lines[0].endswith("pass; floors: pass")
    assert "FAIL; floors: FAIL" in lines[1]
    assert learning.verdicts(comp, ["ppo_lqr"], "valve", margin=10.0)[0].endswith("pass; floors: FAIL")


def test_the_ideal_plants_floors_are_the_fixed_ones(comp):
    """On the ideal plant the floors are fixed cuts (-40% / -20% at these rows, neither the headline one)."""
    for name in ("ppo_probe", "ppo_lqr"):
        changes = [comp.change_pct(i, name) for i in range(2)]
        expected = all(ch["bow_accel_g"] <= -40 and ch["rel_bow_motion_m"] <= -20 for ch in changes)
        assert learning.meets_floors(comp, name, "ideal") == expected
    assert learning.meets_floors(comp, "ppo_probe", "ideal")


@pytest.mark.parametrize("argv, message", [
    (["--runs", "runs/x", "--imitation"], "--runs compares existing run folders"),
    (["--plant", "valve", "--imitation"], "--imitation trains the model-informed agent of the ideal plant"),
    (["--margin", "-0.1"], "--margin must be in"),
])
def test_bad_arguments_are_refused_before_any_work(argv, message, capsys):
    with pytest.raises(SystemExit):
        learning.main(argv)
    assert message in capsys.readouterr().err
