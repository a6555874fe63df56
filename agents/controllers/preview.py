"""Preview control: the best bounded commands with the next ``horizon_s`` of waves known, re-planned every
``replan_s``; the family J*(H) between the causal LQR (H = 0) and the clairvoyant bound (H = the episode).

It reads the waves as :mod:`agents.controllers.clairvoyant` does (the passive craft stepped on a copy of the env, and
the episode's true plant), so it is not causal; but it does not know the whole episode, so it is a preview
controller, neither a bound nor a classical design. In deviation coordinates z = x - x_p (x_p the passive
craft's state, z_{k+1} = phi z_k + gamma u_k), a plan made at step k over a window of M steps, with the
commands u = (u_k .. u_{k+M-1}) stacked input by input, predicts

    W y_{k+i} = W y_p,{k+i} + rows phi^i z_k + (G u)_i   (i = 1..M: G the lifted map of :class:`SetUp`),
    x_{k+M}   = x_p,{k+M} + phi^M z_k + Gamma u,          Gamma = [phi^{M-1} gamma, .., phi gamma, gamma]
                                                          (the columns of each input in turn).

Beyond the window the waves are unknown and taken as zero, so x_{j+1} = phi x_j + gamma u_j and W y_j = rows x_j;
the least remaining cost, sum_{j >= k+M} |rows x_{j+1}|^2 + e |u_j|^2 (e the effort weight, bounds ignored),
is x_{k+M}' S x_{k+M} with S = P - rows' rows, P the discrete Riccati solution of (phi, gamma, rows' rows, e I)
(P counts |rows x|^2 from the first state on, which the window has counted already). With t = W y_p + O z_k
(O: the rows rows phi^i, i = 1..M) and s = x_p,{k+M} + phi^M z_k the plan's cost is

    |t + G u|^2 + e |u|^2 + (s + Gamma u)' S (s + Gamma u)
        = u' (G'G + e I + Gamma' S Gamma) u + 2 (G' t + Gamma' S s)' u + const,

the box QP of :func:`~agents.controllers.clairvoyant.box_qp` with that Hessian and linear term, solved within the
command bounds. The window is cut at the episode's end, and when the known waves reach it the terminal cost is left out
(the episode's cost stops there): with the whole episode known it is the clairvoyant plan. With H = 0 the plan
is the next command with that step's waves unknown too (M = 1, t = rows phi x_k, s = phi x_k): it minimises
e |u|^2 + (phi x_k + gamma u)' P (phi x_k + gamma u), whose minimiser is the LQR's -K x_k
(:func:`agents.controllers.lqr.lqr_gain`). Within the bounds it is that quadratic's least point in the box, which is not
the clipped -K x_k once a bound binds (with the compartments coupled, the free one makes up for the saturated
one). The commands of each plan are applied until the next re-plan.

Ideal actuator only: a plant with a rate limit (a finite slew) or one the model linearises is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import gymnasium as gym
import numpy as np
from gymnasium.vector import VectorEnv
from scipy.linalg import cholesky, solve_discrete_are, solve_triangular
from scipy.optimize import lsq_linear

from aalc_gym.envs.control import ControlModel
from aalc_gym.validation import real

from .clairvoyant import SetUp, box_qp, gram_matrix, normal_matrices, passive_twin
from .controller import Controller, batch, control_models, single


class Window:
    """The matrices of the plans of ``steps`` commands on one episode set-up (discrete model, cost rows, effort
    weight), with the Riccati cost-to-go ``terminal`` (S, n_x x n_x) at the window's end or None."""

    def __init__(self, setup: SetUp, terminal: np.ndarray | None) -> None:
        self.setup, self.terminal = setup, terminal
        phi, gamma, steps = setup.discrete.phi, setup.discrete.gamma, setup.steps
        powers = [np.eye(len(phi))]
        for _ in range(steps):
            powers.append(phi @ powers[-1])
        self.free = np.vstack([np.stack([setup.rows[i] @ p for p in powers[1:]]) for i in range(len(setup.rows))])
        """O (2 M, n_x): the weighted outputs' free response rows phi^i, i = 1..M, output by output."""
        self.end = powers[steps]
        """phi^M: the window's end state from its first."""
        self.reach = np.hstack([np.stack([powers[steps - 1 - i] @ gamma[:, j] for i in range(steps)], axis=1)
                                for j in range(gamma.shape[1])])
        """Gamma (n_x, n M): the window's end state from its commands, input by input."""

    @cached_property
    def normal(self) -> tuple[np.ndarray, np.ndarray]:
        """The plan's Hessian G'G + e I (+ Gamma' S Gamma) and its inverse."""
        if self.terminal is None:
            return self.setup.normal
        gram = gram_matrix(self.setup.markov) + self.reach.T @ self.terminal @ self.reach
        return normal_matrices(gram, self.setup.effort)

    def plan(self, target: np.ndarray, end: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """The commands (M, n) of least cost within ``lower`` .. ``upper`` (n M, input by input) for the weighted
        outputs ``target`` (t: 2 M, output by output) and end state ``end`` (s) the commands add to."""
        linear = self.setup.lifted.T @ target
        if self.terminal is not None:
            linear += self.reach.T @ (self.terminal @ end)
        hessian, inverse = self.normal
        u = box_qp(hessian, inverse, linear, lower, upper)
        if u is None:  # not converged: scipy's bounded least squares on |R u + R^-T c|^2, H = R'R
            factor = cholesky(hessian)
            u = lsq_linear(factor, -solve_triangular(factor, linear, trans="T"), bounds=(lower, upper),
                           method="trf", lsq_solver="lsmr", tol=1e-12).x
        return u.reshape(-1, self.setup.steps).T


@dataclass
class Episode:
    """What the preview controller knows of one episode: its true plant's model, the passive craft's weighted
    outputs W y_p (steps, 2) after each step and states x_p (steps + 1, n_x), and the Riccati cost-to-go S."""

    model: ControlModel
    targets: np.ndarray
    passive_states: np.ndarray
    terminal: np.ndarray


def control_steps(name: str, seconds: float, dt_s: float) -> int:
    """``seconds`` as a whole number of control steps of ``dt_s`` (ValueError if it is not one)."""
    steps = round(seconds / dt_s)
    if abs(steps * dt_s - seconds) > 1e-9 * max(seconds, dt_s):
        raise ValueError(f"{name} must be a whole number of control steps of {dt_s:g} s, got {seconds:g} s")
    return steps


def cost_to_go(model: ControlModel) -> np.ndarray:
    """S = P - rows' rows: the least cost sum_{j >= 0} |rows x_{j+1}|^2 + e |u_j|^2 from x_0 is x_0' S x_0."""
    rows, _, effort = model.cost_rows()
    d, q = model.discrete, rows.T @ rows
    return solve_discrete_are(d.phi, d.gamma, q, effort * np.eye(d.gamma.shape[1])) - q


class Preview(Controller):
    """Every ``replan_s`` (0: every step) the plan of the next ``horizon_s`` of waves (see the module docstring),
    its commands applied until the next; both a whole number of control steps, ``replan_s`` at most
    ``horizon_s``. One plan per sub-env of a batch, on its true plant."""

    batched = True

    def __init__(self, horizon_s: float, replan_s: float = 0.0) -> None:
        self.horizon_s = real("horizon_s", horizon_s, 0.0, unit="s")
        self.replan_s = real("replan_s", replan_s, 0.0, self.horizon_s, unit="s (at most horizon_s)")
        self.name = f"preview_{self.horizon_s:g}s_replan_{self.replan_s:g}s"
        self._windows: dict[tuple, Window] = {}
        """The windows of the last re-plan, by model, weights, length and terminal cost."""

    def reset(self, env: gym.Env) -> None:
        e = single(env)
        outputs, states = passive_twin(e, e.max_steps)
        self.start([e.control_model(true_plant=True)], outputs[:, None], states[:, None], e.time_s)

    def reset_batch(self, envs: VectorEnv) -> None:
        e = batch(envs)
        outputs, states = passive_twin(e, e.max_steps)
        self.start(control_models(e, true_plant=True), outputs, states, e.time_s)

    def start(self, models: list[ControlModel], outputs: np.ndarray, states: np.ndarray, time_s: float) -> None:
        """Prepare the episodes of ``models`` from the passive craft's outputs (steps, N, 2) and states
        (steps + 1, N, n_x) stepped from the current step, which must be the first."""
        if time_s != 0:
            raise RuntimeError("the preview controller needs an env just reset (its passive twin starts there)")
        for model in models:
            if math.isfinite(model.command_slew_per_step) or model.linearised:
                raise ValueError(f"Preview plans for the ideal actuator (bounds only), not a rate-limited plant "
                                 f"(slew {model.command_slew_per_step:g} per step"
                                 f"{', linearised valve' if model.linearised else ''})")
        dt = models[0].dt_s
        self.horizon = control_steps("horizon_s", self.horizon_s, dt)
        self.replan = max(control_steps("replan_s", self.replan_s, dt), 1)
        self.episodes = [Episode(m, outputs[:, i] * m.cost_rows()[1], states[:, i], cost_to_go(m))
                         for i, m in enumerate(models)]
        self.k = 0
        self._windows = {}

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        return self.commands(single(env).state[None])[0]

    def act_batch(self, obs: np.ndarray, envs: VectorEnv) -> np.ndarray:
        return self.commands(batch(envs).state)

    def commands(self, states: np.ndarray) -> np.ndarray:
        """This step's commands (N, n), float64, from the true states (N, n_x): re-planned every
        ``replan`` steps."""
        if self.k % self.replan == 0:
            used: dict[tuple, Window] = {}
            self.plans = [self.plan(episode, x, used) for episode, x in zip(self.episodes, states, strict=True)]
            self._windows = used  # the windows of this re-plan only: those cut at the episode's end change
        u = np.stack([p[self.k % self.replan] for p in self.plans])
        self.k += 1
        return u

    def plan(self, episode: Episode, state: np.ndarray, used: dict[tuple, Window]) -> np.ndarray:
        """The commands (M, n) of the plan at this step from the true ``state``; ``used`` collects the windows."""
        model, k, known = episode.model, self.k, self.horizon
        left = model.max_steps - k
        steps = min(known, left) if known else 1
        window = self.window(model, steps, episode.terminal if known < left else None, used)
        passive = episode.passive_states[k]
        if known:  # the waves of the window: the passive craft's outputs and its state at the window's end
            target = episode.targets[k:k + steps].T.ravel() + window.free @ (state - passive)
            end = episode.passive_states[k + steps] + window.end @ (state - passive)
        else:  # none known: the free response of the whole state
            target, end = window.free @ state, window.end @ state
        lower, upper = (np.repeat(bound, steps) for bound in (model.command_lower, model.command_upper))
        return window.plan(target, end, lower, upper)

    def window(self, model: ControlModel, steps: int, terminal: np.ndarray | None,
               used: dict[tuple, Window]) -> Window:
        """The :class:`Window` of ``steps`` on ``model`` with the cost-to-go ``terminal``, from the last re-plan's
        if it had it, kept in ``used``."""
        d = model.discrete
        rows, _, effort = model.cost_rows()
        key = (d.phi.tobytes(), d.gamma.tobytes(), rows.tobytes(), effort, steps,
               None if terminal is None else terminal.tobytes())
        if key not in used:
            used[key] = self._windows.get(key) or Window(SetUp(d, rows, effort, steps), terminal)
        return used[key]
