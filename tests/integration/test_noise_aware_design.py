"""The probe designs with noisy sensors: the control model's noise of eta_B as the designs read it, against the
env's; the noise-aware wave model's analytic cost on the noisy channels, against the same design fitted for an
exact probe, the short design and the causal reference; and its simulated cost."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym
from aalc_gym import causal
from aalc_gym.causal_sensors import probe_law_taps, sensor_law_cost
from aalc_gym.envs.reference import causal_reference, measured_sensors
from aalc_gym.presets import SEA_STATES
from aalc_gym.table2 import RUNS
from agents.controllers.controller import Passive, with_env
from agents.controllers.lqr import ProbeLQR
from agents.evaluation.comparison import compare
from agents.evaluation.rollouts import table2_conditions

ROWS = {run.row: run for run in RUNS}
GRID = 2**14


def row_model(row: int, noise_scale: float):
    run = ROWS[row]
    env = gym.make(aalc_gym.ENV_IDS[0], sensor_noise_scale=noise_scale).unwrapped
    env.reset(seed=0, options={"speed_kn": run.speed_kn, "condition": run.condition, "hs_m": run.hs_m,
                               "tp_s": SEA_STATES[run.sea_state][1]})
    return env.control_model()


def test_the_control_models_probe_noise_is_the_envs():
    """eta_B read as the designs read it (probe minus the measured bow motion) less the true eta_B: its variance
    about the episode's mean (the bias) is ``probe_noise_m2`` within the sampling error of 1200 samples (the
    sample variance's relative sd is sqrt(2 / 1200) = 4%; 15% is nearly 4 sd)."""
    env = gym.make(aalc_gym.ENV_IDS[0], sensor_noise_scale=2.0).unwrapped
    obs, _ = env.reset(seed=3)
    model = env.control_model()
    index, bow = model.observation_index["rel_bow_motion"], model.output_rows[1]
    error = []
    for a in np.random.default_rng(0).uniform(-1, 1, (1200, model.n_compartments)).astype(np.float32):
        obs, _, _, _, info = env.step(a)
        read = obs[index] / model.observation_scale[index] - env.measured_state @ bow
        error.append(read - (info["rel_bow_motion_m"] - env.state @ bow))
    assert model.sensor_noise_scale == 2.0
    assert np.var(error) == pytest.approx(model.probe_noise_m2, rel=0.15)
    assert row_model(1, 0.0).probe_noise_m2 == 0.0


@pytest.fixture(scope="module")
def noisy_row():
    """(model, problem, the documented sensors) of Table 2 row 1 at the sensors' documented noise."""
    model = row_model(1, 1.0)
    return model, causal.from_control_model(model, GRID), measured_sensors(model, 1.0)


def law_cost(design: ProbeLQR, design_model, noisy_row) -> float:
    """The analytic cost of ``design``'s law, designed on ``design_model``, on the noisy channels of ``noisy_row``."""
    model, problem, sensors = noisy_row
    gain = design.design_gain(design_model)
    taps = probe_law_taps(gain[:, : problem.n_x], gain[:, problem.n_x:].T, model.output_rows)  # on [x, a_B, s]
    return sensor_law_cost(problem, sensors, taps)


def test_the_noise_aware_long_law_beats_the_exact_probes_and_the_short_one(noisy_row):
    """At the documented noise (row 1: eta_B read with 0.059 m of noise, 10% of its variance) the long law fitted
    for an exact probe amplifies the noise (measured: 17 times the passive cost); the noise-aware one (0.166)
    costs less than the short design (0.193) and more than the causal reference on the same channels (0.105)."""
    model = noisy_row[0]
    exact = dataclasses.replace(model, sensor_noise_scale=0.0)
    aware, blind = (law_cost(ProbeLQR.long(), m, noisy_row) for m in (model, exact))
    short = law_cost(ProbeLQR(), model, noisy_row)
    reference = causal_reference(model, 1.0, GRID).cost
    assert reference < aware < short < blind
    assert blind > 10 * aware


def test_the_long_designs_keep_their_gain_with_noisy_sensors():
    """Simulated at the documented noise (one 60 s episode at rows 1 and 5): the long probe LQR at most the
    short one's cost, both well below passive (noise-blind, the long law cost about passive at these rows)."""
    conditions = [c for c in table2_conditions() if c.row in (1, 5)]
    controllers = with_env([Passive(), ProbeLQR(), ProbeLQR.long()], {"sensor_noise_scale": 1.0})
    comp = compare(controllers, conditions, 60.0)
    for i in range(len(conditions)):
        cost = {n: comp.results[i][n]["cost"] for n in comp.controllers}
        assert cost["probe_lqr_long"] < cost["probe_lqr"] < 0.5
