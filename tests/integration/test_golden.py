"""Golden trajectories: every registered id and the action-path variants (rate limit, one and four
compartments, sensor history, short episodes across resets and autoresets), single and vector env, against a
recorded reference (tests/data/golden_trajectories.npz; regenerate with ``python -m tests.data.golden``
after an intended change of behaviour, and say so in the commit).

The tolerance (:data:`tests.data.golden.TOLERANCE`, 1e-5 of each channel's scale) covers what differs between
machines: the float32 wave synthesis's last bits, carried by the stable float64 recursion; its docstring
gives the arithmetic. On one machine two runs are byte-identical.
"""

import numpy as np
import pytest

from tests.data import golden

REFERENCE = golden.load()


@pytest.mark.parametrize("name", list(golden.CASES))
def test_matches_reference(name):
    assert golden.mismatches(REFERENCE[name], golden.rollout(golden.CASES[name])) == []


def test_reference_covers_every_case_and_the_action_path():
    assert set(REFERENCE) == set(golden.CASES)
    for ref in REFERENCE.values():
        assert ref["obs"].shape[0] == golden.STEPS
        assert ref["obs"].dtype == np.float32 and ref["reward"].dtype == np.float64
        assert "info.reward_terms.effort" in ref
    a = golden.actions(golden.CASES["JeffB-v1.single"])
    assert (np.abs(a) > 1).mean() > 0.1  # clipping acts
    contacts = sum(REFERENCE[n]["info.contact"].sum() for n in golden.CASES)
    assert contacts > 0
    short = REFERENCE["short_episodes.single"]
    assert short["reset@steps"].tolist() == [0, 50, 100] and short["truncated"].sum() == 2


@pytest.mark.parametrize("name", list(golden.CASES))
def test_reference_steps_are_far_from_the_contact_threshold(name):
    """The contact flags compare exactly: no step's relative bow motion lies within ten tolerances of the
    clearance, so a last-bit difference cannot flip one."""
    ref = REFERENCE[name]
    s = ref["info.rel_bow_motion_m"]
    clearance = np.broadcast_to(ref["reset.info.clearance_m"][:1], s.shape).copy()
    resets = ref["reset@steps"]
    for episode, step in enumerate(resets[1:], 1):  # the single env's resets after truncation
        clearance[step:] = ref["reset.info.clearance_m"][episode]
    for i, step in enumerate(ref.get("info.clearance_m@steps", [])):  # the vector env's autoresets
        clearance[step:] = ref["info.clearance_m"][i]
    margin = np.abs(s - clearance).min()
    assert margin > 10 * golden.TOLERANCE * np.abs(s).max()
    np.testing.assert_array_equal(ref["info.contact"], s > clearance)


@pytest.mark.parametrize("name", list(golden.CASES))
def test_two_fresh_runs_are_byte_identical(name):
    first, second = (golden.rollout(golden.CASES[name]) for _ in range(2))
    assert first.keys() == second.keys()
    for key in first:
        assert first[key].dtype == second[key].dtype and first[key].tobytes() == second[key].tobytes(), key


def test_the_tolerance_passes_last_digit_noise_and_fails_a_small_action_change():
    name = "JeffB-v1.single"
    case, ref = golden.CASES[name], REFERENCE[name]
    perturbed = {k: (v * (1 + 1e-6)).astype(v.dtype) if v.dtype.kind == "f" else v for k, v in ref.items()}
    assert golden.mismatches(ref, perturbed) == []
    actions = golden.actions(case)
    step = int(np.argmax(np.abs(actions[40:, 0, 0]) < 0.5)) + 40  # unclipped
    actions[step, 0, 0] += 1e-3
    problems = golden.mismatches(ref, golden.rollout(case, actions))
    assert any(p.startswith("obs:") for p in problems), problems
    assert any(p.startswith("info.pressures_pa:") for p in problems), problems


def test_mismatches_reports_keys_shapes_and_exact_fields():
    ref = REFERENCE["JeffB-v1.single"]
    assert golden.mismatches(ref, {k: v for k, v in ref.items() if k != "reward"})[0].startswith("keys differ")
    flipped = dict(ref, truncated=~ref["truncated"])
    assert golden.mismatches(ref, flipped)[0].startswith("truncated: differs")
    assert "float32" in golden.mismatches(ref, dict(ref, reward=ref["reward"].astype(np.float32)))[0]
