"""The box-constrained probe MPC: its QP solver, its unconstrained limit (the probe LQR), its limits and cost."""

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.optimize import minimize

import aalc_gym  # noqa: F401
from agents.common.plants import plant_kwargs
from agents.controllers.controller import batch, single
from agents.controllers.lqr import ProbeLQR
from agents.controllers.mpc import POLISH_SLACK, BatchQP, ProbeMPC, shifted
from agents.evaluation import rollouts

ROW1 = rollouts.table2_conditions()[0]


def test_interior_point_matches_slsqp_on_bounds_and_differences():
    """A small QP with box and difference constraints, both active: the interior point agrees with SLSQP."""
    rng = np.random.default_rng(0)
    m, n_u = 6, 2
    root = rng.normal(size=(m, m))
    hessian = root @ root.T + 0.1 * np.eye(m)
    diff = np.eye(m) - np.eye(m, k=-n_u)
    qp = BatchQP(hessian, np.vstack([np.eye(m), diff]))
    q = 3 * rng.normal(size=(3, m))
    lower = np.tile(np.r_[np.full(m, -0.5), np.full(m, -0.4)], (3, 1))
    upper = np.tile(np.r_[np.full(m, 0.3), np.full(m, 0.4)], (3, 1))
    x = qp.solve(q, lower, upper)
    assert qp.iterations > 0
    rows = np.vstack([qp.a, -qp.a])
    for i in range(3):
        def objective(v, i=i):
            return v @ hessian @ v + 2 * q[i] @ v

        cons = [{"type": "ineq", "fun": lambda v, i=i: np.r_[qp.a @ v - lower[i], upper[i] - qp.a @ v],
                 "jac": lambda v: rows}]
        ref = minimize(objective, np.zeros(m), jac=lambda v, i=i: 2 * hessian @ v + 2 * q[i], constraints=cons,
                       method="SLSQP", options={"ftol": 1e-15, "maxiter": 1000}).x
        active = np.isclose(qp.a @ ref, lower[i], atol=1e-6) | np.isclose(qp.a @ ref, upper[i], atol=1e-6)
        assert active.any()
        # feasible to the tolerance the polish accepts (a polished plan sits on its active bounds to rounding)
        assert np.all(qp.a @ x[i] >= lower[i] - POLISH_SLACK) and np.all(qp.a @ x[i] <= upper[i] + POLISH_SLACK)
        # the interior point stops at a mean complementarity gap of 1e-8 over 4 m constraints: its objective is
        # at most about 4 m 1e-8 above the optimum
        assert objective(x[i]) <= objective(ref) + 4 * m * 1e-8
        np.testing.assert_allclose(x[i], ref, atol=1e-5)


def test_shifted_moves_every_block_a_step_earlier_and_keeps_its_last_step():
    horizon, n = 3, 2
    active = np.zeros((1, 2 * 2 * horizon * n), bool)  # upper and lower rows of [U; differences]
    active[0, [2, 3, 4, 12 + 1]] = True  # upper rows: U step 1 (both), step 2 (first); lower rows: U step 0 (second)
    moved = shifted(active, horizon, n)
    assert np.flatnonzero(moved[0]).tolist() == [0, 1, 2, 4]


@pytest.mark.parametrize("plant", ["ideal", "valve_slow"])
def test_warm_started_plans_are_optimal(plant):
    """Along episodes, the plans solved with the step before's active sets are feasible and no worse than the
    interior point's (cold) plans of the same QPs; where they differ, by no more than the cold plans' excess cost
    allows (strong convexity: |x - x*|^2 <= (f(x) - f(x*)) / lambda_min(G)): the cold plans that the polish did not
    make exact are the interior point's approximations. On the ideal plant the warm start solves most plans."""
    envs = batch(gym.make_vec("aalc_gym/JeffB-v1", num_envs=4, vectorization_mode="vector_entry_point",
                              max_duration_seconds=10.0, **plant_kwargs(plant)))
    obs, _ = envs.reset(seed=[1, 2, 3, 4], options=rollouts.table2_conditions()[2].reset_options)
    mpc = ProbeMPC(horizon=10)
    mpc.reset_batch(envs)
    qp = mpc.groups[0][0].qp
    solve, smallest, counts = qp.solve, np.linalg.eigvalsh(qp.hessian).min(), np.zeros(3, int)

    def both(q, lower, upper, guess=None):
        hot = solve(q, lower, upper, guess)
        counts[:] += qp.warm, int(qp.active.any(axis=1).sum()), 0
        cold = solve(q, lower, upper)
        for x in (hot, cold):
            ax = x @ qp.a.T
            assert np.all(ax >= lower - POLISH_SLACK) and np.all(ax <= upper + POLISH_SLACK)
        f_hot, f_cold = (np.einsum("ij,jk,ik->i", x, qp.hessian, x) + 2 * np.einsum("ij,ij->i", q, x)
                         for x in (hot, cold))
        # the cold plans may leave a bound by POLISH_SLACK, gaining at most that times the gradient's 1-norm
        slack = POLISH_SLACK * np.abs(2 * (hot @ qp.hessian + q)).sum(axis=1)
        assert np.all(f_hot <= f_cold + slack)
        assert np.all(((hot - cold) ** 2).sum(axis=1) <= (f_cold - f_hot + slack) / smallest)
        counts[2] += int((np.abs(hot - cold).max(axis=1) > 1e-9).sum())
        return hot

    qp.solve = both
    for _ in range(120):
        obs, *_ = envs.step(mpc.act_batch(obs, envs))
    envs.close()
    warm, constrained, differing = counts
    assert constrained > 0 and warm > (0.9 if plant == "ideal" else 0.3) * constrained
    assert differing < 0.1 * constrained  # elsewhere both are the exact minimiser


def _wide(model):
    """``model`` with bounds that never bind and no rate limit."""
    wide = np.full_like(model.command_lower, 1e6)
    return dataclasses.replace(model, command_lower=-wide, command_upper=wide, command_slew_per_step=math.inf)


@pytest.mark.parametrize("horizon", [1, 8])
def test_unconstrained_mpc_is_the_probe_lqr(horizon):
    """With bounds that never bind the plan's first command is the probe LQR's, step after step."""
    envs = batch(gym.make_vec("aalc_gym/JeffB-v1", num_envs=2, vectorization_mode="vector_entry_point",
                              max_duration_seconds=5.0))
    obs, _ = envs.reset(seed=[3, 4], options=ROW1.reset_options)
    lqr, mpc = ProbeLQR(), ProbeMPC(horizon=horizon)
    models = [_wide(envs.control_model(i)) for i in range(2)]
    lqr.design(models)
    mpc.design(models)
    for _ in range(40):
        u_lqr = lqr.batch_law(obs, envs.state)
        u_mpc = mpc.commands(obs, envs.state, envs.command)
        np.testing.assert_allclose(u_mpc, u_lqr, rtol=1e-5, atol=1e-6)
        obs, *_ = envs.step(u_lqr)
    assert np.abs(u_lqr).max() > 0.05  # the craft moved
    envs.close()


@pytest.mark.parametrize("plant", ["valve", "valve_slow"])
def test_commands_within_bounds_and_slew(plant):
    """Every command is within the valve's bounds and slew of the last applied one, so the valve applies it as
    it is; the limits bind (the plan is constrained)."""
    envs = batch(gym.make_vec("aalc_gym/JeffB-v1", num_envs=3, vectorization_mode="vector_entry_point",
                              max_duration_seconds=10.0, **plant_kwargs(plant)))
    obs, _ = envs.reset(seed=[5, 6, 7], options=rollouts.table2_conditions()[1].reset_options)
    mpc = ProbeMPC(horizon=6)
    mpc.reset_batch(envs)
    model = envs.control_model()
    slew, bound_hits, slew_hits = model.command_slew_per_step, 0, 0
    for _ in range(200):
        last = envs.command
        u = mpc.act_batch(obs, envs).astype(float)
        assert np.all(u >= model.command_lower - 1e-7) and np.all(u <= model.command_upper + 1e-7)
        assert np.all(np.abs(u - last) <= slew + 1e-6)
        bound_hits += np.isclose(u, model.command_upper, atol=1e-6).sum()
        slew_hits += np.isclose(np.abs(u - last), slew, atol=1e-6).sum()
        obs, *_ = envs.step(u)
        np.testing.assert_allclose(envs.command, u, atol=1e-6)
    assert bound_hits > 0 and slew_hits > 0
    envs.close()


def test_single_env_matches_sub_env():
    """Sub-env i of a batch gets the commands the MPC gives the single env seeded alike."""
    kwargs = {"max_duration_seconds": 3.0, **plant_kwargs("valve")}
    envs = batch(gym.make_vec("aalc_gym/JeffB-v1", num_envs=2, vectorization_mode="vector_entry_point", **kwargs))
    env = gym.make("aalc_gym/JeffB-v1", **kwargs)
    obs_b, _ = envs.reset(seed=[11, 12], options=ROW1.reset_options)
    obs, _ = env.reset(seed=11, options=ROW1.reset_options)
    batched, alone = ProbeMPC(horizon=5), ProbeMPC(horizon=5)
    batched.reset_batch(envs)
    alone.reset(env)
    for _ in range(60):
        u_b, u = batched.act_batch(obs_b, envs), alone.act(obs, env)
        np.testing.assert_allclose(u, u_b[0], atol=1e-6)
        obs_b, *_ = envs.step(u_b)
        obs, *_ = env.step(u)
    assert np.abs(single(env).command).max() > 0
    envs.close()
    env.close()


@pytest.mark.parametrize("row", [1, 4])
def test_mpc_costs_no_more_than_the_probe_lqr_on_the_valve(row):
    """On the central vent valve the MPC, which plans within its limits, costs no more than the probe LQR, which
    clips (two 20 s episodes)."""
    condition = rollouts.table2_conditions()[row - 1]
    costs = {}
    for controller in (ProbeLQR(), ProbeMPC(horizon=10)):
        controller.env_kwargs = plant_kwargs("valve")
        costs[controller.name] = rollouts.run_episodes(controller, condition, [21, 22], 20.0).significant()["cost"]
    assert costs["probe_mpc"] <= costs["probe_lqr"]


def test_bad_arguments_and_plants():
    with pytest.raises(ValueError, match="horizon"):
        ProbeMPC(horizon=0)
    with pytest.raises(ValueError, match="effort_scale"):
        ProbeMPC(effort_scale=0.0)
    with pytest.raises(ValueError, match="rate_weight"):
        ProbeMPC(rate_weight=-1.0)
    with pytest.raises(ValueError, match="plant"):
        ProbeMPC.tuned("valve_fast")


def test_a_newton_matrix_singular_to_working_precision_gets_its_pseudo_inverse_the_others_their_inverse():
    from agents.controllers.mpc import newton_inverse

    regular = np.array([[2.0, 0.5], [0.5, 1.0]])
    singular = np.array([[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.inv(np.stack([regular, singular]))
    out = newton_inverse(np.stack([regular, singular]))
    np.testing.assert_array_equal(out[0], np.linalg.inv(regular))
    np.testing.assert_allclose(out[1], np.linalg.pinv(singular), rtol=1e-12)
    np.testing.assert_array_equal(newton_inverse(regular[None]), np.linalg.inv(regular[None]))
