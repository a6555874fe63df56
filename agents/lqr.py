"""Classical ride control by discrete LQR on the env's own model (same cost as the reward).

With the bow acceleration a_B = c_a x (+ a wave part) and the relative bow motion s = c_s x + eta_B
(c_s x = h - x_B theta), each divided by the passive craft's sigma, the reward's quadratic part is

    x' Q x + u' R u,  Q = (w_a c_a' c_a / sigma_a^2 + w_s c_s' c_s / sigma_s^2) / (w_a + w_s),  R = w_u / n I,

and the discrete algebraic Riccati equation on (phi, gamma) gives u = -K x. The contact penalty is not
quadratic and is left out; the command is clipped to the actuator range [-1, 1].

* :class:`LQR` feeds back the full state only (inertial unit + pressure transducers); the waves are an
  unmeasured disturbance to it.
* :class:`ProbeLQR` adds the bow wave probe. Its wave elevation eta_B = s - (h - x_B theta) (probe minus the
  inertial unit's bow motion) drives a disturbance model designed from the sea spectrum: an autoregressive
  predictor of eta_B (Yule-Walker on the spectrum's autocorrelation in encounter time) and a causal FIR
  map from past eta_B to the wave's state increment and bow acceleration (least squares over the
  spectrum, from the craft model's wave FRFs). One Riccati equation on the augmented state [x, eta_B
  history] gives feedback plus feedforward. It knows the episode's Hs and Tp (a real system would estimate
  them from the probe record) and the design model of the wave forces; it never sees the simulator's
  exact wave force.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from scipy.linalg import solve_discrete_are, solve_toeplitz

from aalc_gym.sea import BAND

from .controller import Controller

PROBE_TAPS = 30
"""Length of the probe's eta_B history (steps): 1.5 s at dt = 0.05 s, longer than a wave takes from the
bow to the stern (about 0.9 s at 40 kn)."""

SPECTRUM_POINTS = 600
"""Frequencies of the least-squares fits over the sea's band."""

NUGGET = 1e-2
"""White-noise share added to the probe autocorrelation at lag 0: keeps the AR predictor well conditioned
and stable for narrow-band seas."""


RIDGE = 1e-3
"""Tikhonov weight of the FIR fit, relative to the mean diagonal of its normal matrix: neighbouring taps of
a band-limited probe signal are nearly collinear, and an unregularised fit has large alternating taps that
amplify the difference between a realisation and the spectrum."""


def reward_weights(env: gym.Env) -> tuple[np.ndarray, np.ndarray, float]:
    """The reward's quadratic part for the current episode: the output rows (2, n_x) giving
    [sqrt(w_a / W) a_B / sigma_a, sqrt(w_s / W) s / sigma_s] from the state (W = w_a + w_s), the same two
    scale factors (2,) for the wave parts of a_B (m/s^2) and s (m), and the effort weight per compartment."""
    e = env.unwrapped
    dyn = e.dynamics
    if dyn is None:
        raise RuntimeError("reset the env before resetting a controller on it")
    sigma_a, sigma_s = e.passive_std
    total = e.accel_weight + e.motion_weight
    scale = np.array([np.sqrt(e.accel_weight / total) / sigma_a, np.sqrt(e.motion_weight / total) / sigma_s])
    c_s = np.zeros_like(dyn.bow_accel)
    c_s[0:2] = [1.0, -dyn.model.craft.bow_x_m]
    return np.stack([scale[0] * dyn.bow_accel, scale[1] * c_s]), scale, e.effort_weight / e.action_space.shape[0]


def lqr_gain(phi: np.ndarray, gamma: np.ndarray, rows: np.ndarray, effort: float) -> np.ndarray:
    """Gain K of u = -K x minimising sum |rows x|^2 + effort |u|^2 for x+ = phi x + gamma u."""
    q = rows.T @ rows
    r = effort * np.eye(gamma.shape[1])
    p = solve_discrete_are(phi, gamma, q, r)
    return np.linalg.solve(r + gamma.T @ p @ gamma, gamma.T @ p @ phi)


class LQR(Controller):
    """Full-state LQR with the reward's cost (see the module docstring)."""

    name = "lqr"

    def reset(self, env: gym.Env) -> None:
        rows, _, effort = reward_weights(env)
        d = env.unwrapped.dynamics.discrete
        self.gain = lqr_gain(d.phi, d.gamma, rows, effort)

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        u = -self.gain @ env.unwrapped.state
        return np.clip(u, -1.0, 1.0).astype(np.float32)


class ProbeLQR(Controller):
    """LQR on [x, eta_B history] with a wave model designed from the spectrum (see the module docstring)."""

    name = "probe_lqr"

    def __init__(self, taps: int = PROBE_TAPS):
        if taps < 1:
            raise ValueError(f"taps must be >= 1, got {taps!r}")
        self.taps = int(taps)

    def reset(self, env: gym.Env) -> None:
        e = env.unwrapped
        if e.sea is None:
            raise ValueError("ProbeLQR designs its wave model from the sea spectrum: it needs irregular waves")
        dyn = e.dynamics
        fir, ar = wave_model(dyn, e.sea, self.taps)
        n_x, p = dyn.discrete.phi.shape[0], self.taps
        companion = np.zeros((p, p))
        companion[0] = ar
        companion[1:, :-1] = np.eye(p - 1)
        phi = np.block([[dyn.discrete.phi, fir[:n_x]], [np.zeros((p, n_x)), companion]])
        gamma = np.vstack([dyn.discrete.gamma, np.zeros((p, dyn.discrete.gamma.shape[1]))])
        rows, scale, effort = reward_weights(env)
        wave_rows = np.stack([scale[0] * fir[n_x], scale[1] * np.eye(p)[0]])
        self.gain = lqr_gain(phi, gamma, np.hstack([rows, wave_rows]), effort)
        self.history = np.zeros(p)
        self.bow_x_m = dyn.model.craft.bow_x_m
        self.rel_index = dyn.actuators.n_compartments + 5

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        x = env.unwrapped.state
        eta_bow = float(obs[self.rel_index]) - (x[0] - self.bow_x_m * x[1])  # probe minus inertial bow motion
        self.history = np.roll(self.history, 1)
        self.history[0] = eta_bow
        u = -self.gain @ np.concatenate([x, self.history])
        return np.clip(u, -1.0, 1.0).astype(np.float32)


def wave_model(dyn, sea, taps: int) -> tuple[np.ndarray, np.ndarray]:
    """Disturbance model of the probe's wave elevation eta_B (m) at steps k, k-1, .., k-taps+1.

    Returns ``fir`` (n_x + 1, taps): the wave's state increment d_k (first n_x rows) and bow acceleration
    (m/s^2, last row) ~ fir @ history, fitted by spectrum-weighted least squares; and ``ar`` (taps,): the
    one-step predictor eta_{k+1} ~ ar @ history from the encounter-time autocorrelation of eta_B.
    """
    lo, hi = (f * sea.peak_frequency_rad_s for f in BAND)
    omega = np.linspace(lo, hi, SPECTRUM_POINTS)
    weight = sea.density(omega) * (omega[1] - omega[0])
    frf = dyn.model.wave_frf(omega)
    discrete = dyn.discrete
    cont = discrete.continuous
    increment = discrete.wave_input(frf.omega_e_rad_s, frf.force)
    accel = frf.force @ (cont.bow @ cont.accel_w)
    target = np.column_stack([increment, accel]) / frf.wave_at_bow[:, None]  # per metre of eta_B
    delay = np.exp(-1j * np.outer(frf.omega_e_rad_s * discrete.dt_s, np.arange(taps)))
    w = np.sqrt(weight)[:, None]
    design = np.vstack([(w * delay).real, (w * delay).imag])
    rhs = np.vstack([(w * target).real, (w * target).imag])
    normal = design.T @ design
    ridge = RIDGE * np.trace(normal) / taps * np.eye(taps)
    fir = np.linalg.solve(normal + ridge, design.T @ rhs).T

    lags = discrete.dt_s * np.arange(taps + 1)
    autocorr = np.cos(np.outer(lags, frf.omega_e_rad_s)) @ weight
    column = autocorr[:taps].copy()
    column[0] *= 1 + NUGGET
    ar = solve_toeplitz(column, autocorr[1:])
    return fir, ar
