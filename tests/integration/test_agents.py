"""Controllers and the comparison: LQR and the probe baseline against the passive craft, the PPO policy
loader's errors, determinism of the table, and ``evaluate.py compare`` on the shipped policy."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from aalc_gym.presets import SEA_STATES
from agents.controllers.classical import classical_controllers
from agents.controllers.controller import Passive
from agents.controllers.lqr import LQR, ProbeLQR
from agents.controllers.policy import PRETRAINED_DIR, PRETRAINED_IMITATION_PPO_DIR, SB3Policy
from agents.evaluation.comparison import compare
from agents.evaluation.reports import to_json
from agents.evaluation.rollouts import Condition, parse_condition, table2_conditions
from agents.runs.run_folder import STATS_FILE, WEIGHTS_FILE, Normalization, save_normalization

CLASSICAL = [c.name for c in classical_controllers()]

ROOT = Path(__file__).resolve().parents[2]
FORTY_KNOTS = Condition(4, 40.0, 2, "design", 0.67, 7.5)
SCHEMA = {"heave_m", "pitch_deg", "bow_accel_g", "rel_bow_motion_m", "contact_fraction", "rms_command", "cost",
          "quadratic_cost"}


@pytest.fixture(scope="module")
def short_comparison():
    """Passive, LQR and the probe LQR at 40 kn, sea state 2, over 30 s of sea."""
    return compare([Passive(), LQR(), ProbeLQR()], [FORTY_KNOTS], sea_time_s=30.0)


def test_table2_conditions_match_the_paper():
    rows = table2_conditions()
    assert [(c.row, c.speed_kn, c.sea_state, c.condition, c.hs_m) for c in rows] == [
        (1, 30.0, 2, "lcg_fwd_5pct", 0.75), (2, 30.0, 3, "design", 1.01), (3, 30.0, 4, "design", 1.98),
        (4, 40.0, 2, "design", 0.67), (5, 40.0, 2, "overweight", 0.67)]
    assert [c.tp_s for c in rows] == [SEA_STATES[c.sea_state][1] for c in rows]  # the calibrated Tp rule


def test_lqr_beats_passive_on_bow_acceleration(short_comparison):
    passive, lqr = (short_comparison.results[0][name] for name in ("passive", "lqr"))
    assert lqr["bow_accel_g"] < 0.7 * passive["bow_accel_g"]
    assert lqr["rel_bow_motion_m"] < passive["rel_bow_motion_m"]
    assert passive["rms_command"] == 0.0 and 0 < lqr["rms_command"] <= 1.0


def test_probe_lqr_beats_lqr(short_comparison):
    lqr, probe = (short_comparison.results[0][name] for name in ("lqr", "probe_lqr"))
    assert probe["bow_accel_g"] < 0.8 * lqr["bow_accel_g"]
    assert probe["rel_bow_motion_m"] < lqr["rel_bow_motion_m"]


@pytest.mark.parametrize("condition", table2_conditions(), ids=lambda c: f"row{c.row}")
def test_lqr_closed_loop_is_stable(condition):
    env = gym.make("aalc_gym/JeffB-v1")
    env.reset(seed=0, options=condition.reset_options)
    d = env.unwrapped.dynamics.discrete
    for controller in (LQR(), ProbeLQR()):
        controller.reset(env)
        n_x = d.phi.shape[0]
        closed = d.phi - d.gamma @ controller.gains[0][:, :n_x]
        assert np.max(np.abs(np.linalg.eigvals(closed))) < 1


def test_probe_lqr_uses_the_probe_not_the_wave_force():
    """The probe baseline's command depends on the probe reading it is given (costly effort: unsaturated)."""
    env = gym.make("aalc_gym/JeffB-v1", effort_weight=1.0)
    obs, _ = env.reset(seed=3)
    a, b = ProbeLQR(), ProbeLQR()
    a.reset(env)
    b.reset(env)
    shifted = obs.copy()
    shifted[-2] += 0.05  # relative bow motion channel (m)
    u_a, u_b = a.act(obs, env), b.act(shifted, env)
    assert np.all(np.abs(u_a) < 1) and np.all(np.abs(u_b) < 1)
    assert np.max(np.abs(u_a - u_b)) > 1e-3


def test_table_is_identical_for_identical_seeds(short_comparison):
    again = compare([Passive(), LQR(), ProbeLQR()], [FORTY_KNOTS], sea_time_s=30.0)
    assert to_json(again) == to_json(short_comparison)
    other = compare([Passive(), LQR()], [FORTY_KNOTS], sea_time_s=30.0, first_seed=7)
    assert other.results[0]["passive"] != short_comparison.results[0]["passive"]


def test_compare_needs_passive_first():
    with pytest.raises(ValueError, match="passive"):
        compare([LQR(), Passive()], [FORTY_KNOTS], sea_time_s=1.0)


@pytest.mark.parametrize("text", ["35/1.2", "35/x/8", "35/1.2/8/heavy/extra"])
def test_bad_condition_text(text):
    with pytest.raises(ValueError, match="condition"):
        parse_condition(text, 1)


def test_condition_text():
    assert parse_condition("35/1.2/8", 1) == Condition(1, 35.0, None, "design", 1.2, 8.0)


# -- the PPO policy loader ---------------------------------------------------------------------------


@pytest.fixture
def run_copy(tmp_path):
    for path in PRETRAINED_DIR.iterdir():
        (tmp_path / path.name).write_bytes(path.read_bytes())
    return tmp_path


@pytest.mark.parametrize("folder", [PRETRAINED_DIR, PRETRAINED_IMITATION_PPO_DIR])
def test_shipped_policy_loads_and_acts(folder):
    """It halves the passive cost per step over a 60-s episode at 40 kn, sea state 2 (same waves)."""
    policy = SB3Policy.from_run(folder, name="ppo")
    costs = {}
    for controller in (Passive(), policy):
        env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=60.0, **controller.env_kwargs)
        obs, _ = env.reset(seed=0)
        controller.reset(env)
        rewards, done = [], False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(controller.act(obs, env))
            rewards.append(reward)
            done = terminated or truncated
        costs[controller.name] = -np.mean(rewards)
    assert costs["passive"] > 0.5
    assert costs["ppo"] < 0.5 * costs["passive"], costs


def test_corrupt_weights_file(run_copy):
    (run_copy / WEIGHTS_FILE).write_bytes(b"not a safetensors file")
    with pytest.raises(ValueError, match="policy.safetensors is not a readable weights file"):
        SB3Policy.from_run(run_copy)


def test_corrupt_stats_file(run_copy):
    (run_copy / STATS_FILE).write_bytes(b"garbage")
    with pytest.raises(ValueError, match="vecnormalize.json is not readable JSON"):
        SB3Policy.from_run(run_copy)


def test_missing_stats(run_copy):
    (run_copy / STATS_FILE).unlink()
    with pytest.raises(FileNotFoundError, match="no normalisation statistics at .*vecnormalize.json"):
        SB3Policy.from_run(run_copy)


def test_policy_runs_in_its_runs_layout():
    policy = SB3Policy.from_run(PRETRAINED_DIR)
    env = gym.make("aalc_gym/JeffB-v1", **policy.env_kwargs)
    assert env.observation_space.shape == policy.policy.observation_space.shape
    assert env.action_space.shape == policy.policy.action_space.shape


def test_wrong_observation_size(run_copy):
    policy = SB3Policy.from_run(run_copy)
    n = policy.policy.observation_space.shape[0]
    layout = {**policy.env_kwargs, "history_steps": policy.env_kwargs.get("history_steps", 0) + 1}
    env = gym.make("aalc_gym/JeffB-v1", **layout)  # two observations more
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match=rf"has observations of shape \({n},\), the env \({n + 2},\)"):
        policy.reset(env)
    with pytest.raises(ValueError, match=rf"observation of shape \({n + 2},\)"):
        policy.act(obs, env)


def test_stats_from_another_run(run_copy):
    """Stats of observations one longer than the model's."""
    n = SB3Policy.from_run(run_copy).policy.observation_space.shape[0] + 1
    save_normalization(run_copy, Normalization(np.zeros(n), np.ones(n), 10.0))
    with pytest.raises(ValueError, match="different runs"):
        SB3Policy.from_run(run_copy)


def refuse_non_json(constant: str):
    raise AssertionError(f"comparison.json holds {constant}, which is not JSON")


def test_evaluate_compare_on_the_shipped_policy(tmp_path):
    subprocess.run([sys.executable, "evaluate.py", "compare", "--sea-time", "3", "--out", str(tmp_path)],
                   cwd=ROOT, check=True, capture_output=True, text=True)
    data = json.loads((tmp_path / "comparison.json").read_text(), parse_constant=refuse_non_json)
    assert [c["row"] for c in data["conditions"]] == [1, 2, 3, 4, 5]
    assert data["conditions"][0]["change_pct_vs_passive"]["lqr"]["rms_command"] is None  # passive's is 0
    for c in data["conditions"]:
        assert {"row", "speed_kn", "sea_state", "hs_m", "tp_s", "results"} <= set(c)
        assert list(c["results"]) == ["passive", *CLASSICAL, "ppo", "imitation_ppo", "clairvoyant"]
        assert all(set(r) == SCHEMA for r in c["results"].values())
        assert c["achievable_cut_share"]["clairvoyant"] == 1.0 and c["achievable_cut_share"]["passive"] == 0.0
        assert c["results"]["passive"]["cost"] == 1.0
    assert data["bounds"] == ["clairvoyant"]
    for name in ("comparison.md", "comparison.csv", "bow_accel_spectra.png", "bow_clearance.png", "reductions.png"):
        assert (tmp_path / name).stat().st_size > 0
