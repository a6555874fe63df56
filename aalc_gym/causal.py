"""An analytic reference for causal ride control: the stationary cost of linear laws in an irregular sea
(docs/model.md section 12).

Everything is evaluated exactly on a grid of N discrete frequencies theta_k = 2 pi k / N (rad per step) of the
discrete model x_{k+1} = phi x_k + gamma u_k + d_k (:mod:`aalc_gym.state_space`). The waves enter through the
vector v = [d (n_x), a_w (m/s^2), eta_B (m)]: the state increment over a step, the wave part of the bow
acceleration and the wave elevation at the bow, each the exact (non-rational) transfer function of the wave
elevation, as in the env's records (:mod:`aalc_gym.realisations`). Their cross-spectral matrix Phi_vv is
built from the sea's encounter spectrum over :data:`~aalc_gym.realisations.BAND`, folded onto the grid as
sampling folds it. The per-step cost is the reward's quadratic part, stationary (the contact penalty is not
quadratic and is left out; nothing clips):

    J = E |rows x_{k+1} + scale * [a_w, eta_B]_{k+1}|^2 + effort |u_k|^2,

with the reward's rows, scales and effort weight (``ControlModel.cost_rows``), so the passive craft's J is 1
up to the passive sigmas' own quadrature. The measurement is the bow probe, y_k = eta_B,k + n_k with white
noise of std ``probe_noise_m``.

* :func:`law_cost`: J of a given law u_k = -K x_k - sum_j F_j y_{k-j} (state feedback plus an FIR filter of
  the probe, e.g. the probe LQR); :func:`law_transfer` its closed loop per frequency and :func:`realised_cost`
  its stationary cost step by step in one realisation of harmonic waves (the env's), for checks by simulation.
* :func:`basis_law`: the best law of that form whose probe filter lies in a given basis (a finite history, a
  filter bank): what an observation's features of the probe's record allow.
* :func:`causal_optimum`: the optimal causal linear law whose wave information is the probe's record, u = Q(z) y
  (Q causal; the controller knows the model and its own commands, not the waves' part of the state), by
  Wiener-Hopf: with Z = G u + P v the cost outputs, M^* M = G^* G from the Riccati equation and
  Phi_yy = L L^* the probe's spectral factor (cepstrum), T = M^{-*} G^* Phi_zy / L^*, and
  J_causal = J_noncausal + mean |[T]_-|^2, Q = -M^{-1} [T]_+ / L.
* :func:`noncausal_optimum`: the optimum of a controller that knows every wave in advance (per frequency,
  u = -(G^* G)^{-1} G^* P v), the unconstrained counterpart of the clairvoyant bound.

The optimum on every measured channel (the state, the bow accelerometer, the probe) is
:mod:`aalc_gym.causal_sensors`'s; an episode's reference at the sensors' documented noise,
:func:`aalc_gym.envs.reference.causal_reference`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import solve_discrete_are, sqrtm

from .realisations import BAND
from .responses import PassiveModel
from .state_space import DiscreteModel
from .waves import Sea, encounter_density, encounter_frequency, wave_frequency

GRID_POINTS = 2**15
"""Discrete frequencies N of the grid: 2^15 at dt = 0.05 s spaces them 0.0038 rad/s (encounter) apart and
spans 1638 s of impulse response."""

PROBE_NOISE_M = 0.03
"""Default white noise of the probe, m (std per sample): the bow wave probe's typical figure
(:data:`aalc_gym.envs.sensors.TYPICAL_NOISE`, docs/environment.md, Sensors; a test checks they agree)."""


@dataclass(frozen=True)
class Problem:
    """A stationary ride-control problem on the frequency grid.

    Attributes:
        discrete: the design model (phi, gamma at dt_s).
        rows: (2, n_x) cost rows on the state; scale (2,) on the wave parts [a_w, eta_B]; effort the weight of
            |u|^2 per step (``ControlModel.cost_rows``).
        theta: (N,) discrete frequencies, rad per step.
        waves: (N, m, m) Hermitian cross-spectral density of v = [d, a_w, eta_B] (m = n_x + 2), two-sided in
            theta: E[v v^*] = mean over the grid (SI units of v squared).
    """

    discrete: DiscreteModel
    rows: np.ndarray
    scale: np.ndarray
    effort: float
    theta: np.ndarray
    waves: np.ndarray

    @property
    def n_x(self) -> int:
        return self.discrete.phi.shape[0]

    @property
    def n_u(self) -> int:
        return self.discrete.gamma.shape[1]

    def resolvent(self, theta: np.ndarray | None = None) -> np.ndarray:
        """(N, n_x, n_x) (z I - phi)^-1, z = e^{i theta}, on the grid (or at ``theta``, rad per step)."""
        z = np.exp(1j * (self.theta if theta is None else theta))
        return np.linalg.inv(z[:, None, None] * np.eye(self.n_x) - self.discrete.phi)

    def outputs(self, theta: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """G (N, 2 + n_u, n_u) and P (N, 2 + n_u, m): the cost outputs Z = [rows x_{k+1} + scale w_{k+1};
        sqrt(effort) u_k] = G u + P v, on the grid (or at ``theta``)."""
        theta = self.theta if theta is None else theta
        n_x, n_u = self.n_x, self.n_u
        z = np.exp(1j * theta)[:, None, None]
        zr = z * (self.rows @ self.resolvent(theta))  # rows z (zI - phi)^-1
        g = np.concatenate([zr @ self.discrete.gamma, np.broadcast_to(np.sqrt(self.effort) * np.eye(n_u),
                                                                      (len(theta), n_u, n_u))], axis=1)
        p = np.zeros((len(theta), 2 + n_u, n_x + 2), complex)
        p[:, :2, :n_x] = zr
        p[:, :2, n_x:] = z * np.diag(self.scale)
        return g, p

    def passive_cost(self) -> float:
        """J of u = 0."""
        _, p = self.outputs()
        return mean_trace(p @ self.waves @ adjoint(p))

    def probe_spectrum(self, probe_noise_m: float) -> np.ndarray:
        """(N,) Phi_yy of the probe y = eta_B + n, m^2 per (rad per step), two-sided."""
        return self.waves[:, -1, -1].real + probe_noise_m**2


def problem(passive: PassiveModel, discrete: DiscreteModel, sea: Sea, rows: np.ndarray, scale: np.ndarray,
            effort: float, n: int = GRID_POINTS) -> Problem:
    """The :class:`Problem` of the craft ``passive`` discretised as ``discrete`` in ``sea``, with the cost rows,
    scales and effort weight of ``ControlModel.cost_rows``, on ``n`` frequencies (even)."""
    if n < 64:
        raise ValueError(f"grid points n must be >= 64, got {n!r}")
    dt = discrete.dt_s
    step = 2 * np.pi / (n * dt)  # encounter frequency spacing, rad/s
    lo, hi = (encounter_frequency(f * sea.peak_frequency_rad_s, passive.speed_m_s) for f in BAND)
    j = np.arange(int(np.ceil(lo / step)), int(np.floor(hi / step)) + 1)
    omega_e = j * step
    v = wave_vectors(passive, discrete, omega_e)
    # one-sided S_e (m^2 s) to two-sided in theta: Phi = pi S_e / dt, so that mean over the grid = variance
    density = np.pi * encounter_density(sea, omega_e, passive.speed_m_s) / dt
    bins = j % n
    folded = bins > n // 2
    v = np.where(folded[:, None], v.conj(), v)
    bins = np.where(folded, n - bins, bins)
    waves = np.zeros((n, v.shape[1], v.shape[1]), complex)
    np.add.at(waves, bins, density[:, None, None] * v[:, :, None] * v[:, None, :].conj())
    # a real process: Phi(-theta) = conj(Phi(theta))
    half = (n - 1) // 2
    waves[n - half :] = waves[1 : half + 1].conj()[::-1]
    theta = 2 * np.pi * np.arange(n) / n
    return Problem(discrete, np.asarray(rows, float), np.asarray(scale, float), float(effort), theta, waves)


def wave_vectors(passive: PassiveModel, discrete: DiscreteModel, omega_e_rad_s: np.ndarray) -> np.ndarray:
    """(n, n_x + 2) complex: v = [d, a_w, eta_B] per metre of wave amplitude of the components at encounter
    frequencies ``omega_e_rad_s`` (rad/s), the phase of eta at the reference point at t_k (as the env's records)."""
    frf = passive.wave_frf(wave_frequency(omega_e_rad_s, passive.speed_m_s))
    cont = discrete.continuous
    return np.column_stack([discrete.wave_input(omega_e_rad_s, frf.force), frf.force @ (cont.bow @ cont.accel_w),
                            frf.wave_at_bow])


def from_control_model(model: Any, n: int = GRID_POINTS) -> Problem:
    """The :class:`Problem` of an env's :class:`~aalc_gym.envs.control.ControlModel` (its design model, sea and
    the reward's cost); raises ValueError for a regular wave."""
    if model.sea is None:
        raise ValueError("the causal reference is stationary in an irregular sea: the control model has a "
                         "regular wave (sea None)")
    rows, scale, effort = model.cost_rows()
    return problem(model.passive, model.discrete, model.sea, rows, scale, effort, n)


def lqr(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """The LQR gain K (n_u, n_x) of the cost (u = -K x) and W = effort I + gamma' P gamma (n_u, n_u): the return
    difference identity G^* G = (I + K H)^* W (I + K H), H = (zI - phi)^-1 gamma."""
    d = problem.discrete
    r = problem.effort * np.eye(problem.n_u)
    p = solve_discrete_are(d.phi, d.gamma, problem.rows.T @ problem.rows, r)
    w = r + d.gamma.T @ p @ d.gamma
    return np.linalg.solve(w, d.gamma.T @ p @ d.phi), w


def control_factor(problem: Problem) -> np.ndarray:
    """M (N, n_u, n_u), causal and minimum phase with M^* M = G^* G on the grid: W^1/2 (I + K (zI - phi)^-1 gamma)."""
    k, w = lqr(problem)
    return np.real(sqrtm(w)) @ (np.eye(problem.n_u) + k @ problem.resolvent() @ problem.discrete.gamma)


def spectral_factor(spectrum: np.ndarray) -> np.ndarray:
    """L (N,), causal and minimum phase with |L|^2 = ``spectrum`` (> 0, on the full grid), by the cepstrum."""
    if not np.all(spectrum > 0):
        raise ValueError("the spectrum to factor must be > 0 everywhere (give the probe a noise floor > 0)")
    n = spectrum.size
    c = np.fft.ifft(np.log(spectrum)).real
    causal = np.zeros(n)
    causal[0] = c[0] / 2
    causal[1 : n // 2] = c[1 : n // 2]
    causal[n // 2] = c[n // 2] / 2
    return np.exp(np.fft.fft(causal))


@dataclass(frozen=True)
class Optimum:
    """The optimal causal law u = Q(z) y of :func:`causal_optimum` and its costs.

    Attributes:
        cost: J of the law (passive: :meth:`Problem.passive_cost`, about 1).
        noncausal_cost: J of the best law with the same probe measured over all time (past and future).
        impulse: (N, n_u) the impulse response q_j of Q (u_k = sum_j q_j y_{k-j}; causal, j < N/2 used).
        probe_noise_m: the probe's white-noise std, m.
    """

    cost: float
    noncausal_cost: float
    impulse: np.ndarray
    probe_noise_m: float

    def taps(self, n: int) -> np.ndarray:
        """The first ``n`` taps (n, n_u) as the F_j of :func:`law_cost` (u = -sum F_j y_{k-j})."""
        return -self.impulse[:n].real


def causal_optimum(problem: Problem, probe_noise_m: float = PROBE_NOISE_M) -> Optimum:
    """The optimal causal linear law on the probe's record at white noise ``probe_noise_m`` (m, > 0)."""
    if not (np.isfinite(probe_noise_m) and probe_noise_m > 0):
        raise ValueError(f"probe_noise_m must be a finite value > 0 (m), got {probe_noise_m!r}")
    if len(problem.theta) % 2:
        raise ValueError(f"the causal optimum splits the grid at N / 2: N must be even, got {len(problem.theta)}")
    g, p = problem.outputs()
    m = control_factor(problem)
    phi_yy = problem.probe_spectrum(probe_noise_m)
    l_factor = spectral_factor(phi_yy)
    phi_zy = (p @ problem.waves[:, :, -1:])[:, :, 0]  # P Phi_v,eta (N, 2 + n_u)
    t = np.linalg.solve(adjoint(m), (adjoint(g) @ phi_zy[:, :, None]))[:, :, 0] / l_factor.conj()[:, None]
    zz = mean_trace(p @ problem.waves @ adjoint(p))
    noncausal = zz - float(np.mean(np.sum(np.abs(t) ** 2, axis=1)))
    n = len(problem.theta)
    impulse_t = np.fft.ifft(t, axis=0)
    anticausal = impulse_t[n // 2 :]
    causal_t = np.fft.fft(np.concatenate([impulse_t[: n // 2], np.zeros_like(anticausal)]), axis=0)
    cost = noncausal + float(np.sum(np.abs(anticausal) ** 2))  # Parseval: mean |[T]_-|^2 over the grid
    q = -np.linalg.solve(m, causal_t[:, :, None])[:, :, 0] / l_factor[:, None]
    return Optimum(cost, noncausal, np.fft.ifft(q, axis=0), float(probe_noise_m))


def noncausal_transfer(problem: Problem, theta: np.ndarray | None = None) -> np.ndarray:
    """(N, 2 + n_u, m) the cost outputs per unit v under the best law that knows the whole wave record (past and
    future, every channel), unconstrained: per frequency u = -(G^* G)^-1 G^* P v; on the grid or at ``theta``."""
    g, p = problem.outputs(theta)
    return p - g @ np.linalg.solve(adjoint(g) @ g, adjoint(g) @ p)


def noncausal_optimum(problem: Problem) -> float:
    """J of the law of :func:`noncausal_transfer`: the unconstrained counterpart of the clairvoyant bound."""
    z = noncausal_transfer(problem)
    return mean_trace(z @ problem.waves @ adjoint(z))


def law_transfer(problem: Problem, state_gain: np.ndarray | None = None, probe_taps: np.ndarray | None = None,
                 theta: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The cost outputs of the law u_k = -K x_k - sum_j F_j y_{k-j} per unit v (N, 2 + n_u, m) and per unit probe
    noise (N, 2 + n_u, 1), on the grid or at ``theta``: ``state_gain`` K (n_u, n_x) and ``probe_taps`` F
    (p, n_u), either None for zero. Raises ValueError for a law whose closed loop is unstable."""
    n_x, n_u = problem.n_x, problem.n_u
    theta = problem.theta if theta is None else theta
    k = np.zeros((n_u, n_x)) if state_gain is None else np.asarray(state_gain, float)
    f = np.zeros((1, n_u)) if probe_taps is None else np.asarray(probe_taps, float)
    if k.shape != (n_u, n_x) or f.ndim != 2 or f.shape[1] != n_u:
        raise ValueError(f"state_gain must be ({n_u}, {n_x}) and probe_taps (p, {n_u}); got {k.shape}, {f.shape}")
    d = problem.discrete
    radius = np.max(np.abs(np.linalg.eigvals(d.phi - d.gamma @ k)))
    if radius >= 1:
        raise ValueError(f"the closed loop phi - gamma K is unstable (spectral radius {radius:.4f} >= 1)")
    on_grid = theta is problem.theta and f.shape[0] <= theta.size  # sum_j F_j z^-j, (N, n_u), by FFT on the grid
    fz = np.fft.fft(f, n=theta.size, axis=0) if on_grid else np.exp(-1j * np.outer(theta, np.arange(f.shape[0]))) @ f
    g, p, kr, loop = _closed_loop(problem, k, theta)
    drive = np.zeros((len(theta), n_u, n_x + 2), complex)  # loop u = -K (zI - phi)^-1 d - F(z) (eta_B + n)
    drive[:, :, :n_x] = -kr
    drive[:, :, -1] = -fz
    return g @ np.linalg.solve(loop, drive) + p, g @ np.linalg.solve(loop, -fz[:, :, None])


def _closed_loop(problem: Problem, state_gain: np.ndarray, theta: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
    """G and P (:meth:`Problem.outputs`), K (zI - phi)^-1 and the return difference I + K (zI - phi)^-1 gamma of the
    state feedback K = ``state_gain``, on the grid or at ``theta``."""
    g, p = problem.outputs(theta)
    kr = state_gain @ problem.resolvent(theta)
    return g, p, kr, np.eye(problem.n_u) + kr @ problem.discrete.gamma


def law_cost(problem: Problem, state_gain: np.ndarray | None = None, probe_taps: np.ndarray | None = None,
             probe_noise_m: float = 0.0) -> float:
    """J of the law of :func:`law_transfer` with white probe noise of std ``probe_noise_m`` (m)."""
    z_v, z_n = law_transfer(problem, state_gain, probe_taps)
    noise = float(np.mean(np.sum(np.abs(z_n) ** 2, axis=(1, 2))))
    return mean_trace(z_v @ problem.waves @ adjoint(z_v)) + probe_noise_m**2 * noise


def basis_law(problem: Problem, state_gain: np.ndarray | None, basis: np.ndarray,
              probe_noise_m: float = 0.0) -> np.ndarray:
    """The probe taps F = B C (p, n_u) of least :func:`law_cost` beside ``state_gain`` K whose filters lie in the
    span of the columns of ``basis`` B (p, M): what a law reading the probe through M linear features of its
    record (the last M samples: B = I; the memory's Laguerre filters,
    :func:`aalc_gym.envs.memory.laguerre_impulses`) can do at best. J is quadratic in C (the closed loop's
    outputs are affine in F), so C is one linear solve: with w = G (I + K (zI - phi)^-1 gamma)^-1 F(z) the
    law's part of the outputs, J = J(F = 0) - 2 Re E[w^* Z_0 Phi_v,eta] + E[|w|^2 (Phi_eta,eta + noise^2)]."""
    b = np.asarray(basis, float)
    if b.ndim != 2 or not 1 <= b.shape[0] <= problem.theta.size:
        raise ValueError(f"basis must be (p, M) with 1 <= p <= {problem.theta.size}, got shape {b.shape}")
    n_u, n = problem.n_u, problem.theta.size
    k = np.zeros((n_u, problem.n_x)) if state_gain is None else np.asarray(state_gain, float)
    z0, _ = law_transfer(problem, k)
    g, _, _, loop = _closed_loop(problem, k)
    gl = g @ np.linalg.inv(loop)  # (N, 2 + n_u, n_u)
    psi = (gl[:, :, None, :] * np.fft.fft(b, n=n, axis=0)[:, None, :, None]).reshape(n, g.shape[1], -1)
    weight = problem.waves[:, -1, -1].real + probe_noise_m**2
    hessian = np.einsum("noa,nob,n->ab", psi.conj(), psi, weight).real / n
    linear = np.einsum("noa,no->a", psi.conj(), (z0 @ problem.waves[:, :, -1:])[:, :, 0]).real / n
    return b @ np.linalg.solve(hessian, linear).reshape(b.shape[1], n_u)


def realised_cost(transfer: np.ndarray, waves: np.ndarray, dt_s: float, omega_e_rad_s: np.ndarray,
                  amplitude_m: np.ndarray, phase_rad: np.ndarray, steps: int) -> np.ndarray:
    """(steps,) the per-step cost of a law in one realisation of harmonic waves: |z_k|^2 with
    z_k = Re sum_j a_j T_j v_j exp(i (omega_j k dt + phi_j)), ``transfer`` T (n, 2 + n_u, m) at the components'
    theta_j = omega_j dt (from :func:`law_transfer` or :func:`noncausal_transfer`), ``waves`` their v_j
    (:func:`wave_vectors`), their encounter frequencies (rad/s), amplitudes (m) and phases (rad); the stationary
    response, from the infinite past (no start transient)."""
    residual = (transfer @ waves[:, :, None])[:, :, 0] * amplitude_m[:, None]  # (n, 2 + n_u)
    phasor = np.exp(1j * (np.outer(dt_s * np.arange(steps), omega_e_rad_s) + phase_rad))
    return np.sum((phasor @ residual).real ** 2, axis=1)


def adjoint(a: np.ndarray) -> np.ndarray:
    """The conjugate transpose of the last two axes."""
    return np.conj(np.swapaxes(a, -1, -2))


def mean_trace(a: np.ndarray) -> float:
    """The mean over the grid of the real trace of (N, k, k)."""
    return float(np.mean(np.trace(a, axis1=-2, axis2=-1).real))
