"""The clairvoyant bound: the best command sequence within the actuator limits for a whole, known episode.

Not a controller: it knows the episode's waves in advance, so no causal controller can beat it on the cost
it minimises. The craft is linear in the command. Over an episode of N steps the outputs the reward weighs,
y_{k+1} = [a_B, s]_{k+1} after command u_k, are

    y = y_0 + G u,   G lower block-Toeplitz of the Markov parameters C phi^i gamma (i = 0..N-1),

with y_0 the passive craft's outputs in the episode's waves (stepped on a copy of the env) and (phi, gamma)
the env's own discrete model of the episode's true craft (``control_model(true_plant=True)``: with model error
the bound knows the true plant, which keeps it a bound). The reward's quadratic part, summed over the episode,

    sum_k |W y_{k+1}|^2 + (w_u / n) |u_k|^2,   W = diag(sqrt(w_a / (w_a + w_s)) / sigma_a, ...),

is minimised over the actuator's applied commands (N n variables, 2400 for the 60 s comparison episodes with
two commands): each within its compartment's bounds, lower_i <= u_k,i <= upper_i (``command_lower``,
``command_upper`` of the control model: [-1, 1] for the ideal actuator, [-1, 0.5] for the vent valves), and,
with a rate limit (``command_slew_per_step`` s), |u_k - u_{k-1}| <= s from u_{-1} = 0, the command applied at
reset. Both are exact convex quadratic programmes:

- Bounds only: a bounded least-squares problem, solved exactly on its normal equations (dense N n x N n
  matrices, built and inverted once per episode set-up) by block principal pivoting (:func:`box_qp`): about
  ten iterations of one Cholesky solve each, a second or less per episode on one core. Should it not converge,
  ``scipy.optimize.lsq_linear`` solves the stacked least-squares system instead (tens of seconds).
- With the rate limit: the state-space form of the same problem (the states of the command's response as
  variables beside the commands, so every matrix is sparse) by PIQP's proximal interior-point method
  (:func:`slew_qp`; ``pip install "aalc-gym[bound]"``): its optimality conditions met to 2e-8 to 1.5e-7
  (relative, :func:`slew_kkt_violation`) and the objective to 3e-12 of a solve at 1e-12, in about half a
  second per episode (``benchmarks/bound_solver.py`` prints the timings and residuals of this and of the other
  solvers tried).

The plan is then passed through the actuator's clip and rate limit (the env's command path), which moves it
by rounding at most, so the replay reproduces the plan's predicted outputs and cost. The contact penalty is
not quadratic and is left out of the plan; replaying the commands through the env gives all the reward's
terms.

On the orifice vent valve (``actuator="nonlinear"``, ``ControlModel.linearised``) the plant is not linear in
the command: the plan is that of its linearisation about the bias opening, and its replay on the true valve
is an upper estimate of the optimum, not a bound. :class:`Clairvoyant` then needs ``linearised=True``, which
names it :data:`ESTIMATE_NAME` and takes it out of the comparison's bounds (and so of the cut shares).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from functools import cached_property

import gymnasium as gym
import numpy as np
import scipy.sparse as sp
from gymnasium.vector import VectorEnv
from scipy.linalg import cho_factor, cho_solve, lapack, toeplitz
from scipy.optimize import lsq_linear

from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.envs import JeffBEnv, JeffBVectorEnv
from aalc_gym.envs.control import ControlModel

from ..common.plants import plant_kwargs
from .controller import Controller, batch, control_models, single

MAX_ITERATIONS = 500
"""Pivoting iterations before falling back to ``lsq_linear``."""

SLEW_QP_TOLERANCE = 1e-9
"""PIQP's absolute and relative tolerance on the rate-limited plan's residuals and duality gap (at 1e-10 and below
it stalls on some comparison episodes)."""

ESTIMATE_NAME = "clairvoyant (linearised: an estimate, not a bound)"
"""The entry's name on a plant the discrete model linearises (the orifice vent valve)."""


class SetUp:
    """The matrices of one episode set-up (discrete model, cost rows, effort weight, length), each built when
    first needed and then shared by the episodes of the set-up."""

    def __init__(self, discrete, rows: np.ndarray, effort: float, steps: int) -> None:
        self.discrete, self.rows, self.effort, self.steps = discrete, rows, effort, steps

    @cached_property
    def markov(self) -> np.ndarray:
        """:func:`markov_parameters` (N, 2, n)."""
        return markov_parameters(self.discrete, self.rows, self.steps)

    @cached_property
    def lifted(self) -> np.ndarray:
        """G (2 N, N n): :func:`lifted_map`, read-only."""
        g = lifted_map(self.markov)
        g.setflags(write=False)
        return g

    @cached_property
    def normal(self) -> tuple[np.ndarray, np.ndarray]:
        """The Hessian G'G + effort I and its inverse: :func:`normal_matrices` of :func:`gram_matrix`."""
        return normal_matrices(gram_matrix(self.markov), self.effort)

    @cached_property
    def state_space(self) -> tuple[sp.csc_matrix, sp.csc_matrix, sp.csc_matrix]:
        """The sparse form of the plan's QP over x = [u (input by input), z_1..z_N (the states' deviations from
        the passive craft's, step by step)]: the Hessian P of x'Px / 2, the dynamics A x = 0
        (z_{k+1} = phi z_k + gamma u_k, z_0 = 0) and the command differences D x = (u_k - u_{k-1})_k."""
        phi, gamma = self.discrete.phi, self.discrete.gamma
        n_x, n_u, steps = phi.shape[0], gamma.shape[1], self.steps
        eye = sp.identity(steps, format="csc")
        hessian = sp.block_diag([self.effort * sp.identity(steps * n_u), sp.kron(eye, self.rows.T @ self.rows)])
        inputs = sp.hstack([sp.kron(eye, gamma[:, [j]]) for j in range(n_u)])
        dynamics = sp.hstack([-inputs, sp.identity(steps * n_x) - sp.kron(sp.eye(steps, k=-1), phi)])
        differences = sp.hstack([difference_matrix(n_u, steps), sp.csc_matrix((steps * n_u, steps * n_x))])
        return hessian.tocsc(), dynamics.tocsc(), differences.tocsc()


Cache = dict[tuple, SetUp]
"""The :class:`SetUp` s of the episodes planned, by their model, weights and length."""


@dataclass(frozen=True)
class Plan:
    """The optimal commands of one episode and what the linear model predicts for them.

    Attributes:
        commands: (N, n) applied commands within the actuator's bounds and rate limit, step by step.
        outputs: (N, 2) predicted bow acceleration (m/s^2, down) and relative bow motion (m) after each step.
        passive_outputs: (N, 2) the same for the passive craft.
        quadratic_cost: predicted mean per step of the reward's quadratic part (passive about 1).
        bound: False on a plant the model linearises (the orifice valve): the plan is then an estimate.
    """

    commands: np.ndarray
    outputs: np.ndarray
    passive_outputs: np.ndarray
    quadratic_cost: float
    bound: bool = True


class Clairvoyant(Controller):
    """Replays the :class:`Plan` made at each reset (one per sub-env of a batch): the bound of a comparison, not a
    causal controller.

    With ``linearised`` (for the orifice vent valve, whose control model is a linearisation) it is named
    :data:`ESTIMATE_NAME` and is no bound; a reset on a plant of the other kind is an error, so that the entry's
    name always says what it is (:meth:`for_plant` chooses)."""

    batched = True

    def __init__(self, linearised: bool = False) -> None:
        self.linearised = linearised
        self.name = ESTIMATE_NAME if linearised else "clairvoyant"
        self.bound = not linearised
        self._matrices: Cache = {}

    @classmethod
    def for_plant(cls, plant: str) -> Clairvoyant:
        """The entry for the plant named ``plant`` (:data:`agents.common.plants.PLANTS`)."""
        return cls(linearised=plant_kwargs(plant).get("actuator") == "nonlinear")

    def reset(self, env: gym.Env) -> None:
        self.start([plan_episode(env, self._matrices)])

    def reset_batch(self, envs: VectorEnv) -> None:
        self.start(plan_episodes(envs, self._matrices))

    def start(self, plans: list[Plan]) -> None:
        """Replay ``plans``, one per sub-env, from their first step."""
        if any(p.bound == self.linearised for p in plans):
            kind = "linearises" if self.linearised else "is"
            raise ValueError(f"Clairvoyant(linearised={self.linearised}) on a plant the control model does not "
                             f"say it {kind}: use Clairvoyant(linearised={not self.linearised})")
        self.plans = plans
        self.commands = np.stack([p.commands for p in plans], axis=1)  # (steps, N, n)
        self.k = 0

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        return self.replay()[0]

    def act_batch(self, obs: np.ndarray, envs: VectorEnv) -> np.ndarray:
        return self.replay()

    def replay(self) -> np.ndarray:
        """The plans' commands (N, n) of this step, float64: the replay reproduces the plans to rounding."""
        u = self.commands[self.k]
        self.k += 1
        return u


def plan_episode(env: gym.Env, cache: Cache | None = None) -> Plan:
    """The clairvoyant :class:`Plan` of the episode ``env`` has just been reset to; ``cache`` keeps the
    matrices of the set-ups seen (one per speed, condition and sea)."""
    e = single(env)
    model = _fresh_model(e.control_model(true_plant=True), e.time_s)
    return plan(model, passive_outputs(e, model.max_steps), cache)


def plan_episodes(envs: VectorEnv, cache: Cache | None = None) -> list[Plan]:
    """The :class:`Plan` of each sub-env of the vector env ``envs``, just reset (as :func:`plan_episode`)."""
    e = batch(envs)
    models = [_fresh_model(model, e.time_s) for model in control_models(e, true_plant=True)]
    passive = passive_outputs(e, e.max_steps)
    return [plan(model, passive[:, i], cache) for i, model in enumerate(models)]


def _fresh_model(model: ControlModel, time_s: float) -> ControlModel:
    """``model``, checked to be of an env just reset (at ``time_s`` 0)."""
    if time_s != 0:
        raise RuntimeError("the clairvoyant plan needs an env just reset (the plan covers the whole episode)")
    return model


def plan(model: ControlModel, passive: np.ndarray, cache: Cache | None = None) -> Plan:
    """The :class:`Plan` of an episode of ``model`` whose passive outputs are ``passive`` (steps, 2)."""
    d, n_u, steps = model.discrete, model.n_compartments, model.max_steps
    rows, scale, effort = model.cost_rows()
    key = (d.phi.tobytes(), d.gamma.tobytes(), rows.tobytes(), effort, steps)
    cache = {} if cache is None else cache
    setup = cache.setdefault(key, SetUp(d, rows, effort, steps))
    target = (passive * scale).T.ravel()  # W y_0, output-major
    lower, upper = np.repeat(model.command_lower, steps), np.repeat(model.command_upper, steps)
    slew = model.command_slew_per_step
    pivoted = None if math.isfinite(slew) else box_qp(*setup.normal, setup.lifted.T @ target, lower, upper)
    if math.isfinite(slew):
        u = actuator_path(slew_qp(setup, target, lower, upper, slew)[0], lower, upper, slew, steps)
    elif pivoted is not None:
        u = pivoted
    else:  # not converged: scipy's bounded least squares on the stacked system
        lifted = setup.lifted
        system = np.vstack([lifted, np.sqrt(effort) * np.eye(lifted.shape[1])])
        rhs = np.concatenate([-target, np.zeros(lifted.shape[1])])
        u = lsq_linear(system, rhs, bounds=(lower, upper), method="trf", lsq_solver="lsmr", tol=1e-12).x
    outputs = passive + (setup.lifted @ u).reshape(2, steps).T / scale
    weighted = (outputs * scale) ** 2
    quadratic = (weighted.sum() + effort * u @ u) / steps
    return Plan(u.reshape(n_u, steps).T.copy(), outputs, passive, float(quadratic), not model.linearised)


def passive_outputs(env: JeffBEnv | JeffBVectorEnv, steps: int) -> np.ndarray:
    """(steps, 2) bow acceleration (m/s^2) and relative bow motion (m) of the passive craft after each step,
    stepped on a copy of ``env`` (the same waves); (steps, N, 2) for the sub-envs of a vector env."""
    return passive_twin(env, steps)[0]


def passive_twin(env: JeffBEnv | JeffBVectorEnv, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """The passive craft stepped on a copy of ``env`` (the same waves): its outputs after each step, as
    :func:`passive_outputs`, and its states (steps + 1, n_x) from the current one on ((steps + 1, N, n_x) for a
    vector env; :attr:`JeffBEnv.state <aalc_gym.envs.jeffb.JeffBEnv.state>`)."""
    twin = copy.deepcopy(env)
    zero = np.zeros(twin.action_space.shape or ())
    out, states = [], [twin.state.copy()]
    for _ in range(steps):
        info = twin.step(zero)[-1]
        out.append(np.stack([np.multiply(info["bow_accel_g"], GRAVITY_M_S2), info["rel_bow_motion_m"]], axis=-1))
        states.append(twin.state.copy())
    return np.array(out), np.array(states)


def markov_parameters(discrete, rows: np.ndarray, steps: int) -> np.ndarray:
    """(steps, m, n) rows @ phi^i @ gamma, i = 0..steps-1: the outputs' response to a unit command."""
    out = np.empty((steps, rows.shape[0], discrete.gamma.shape[1]))
    x = discrete.gamma
    for i in range(steps):
        out[i] = rows @ x
        x = discrete.phi @ x
    return out


def lifted_map(markov: np.ndarray) -> np.ndarray:
    """G (m N, n N): the weighted outputs after steps 1..N, stacked output by output, from the commands
    u_0..u_{N-1} stacked input by input, for the Markov parameters ``markov`` (N, m, n): a block of
    lower-triangular Toeplitz matrices."""
    zero = np.zeros(len(markov))
    return np.block([[toeplitz(markov[:, i, j], zero) for j in range(markov.shape[2])]
                     for i in range(markov.shape[1])])


def gram_matrix(markov: np.ndarray) -> np.ndarray:
    """G'G for the G of :func:`lifted_map`, in O(N^2) per block. Its block (j, l) is sum_i T_ij' T_il, where
    (T_a' T_b)[p, q] = sum over k >= max(p, q) of a[k - p] b[k - q]; counted from the last step (p' = N-1-p,
    q' = N-1-q) this is R[p', q'] = R[p'-1, q'-1] + a[p'] b[q']: a running sum along each diagonal."""
    steps, _, n_u = markov.shape
    gram = np.empty((n_u * steps, n_u * steps))
    for j in range(n_u):
        for m in range(j, n_u):
            products = markov[:, :, j] @ markov[:, :, m].T  # sum_i a_i[p'] b_i[q']
            running = products.copy()
            for p in range(1, steps):
                running[p, 1:] += running[p - 1, :-1]
            block = running[::-1, ::-1]
            if j == m:
                mirror_upper(block)
            gram[j * steps:(j + 1) * steps, m * steps:(m + 1) * steps] = block
            gram[m * steps:(m + 1) * steps, j * steps:(j + 1) * steps] = block.T
    return gram


def normal_matrices(gram: np.ndarray, effort: float) -> tuple[np.ndarray, np.ndarray]:
    """H = G'G + effort I (``gram`` = G'G), the Hessian of the plan's cost, and its inverse (from its Cholesky
    factor): the same for every episode of a set-up."""
    hessian = gram + effort * np.eye(len(gram))
    factor, info = lapack.dpotrf(hessian, lower=False)
    if info:
        raise np.linalg.LinAlgError(f"the plan's Hessian is not positive definite (LAPACK dpotrf info {info})")
    inverse, info = lapack.dpotri(factor, lower=False)
    if info:
        raise np.linalg.LinAlgError(f"the plan's Hessian is singular (LAPACK dpotri info {info})")
    mirror_upper(inverse)
    inverse = inverse.T  # symmetric: the C-ordered view of LAPACK's Fortran-ordered array, for the row-major products
    for m in (hessian, inverse):
        m.setflags(write=False)
    return hessian, inverse


def mirror_upper(matrix: np.ndarray, block: int = 256) -> None:
    """Make the square ``matrix`` symmetric in place, its lower triangle a copy of its upper one; by blocks of
    ``block`` rows, without the whole-matrix temporaries of ``np.triu`` (tens of ms at the plan's 2400 x 2400)."""
    for i in range(0, len(matrix), block):
        rows = slice(i, i + block)
        matrix[rows, :i] = matrix[:i, rows].T
        diagonal = matrix[rows, rows]
        diagonal[...] = np.triu(diagonal) + np.triu(diagonal, 1).T


def difference_matrix(n_inputs: int, steps: int) -> sp.csc_matrix:
    """D (n N, n N): (D u)_k = u_k - u_{k-1} for the commands stacked input by input, u_{-1} = 0."""
    one = sp.identity(steps) - sp.eye(steps, k=-1)
    return sp.block_diag([one] * n_inputs, format="csc")


def box_qp(hessian: np.ndarray, inverse: np.ndarray, linear: np.ndarray, lower: np.ndarray,
           upper: np.ndarray) -> np.ndarray | None:
    """argmin u'Hu / 2 + c'u over lower <= u <= upper for a positive definite ``hessian`` H, given its ``inverse``
    and ``linear`` = c, by block principal pivoting (Judice and Pires); None if it has not converged.

    With the commands of a set A held at their bounds v_A, the others F are optimal at
    u_F = H_FF^-1 (-c_F - H_FA v_A), or equally u = -H^-1 (c + E_A mu) with mu = (H^-1)_AA^-1 (u*_A - v_A)
    (u* = -H^-1 c, the unbounded optimum); the gradient is -mu on A and 0 on F. Each iteration takes the
    smaller of the two solves. It then moves every command that breaks the optimality conditions to the other
    set; when that stops reducing their number, for at most three tries, only the last one moves (Murty's
    rule), which terminates for a positive definite H."""
    unbounded = -inverse @ linear
    at_upper, at_lower = unbounded >= upper, unbounded <= lower
    fewest, tries = unbounded.size + 1, 3
    for _ in range(MAX_ITERATIONS):
        held = at_upper | at_lower
        index, rest = np.flatnonzero(held), np.flatnonzero(~held)
        value = np.where(at_upper[index], upper[index], lower[index])
        u, mu = unbounded.copy(), np.zeros(unbounded.size)
        if 0 < index.size <= rest.size:
            columns = inverse[:, index]
            mu[index] = _solve(columns[index], unbounded[index] - value)
            u -= columns @ mu[index]
        elif index.size:
            u[index] = value
            rows = hessian[rest]
            u[rest] = _solve(rows[:, rest], -linear[rest] - rows[:, index] @ value)
            mu[index] = -(hessian[index] @ u + linear[index])
        u[index] = value
        above, below = u > upper, u < lower
        wrong = (~held & (above | below)) | (at_upper & (mu < 0)) | (at_lower & (mu > 0))
        count = int(wrong.sum())
        if count == 0:
            return u
        if count < fewest:
            fewest, tries = count, 3
        elif tries > 0:
            tries -= 1
        else:
            last = np.flatnonzero(wrong)[-1]
            wrong = np.zeros_like(wrong)
            wrong[last] = True
        at_upper = (at_upper & ~wrong) | (wrong & ~held & above)
        at_lower = (at_lower & ~wrong) | (wrong & ~held & below)
    return None


def slew_qp(setup: SetUp, target: np.ndarray, lower: np.ndarray, upper: np.ndarray,
            slew: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The plan's commands u (N n, input by input) under the bounds and |u_k - u_{k-1}| <= ``slew``, and the
    multipliers of the bounds and of the slew constraints (:func:`kkt_violation`), by PIQP on the set-up's
    sparse form (:attr:`SetUp.state_space`) with ``target`` the passive craft's weighted outputs (2 N,
    output-major). Its solution is within about :data:`SLEW_QP_TOLERANCE` of the bounds, not yet on them
    (:func:`actuator_path`)."""
    try:
        import piqp
    except ImportError:
        raise ImportError('the clairvoyant bound with a rate limit (the vent valves) needs the QP solver PIQP: '
                          'pip install "aalc-gym[bound]"') from None
    hessian, dynamics, differences = setup.state_space
    n_u, free = lower.size, np.full(dynamics.shape[1] - lower.size, np.inf)
    weighted = target.reshape(2, setup.steps).T  # (N, 2): W y_0 after each step
    solver = piqp.SparseSolver()
    solver.settings.eps_abs = solver.settings.eps_rel = SLEW_QP_TOLERANCE
    solver.setup(hessian, np.concatenate([np.zeros(n_u), (weighted @ setup.rows).ravel()]), A=dynamics,
                 b=np.zeros(dynamics.shape[0]), G=differences, h_l=np.full(n_u, -slew), h_u=np.full(n_u, slew),
                 x_l=np.concatenate([lower, -free]), x_u=np.concatenate([upper, free]))
    status = solver.solve()
    if status != piqp.PIQP_SOLVED:
        raise RuntimeError(f"PIQP did not solve the rate-limited clairvoyant plan: {status}")
    r = solver.result
    return r.x[:n_u].copy(), (r.z_bu - r.z_bl)[:n_u], r.z_u - r.z_l


def actuator_path(u: np.ndarray, lower: np.ndarray, upper: np.ndarray, slew: float, steps: int) -> np.ndarray:
    """The commands u (N n, input by input) as the actuator applies them: each clipped to its bounds, then to
    within ``slew`` of the one before (u_{-1} = 0), as the env does."""
    out = u.reshape(-1, steps).copy()
    last = np.zeros(out.shape[0])
    low, high = lower.reshape(-1, steps), upper.reshape(-1, steps)
    for k in range(steps):
        last = out[:, k] = np.clip(np.clip(out[:, k], low[:, k], high[:, k]), last - slew, last + slew)
    return out.ravel()


def _solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """matrix^-1 rhs for a positive definite matrix (Cholesky)."""
    return cho_solve(cho_factor(matrix, check_finite=False), rhs, check_finite=False)


def kkt_violation(hessian: np.ndarray, linear: np.ndarray, u: np.ndarray, lower: np.ndarray,
                  upper: np.ndarray) -> float:
    """How far ``u`` is from the box QP's optimum: bounds, and a gradient that is zero on the free commands,
    <= 0 at the upper bound and >= 0 at the lower one (relative to the largest gradient entry)."""
    g = hessian @ u + linear
    outside = np.maximum(np.maximum(u - upper, lower - u), 0.0).max()
    at_upper, at_lower = u >= upper - 1e-12, u <= lower + 1e-12
    free = ~(at_upper | at_lower)
    worst = max(np.abs(g[free]).max(initial=0.0), g[at_upper].max(initial=0.0), (-g[at_lower]).max(initial=0.0))
    return max(outside, worst / max(np.abs(linear).max(), 1e-300))


def slew_kkt_violation(hessian: np.ndarray, linear: np.ndarray, u: np.ndarray, lower: np.ndarray,
                       upper: np.ndarray, slew: float, n_inputs: int, bound_multipliers: np.ndarray,
                       slew_multipliers: np.ndarray) -> float:
    """How far ``u`` (N n, ``n_inputs`` chains of N steps) and its multipliers (:func:`slew_qp`: beta of the
    bounds, lambda of the differences D u = (u_k - u_{k-1})_k, each > 0 at its upper limit and < 0 at its lower
    one) are from the optimality conditions of u'Hu / 2 + c'u under the bounds and |D u| <= ``slew``: the
    limits (fractions of dp_max), H u + c + beta + D' lambda = 0, and each multiplier's size times its
    constraint's slack, these two relative to the largest entry of c."""
    d = difference_matrix(n_inputs, u.size // n_inputs)
    du, beta, lam = d @ u, bound_multipliers, slew_multipliers
    outside = max(np.max(u - upper), np.max(lower - u), np.max(np.abs(du)) - slew, 0.0)
    stationarity = np.abs(hessian @ u + linear + beta + d.T @ lam).max()
    slack = np.concatenate([np.where(beta > 0, upper - u, u - lower), slew - np.sign(lam) * du])
    complementarity = np.max(np.abs(np.concatenate([beta, lam])) * np.maximum(slack, 0.0))
    return max(outside, max(stationarity, complementarity) / max(np.abs(linear).max(), 1e-300))
