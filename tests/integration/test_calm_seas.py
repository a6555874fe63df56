"""Calm seas: from Hs 1e-300 m to the cushion's limit, every id's reset refuses a sea with a one-line ValueError
naming the bound, or its rewards and observations over an episode of full commands are finite and in their
documented ranges (the env's manual, Rewards: the normalising sigmas' floor, aalc_gym.envs.task.STD_FLOOR)."""

import json
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym  # noqa: F401  (registers the ids)
from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.craft import CONDITIONS
from aalc_gym.derivatives import SPEED_RANGE_KN
from aalc_gym.envs import ENV_IDS, JeffBEnv
from aalc_gym.envs.task import OBS_BOUND, STD_FLOOR
from aalc_gym.presets import SEA_STATES, passive_model
from aalc_gym.waves import SPECTRA, Sea

ROOT = Path(__file__).resolve().parents[2]
CUSHION_LIMIT_M = 2 * 1.524
"""The largest Hs whose trough (Hs / 2 at the default trough_depth_ratio) stays below the cushion height."""
MIN_STEP_REWARD = -1e5
"""The manual's bound on a step's reward at the default weights, full commands in calm water included."""


def full_commands(env: JeffBEnv, steps: int):
    """Full commands, -1 and +1 in turn for 1 s each (near the craft's heave-pitch resonance), every compartment
    alike for 10 s, then fore and aft opposed for 10 s (pitch), and so on: the rewards and observations."""
    alike = np.ones(env.action_space.shape, np.float32)
    opposed = np.where(np.arange(alike.size) % 2, -1, 1).astype(np.float32)
    for k in range(steps):
        command = opposed if (k // 200) % 2 else alike
        obs, reward, *_ = env.step(command if (k // 20) % 2 else -command)
        yield reward, obs


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_every_sea_from_calm_to_the_cushion_is_refused_by_its_bound_or_well_posed(env_id):
    env = gym.make(env_id).unwrapped
    accepted = 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no divide-by-zero or overflow on the way
        for seed, hs in enumerate(np.logspace(-300, np.log10(CUSHION_LIMIT_M), 40)):
            try:
                obs, _ = env.reset(seed=seed, options={"hs_m": float(hs), "tp_s": 8.0})  # the ids' draws vary
            except ValueError as err:
                message = str(err)
                assert "\n" not in message and "hs_m" in message and "cushion height 1.524 m" in message
                assert hs >= CUSHION_LIMIT_M * (1 - 1e-12)
                continue
            accepted += 1
            assert np.isfinite(obs).all() and (np.abs(obs) <= OBS_BOUND).all()
            for reward, obs in full_commands(env, env.max_steps):
                assert np.isfinite(reward) and MIN_STEP_REWARD <= reward <= 0, (hs, reward)
                assert np.isfinite(obs).all() and (np.abs(obs) <= OBS_BOUND).all(), hs
    assert accepted == 39  # all but the cushion's limit itself


@pytest.mark.parametrize("options", [
    {"hs_m": 1e-6, "tp_s": 8.0},  # was -9.9e6 per step
    {"hs_m": 1e-100, "tp_s": 8.0},  # was -9.9e194
    {"hs_m": 1e-160, "tp_s": 8.0},  # was -inf and NaN
    {"hs_m": 5e-324, "tp_s": 3.0},  # the smallest positive float
    {"waves": "regular", "wave_height_m": 1e-300},  # was -inf
])
def test_calm_water_rewards_are_finite_and_normalised_by_the_floor(options):
    env = JeffBEnv(max_duration_seconds=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env.reset(seed=0, options=options)
        rewards = [reward for reward, _ in full_commands(env, env.max_steps)]
    assert env.control_model().passive_std == STD_FLOOR
    assert np.isfinite(rewards).all() and MIN_STEP_REWARD <= min(rewards) and max(rewards) < 0


def test_the_passive_craft_costs_nothing_in_calm_water_and_about_one_at_table_2_seas():
    """Below the floor the passive cost per step is (sigma_passive / floor)^2, not the 1 of a Table 2 sea (at Hs
    1e-50 it was -0.0032 from an underflowing normalisation)."""
    env = JeffBEnv()
    for options, low, high in [({"hs_m": 1e-50, "tp_s": 8.0}, -1e-90, 0.0), ({"sea_state": 2}, -1.5, -0.6)]:
        env.reset(seed=0, options=options)
        zeros = np.zeros(env.action_space.shape, np.float32)
        mean = np.mean([env.step(zeros)[1] for _ in range(env.max_steps)])
        assert low <= mean <= high, (options, mean)


def test_the_floor_is_below_every_table_2_sea():
    """The floor leaves the reward of every preset sea unchanged: the passive sigmas over the speed range, the
    loading conditions, the sea states and the spectra are all above it (by a factor of 9 or more)."""
    lowest = np.full(2, np.inf)
    for speed_kn in np.linspace(*SPEED_RANGE_KN, 6):
        for condition in CONDITIONS:
            model = passive_model(float(speed_kn), condition)
            for hs_m, tp_s in SEA_STATES.values():
                for spectrum in SPECTRA:
                    significant = model.significant_values(Sea(hs_m, tp_s, spectrum))
                    sigmas = significant["bow_accel_g"] * GRAVITY_M_S2 / 4, significant["rel_bow_motion_m"] / 4
                    lowest = np.minimum(lowest, sigmas)
    assert (lowest > 9 * np.array(STD_FLOOR)).all(), lowest


@pytest.mark.parametrize(("options", "bound"), [
    ({"hs_m": 1e300, "tp_s": 8.0}, r"hs_m must be in \(0, 6\] m, got 1e\+300"),  # was a bare OverflowError
    ({"hs_m": float("inf"), "tp_s": 8.0}, r"hs_m must be a finite number in \(0, 6\] m"),  # was "(0, inf]"
    ({"hs_m": 0.0, "tp_s": 8.0}, r"hs_m must be in \(0, 6\] m, got 0.0"),
    ({"waves": "regular", "wave_height_m": 1e300}, r"wave_height_m / wavelength_m = 2.04e\+298: a wave steeper"),
])
def test_out_of_range_seas_are_one_line_naming_the_bound(options, bound):
    with pytest.raises(ValueError, match=bound) as error:
        JeffBEnv().reset(seed=0, options=options)
    assert "\n" not in str(error.value)


def test_the_comparison_refuses_a_calm_condition_by_its_bound_and_finishes_at_it(tmp_path):
    """``--condition 35/1e-7/8`` was a LinAlgError from the LQR design after the work began; a comparison's costs
    are ratios to the passive craft's, which vanishes in calm water, so its conditions start at 1 cm. At that
    bound and at Hs 0.05 m the clairvoyant bound's solver finishes (it ran for minutes at Hs 0.05-0.1 m) and
    costs least, and at 0.05 m every classical design costs less than the passive craft."""
    command = [sys.executable, "evaluate.py", "compare", "--sea-time", "3", "--workers", "1"]
    refused = subprocess.run([*command, "--condition", "35/1e-7/8", "--out", str(tmp_path / "refused")], cwd=ROOT,
                             capture_output=True, text=True, timeout=600)
    assert refused.returncode == 2 and refused.stderr.strip().splitlines()[-1].endswith(
        "condition '35/1e-7/8': Hs must be in [0.01, 3.048) m, got 1e-07")
    assert not (tmp_path / "refused").exists()
    out = tmp_path / "calm"
    result = subprocess.run([*command, "--condition", "50/0.01/3", "--condition", "30/0.05/5", "--out", str(out)],
                            cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    comparison = json.loads((out / "comparison.json").read_text())
    for condition in comparison["conditions"]:
        costs = {name: entry["cost"] for name, entry in condition["results"].items()}
        assert all(np.isfinite(c) for c in costs.values()), costs
        bound = costs.pop("clairvoyant")
        assert bound < min(costs.values()), (bound, costs)
        if condition["hs_m"] == 0.05:  # no classical design saturates into a limit cycle (lqr: 50, now 0.57)
            assert max(costs[name] for name in comparison["classical"]) < 1, costs


@pytest.mark.parametrize("options", [{"speed_kn": 35.0, "hs_m": 1e-7, "tp_s": 8.0},
                                     {"speed_kn": 40.0, "hs_m": 1e-300, "tp_s": 6.0}])
def test_every_classical_design_commands_finitely_in_calm_water(options):
    """The designs from the env's control model at calm seas (the LQR's Riccati equation was singular at Hs
    1e-7 m, the probe's wave model at 1e-300 m): finite commands within the bounds."""
    from agents.controllers.classical import classical_controllers

    env = JeffBEnv(max_duration_seconds=3.0)
    for controller in classical_controllers():
        obs, _ = env.reset(seed=0, options=options)
        controller.reset(env)
        for _ in range(env.max_steps):
            action = controller.act(obs, env)
            assert np.isfinite(action).all() and (np.abs(action) <= 1).all(), controller.name
            obs, *_ = env.step(action)


def test_designs_that_saturation_destabilises_are_redone_and_table_2_designs_are_not():
    """The plain LQR at 30 kn, Hs 0.05 m, Tp 5 s is stable only at its full gain (a clipped command lowers it: it
    cost 50 times the passive craft); the saturation-safe design is stable at every factor; at the Table 2 seas
    (and at Hs 0.1 m) the first design already is, so those designs are unchanged."""
    from agents.controllers.lqr import lqr_gain, probe_model, saturation_safe_gain, stable_under_saturation

    env = JeffBEnv()
    for options, first_passes in [({"speed_kn": 30.0, "hs_m": 0.05, "tp_s": 5.0}, False),
                                  ({"speed_kn": 40.0, "hs_m": 0.1, "tp_s": 6.0}, True),
                                  *(({"speed_kn": v, "sea_state": s}, True) for v in (25.0, 50.0) for s in (2, 4))]:
        env.reset(seed=0, options=options)
        model = env.control_model()
        for phi, gamma, rows, effort in [(model.discrete.phi, model.discrete.gamma, *model.cost_rows()[::2]),
                                         probe_model(model, 30)]:
            first = lqr_gain(phi, gamma, rows, effort)
            assert stable_under_saturation(phi, gamma, first) is first_passes, options
            safe = saturation_safe_gain(phi, gamma, rows, effort)
            assert stable_under_saturation(phi, gamma, safe)
            assert bool((safe == first).all()) is first_passes


def test_the_reward_bound_follows_from_the_commands_peak_gain():
    """The manual's -1e5: from rest in calm water, |a_B| and |s| stay below the l1 norms of the impulse responses
    from the commands (|u| <= 1), so a step costs at most w_a/W (l1_a / floor_a)^2 + w_s/W (l1_s / floor_s)^2 + w_u:
    below 3e4 for the nominal crafts at 25-50 kn, a third of the bound (the drawn crafts' margin)."""
    env = JeffBEnv()
    for speed_kn in (25.0, 37.5, 50.0):
        for condition in CONDITIONS:
            env.reset(seed=0, options={"speed_kn": speed_kn, "condition": condition, "hs_m": 1e-300, "tp_s": 8.0})
            model = env.control_model()
            response, l1 = model.discrete.gamma, np.zeros(2)
            for _ in range(3000):  # the slowest mode decays as 0.98^k
                l1 += np.abs(model.output_rows @ response).sum(axis=1)
                response = model.discrete.phi @ response
            shares = np.array(model.weights.output_shares())
            bound = shares @ (l1 / np.array(STD_FLOOR)) ** 2 + model.weights.effort
            assert bound < -MIN_STEP_REWARD / 3, (speed_kn, condition, bound)
