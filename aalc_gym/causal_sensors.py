"""The causal optimum over every measured channel (docs/model.md section 12): the measurement model, the
matrix spectral factor (Wilson's algorithm), the multichannel Wiener-Hopf optimum and the cost of a linear law
on the measurements.

The measured channels are y_k = C x_k + E w_k + n_k (p channels; for the env the state x itself, the bow
acceleration a_B = c_a x + a_w and the relative bow motion s = c_s x + eta_B), with w = [a_w, eta_B] the
waves' parts at t_k (the last two entries of v, :mod:`aalc_gym.causal`) and n white noise, independent
between channels and steps, of std sigma_i. On the grid, y = H_u u + H_v v + n with H_u = C (zI - phi)^-1
gamma (strictly causal) and H_v = [C (zI - phi)^-1, E].

The controller knows the model and its own commands, so its information is y_v = y - H_u u = H_v v + n, and
(the plant being stable) every causal law is u = Q(z) y_v with Q causal. With the channels scaled to unit
noise, y~ = S^-1 y_v (S = diag sigma), the spectrum Phi_y~y~ = S^-1 H_v Phi_vv H_v^* S^-1 + I = L L^* with L
causal and minimum phase (:func:`matrix_spectral_factor`), and as for the probe alone,

    T = M^-* G^* Phi_zy~ L^-*,   J = J_nc + mean |[T]_-|^2,   Q = -M^-1 [T]_+ L^-1 S^-1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .causal import Problem, adjoint, control_factor, mean_trace


@dataclass(frozen=True)
class Sensors:
    """Measured channels y = rows x + wave [a_w, eta_B] + white noise.

    Attributes:
        rows: (p, n_x) on the state x (SI).
        wave: (p, 2) on the waves' parts [a_w (m/s^2), eta_B (m)] at the same step.
        noise_std: (p,) the white noise's std per sample, SI, > 0.
        names: the channels' names.
    """

    rows: np.ndarray
    wave: np.ndarray
    noise_std: np.ndarray
    names: tuple[str, ...]

    def __post_init__(self) -> None:
        p = len(self.names)
        if self.rows.shape[0] != p or self.wave.shape != (p, 2) or self.noise_std.shape != (p,):
            raise ValueError(f"{p} channels need rows (p, n_x), wave (p, 2) and noise_std (p,); got "
                             f"{self.rows.shape}, {self.wave.shape}, {self.noise_std.shape}")
        if not np.all(np.isfinite(self.noise_std) & (self.noise_std > 0)):
            raise ValueError(f"every channel's noise_std must be finite and > 0 (SI), got {self.noise_std}")


def state_sensors(output_rows: np.ndarray, noise_std: np.ndarray, names: tuple[str, ...]) -> Sensors:
    """The env's measured channels [x, a_B, s] from ``output_rows`` (2, n_x) (``ControlModel.output_rows``: a_B
    and h_B from the state), with white-noise std ``noise_std`` (n_x + 2,) (SI) and ``names``."""
    output_rows = np.asarray(output_rows, float)
    n_x = output_rows.shape[1]
    wave = np.zeros((n_x + 2, 2))
    wave[n_x:] = np.eye(2)
    return Sensors(np.vstack([np.eye(n_x), output_rows]), wave, np.asarray(noise_std, float), tuple(names))


def probe_sensor(n_x: int, noise_std_m: float) -> Sensors:
    """The probe's wave elevation eta_B alone (m), with white noise of std ``noise_std_m``: the measurement of
    :func:`aalc_gym.causal.causal_optimum`."""
    return Sensors(np.zeros((1, n_x)), np.array([[0.0, 1.0]]), np.array([float(noise_std_m)]), ("eta_B",))


def measurement_transfer(problem: Problem, sensors: Sensors) -> tuple[np.ndarray, np.ndarray]:
    """H_u (N, p, n_u) and H_v (N, p, m) on the grid: y = H_u u + H_v v + n."""
    cr = sensors.rows @ problem.resolvent()
    h_v = np.concatenate([cr, np.broadcast_to(sensors.wave, (len(problem.theta), *sensors.wave.shape))], axis=2)
    return cr @ problem.discrete.gamma, h_v


def matrix_spectral_factor(spectrum: np.ndarray, tol: float = 1e-10, max_iterations: int = 100) -> np.ndarray:
    """L (N, p, p), causal and minimum phase with L L^* = ``spectrum`` (N, p, p), Hermitian positive definite at
    every point of the full grid (N even), by Wilson's Newton iteration (Wilson 1972): L <- L [L^-1 S L^-* + I]_+,
    [.]_+ the causal part with half the lag-0 term's diagonal and its upper triangle (so L's lag 0 is upper
    triangular with a positive diagonal), from the upper-triangular factor of the lag-0 covariance, until the
    relative change is below ``tol`` or, once below 1e-6, stops falling (rounding: each Newton step squares it).
    Raises ValueError for a spectrum that is not positive definite, RuntimeError if it has not converged in
    ``max_iterations``."""
    n, p, _ = spectrum.shape
    if n % 2:
        raise ValueError(f"the factor splits the grid at N / 2: N must be even, got {n}")
    try:
        np.linalg.cholesky(spectrum)
    except np.linalg.LinAlgError:
        raise ValueError("the spectrum to factor must be Hermitian positive definite at every frequency (give "
                         "every channel a noise floor > 0)") from None
    flip = np.eye(p)[::-1]  # J Chol(J R J) J: the upper-triangular factor of the lag-0 covariance R
    start = flip @ np.linalg.cholesky(flip @ spectrum.mean(axis=0) @ flip) @ flip
    factor = np.broadcast_to(start, spectrum.shape).copy()
    eye, upper = np.eye(p), np.triu(np.ones((p, p)), 1)
    change = last = np.inf
    for _ in range(max_iterations):
        inverse = np.linalg.inv(factor)
        lags = np.fft.ifft(inverse @ spectrum @ adjoint(inverse) + eye, axis=0)
        lags[0] = lags[0] * upper + np.diag(np.diag(lags[0]).real / 2)
        lags[n // 2] /= 2
        lags[n // 2 + 1 :] = 0
        new = factor @ np.fft.fft(lags, axis=0)
        change = float(np.max(np.abs(new - factor)) / np.max(np.abs(new)))
        factor = new
        if change < tol or (change < 1e-6 and change > last / 2):
            return factor
        last = change
    raise RuntimeError(f"the spectral factor did not converge in {max_iterations} iterations (last relative "
                       f"change {change:.1e})")


@dataclass(frozen=True)
class SensorOptimum:
    """The optimal causal law u = Q(z) y_v of :func:`sensor_optimum` and its costs.

    Attributes:
        cost: J of the law (passive: :meth:`Problem.passive_cost`, about 1).
        noncausal_cost: J of the best law with the same channels measured over all time (past and future).
        impulse: (N, n_u, p) the impulse response q_j of Q (u_k = sum_j q_j y_v,k-j; causal, j < N/2 used).
        sensors: the measured channels and their noise.
    """

    cost: float
    noncausal_cost: float
    impulse: np.ndarray
    sensors: Sensors

    def taps(self, n: int) -> np.ndarray:
        """The first ``n`` taps (n, n_u, p) as the F_j of :func:`sensor_law_cost` with ``model_based``."""
        return -self.impulse[:n].real


def sensor_optimum(problem: Problem, sensors: Sensors) -> SensorOptimum:
    """The optimal causal linear law on the record of every channel of ``sensors`` (see the module docstring)."""
    n = len(problem.theta)
    if n % 2:
        raise ValueError(f"the causal optimum splits the grid at N / 2: N must be even, got {n}")
    g, p = problem.outputs()
    m = control_factor(problem)
    scale = 1 / sensors.noise_std
    _, h_v = measurement_transfer(problem, sensors)
    h_v = scale[:, None] * h_v
    phi_vy = problem.waves @ adjoint(h_v)  # (N, m, p)
    factor = matrix_spectral_factor(h_v @ phi_vy + np.eye(len(scale)))
    t = np.linalg.solve(adjoint(m), adjoint(g) @ p @ phi_vy)  # M^-* G^* Phi_zy~, (N, n_u, p)
    t = adjoint(np.linalg.solve(factor, adjoint(t)))  # ... L^-*
    noncausal = mean_trace(p @ problem.waves @ adjoint(p)) - float(np.mean(np.sum(np.abs(t) ** 2, axis=(1, 2))))
    impulse_t = np.fft.ifft(t, axis=0)
    anticausal = impulse_t[n // 2 :]
    cost = noncausal + float(np.sum(np.abs(anticausal) ** 2))  # Parseval: mean |[T]_-|^2 over the grid
    causal_t = np.fft.fft(np.concatenate([impulse_t[: n // 2], np.zeros_like(anticausal)]), axis=0)
    q = -np.linalg.solve(m, causal_t) @ np.linalg.inv(factor) * scale
    return SensorOptimum(cost, noncausal, np.fft.ifft(q, axis=0), sensors)


def sensor_law_cost(problem: Problem, sensors: Sensors, taps: np.ndarray, model_based: bool = False) -> float:
    """J of the law u_k = -sum_j F_j y_{k-j} on the measured channels (``taps`` F (T, n_u, p)) with their white
    noise; with ``model_based`` on y_v = y - H_u u (the measurement less the modelled effect of the law's own
    commands, as :attr:`SensorOptimum.impulse` acts). Raises ValueError for a law whose closed loop is unstable
    (the winding of det(I + F H_u) on the grid; the passive plant must be stable)."""
    f = np.asarray(taps, float)
    n_u, p = problem.n_u, len(sensors.names)
    if f.ndim != 3 or f.shape[1:] != (n_u, p) or f.shape[0] > len(problem.theta):
        raise ValueError(f"taps must be (T, {n_u}, {p}) with T <= {len(problem.theta)}; got {f.shape}")
    fz = np.fft.fft(f, n=len(problem.theta), axis=0)
    g, pm = problem.outputs()
    h_u, h_v = measurement_transfer(problem, sensors)
    loop = np.broadcast_to(np.eye(n_u), fz.shape[:1] + (n_u, n_u)) if model_based else np.eye(n_u) + fz @ h_u
    if not model_based:
        _check_stable(problem, np.linalg.det(loop))
    z_v = g @ np.linalg.solve(loop, -fz @ h_v) + pm
    z_n = g @ np.linalg.solve(loop, -fz) * sensors.noise_std
    return mean_trace(z_v @ problem.waves @ adjoint(z_v)) + float(np.mean(np.sum(np.abs(z_n) ** 2, axis=(1, 2))))


def _check_stable(problem: Problem, det: np.ndarray) -> None:
    """ValueError unless det(I + F H_u) on the grid winds zero times round the origin (Nyquist: the open loop is
    stable and tends to 0 as z -> infinity, so a zero winding is a stable closed loop)."""
    radius = np.max(np.abs(np.linalg.eigvals(problem.discrete.phi)))
    if radius >= 1:
        raise ValueError(f"the plant phi is unstable (spectral radius {radius:.4f} >= 1)")
    steps = np.angle(np.roll(det, -1) / det)
    if np.max(np.abs(steps)) > np.pi / 2:
        raise ValueError("the grid is too coarse to follow det(I + F H_u): the closed loop is near instability")
    winding = int(round(float(np.sum(steps)) / (2 * np.pi)))
    if winding:
        raise ValueError(f"the closed loop is unstable: det(I + F H_u) winds {winding} times round the origin")


def probe_law_taps(state_gain: np.ndarray, probe_taps: np.ndarray, output_rows: np.ndarray) -> np.ndarray:
    """The taps (T, n_u, n_x + 2) on the channels of :func:`state_sensors` of the law u_k = -K x_k - sum_j F_j
    eta_B,k-j (``state_gain`` K (n_u, n_x), ``probe_taps`` F (T, n_u)) with x the measured state and
    eta_B = s - h_B the probe less the measured bow motion (``output_rows``' second row), as the probe LQR
    reads them."""
    k, f, bow = (np.asarray(a, float) for a in (state_gain, probe_taps, np.asarray(output_rows)[1]))
    taps = np.zeros((f.shape[0], f.shape[1], bow.size + 2))
    taps[:, :, : bow.size] = -f[:, :, None] * bow
    taps[:, :, -1] = f
    taps[0, :, : bow.size] += k
    return taps
