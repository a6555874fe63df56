"""The clairvoyant bound: the best command sequence within the actuator limits for a whole, known episode.

Not a controller: it knows the episode's waves in advance, so no causal controller can beat it on the cost
it minimises. The craft is linear in the command. Over an episode of N steps the outputs the reward weighs,
y_{k+1} = [a_B, s]_{k+1} after command u_k, are

    y = y_0 + G u,   G lower block-Toeplitz of the Markov parameters C phi^i gamma (i = 0..N-1),

with y_0 the passive craft's outputs in the episode's waves (stepped on a copy of the env) and (phi, gamma)
the env's own discrete model of the episode's true craft (``control_model(true_plant=True)``: with model error
the bound knows the true plant, which keeps it a bound). The reward's quadratic part, summed over the episode,

    sum_k |W y_{k+1}|^2 + (w_u / n) |u_k|^2,   W = diag(sqrt(w_a / (w_a + w_s)) / sigma_a, ...),

is minimised over -1 <= u <= 1: a bounded least-squares problem (N n variables, 2400 for the 60 s
comparison episodes with two commands). It is solved exactly on its normal equations (dense N n x N n
matrices, built and inverted once per episode set-up) by block principal pivoting (:func:`box_qp`): about
ten iterations of one Cholesky solve each, a second or less per episode on one core. Should it not converge,
``scipy.optimize.lsq_linear`` solves the stacked least-squares system instead (tens of seconds). The contact
penalty is not quadratic and is left out of the plan; replaying the commands through the env gives all the
reward's terms. The rate limit is not modelled: the bound needs an env without one.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from gymnasium.vector import VectorEnv
from scipy.linalg import cho_factor, cho_solve, toeplitz
from scipy.optimize import lsq_linear

from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.envs import JeffBEnv, JeffBVectorEnv
from aalc_gym.envs.control import ControlModel

from .controller import Controller, batch, control_models, single

MAX_ITERATIONS = 500
"""Pivoting iterations before falling back to ``lsq_linear``."""

Cache = dict[tuple, tuple[np.ndarray, np.ndarray, np.ndarray]]
"""The lifted map and normal matrices (:func:`lifted_map`, :func:`normal_matrices`) of the set-ups planned, by
their model, weights and length."""


@dataclass(frozen=True)
class Plan:
    """The optimal commands of one episode and what the linear model predicts for them.

    Attributes:
        commands: (N, n) commands in [-1, 1], step by step.
        outputs: (N, 2) predicted bow acceleration (m/s^2, down) and relative bow motion (m) after each step.
        passive_outputs: (N, 2) the same for the passive craft.
        quadratic_cost: predicted mean per step of the reward's quadratic part (passive about 1).
    """

    commands: np.ndarray
    outputs: np.ndarray
    passive_outputs: np.ndarray
    quadratic_cost: float


class Clairvoyant(Controller):
    """Replays the :class:`Plan` made at each reset (one per sub-env of a batch): the bound of a comparison, not a
    causal controller."""

    name = "clairvoyant"
    bound = True
    batched = True

    def __init__(self) -> None:
        self._matrices: Cache = {}

    def reset(self, env: gym.Env) -> None:
        self.start([plan_episode(env, self._matrices)])

    def reset_batch(self, envs: VectorEnv) -> None:
        self.start(plan_episodes(envs, self._matrices))

    def start(self, plans: list[Plan]) -> None:
        """Replay ``plans``, one per sub-env, from their first step."""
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
    lifted map and normal matrices of the set-ups seen (one per speed, condition and sea)."""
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
    """``model``, checked to be of an env just reset (at ``time_s`` 0) and without a rate limit."""
    if time_s != 0:
        raise RuntimeError("the clairvoyant plan needs an env just reset (the plan covers the whole episode)")
    if model.command_slew_per_step != math.inf:
        raise ValueError("the clairvoyant bound does not model the rate limit: use an env without one")
    if not (np.all(model.command_lower == -1.0) and np.all(model.command_upper == 1.0)):
        raise ValueError("the clairvoyant bound models the command range [-1, 1] only: use the ideal actuator")
    return model


def plan(model: ControlModel, passive: np.ndarray, cache: Cache | None = None) -> Plan:
    """The :class:`Plan` of an episode of ``model`` whose passive outputs are ``passive`` (steps, 2)."""
    d, n_u, steps = model.discrete, model.n_compartments, model.max_steps
    rows, scale, effort = model.cost_rows()
    key = (d.phi.tobytes(), d.gamma.tobytes(), rows.tobytes(), effort, steps)
    cache = {} if cache is None else cache
    if key not in cache:
        lifted = lifted_map(d, rows, steps)  # (2 N, N n), rows output-major
        lifted.setflags(write=False)
        cache[key] = (lifted, *normal_matrices(lifted, effort))
    lifted, hessian, inverse = cache[key]
    target = (passive * scale).T.ravel()  # W y_0, output-major
    u = box_qp(hessian, inverse, lifted.T @ target)
    if u is None:  # not converged: scipy's bounded least squares on the stacked system
        system = np.vstack([lifted, np.sqrt(effort) * np.eye(lifted.shape[1])])
        rhs = np.concatenate([-target, np.zeros(lifted.shape[1])])
        u = lsq_linear(system, rhs, bounds=(-1.0, 1.0), method="trf", lsq_solver="lsmr", tol=1e-12).x
    outputs = passive + (lifted @ u).reshape(2, steps).T / scale
    weighted = (outputs * scale) ** 2
    quadratic = (weighted.sum() + effort * u @ u) / steps
    return Plan(u.reshape(n_u, steps).T.copy(), outputs, passive, float(quadratic))


def passive_outputs(env: JeffBEnv | JeffBVectorEnv, steps: int) -> np.ndarray:
    """(steps, 2) bow acceleration (m/s^2) and relative bow motion (m) of the passive craft after each step,
    stepped on a copy of ``env`` (the same waves); (steps, N, 2) for the sub-envs of a vector env."""
    twin = copy.deepcopy(env)
    zero = np.zeros(twin.action_space.shape or ())
    out = []
    for _ in range(steps):
        info = twin.step(zero)[-1]
        out.append(np.stack([np.multiply(info["bow_accel_g"], GRAVITY_M_S2), info["rel_bow_motion_m"]], axis=-1))
    return np.array(out)


def markov_parameters(discrete, rows: np.ndarray, steps: int) -> np.ndarray:
    """(steps, m, n) rows @ phi^i @ gamma, i = 0..steps-1: the outputs' response to a unit command."""
    out = np.empty((steps, rows.shape[0], discrete.gamma.shape[1]))
    x = discrete.gamma
    for i in range(steps):
        out[i] = rows @ x
        x = discrete.phi @ x
    return out


def lifted_map(discrete, rows: np.ndarray, steps: int) -> np.ndarray:
    """G (m N, n N): the weighted outputs after steps 1..N, stacked output by output, from the commands
    u_0..u_{N-1} stacked input by input (``rows`` (m, n_x): the weighted outputs from the state)."""
    h = markov_parameters(discrete, rows, steps)
    zero = np.zeros(steps)
    return np.block([[toeplitz(h[:, i, j], zero) for j in range(h.shape[2])] for i in range(h.shape[1])])


def normal_matrices(lifted: np.ndarray, effort: float) -> tuple[np.ndarray, np.ndarray]:
    """H = G'G + effort I, the Hessian of the plan's cost, and its inverse: the same for every episode of a
    set-up."""
    hessian = lifted.T @ lifted
    hessian[np.diag_indices_from(hessian)] += effort
    inverse = _solve(hessian, np.eye(len(hessian)))
    for m in (hessian, inverse):
        m.setflags(write=False)
    return hessian, inverse


def box_qp(hessian: np.ndarray, inverse: np.ndarray, linear: np.ndarray) -> np.ndarray | None:
    """argmin u'Hu / 2 + c'u over -1 <= u <= 1 for a positive definite ``hessian`` H, given its ``inverse``
    and ``linear`` = c, by block principal pivoting (Judice and Pires); None if it has not converged.

    With the commands of a set A held at their bounds v_A, the others F are optimal at
    u_F = H_FF^-1 (-c_F - H_FA v_A), or equally u = -H^-1 (c + E_A mu) with mu = (H^-1)_AA^-1 (u*_A - v_A)
    (u* = -H^-1 c, the unbounded optimum); the gradient is -mu on A and 0 on F. Each iteration takes the
    smaller of the two solves. It then moves every command that breaks the optimality conditions to the other
    set; when that stops reducing their number, for at most three tries, only the last one moves (Murty's
    rule), which terminates for a positive definite H."""
    unbounded = -inverse @ linear
    upper, lower = unbounded >= 1.0, unbounded <= -1.0
    fewest, tries = unbounded.size + 1, 3
    for _ in range(MAX_ITERATIONS):
        held = upper | lower
        index, rest = np.flatnonzero(held), np.flatnonzero(~held)
        value = np.where(upper[index], 1.0, -1.0)
        u, mu = unbounded.copy(), np.zeros(unbounded.size)
        if 0 < index.size <= rest.size:
            mu[index] = _solve(inverse[np.ix_(index, index)], unbounded[index] - value)
            u -= inverse[:, index] @ mu[index]
        elif index.size:
            u[index] = value
            u[rest] = _solve(hessian[np.ix_(rest, rest)], -linear[rest] - hessian[np.ix_(rest, index)] @ value)
            mu[index] = -(hessian[index] @ u + linear[index])
        u[index] = value
        wrong = (~held & (np.abs(u) > 1.0)) | (upper & (mu < 0)) | (lower & (mu > 0))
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
        upper = (upper & ~wrong) | (wrong & ~held & (u > 1.0))
        lower = (lower & ~wrong) | (wrong & ~held & (u < -1.0))
    return None


def _solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """matrix^-1 rhs for a positive definite matrix (Cholesky)."""
    return cho_solve(cho_factor(matrix, check_finite=False), rhs, check_finite=False)


def kkt_violation(hessian: np.ndarray, linear: np.ndarray, u: np.ndarray) -> float:
    """How far ``u`` is from the box QP's optimum: bounds, and a gradient that is zero on the free commands,
    <= 0 at the upper bound and >= 0 at the lower one (relative to the largest gradient entry)."""
    g = hessian @ u + linear
    outside = np.maximum(np.abs(u) - 1.0, 0.0).max()
    at_upper, at_lower = u >= 1.0 - 1e-12, u <= -1.0 + 1e-12
    free = ~(at_upper | at_lower)
    worst = max(np.abs(g[free]).max(initial=0.0), g[at_upper].max(initial=0.0), (-g[at_lower]).max(initial=0.0))
    return max(outside, worst / max(np.abs(linear).max(), 1e-300))
