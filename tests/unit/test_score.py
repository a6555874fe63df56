"""The bound-normalised score: its closed form, its refusals, and the reference costs it is read against."""

import numpy as np
import pytest

from aalc_gym.score import TOLERANCE, Reference, bound_normalised_score, reference, references


def test_score_is_zero_for_the_passive_cost_one_for_the_bound_and_linear_between():
    assert bound_normalised_score(0.9, 0.9, 0.3) == 0.0
    assert bound_normalised_score(0.3, 0.9, 0.3) == 1.0
    assert bound_normalised_score(0.6, 0.9, 0.3) == pytest.approx(0.5, rel=1e-15)
    assert bound_normalised_score(1.2, 0.9, 0.3) == pytest.approx(-0.5, rel=1e-15)  # worse than passive
    scores = bound_normalised_score([0.9, 0.6], np.array([0.9, 1.2]), 0.3)
    np.testing.assert_allclose(scores, [0.0, 2 / 3], rtol=1e-15)


def test_a_score_above_one_beyond_the_tolerance_is_refused_naming_it():
    cut = 0.6
    assert bound_normalised_score(0.3 - 0.5 * TOLERANCE * cut, 0.9, 0.3) > 1  # rounding of the bound: accepted
    with pytest.raises(ValueError, match=r"score of 1\.00000[0-9]*.* above 1 \+ the bound solver's tolerance 1e-06"):
        bound_normalised_score(0.3 - 2 * TOLERANCE * cut, 0.9, 0.3)
    with pytest.raises(ValueError, match=r"score of 2\.0 .*tolerance 1e-06"):
        bound_normalised_score([1.0, 0.0], [1.0, 1.0], [0.5, 0.5])  # one bad episode refuses the set


@pytest.mark.parametrize(("args", "message"), [
    ((float("nan"), 0.9, 0.3), "the cost must be finite, got nan"),
    ((0.5, float("inf"), 0.3), "the passive cost must be finite, got inf"),
    ((0.5, 0.9, 0.9), "the bound cost must be below the passive cost, got bound 0.9 and passive 0.9"),
])
def test_bad_costs_are_refused(args, message):
    with pytest.raises(ValueError, match=message):
        bound_normalised_score(*args)


def test_references_cover_every_table2_row_and_comparison_seed_on_three_plants():
    doc = references()
    assert doc["env_id"] == "aalc_gym/JeffB-v1" and doc["episode_s"] == 60.0
    assert doc["seeds"] == list(range(1_000_000, 1_000_010))
    assert {name: p["env_kwargs"] for name, p in doc["plants"].items()} == {
        "ideal": {}, "valve": {"actuator": "linear"}, "valve_slow": {"actuator": "linear", "valve": "slow"}}
    for plant in doc["plants"].values():
        assert list(plant["rows"]) == ["1", "2", "3", "4", "5"]
        for row in plant["rows"].values():
            passive, bound = np.array(row["passive_cost"]), np.array(row["bound_cost"])
            assert passive.shape == bound.shape == (10,)
            assert np.all((passive > 0.9) & (passive < 1.1))  # the cost is normalised: passive about 1
            assert np.all(bound < 0.5 * passive)  # the cut exceeds half the passive cost (TOLERANCE's premise)
    ideal, slow = (doc["plants"][p]["rows"]["3"] for p in ("ideal", "valve_slow"))
    np.testing.assert_allclose(slow["passive_cost"], ideal["passive_cost"], rtol=1e-12)  # zero command: passive
    assert np.all(np.array(slow["bound_cost"]) > ideal["bound_cost"])  # less authority, a higher bound


def test_reference_lookup_and_its_errors():
    doc = references()
    ref = reference("valve", 2, 1_000_003)
    assert ref == Reference(doc["plants"]["valve"]["rows"]["2"]["passive_cost"][3],
                            doc["plants"]["valve"]["rows"]["2"]["bound_cost"][3])
    assert ref.score(ref.bound_cost) == 1.0 and ref.score(ref.passive_cost) == 0.0
    with pytest.raises(ValueError, match="unknown plant 'valve_nonlinear'; valid values: ideal, valve, valve_slow"):
        reference("valve_nonlinear", 1, 1_000_000)
    with pytest.raises(ValueError, match=r"row must be an integer \[1, 5\], got 6"):
        reference("ideal", 6, 1_000_000)
    with pytest.raises(ValueError, match="unknown seed 7; valid values: 1000000, "):
        reference("ideal", 1, 7)
