"""Time and accuracy of the rate-limited clairvoyant plan's QP solver.

    python benchmarks/bound_solver.py [--rows 1 2 3 4 5] [--valves central slow] [--others]

For the linear vent valves (bounds [-1, 0.5], slew 0.5 or 0.25 per 0.05 s step) and the first comparison
episode (seed 1000000, 60 s: 1200 steps x 2 commands) of each Table 2 row, it builds the plan's QP
(:mod:`agents.controllers.clairvoyant`) and prints, for PIQP on the sparse state-space form
(:func:`agents.controllers.clairvoyant.slew_qp`)
at two tolerances (the package's, 1e-9, and 1e-12):

- the wall time of one solve, set-up included (the machine's load average is printed beside: the figures are
  of a shared machine unless it reads below 1);
- the optimality conditions' worst residual (:func:`agents.controllers.clairvoyant.slew_kkt_violation`, relative) of the
  plan passed through the actuator's clip and slew, as the env applies it;
- the objective's gap to the tighter tolerance's, relative, and the share of steps where the slew and the
  bounds bind.

With ``--others``, Clarabel and OSQP (polished) on the same sparse form, row 3 only, if installed: time,
objective gap to PIQP's and largest excess over the limits
(``pip install clarabel osqp``; not dependencies of the package).
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator

import aalc_gym  # noqa: F401  (registers the env ids)
from agents.controllers import clairvoyant
from agents.evaluation.rollouts import table2_conditions
from agents.runs.config import COMPARE_SEED

TOLERANCES = (1e-9, 1e-12)


def episode_qp(valve: str, row: int):
    """The plan's QP of the first comparison episode of Table 2 row ``row`` on the linear ``valve``."""
    env = gym.make("aalc_gym/JeffB-v1", max_duration_seconds=60.0, actuator="linear", valve=valve)
    env.reset(seed=COMPARE_SEED, options=table2_conditions()[row - 1].reset_options)
    model = env.unwrapped.control_model(true_plant=True)
    rows, scale, effort = model.cost_rows()
    steps = model.max_steps
    setup = clairvoyant.SetUp(model.discrete, rows, effort, steps)
    target = (clairvoyant.passive_outputs(env.unwrapped, steps) * scale).T.ravel()
    lifted = setup.lifted
    n = lifted.shape[1]
    hessian = LinearOperator((n, n), matvec=lambda v: lifted.T @ (lifted @ v) + effort * v)
    lower, upper = np.repeat(model.command_lower, steps), np.repeat(model.command_upper, steps)
    return setup, target, hessian, lifted.T @ target, lower, upper, model.command_slew_per_step


def objective(hessian, linear: np.ndarray, u: np.ndarray) -> float:
    return float(u @ (hessian @ u) / 2 + linear @ u)


def piqp_rows(valve: str, row: int) -> list[str]:
    setup, target, hessian, linear, lower, upper, slew = episode_qp(valve, row)
    lines, best, default = [], None, clairvoyant.SLEW_QP_TOLERANCE
    for tol in sorted(TOLERANCES):  # the tightest first: the reference objective
        clairvoyant.SLEW_QP_TOLERANCE = tol
        start = time.perf_counter()
        u, beta, lam = clairvoyant.slew_qp(setup, target, lower, upper, slew)
        seconds = time.perf_counter() - start
        u = clairvoyant.actuator_path(u, lower, upper, slew, setup.steps)
        f = objective(hessian, linear, u)
        best = f if best is None else best
        kkt = clairvoyant.slew_kkt_violation(hessian, linear, u, lower, upper, slew, 2, beta, lam)
        change = np.abs(np.diff(u.reshape(2, -1), axis=1, prepend=0.0))
        lines.append(f"{valve:8s} {row:3d}  piqp {tol:7.0e} {seconds:7.2f} s  KKT {kkt:8.1e}  "
                     f"gap {(f - best) / abs(best):9.1e}  slew binds {np.mean(change > slew - 1e-6):.2f}  "
                     f"bounds bind {np.mean((u <= lower + 1e-6) | (u >= upper - 1e-6)):.2f}")
    clairvoyant.SLEW_QP_TOLERANCE = default
    return lines[::-1]


def other_solvers(valve: str) -> None:
    """Clarabel and OSQP on the sparse form of row 3's QP: time, objective gap to PIQP's, infeasibility."""
    setup, target, hessian, linear, lower, upper, slew = episode_qp(valve, 3)
    reference = objective(hessian, linear, clairvoyant.actuator_path(
        clairvoyant.slew_qp(setup, target, lower, upper, slew)[0], lower, upper, slew, setup.steps))
    p, dynamics, differences = setup.state_space
    n_u = lower.size
    q = np.concatenate([np.zeros(n_u), (target.reshape(2, -1).T @ setup.rows).ravel()])
    box = sp.hstack([sp.identity(n_u), sp.csc_matrix((n_u, p.shape[0] - n_u))])
    inequality = sp.vstack([box, differences]).tocsc()
    low, high = np.concatenate([lower, np.full(n_u, -slew)]), np.concatenate([upper, np.full(n_u, slew)])
    solvers = {"clarabel": lambda: clarabel_solve(p, q, dynamics, inequality, low, high),
               "osqp": lambda: osqp_solve(p, q, dynamics, inequality, low, high)}
    for name, solve in solvers.items():
        try:
            start = time.perf_counter()
            x = solve()
        except ImportError:
            print(f"{valve:8s}   3  {name}: not installed")
            continue
        seconds = time.perf_counter() - start
        u = x[:n_u]
        outside = max(np.max(u - upper), np.max(lower - u), np.max(np.abs(differences @ x)) - slew, 0.0)
        gap = (objective(hessian, linear, u) - reference) / abs(reference)
        print(f"{valve:8s}   3  {name:8s} {seconds:8.2f} s  gap to PIQP {gap:9.1e}  outside the limits {outside:8.1e}")


def clarabel_solve(p, q, dynamics, inequality, low, high) -> np.ndarray:
    import clarabel

    a = sp.vstack([dynamics, inequality, -inequality]).tocsc()
    b = np.concatenate([np.zeros(dynamics.shape[0]), high, -low])
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-10
    cones = [clarabel.ZeroConeT(dynamics.shape[0]), clarabel.NonnegativeConeT(2 * inequality.shape[0])]
    return np.array(clarabel.DefaultSolver(sp.triu(p).tocsc(), q, a, b, cones, settings).solve().x)


def osqp_solve(p, q, dynamics, inequality, low, high) -> np.ndarray:
    import osqp

    zero = np.zeros(dynamics.shape[0])
    solver = osqp.OSQP()
    solver.setup(p, q, sp.vstack([dynamics, inequality]).tocsc(), np.concatenate([zero, low]),
                 np.concatenate([zero, high]), eps_abs=1e-9, eps_rel=1e-9, polishing=True, verbose=False,
                 max_iter=200_000)
    return solver.solve().x


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rows", type=int, nargs="+", default=[1, 2, 3, 4, 5], choices=range(1, 6))
    parser.add_argument("--valves", nargs="+", default=["central", "slow"], choices=["central", "slow"])
    parser.add_argument("--others", action="store_true", help="also Clarabel and OSQP, if installed (row 3)")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for valve in args.valves:
        for row in args.rows:
            print("\n".join(piqp_rows(valve, row)), flush=True)
        if args.others:
            other_solvers(valve)
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
