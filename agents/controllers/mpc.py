"""Receding-horizon ride control within the actuator's limits: the box-constrained probe MPC.

At every step :class:`ProbeMPC` plans the next H commands U = [u_0 .. u_{H-1}] on the probe LQR's augmented
model z = [x, eta_B history] (:func:`agents.controllers.lqr.probe_model`: the nominal craft and the AR wave predictor),
with the probe LQR's stage cost |C z|^2 + r |u|^2 and the Riccati solution P of that LQR as terminal cost:

    min  sum_{k=1}^{H-1} |C z_k|^2 + z_H' P z_H + sum_{k=0}^{H-1} r |u_k|^2 + w_d |u_k - u_{k-1}|^2
    s.t. lower <= u_k <= upper,  |u_k - u_{k-1}| <= s  (k = 0 .. H-1),

with the bounds and the slew per step s of ``ControlModel.command_lower``, ``command_upper`` and
``command_slew_per_step``, u_{-1} the command the actuator applied last step (the env's ``command``),
r = ``effort_scale`` w_u / n and w_d = ``rate_weight``. It applies u_0. Without active constraints and with
w_d = 0 the plan's u_0 is the probe LQR's command (with the same effort). The contact penalty is left out, as
in the LQR.

Condensed (z_k written as the free response of z_0 plus the lifted map of U), the plan is a QP in H n
variables, U' G U + 2 U' (F z_0 + E u_{-1}), with bounds on U and, with a slew limit, on its differences. Its
Hessian G depends on the design model only (one per condition: every sub-env of a comparison's batch shares
it). :class:`BatchQP` first tries the unconstrained minimiser, exact where it is feasible, then the active set
of the sub-env's plan of the step before, shifted by a step (the equality-constrained minimiser on it, exact where
it meets the optimality conditions), and otherwise solves the remaining QPs at once by a primal-dual interior-point
method (Mehrotra's predictor-corrector, the N Newton systems inverted together by numpy): about ten iterations,
to a complementarity gap of 1e-8. On the ideal actuator the step before's active set solves about 99% of the
constrained plans, on the vent valves 60-75%.
``benchmarks/mpc_solver.py`` measures its time per step and its error against OSQP solved to high accuracy
(when OSQP is installed: ``pip install osqp``; the controller does not need it).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.linalg import solve_discrete_are

from aalc_gym.envs.control import ControlModel
from aalc_gym.validation import integer, real

from ..common.plants import plant_kwargs
from .lqr import PROBE_TAPS, ProbeLQR, probe_model

TUNED = Path(__file__).parents[1] / "tuned" / "probe_mpc.json"
"""The tuned horizon and weights per plant (``benchmarks/tune_probe_mpc.py`` writes it)."""

MAX_HORIZON = 100
"""Longest horizon, steps (5 s at dt = 0.05 s): the QP's size grows with it."""

POLISH_SLACK = 1e-9
"""How far a polished plan may leave a bound, or a multiplier its sign, for the active set to be accepted."""

POLISH_ROUNDS = 4
"""Active sets tried per polish: the interior point's, then corrected."""

MAX_WEIGHT = 1e14
"""Cap on an interior-point weight (multiplier / slack): beyond it the constraint is active to working
precision, and larger weights make the Newton matrix singular (the polish then makes the solution exact)."""


class BatchQP:
    """min x' G x + 2 q' x subject to l <= A x <= u for a batch of linear terms q and bounds (l, u) sharing G
    and A, by a primal-dual interior-point method (Mehrotra's predictor-corrector): every iteration inverts
    the N Newton matrices G + A' W A at once. Its answer is then polished: the equality-constrained minimiser
    on the active set it found, kept where it satisfies the optimality conditions (then it is exact to
    rounding), as OSQP polishes its ADMM solutions.

    The interior point stops when every problem's residuals (inf-norm) and complementarity gap are below
    ``tolerance`` or after ``max_iterations``; ``iterations`` holds the count of the last solve (0: no problem
    needed it), ``warm`` how many of its problems the guessed active sets solved and ``polished`` how many of
    those the interior point found were polished.
    """

    TOLERANCE = 1e-8

    def __init__(self, hessian: np.ndarray, a: np.ndarray, tolerance: float = TOLERANCE, max_iterations: int = 50):
        self.hessian = hessian
        self.g = np.vstack([a, -a])  # G x <= h = [u; -l]
        self.a = a
        self.unconstrained = -np.linalg.inv(hessian)
        self.hinv_at = -self.unconstrained @ a.T  # H^{-1} A'
        self.schur = a @ self.hinv_at  # A H^{-1} A'
        self.ridge = 1e-12 * np.diag(self.schur).max()
        self.tolerance, self.max_iterations = tolerance, max_iterations
        self.iterations = self.polished = self.warm = 0
        self.active = np.zeros((0, 2 * a.shape[0]), bool)

    def solve(self, q: np.ndarray, lower: np.ndarray, upper: np.ndarray,
              guess: np.ndarray | None = None) -> np.ndarray:
        """The minimisers (N, m) for linear terms ``q`` (N, m) and bounds (N, rows of A). ``guess``: active sets
        (N, 2 rows of A: upper bounds, then lower) to polish first, e.g. the plans of the step before shifted by a
        step; the problems where that gives no minimiser go to the interior point. :attr:`active` then holds the
        minimisers' active sets."""
        x = q @ self.unconstrained  # G symmetric
        az = x @ self.a.T
        todo = np.flatnonzero(~np.all((az >= lower) & (az <= upper), axis=1))
        self.active = np.zeros((len(q), 2 * self.a.shape[0]), bool)
        self.iterations = self.polished = self.warm = 0
        if todo.size and guess is not None:
            exact, active, ok = self._polish(x[todo], lower[todo], upper[todo], guess[todo])
            x[todo[ok]], self.active[todo[ok]] = exact[ok], active[ok]
            todo, self.warm = todo[~ok], int(ok.sum())
        if todo.size:
            approx, active = self._interior_point(q[todo], np.hstack([upper, -lower])[todo], x[todo])
            exact, polished, ok = self._polish(x[todo], lower[todo], upper[todo], active)
            x[todo] = np.where(ok[:, None], exact, approx)
            self.active[todo] = np.where(ok[:, None], polished, active)
            self.polished = int(ok.sum())
        return x

    def _interior_point(self, q: np.ndarray, h: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """min x' G x + 2 q' x subject to g x <= h for each row of ``q``, ``h``, from ``x``: the minimisers and
        the active sets (the constraints whose multiplier exceeds their slack)."""
        g, out = self.g, x.copy()
        active = np.zeros((len(q), g.shape[0]), bool)
        slack = np.maximum(h - x @ g.T, 1.0)
        dual = np.ones_like(slack)
        rows = np.arange(len(q))  # the problems not yet converged
        for iteration in range(1, self.max_iterations + 1):
            self.iterations = iteration
            r_dual = x @ self.hessian + q + dual @ g
            r_primal = x @ g.T + slack - h
            gap = (slack * dual).mean(axis=1, keepdims=True)
            done = np.maximum(np.abs(r_dual).max(axis=1), np.abs(r_primal).max(axis=1)) < self.tolerance
            done &= gap[:, 0] < self.tolerance
            if done.any():
                out[rows[done]] = x[done]
                active[rows[done]] = dual[done] > slack[done]
                keep = ~done
                rows, q, h, x, slack, dual = rows[keep], q[keep], h[keep], x[keep], slack[keep], dual[keep]
                r_dual, r_primal, gap = r_dual[keep], r_primal[keep], gap[keep]
                if not rows.size:
                    break
            w = np.minimum(dual / slack, MAX_WEIGHT)
            inverse = newton_inverse(self.hessian + (g.T * w[:, None, :]) @ g)
            newton = (inverse, w, slack, r_dual, r_primal)
            dx, d_slack, d_dual = self._newton(*newton, slack * dual)  # predictor: the affine step
            step = _step(slack, d_slack, dual, d_dual)
            gap_affine = ((slack + step * d_slack) * (dual + step * d_dual)).mean(axis=1, keepdims=True)
            centring = (gap_affine / gap) ** 3
            dx, d_slack, d_dual = self._newton(*newton, slack * dual + d_slack * d_dual - centring * gap)
            step = np.minimum(1.0, 0.99 * _step(slack, d_slack, dual, d_dual, 1 / 0.99))
            x, slack, dual = x + step * dx, slack + step * d_slack, dual + step * d_dual
        out[rows] = x  # not converged within max_iterations: the last iterate
        active[rows] = dual > slack
        return out, active

    def _newton(self, inverse: np.ndarray, w: np.ndarray, slack: np.ndarray, r_dual: np.ndarray,
                r_primal: np.ndarray, r_comp: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The Newton step (dx, d_slack, d_dual) for the residuals and the complementarity target ``r_comp``."""
        target = r_comp / slack
        dx = (inverse @ (-r_dual - (w * r_primal - target) @ self.g)[..., None])[..., 0]
        g_dx = dx @ self.g.T
        return dx, -r_primal - g_dx, w * (g_dx + r_primal) - target

    def _polish(self, free: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                active: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The exact minimisers on the active sets ``active`` (N, 2 rows of A: upper bounds, then lower), the sets
        corrected up to :data:`POLISH_ROUNDS` times (violated bounds added, multipliers of the wrong sign dropped),
        for the unconstrained minimisers ``free``: (minimisers, their active sets, ok), the first two valid where
        ``ok``: where a set satisfied the optimality conditions (feasible, multipliers of the right sign; the
        minimiser is then exact to rounding)."""
        n_rows = self.a.shape[0]
        at_upper, at_lower = active[:, :n_rows], active[:, n_rows:]
        out, sets, ok_all = np.empty_like(free), np.empty_like(active), np.zeros(len(free), bool)
        todo = np.arange(len(free))
        for _ in range(POLISH_ROUNDS):
            on = at_upper | at_lower
            bound = np.where(at_upper, upper, lower)
            # A H^-1 A' on the active rows (a ridge keeps dependent ones solvable), the identity elsewhere
            system = (self.schur * (on[:, :, None] & on[:, None, :])
                      + np.eye(n_rows) * np.where(on, self.ridge, 1.0)[:, :, None])
            mu = np.linalg.solve(system, (on * (free @ self.a.T - bound))[..., None])[..., 0]
            exact = free - mu @ self.hinv_at.T
            ax = exact @ self.a.T
            above, below = ax > upper + POLISH_SLACK, ax < lower - POLISH_SLACK
            wrong_sign = (at_upper & (mu < -POLISH_SLACK)) | (at_lower & (mu > POLISH_SLACK))
            ok = ~np.any(above | below | wrong_sign, axis=1)
            out[todo[ok]], sets[todo[ok]], ok_all[todo[ok]] = exact[ok], np.hstack([at_upper, at_lower])[ok], True
            keep = ~ok
            at_upper = (at_upper & ~wrong_sign | above)[keep]
            at_lower = (at_lower & ~wrong_sign | below)[keep]
            todo, free, lower, upper = todo[keep], free[keep], lower[keep], upper[keep]
            if not todo.size:
                break
        return out, sets, ok_all


def shifted(active: np.ndarray, horizon: int, n: int) -> np.ndarray:
    """Active sets (N, rows) of plans whose constraint rows come in blocks of ``horizon`` steps of ``n`` commands
    each, a step later: each block's steps 1 .. H-1 moved to 0 .. H-2, its last step kept."""
    steps = active.reshape(len(active), -1, horizon, n)
    return np.concatenate([steps[:, :, 1:], steps[:, :, -1:]], axis=2).reshape(active.shape)


def _step(slack: np.ndarray, d_slack: np.ndarray, dual: np.ndarray, d_dual: np.ndarray,
          most: float = 1.0) -> np.ndarray:
    """(N, 1) the longest step (at most ``most``) keeping the slacks and duals non-negative."""
    values, steps = np.hstack([slack, dual]), np.hstack([d_slack, d_dual])
    ratios = np.divide(-values, steps, out=np.full_like(values, most), where=steps < 0)
    return np.minimum(most, ratios.min(axis=1, keepdims=True))


def newton_inverse(matrices: np.ndarray) -> np.ndarray:
    """The inverse of each matrix of the stack (N, m, m), the pseudo-inverse (SVD) of one LAPACK finds singular:
    near convergence a multiplier over a vanishing slack can make a Newton matrix singular to working precision
    (condition 1e17 was seen with noisy sensors); the polish then makes the solution exact."""
    try:
        return np.linalg.inv(matrices)
    except np.linalg.LinAlgError:
        out = np.empty_like(matrices)
        for i, m in enumerate(matrices):
            try:
                out[i] = np.linalg.inv(m)
            except np.linalg.LinAlgError:
                out[i] = np.linalg.pinv(m)
        return out


@dataclass(frozen=True)
class Design:
    """The condensed plan of one design model: U' G U + 2 U' (F z_0 + E u_{-1}) (see the module docstring).

    Attributes:
        state_map: F (H n, n_z).
        command_map: E (H n, n): the rate weight's pull towards the last applied command.
        gain: the probe LQR's gain K (n, n_z) with the same stage cost (the terminal law).
        qp: the solver of the plan, with G and the constraint rows A (U, and with a slew limit its differences).
    """

    state_map: np.ndarray
    command_map: np.ndarray
    gain: np.ndarray
    qp: BatchQP


def condense(phi: np.ndarray, gamma: np.ndarray, rows: np.ndarray, effort: float, horizon: int,
             rate_weight: float, slew_limited: bool) -> Design:
    """The :class:`Design` of the plan over ``horizon`` steps for z+ = phi z + gamma u with stage cost
    |rows z|^2 + effort |u|^2 (+ ``rate_weight`` |u_k - u_{k-1}|^2) and the Riccati terminal cost; the
    differences are constrained if ``slew_limited``."""
    n_z, n_u = gamma.shape
    q = rows.T @ rows
    r = effort * np.eye(n_u)
    terminal = solve_discrete_are(phi, gamma, q, r)
    gain = np.linalg.solve(r + gamma.T @ terminal @ gamma, gamma.T @ terminal @ phi)
    powers = [np.eye(n_z)]
    for _ in range(horizon):
        powers.append(phi @ powers[-1])
    free = np.vstack(powers[1:])  # z_1 .. z_H from z_0
    lifted = np.zeros((horizon * n_z, horizon * n_u))  # z_{k+1} from u_j, j <= k
    for k in range(horizon):
        for j in range(k + 1):
            lifted[k * n_z:(k + 1) * n_z, j * n_u:(j + 1) * n_u] = powers[k - j] @ gamma
    weights = np.kron(np.eye(horizon), q)
    weights[-n_z:, -n_z:] = terminal
    m = horizon * n_u
    diff = np.eye(m) - np.eye(m, k=-n_u)  # row block k: u_k - u_{k-1}, u_{-1} left to the bounds
    hessian = lifted.T @ weights @ lifted + effort * np.eye(m) + rate_weight * diff.T @ diff
    constraints = np.vstack([np.eye(m), diff]) if slew_limited else np.eye(m)
    return Design(lifted.T @ weights @ free, -rate_weight * diff[:, :n_u], gain,
                  BatchQP((hessian + hessian.T) / 2, constraints))


class ProbeMPC(ProbeLQR):
    """The box-constrained probe MPC (see the module docstring); one plan and probe history per sub-env of a
    batch, the sub-envs of one design model solved together. :meth:`law` is the terminal law (the probe LQR with
    the MPC's effort weight).

    Args:
        horizon: H, steps planned (1 .. :data:`MAX_HORIZON`).
        effort_scale: the effort weight r over the reward's w_u / n, > 0.
        rate_weight: w_d, the weight of |u_k - u_{k-1}|^2 (u in fractions of dp_max), >= 0.
        taps: the probe history's length, steps (as the probe LQR's).
    """

    name = "probe_mpc"

    def __init__(self, horizon: int = 10, effort_scale: float = 1.0, rate_weight: float = 0.0,
                 taps: int = PROBE_TAPS):
        super().__init__(taps)
        self.horizon = integer("horizon", horizon, 1, MAX_HORIZON)
        self.effort_scale = real("effort_scale", effort_scale, 0.0, math.inf, low_open=True)
        self.rate_weight = real("rate_weight", rate_weight, 0.0, math.inf)
        self._designs: dict[bytes, Design] = {}

    @classmethod
    def tuned(cls, plant: str) -> ProbeMPC:
        """The MPC with the horizon and weights tuned for ``plant`` (a name of :data:`agents.common.plants.PLANTS`),
        on the env of that plant (``env_kwargs``)."""
        kwargs = plant_kwargs(plant)
        table = json.loads(TUNED.read_text()) if TUNED.exists() else {}
        if plant not in table:
            raise ValueError(f"no tuned probe MPC for plant {plant!r} in {TUNED} (tuned for {sorted(table)}): "
                             "run benchmarks/tune_probe_mpc.py")
        mpc = cls(**table[plant]["weights"])
        mpc.env_kwargs = kwargs
        return mpc

    def design(self, models: list[ControlModel]) -> None:
        """The plans of the episodes of ``models`` (one design per distinct model), their probe histories
        emptied."""
        self.start_probe(models)
        model = models[0]  # the actuator is the env's, the same in every episode
        self.slew = model.command_slew_per_step
        keys = [self._design(m) for m in models]
        self.groups = [(self._designs[key], np.array([i for i, k in enumerate(keys) if k == key]))
                       for key in dict.fromkeys(keys)]
        self.gains = np.stack([self._designs[key].gain for key in keys])
        self.box = np.tile(model.command_lower, self.horizon), np.tile(model.command_upper, self.horizon)
        rows = self.groups[0][0].qp.a.shape[0]
        self.active = np.zeros((len(models), 2 * rows), bool)  # each plan's active set, last step

    def _design(self, model: ControlModel) -> bytes:
        phi, gamma, rows, effort = probe_model(model, self.taps)
        key = b"".join(a.tobytes() for a in (phi, gamma, rows, np.array([effort, self.slew])))
        if key not in self._designs:
            self._designs[key] = condense(phi, gamma, rows, self.effort_scale * effort, self.horizon,
                                          self.rate_weight, math.isfinite(self.slew))
        return key

    def commands(self, obs: np.ndarray, states: np.ndarray, applied: np.ndarray) -> np.ndarray:
        """The first planned commands (N, n) float32 for the observations (N, n_obs), states (N, n_x) and the
        commands applied last step (N, n) (it updates the probe histories: once per step)."""
        z = self.augmented_state(obs, states)
        (low, high), n = self.box, applied.shape[1]
        lower, upper = np.tile(low, (len(z), 1)), np.tile(high, (len(z), 1))
        if math.isfinite(self.slew):  # u_0 within s of u_{-1}, later steps within s of each other
            step = np.full_like(lower, self.slew)
            step_low, step_high = -step, step.copy()
            step_low[:, :n] += applied
            step_high[:, :n] += applied
            lower, upper = np.hstack([lower, step_low]), np.hstack([upper, step_high])
        plans = np.empty_like(z, shape=(len(z), low.size))
        for design, index in self.groups:
            q = z[index] @ design.state_map.T + applied[index] @ design.command_map.T
            plans[index] = design.qp.solve(q, lower[index], upper[index], shifted(self.active[index], self.horizon, n))
            self.active[index] = design.qp.active
        first_low = np.maximum(low[:n], applied - self.slew)  # the QP's tolerance off the limits
        first_high = np.minimum(high[:n], applied + self.slew)
        return np.clip(plans[:, :n], first_low, first_high).astype(np.float32)
