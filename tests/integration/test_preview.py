"""The preview controller J*(H): the clairvoyant bound with the whole episode known (one plan, or re-planned every
step), never below the bound, the LQR with no preview, the single and the batched env alike, bad arguments and
rate-limited plants refused."""

import math

import gymnasium as gym
import numpy as np
import pytest

from agents.controllers.clairvoyant import Clairvoyant
from agents.controllers.lqr import LQR
from agents.controllers.preview import Preview
from agents.evaluation.rollouts import Condition, run_episodes

EPISODE_S = 6.0
SATURATING = Condition(3, 30.0, 4, "design", 1.98, 8.8)  # the actuators saturate
CALM = {"speed_kn": 45.0, "condition": "design", "hs_m": 0.3, "tp_s": 5.0}  # the LQR stays within its bounds


SEEDS = [5, 6]


@pytest.fixture(scope="module")
def costs():
    """The quadratic cost of each episode (2 x 6 s, in the vector env) of the bound and of the previews."""
    entries = [Clairvoyant(), Preview(EPISODE_S, EPISODE_S), Preview(EPISODE_S), Preview(0.0), Preview(0.5, 0.25),
               Preview(1.0, 0.25), Preview(2.0, 0.25)]
    return {c.name: run_episodes(c, SATURATING, SEEDS, EPISODE_S).episode_quadratic_costs() for c in entries}


def test_one_plan_of_the_whole_episode_is_the_bound(costs):
    np.testing.assert_allclose(costs["preview_6s_replan_6s"], costs["clairvoyant"], rtol=1e-9)


def test_replanning_every_step_with_the_whole_episode_known_is_the_bound(costs):
    """The principle of optimality: a re-plan from the state the plan predicted learns nothing new."""
    np.testing.assert_allclose(costs["preview_6s_replan_0s"], costs["clairvoyant"], rtol=1e-9)


def test_every_preview_is_at_or_above_the_bound_and_foresight_pays(costs):
    bound = costs["clairvoyant"]
    previews = [costs[f"preview_{h:g}s_replan_{r:g}s"] for h, r in ((0, 0), (0.5, 0.25), (1, 0.25), (2, 0.25))]
    assert all(np.all(cost >= bound * (1 - 1e-12)) for cost in previews)
    assert np.all(bound < previews[-1]) and np.all(previews[-1] < previews[0])  # the saturating sea: they differ


def test_no_preview_is_the_lqr_within_its_bounds():
    """H = 0 is the LQR's -K x (the terminal Riccati cost-to-go alone): equal to the LQR entry's commands (float32)
    while no bound binds."""
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=EPISODE_S)
    obs, _ = env.reset(seed=7, options=CALM)
    preview, lqr = Preview(0.0), LQR()
    preview.reset(env)
    lqr.reset(env)
    commands, reference = [], []
    for _ in range(env.unwrapped.max_steps):
        commands.append(preview.act(obs, env))
        reference.append(lqr.act(obs, env))
        obs, *_ = env.step(commands[-1])
    commands = np.array(commands)
    assert 0.2 < np.abs(commands).max() < 0.9
    np.testing.assert_allclose(commands, reference, rtol=0, atol=1e-6)


def test_the_single_env_gives_the_batched_commands():
    single, batched = (run_episodes(Preview(1.0, 0.25), SATURATING, SEEDS, EPISODE_S, batched=b)
                       for b in (False, True))
    np.testing.assert_allclose(single.command, batched.command, rtol=0, atol=1e-12)
    assert np.abs(batched.command).max() == 1.0


@pytest.mark.parametrize(("args", "message"), [
    ((-1.0,), "horizon_s must be in"), ((math.nan,), "horizon_s must be a finite number"),
    ((1.0, 2.0), "replan_s must be in"), ((1.0, math.nan), "replan_s must be a finite number"),
    ((0.0, 0.05), "replan_s must be in"), ((1.0, -0.25), "replan_s must be in")])
def test_bad_arguments_are_refused(args, message):
    with pytest.raises(ValueError, match=message):
        Preview(*args)


def test_a_horizon_between_control_steps_is_refused():
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=1.0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="horizon_s must be a whole number of control steps of 0.05 s, got 0.12 s"):
        Preview(0.12).reset(env)


@pytest.mark.parametrize("plant", [{"rate_limit_pa_s": 1e4}, {"actuator": "linear"}])
def test_a_rate_limited_plant_is_refused(plant):
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=1.0, **plant)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not a rate-limited plant"):
        Preview(0.5).reset(env)
