"""The clairvoyant bound: bounded commands, a replay that reproduces its prediction, optimality against scipy's
bounded least squares, and no controller below it."""

import gymnasium as gym
import numpy as np
import pytest
from scipy.optimize import lsq_linear

from aalc_gym.constants import GRAVITY_M_S2
from agents.clairvoyant import Clairvoyant, box_qp, kkt_violation, normal_matrices, plan_episode
from agents.compare import Condition, compare
from agents.controller import Passive
from agents.lqr import ProbeLQR

SEA_STATE_4 = {"speed_kn": 30.0, "condition": "design", "hs_m": 1.98, "tp_s": 8.8}  # saturates the actuators


def short_env(n_compartments=2):
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=6.0, n_compartments=n_compartments)
    env.reset(seed=7, options=SEA_STATE_4)
    return env


@pytest.mark.parametrize("n_compartments", [2, 4])
def test_plan_is_bounded_and_its_replay_reproduces_the_prediction(n_compartments):
    env = short_env(n_compartments)
    plan = plan_episode(env)
    assert plan.commands.shape == (120, n_compartments)
    assert np.abs(plan.commands).max() <= 1.0
    assert np.mean(np.abs(plan.commands) > 0.999) > 0.2  # the bounds bind: not an unconstrained solution
    outputs, cost, contact = [], [], []
    for u in plan.commands:
        _, reward, _, _, info = env.step(u)
        outputs.append((info["bow_accel_g"] * GRAVITY_M_S2, info["rel_bow_motion_m"]))
        cost.append(-reward)
        contact.append(info["contact"])
    np.testing.assert_allclose(outputs, plan.outputs, rtol=0, atol=1e-9 * np.abs(plan.outputs).max())
    quadratic = np.mean(cost) - env.unwrapped.settings.contact_penalty * np.mean(contact)
    assert quadratic == pytest.approx(plan.quadratic_cost, rel=1e-9)
    assert plan.quadratic_cost < 0.5  # passive is about 1


def test_four_compartments_reach_the_same_bound_as_the_pairs():
    assert plan_episode(short_env(4)).quadratic_cost == pytest.approx(plan_episode(short_env(2)).quadratic_cost,
                                                                       rel=1e-9)


def test_pivoting_matches_scipy_bounded_least_squares():
    rng = np.random.default_rng(0)
    lifted, target = rng.normal(size=(80, 40)), 20 * rng.normal(size=80)
    hessian, inverse = normal_matrices(lifted, 0.01)
    u = box_qp(hessian, inverse, lifted.T @ target)
    system = np.vstack([lifted, 0.1 * np.eye(40)])
    reference = lsq_linear(system, np.concatenate([-target, np.zeros(40)]), bounds=(-1, 1), method="bvls").x
    assert np.mean(np.abs(u) == 1.0) > 0.2
    np.testing.assert_allclose(u, reference, atol=1e-9)
    assert kkt_violation(hessian, lifted.T @ target, u) < 1e-10


def test_no_controller_beats_the_bound():
    condition = Condition(3, 30.0, 4, "design", 1.98, 8.8)
    comp = compare([Passive(), ProbeLQR(), Clairvoyant()], [condition], sea_time_s=10.0)
    results = comp.results[0]
    assert comp.bounds == ["clairvoyant"]
    assert results["passive"]["cost"] == 1.0 and results["passive"]["quadratic_cost"] == 1.0
    assert results["clairvoyant"]["quadratic_cost"] < results["probe_lqr"]["quadratic_cost"] < 1.0
    assert comp.cut_share(0, "clairvoyant") == 1.0 and comp.cut_share(0, "passive") == 0.0
    assert 0 < comp.cut_share(0, "probe_lqr") < 1


def test_the_bound_needs_a_fresh_episode_and_no_rate_limit():
    env = short_env()
    env.step(np.zeros(2, np.float32))
    with pytest.raises(RuntimeError, match="just reset"):
        plan_episode(env)
    limited = gym.make("aalc_gym/JeffB-v1", rate_limit_pa_s=1e4)
    limited.reset(seed=0)
    with pytest.raises(ValueError, match="rate limit"):
        plan_episode(limited)
