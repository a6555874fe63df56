"""The held-out split: aalc_gym/JeffBTrainHeldIn-v1 never draws the HELD_OUT speeds, sea state or spectrum, and
aalc_gym/JeffBHeldOut-v1 draws nothing else, in the same observation layout. (Gymnasium's and SB3's checkers
run on every id in tests/integration/test_env.py.)"""

import gymnasium as gym
import numpy as np
import pytest

from aalc_gym.envs import ENV_IDS, ENV_KWARGS, HELD_OUT
from aalc_gym.presets import SEA_STATES

HELD_IN_ID, HELD_OUT_ID = "aalc_gym/JeffBTrainHeldIn-v1", "aalc_gym/JeffBHeldOut-v1"
DRAWS = 64
"""Resets per id: each missing sea state of the held-in id would go undrawn with probability 2^-64."""

HELD_OUT_HS_M = {SEA_STATES[n][0] for n in HELD_OUT["sea_state"]}
LOW_KN, HIGH_KN = HELD_OUT["speed_kn"]


def draws(env_id, seed):
    """The speed (kn), Hs (m), spectrum and loading of DRAWS episodes: one reset of DRAWS sub-envs."""
    envs = gym.make_vec(env_id, num_envs=DRAWS, vectorization_mode="vector_entry_point")
    envs.reset(seed=seed)
    return [(e.setup.speed_kn, e.setup.sea.hs_m, e.setup.sea.spectrum, e.setup.condition) for e in envs.episodes]


def test_both_ids_are_registered():
    assert {HELD_IN_ID, HELD_OUT_ID} <= set(ENV_IDS)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_held_in_id_never_draws_a_held_out_speed_sea_state_or_spectrum(seed):
    drawn = draws(HELD_IN_ID, seed)
    speeds = np.array([d[0] for d in drawn])
    assert np.all((speeds >= 25.0) & (speeds <= LOW_KN)) and speeds.max() > LOW_KN - 2.0
    assert {d[1] for d in drawn} == {SEA_STATES[2][0], SEA_STATES[4][0]}  # both, neither held out
    assert not {d[1] for d in drawn} & HELD_OUT_HS_M
    assert {d[2] for d in drawn} == {"bretschneider"}
    assert {d[3] for d in drawn} == {"design", "lcg_fwd_5pct", "overweight"}


@pytest.mark.parametrize("seed", [0, 1])
def test_the_held_out_id_draws_only_the_held_out_conditions(seed):
    drawn = draws(HELD_OUT_ID, seed)
    speeds = np.array([d[0] for d in drawn])
    assert np.all((speeds >= LOW_KN) & (speeds <= HIGH_KN))
    assert {d[1] for d in drawn} == HELD_OUT_HS_M
    assert {d[2] for d in drawn} == {HELD_OUT["spectrum"]} == {"jonswap"}
    assert {d[3] for d in drawn} == {"design", "lcg_fwd_5pct", "overweight"}


def test_a_policy_trained_on_the_held_in_id_runs_on_the_held_out_one():
    held_in, held_out = gym.make(HELD_IN_ID), gym.make(HELD_OUT_ID)
    assert held_in.observation_space == held_out.observation_space
    assert held_in.action_space == held_out.action_space
    # the held-in id is JeffBTrain-v1 (the shipped policy's variant) with the held-out conditions taken out
    train = ENV_KWARGS["aalc_gym/JeffBTrain-v1"]
    assert {k: v for k, v in ENV_KWARGS[HELD_IN_ID].items() if k not in HELD_OUT} == \
        {k: v for k, v in train.items() if k not in HELD_OUT}
    assert ENV_KWARGS[HELD_IN_ID]["sea_state"] == tuple(s for s in train["sea_state"] if s not in HELD_OUT["sea_state"])
