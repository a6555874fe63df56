"""The clairvoyant bound: bounded (and rate-limited) commands, a replay that reproduces its prediction,
optimality against scipy's bounded least squares and the rate-limited QP's optimality conditions, no controller
below it, and the linearised plan on the orifice valve named an estimate."""

import gymnasium as gym
import numpy as np
import pytest
from scipy.optimize import lsq_linear

from aalc_gym.constants import GRAVITY_M_S2
from agents.common.plants import PLANTS
from agents.controllers.clairvoyant import (
    ESTIMATE_NAME,
    Clairvoyant,
    SetUp,
    actuator_path,
    box_qp,
    gram_matrix,
    kkt_violation,
    lifted_map,
    mirror_upper,
    normal_matrices,
    plan_episode,
    slew_kkt_violation,
    slew_qp,
)
from agents.controllers.classical import classical_controllers
from agents.controllers.controller import Passive
from agents.controllers.lqr import LQR, ProbeLQR
from agents.evaluation.comparison import compare
from agents.evaluation.reports import to_json, to_markdown
from agents.evaluation.rollouts import Condition, table2_conditions

SEA_STATE_4 = {"speed_kn": 30.0, "condition": "design", "hs_m": 1.98, "tp_s": 8.8}  # saturates the actuators


def short_env(n_compartments=2, **plant):
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=6.0, n_compartments=n_compartments, **plant)
    env.reset(seed=7, options=SEA_STATE_4)
    return env


def assert_replay_reproduces(env, plan):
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


@pytest.mark.parametrize("n_compartments", [2, 4])
def test_plan_is_bounded_and_its_replay_reproduces_the_prediction(n_compartments):
    env = short_env(n_compartments)
    plan = plan_episode(env)
    assert plan.commands.shape == (120, n_compartments)
    assert np.abs(plan.commands).max() <= 1.0
    assert np.mean(np.abs(plan.commands) > 0.999) > 0.2  # the bounds bind: not an unconstrained solution
    assert_replay_reproduces(env, plan)


@pytest.mark.parametrize("plant", [{"actuator": "linear"}, {"actuator": "linear", "valve": "slow"},
                                   {"rate_limit_pa_s": 1e4}])
def test_rate_limited_plan_keeps_the_limits_and_its_replay_reproduces_the_prediction(plant):
    """The replay matches to rounding: the plan is the solver's solution passed through the actuator's clip and
    slew, which the env applies again."""
    env = short_env(**plant)
    model = env.unwrapped.control_model()
    plan = plan_episode(env)
    steps = np.diff(plan.commands, axis=0, prepend=0.0)
    assert np.all(plan.commands >= model.command_lower) and np.all(plan.commands <= model.command_upper)
    # a step at the limit, u_k - u_(k-1) recomputed here, may round one ulp (of |u| <= 1) above it
    assert np.abs(steps).max() <= model.command_slew_per_step + 2 * np.finfo(float).eps
    assert np.mean(np.abs(steps) > model.command_slew_per_step - 1e-6) > 0.05  # the rate limit binds
    assert np.mean(plan.commands >= model.command_upper - 1e-6) > 0.05  # so does the upper bound
    assert_replay_reproduces(env, plan)


def episode_qp(env, slew=None):
    """The plan's QP of ``env``'s episode: its set-up, the dense H and c, the bounds and the slew per step."""
    model = env.unwrapped.control_model(true_plant=True)
    rows, scale, effort = model.cost_rows()
    steps = model.max_steps
    setup = SetUp(model.discrete, rows, effort, steps)
    target = (plan_episode(env).passive_outputs * scale).T.ravel()
    lower, upper = np.repeat(model.command_lower, steps), np.repeat(model.command_upper, steps)
    return (setup, target, setup.normal[0], setup.lifted.T @ target, lower, upper,
            model.command_slew_per_step if slew is None else slew)


def test_rate_limited_plan_meets_the_optimality_conditions():
    """KKT of the rate-limited QP, checked on the dense form: PIQP stops at 1e-9 on its own residuals, which
    leaves complementarity products of a few 1e-8 relative; a feasible point off the optimum fails the check."""
    setup, target, hessian, linear, lower, upper, slew = episode_qp(short_env(actuator="linear"))
    u, beta, lam = slew_qp(setup, target, lower, upper, slew)
    assert slew_kkt_violation(hessian, linear, u, lower, upper, slew, 2, beta, lam) < 1e-7
    worse = actuator_path(0.99 * u, lower, upper, slew, setup.steps)
    assert slew_kkt_violation(hessian, linear, worse, lower, upper, slew, 2, beta, lam) > 1e-4
    assert worse @ hessian @ worse / 2 + linear @ worse > u @ hessian @ u / 2 + linear @ u


def test_sparse_rate_limited_qp_without_a_binding_slew_matches_the_pivoting():
    """The state-space form and the dense normal equations are the same problem: with a slew larger than the
    command range the two solvers agree on the objective to rounding (a residual r moves it by O(r^2); the
    commands themselves only to sqrt(gap / effort) in the flattest directions)."""
    setup, target, hessian, linear, lower, upper, _ = episode_qp(short_env(actuator="linear"))
    u = actuator_path(slew_qp(setup, target, lower, upper, 10.0)[0], lower, upper, 10.0, setup.steps)
    exact = box_qp(hessian, setup.normal[1], linear, lower, upper)
    assert np.mean(exact >= upper) > 0.1
    f, f_exact = (v @ hessian @ v / 2 + linear @ v for v in (u, exact))
    assert f == pytest.approx(f_exact, rel=1e-12)


def test_four_compartments_reach_the_same_bound_as_the_pairs():
    assert plan_episode(short_env(4)).quadratic_cost == pytest.approx(plan_episode(short_env(2)).quadratic_cost,
                                                                       rel=1e-9)


@pytest.mark.parametrize("n_compartments", [2, 4])
def test_the_gram_matrix_of_the_toeplitz_recursion_is_the_dense_product(n_compartments):
    """G'G by running sums along its diagonals equals the dense product G'G to rounding, symmetric."""
    rng = np.random.default_rng(1)
    markov = rng.normal(size=(50, 2, n_compartments)) * np.exp(-0.1 * np.arange(50))[:, None, None]
    lifted = lifted_map(markov)
    gram = gram_matrix(markov)
    np.testing.assert_allclose(gram, lifted.T @ lifted, rtol=0, atol=1e-13 * np.abs(lifted.T @ lifted).max())
    np.testing.assert_array_equal(gram, gram.T)
    changed = markov.copy()
    changed[10, 1, 0] += 1e-6
    assert not np.allclose(gram_matrix(changed), gram, rtol=0, atol=1e-12)


@pytest.mark.parametrize("n", [1, 7, 600])
def test_mirror_upper_copies_the_upper_triangle_below_it(n):
    """By blocks of 3 and of the default 256 (the last block short): the lower triangle becomes the upper's
    mirror, the upper one is left as it was."""
    matrix = np.random.default_rng(n).normal(size=(n, n))
    expected = np.triu(matrix) + np.triu(matrix, 1).T
    for block in (3, 256):
        mirrored = matrix.copy()
        mirror_upper(mirrored, block)
        np.testing.assert_array_equal(mirrored, expected)


def test_the_plan_hessians_inverse_is_symmetric_and_c_ordered():
    rng = np.random.default_rng(3)
    lifted = rng.normal(size=(90, 60))
    hessian, inverse = normal_matrices(lifted.T @ lifted, 0.01)
    assert inverse.flags.c_contiguous and not inverse.flags.writeable
    np.testing.assert_array_equal(inverse, inverse.T)
    np.testing.assert_allclose(inverse @ hessian, np.eye(60), atol=1e-10)


@pytest.mark.parametrize("upper", [1.0, 0.5])
def test_pivoting_matches_scipy_bounded_least_squares(upper):
    rng = np.random.default_rng(0)
    lifted, target = rng.normal(size=(80, 40)), 20 * rng.normal(size=80)
    hessian, inverse = normal_matrices(lifted.T @ lifted, 0.01)
    low, high = np.full(40, -1.0), np.full(40, upper)
    u = box_qp(hessian, inverse, lifted.T @ target, low, high)
    system = np.vstack([lifted, 0.1 * np.eye(40)])
    reference = lsq_linear(system, np.concatenate([-target, np.zeros(40)]), bounds=(low, high), method="bvls").x
    assert np.mean((u == -1.0) | (u == upper)) > 0.2
    np.testing.assert_allclose(u, reference, atol=1e-9)
    assert kkt_violation(hessian, lifted.T @ target, u, low, high) < 1e-10


def test_no_controller_beats_the_bound():
    condition = Condition(3, 30.0, 4, "design", 1.98, 8.8)
    comp = compare([Passive(), ProbeLQR(), Clairvoyant()], [condition], sea_time_s=10.0)
    results = comp.results[0]
    assert comp.bounds == ["clairvoyant"]
    assert results["passive"]["cost"] == 1.0 and results["passive"]["quadratic_cost"] == 1.0
    assert results["clairvoyant"]["quadratic_cost"] < results["probe_lqr"]["quadratic_cost"] < 1.0
    assert comp.cut_share(0, "clairvoyant") == 1.0 and comp.cut_share(0, "passive") == 0.0
    assert 0 < comp.cut_share(0, "probe_lqr") < 1


def valve_entries(plant, linearised=False):
    entries = [Passive(), LQR(), ProbeLQR(), Clairvoyant(linearised)]
    for entry in entries:
        entry.env_kwargs = PLANTS[plant]
    return entries


@pytest.mark.parametrize("plant", ["valve", "valve_slow"])
def test_no_causal_entry_beats_the_bound_on_the_valve_at_any_table2_row(plant):
    entries = [Passive(), *classical_controllers(plant), Clairvoyant()]
    comp = compare(entries, table2_conditions(), sea_time_s=10.0, plant=plant)
    assert comp.bounds == ["clairvoyant"]
    causal = [c.name for c in entries[:-1]]
    for results in comp.results:
        bound = results["clairvoyant"]["quadratic_cost"]
        assert all(bound <= results[name]["quadratic_cost"] for name in causal)
        assert bound < 0.9 * results["probe_lqr"]["quadratic_cost"]


def test_on_the_orifice_valve_the_linearised_plan_is_named_an_estimate():
    condition = Condition(3, 30.0, 4, "design", 1.98, 8.8)
    with pytest.raises(ValueError, match="linearised=True"):
        compare(valve_entries("valve_nonlinear")[::3], [condition], sea_time_s=5.0)
    assert Clairvoyant.for_plant("valve_nonlinear").name == ESTIMATE_NAME
    assert ESTIMATE_NAME == "clairvoyant (linearised: an estimate, not a bound)"
    comp = compare(valve_entries("valve_nonlinear", linearised=True)[::3], [condition], sea_time_s=5.0)
    assert comp.bounds == [] and comp.cut_share(0, "passive") is None
    assert comp.results[0][ESTIMATE_NAME]["quadratic_cost"] < 1.0
    assert f"| {ESTIMATE_NAME} |" in to_markdown(comp) and to_json(comp)["bounds"] == []
    with pytest.raises(ValueError, match="linearised=False"):
        compare(valve_entries("valve", linearised=True)[::3], [condition], sea_time_s=5.0)


def test_the_bound_needs_a_fresh_episode():
    env = short_env()
    env.step(np.zeros(2, np.float32))
    with pytest.raises(RuntimeError, match="just reset"):
        plan_episode(env)
