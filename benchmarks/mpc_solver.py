"""The probe MPC's QP solver: time per step for a batch and error against OSQP.

    python benchmarks/mpc_solver.py                     # 10 sub-envs, 200 steps, row 1, central valve
    python benchmarks/mpc_solver.py --plant valve_slow --row 3 --horizon 20

Steps ``--envs`` episodes of a Table 2 row on a plant with :class:`agents.controllers.mpc.ProbeMPC` and prints the
controller's wall time per step (the whole batch: probe history, QP, clipping), the share of the plans that
were constrained (the unconstrained plan infeasible), of those the share the step before's active set
solved (``--cold``: none, every constrained plan from the interior point), and the interior point's
iterations. With OSQP installed
(``pip install osqp``; the controller does not use it) it also solves every recorded QP with OSQP, one solver
per sub-env with its factorisation kept and warm-started, at its default accuracy and polished to 1e-10, and
prints OSQP's time per step and the largest differences of the first command and of the whole plan. Wall
times depend on the machine and its load (it prints the load average).
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np

import aalc_gym  # noqa: F401  (registers the ids)
from agents.common.plants import plant_kwargs
from agents.controllers.controller import batch
from agents.controllers.mpc import BatchQP, ProbeMPC
from agents.evaluation import rollouts


def rollout(plant: str, row: int, horizon: int, n_envs: int, steps: int, seed: int, tolerance: float,
            cold: bool = False):
    """Print the MPC's time per step; return the QPs it solved (hessian, constraint rows, [(q, lower, upper,
    plans)]) and the number of commands."""
    condition = rollouts.table2_conditions()[row - 1]
    envs = batch(gym.make_vec(rollouts.ENV_ID, num_envs=n_envs, vectorization_mode="vector_entry_point",
                              **plant_kwargs(plant)))
    obs, _ = envs.reset(seed=list(range(seed, seed + n_envs)), options=condition.reset_options)
    mpc = ProbeMPC(horizon=horizon)
    mpc.reset_batch(envs)
    design = mpc.groups[0][0]
    qp, solve = design.qp, design.qp.solve
    qp.tolerance = tolerance
    recorded, iterations, constrained, warm = [], [], 0, 0

    def recording(q, lower, upper, guess=None):
        nonlocal constrained, warm
        plans = solve(q, lower, upper, None if cold else guess)
        recorded.append((q.copy(), lower.copy(), upper.copy(), plans.copy()))
        iterations.append(qp.iterations)
        constrained += int(qp.active.any(axis=1).sum())
        warm += qp.warm
        return plans

    qp.solve = recording
    elapsed = 0.0
    for _ in range(steps):
        start = time.perf_counter()
        u = mpc.act_batch(obs, envs)
        elapsed += time.perf_counter() - start
        obs, *_ = envs.step(u)
    envs.close()
    its = np.array(iterations)
    print(f"ProbeMPC horizon {horizon}, {n_envs} sub-envs, row {row}, plant {plant}: {1e3 * elapsed / steps:.2f} ms "
          f"per step; plans constrained {constrained / (steps * n_envs):.0%}, of those solved by the step before's "
          f"active set {warm / max(constrained, 1):.0%}; interior point at {np.mean(its > 0):.0%} of the steps, "
          f"iterations mean {its[its > 0].mean() if (its > 0).any() else 0:.1f}, max {its.max()} "
          f"(tolerance {tolerance:g})")
    return qp.hessian, qp.a, recorded, mpc.gains.shape[1]


def osqp_comparison(hessian: np.ndarray, a: np.ndarray, recorded: list, n_u: int) -> None:
    """OSQP on the recorded QPs: its time per step and its differences from the interior point's plans."""
    try:
        import osqp
        from scipy import sparse
    except ImportError:
        print("OSQP not installed (pip install osqp): no comparison")
        return
    n_envs = recorded[0][0].shape[0]
    p, a_sparse = sparse.csc_matrix(2 * np.triu(hessian)), sparse.csc_matrix(a)
    for label, settings in (("default accuracy", {}),
                            ("polished, eps 1e-10", {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True,
                                                     "max_iter": 100_000})):
        solvers = []
        for _ in range(n_envs):
            s = osqp.OSQP()
            s.setup(p, 2 * recorded[0][0][0], a_sparse, recorded[0][1][0], recorded[0][2][0], verbose=False,
                    warm_starting=True, **settings)
            solvers.append(s)
        first, whole, elapsed = 0.0, 0.0, 0.0
        for q, lower, upper, plans in recorded:
            start = time.perf_counter()
            xs = []
            for i, s in enumerate(solvers):
                s.update(q=2 * q[i], l=lower[i], u=upper[i])
                xs.append(s.solve().x)
            elapsed += time.perf_counter() - start
            x = np.array(xs)
            first = max(first, np.abs(x[:, :n_u] - plans[:, :n_u]).max())
            whole = max(whole, np.abs(x - plans).max())
        print(f"OSQP {label}: {1e3 * elapsed / len(recorded):.2f} ms per step; largest difference from the "
              f"interior point: first command {first:.2e}, plan {whole:.2e} (fractions of dp_max)")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--plant", default="valve")
    parser.add_argument("--row", type=int, default=1, choices=range(1, 6))
    parser.add_argument("--horizon", type=int, default=10)
    parser.add_argument("--envs", type=int, default=10)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tolerance", type=float, default=BatchQP.TOLERANCE, help="the interior point's")
    parser.add_argument("--cold", action="store_true", help="no warm start: every constrained plan from the "
                        "interior point")
    args = parser.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    osqp_comparison(*rollout(args.plant, args.row, args.horizon, args.envs, args.steps, args.seed, args.tolerance,
                                   args.cold))


if __name__ == "__main__":
    main()
