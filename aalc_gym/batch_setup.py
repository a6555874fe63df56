"""The episode set-up of N crafts at once, as pure functions of arrays: the exact discretisation, the wave
FRFs with the per-step wave inputs, and the passive crafts' bow sigmas, each craft at its own speed, loading
and deviation from the nominal model (docs/model.md sections 5, 6 and 10).

Each result is its one-craft route's to rounding (tests/unit/test_batch_setup.py pins them together):
:func:`~aalc_gym.state_space.discretise` (the same ``scipy.linalg.expm``, on the stacked blocks),
:meth:`~aalc_gym.responses.PassiveModel.wave_frf` (the 2 x 2 dynamic stiffness solved by Cramer's rule rather
than inverted), :func:`~aalc_gym.realisations.wave_transfer` and the bow rows of
:meth:`~aalc_gym.responses.PassiveModel.significant_values` (the same grid and trapezoidal rule). The wave's
state increment uses that the wave force drives the motion states only: with x_w the motion FRF [h, theta],
(i w I - A)^-1 B_w F = [x_w, i w x_w] exactly, so G = (e^{i w dt} I - phi) [x_w, i w x_w] on the first four
states, where :meth:`~aalc_gym.state_space.DiscreteModel.wave_input` solves the whole n_x system.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np
from scipy.linalg import expm

from .actuators import Actuators
from .excitation import wave_motion
from .responses import PassiveModel, spectral_grid
from .state_space import ContinuousModel
from .waves import Sea, encounter_frequency, wavenumber

SIGMA_CHUNK = 4
"""Crafts whose spectral grids are evaluated together: keeps the working arrays (about 128 kB each) in cache."""


@dataclass(frozen=True)
class CraftArrays:
    """N crafts' equations of motion and geometry, stacked.

    Attributes:
        mass, added_mass, damping, stiffness: (N, 2, 2) the matrices of
            :class:`~aalc_gym.equations.MotionEquations` (their units).
        speed_m_s: (N,) speeds, m/s.
        bow_x_m, length_m: (N,) bow point forward of the reference, and reference length, m.
        lag_s: (N,) the excitation's lag time constant, s.
    """

    mass: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    speed_m_s: np.ndarray
    bow_x_m: np.ndarray
    length_m: np.ndarray
    lag_s: np.ndarray

    @classmethod
    def of(cls, models: list[PassiveModel]) -> CraftArrays:
        """The arrays of passive ``models``."""
        eqs = [m.equations for m in models]
        return cls(np.stack([e.mass for e in eqs]), np.stack([e.added_mass for e in eqs]),
                   np.stack([e.damping for e in eqs]), np.stack([e.stiffness for e in eqs]),
                   np.array([m.speed_m_s for m in models]), np.array([m.craft.bow_x_m for m in models]),
                   np.array([m.craft.length_m for m in models]),
                   np.array([m.excitation.lag_time_constant_s for m in models]))

    def rows(self, index: slice | np.ndarray) -> CraftArrays:
        """The crafts ``index``."""
        return CraftArrays(**{f.name: getattr(self, f.name)[index] for f in fields(self)})


def motion_frf(crafts: CraftArrays, omega_rad_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Encounter frequencies (N, J) (rad/s), wave forces (N, J, 2) ([Z (N/m), M (N m/m)]) and motions (N, J, 2)
    ([h (m/m), theta (rad/m)]) of each craft at its wave frequencies ``omega_rad_s`` (N, J) (rad/s) or a shared
    grid (J,): :meth:`~aalc_gym.responses.PassiveModel.wave_frf`'s, with the dynamic stiffness solved by
    Cramer's rule."""
    omega = np.broadcast_to(omega_rad_s, (crafts.speed_m_s.size, np.shape(omega_rad_s)[-1]))
    we = encounter_frequency(omega, crafts.speed_m_s[:, None])
    x_w = wave_motion(wavenumber(omega), crafts.length_m[:, None])  # (N, J, 2): [x_0, i y_1]
    x0, y1 = x_w[..., 0].real, x_w[..., 1].imag
    lag = 1 / (1 + 1j * we * crafts.lag_s[:, None])
    w2 = we * we

    def entry(matrix: np.ndarray, i: int, j: int) -> np.ndarray:
        return matrix[:, i, j, None]

    force = np.empty(x_w.shape, complex)
    k = np.empty((2, 2) + we.shape, complex)  # the dynamic stiffness C - w^2 M + i w B
    for i in range(2):
        # (C_i0 - w^2 A_i0 + i w B_i0) x_0 + (C_i1 - w^2 A_i1 + i w B_i1) i y_1
        g = np.empty(we.shape, complex)
        g.real = (entry(crafts.stiffness, i, 0) - w2 * entry(crafts.added_mass, i, 0)) * x0
        g.real -= we * entry(crafts.damping, i, 1) * y1
        g.imag = we * entry(crafts.damping, i, 0) * x0
        g.imag += (entry(crafts.stiffness, i, 1) - w2 * entry(crafts.added_mass, i, 1)) * y1
        np.multiply(lag, g, out=force[..., i])
        for j in range(2):
            k[i, j].real = entry(crafts.stiffness, i, j) - w2 * entry(crafts.mass, i, j)
            k[i, j].imag = we * entry(crafts.damping, i, j)
    det = k[0, 0] * k[1, 1] - k[0, 1] * k[1, 0]
    motion = np.empty_like(force)
    motion[..., 0] = (k[1, 1] * force[..., 0] - k[0, 1] * force[..., 1]) / det
    motion[..., 1] = (k[0, 0] * force[..., 1] - k[1, 0] * force[..., 0]) / det
    return we, force, motion


def bow_sigmas(crafts: CraftArrays, sea: Sea) -> np.ndarray:
    """(N, 2) standard deviations of each passive craft's bow acceleration (m/s^2) and relative bow motion (m) in
    the irregular ``sea``: the bow rows of :meth:`~aalc_gym.responses.PassiveModel.significant_values` / 4 (its
    :func:`~aalc_gym.responses.spectral_grid` and trapezoidal rule), for those two responses alone.

    In real arithmetic on polynomials in the encounter frequency w: the dynamic stiffness K = C - w^2 M + i w B
    and the relative-motion operator R = C - w^2 A + i w B (:mod:`aalc_gym.excitation`) make the bow motion
    h_B = L(w) (x_0 U + i y_1 V) / det K, with x_w = [x_0, i y_1] the wave motion, P = K_11 + x_B K_10,
    Q = K_01 + x_B K_00, U = P R_00 - Q R_10 and V = P R_01 - Q R_11; det K, U and V are quartics in w whose real
    parts are even and imaginary parts odd, their coefficients computed per craft."""
    n = crafts.speed_m_s.size
    c, m, a, b, xb = crafts.stiffness, crafts.mass, crafts.added_mass, crafts.damping, crafts.bow_x_m
    k = [[(c[:, i, j], m[:, i, j], b[:, i, j]) for j in range(2)] for i in range(2)]
    r = [[(c[:, i, j], a[:, i, j], b[:, i, j]) for j in range(2)] for i in range(2)]
    p = tuple(x + xb * y for x, y in zip(k[1][1], k[1][0], strict=True))
    q = tuple(x + xb * y for x, y in zip(k[0][1], k[0][0], strict=True))
    det = _difference(_product(k[0][0], k[1][1]), _product(k[0][1], k[1][0]))
    u = _difference(_product(p, r[0][0]), _product(q, r[1][0]))
    v = _difference(_product(p, r[0][1]), _product(q, r[1][1]))
    coefficients = np.stack([*det, *u, *v, crafts.lag_s], axis=1)  # (N, 16)
    variance = np.empty((n, 2))
    for start in range(0, n, SIGMA_CHUNK):
        rows = slice(start, start + SIGMA_CHUNK)
        omega, weights, x0, y1, cos, sin = _sea_grid(sea, *(_shared(v) for v in (crafts.length_m[rows],
                                                                                  crafts.bow_x_m[rows])))
        we = encounter_frequency(omega[None], crafts.speed_m_s[rows, None])
        w2 = we * we
        co = coefficients[rows].T[..., None]
        det_r, det_i, u_r, u_i, v_r, v_i = (_even(co[i : i + 3], w2) if j % 2 == 0 else we * _odd(co[i : i + 2], w2)
                                            for j, i in enumerate((0, 3, 5, 8, 10, 13)))
        wt = we * co[15]  # the lag L = (1 - i w tau) / (1 + (w tau)^2)
        lag_r = 1 / (1 + wt * wt)
        lag_i = -wt * lag_r
        g_r = x0 * u_r - y1 * v_i  # x_0 U + i y_1 V
        g_i = x0 * u_i + y1 * v_r
        num_r = lag_r * g_r - lag_i * g_i
        num_i = lag_r * g_i + lag_i * g_r
        det2 = det_r * det_r + det_i * det_i
        # |e^{i k x_B} + h_B|^2 = |e^{i k x_B} det K + num|^2 / |det K|^2
        rel_r = cos * det_r - sin * det_i + num_r
        rel_i = cos * det_i + sin * det_r + num_i
        variance[rows, 0] = (w2 * w2 * (num_r * num_r + num_i * num_i) / det2) @ weights
        variance[rows, 1] = ((rel_r * rel_r + rel_i * rel_i) / det2) @ weights
    return np.sqrt(variance)


def _product(x: tuple, y: tuple) -> tuple:
    """The coefficients (e_0, e_2, e_4, o_1, o_3) of (c - w^2 m + i w b)(c' - w^2 m' + i w b') from x = (c, m, b)
    and y = (c', m', b'): real part e_0 + e_2 w^2 + e_4 w^4, imaginary part w (o_1 + o_3 w^2)."""
    (c, m, b), (c2, m2, b2) = x, y
    return c * c2, -(c * m2 + m * c2 + b * b2), m * m2, c * b2 + b * c2, -(m * b2 + b * m2)


def _difference(x: tuple, y: tuple) -> tuple:
    return tuple(s - t for s, t in zip(x, y, strict=True))


def _even(co: np.ndarray, w2: np.ndarray) -> np.ndarray:
    return co[0] + w2 * (co[1] + w2 * co[2])


def _odd(co: np.ndarray, w2: np.ndarray) -> np.ndarray:
    return co[0] + w2 * co[1]


@lru_cache(maxsize=64)
def _grid_of(sea: Sea, length_m: tuple[float, ...], bow_x_m: tuple[float, ...]) -> tuple[np.ndarray, ...]:
    """What :func:`bow_sigmas` needs of ``sea``'s spectral grid for crafts of lengths and bow points (m) ``length_m``
    and ``bow_x_m`` (one each, or one per craft): the wave frequencies (rad/s), the trapezoidal rule's weights
    times the spectral density, the wave motion x_w = [x_0, i y_1] per metre of wave (:mod:`aalc_gym.excitation`),
    and cos and sin of k x_B; cached on these exact inputs."""
    omega = spectral_grid(sea)
    k = wavenumber(omega)
    weights = np.empty(omega.size)  # the trapezoidal rule as weights on the samples
    steps = np.diff(omega)
    weights[:-1], weights[-1] = steps / 2, 0.0
    weights[1:] += steps / 2
    weights *= sea.density(omega)
    x_w = wave_motion(k[None], np.array(length_m)[:, None])
    phase = k[None] * np.array(bow_x_m)[:, None]
    arrays = omega, weights, x_w[..., 0].real.copy(), x_w[..., 1].imag.copy(), np.cos(phase), np.sin(phase)
    for array in arrays:
        array.setflags(write=False)
    return arrays


def _sea_grid(sea: Sea, length_m: np.ndarray, bow_x_m: np.ndarray) -> tuple[np.ndarray, ...]:
    return _grid_of(sea, tuple(length_m.tolist()), tuple(bow_x_m.tolist()))


def size_chunks(sizes: list[int], chunk: int) -> list[np.ndarray]:
    """Indices of the items of ``sizes`` in chunks of ``chunk``, the items ordered by size, so that a chunk padded to
    its largest item holds little padding (sorted, 4096 episodes of ``JeffBTrain-v1`` pad 0.2% in chunks of 16,
    unsorted 37%)."""
    order = np.argsort(sizes, kind="stable")
    return [order[start : start + chunk] for start in range(0, len(sizes), chunk)]


def _shared(values: np.ndarray) -> np.ndarray:
    """``values`` (N,), or its first entry alone (1,) if all are equal (a row that broadcasts)."""
    return values[:1] if (values == values[0]).all() else values


def continuous_models(models: list[PassiveModel], actuators: list[Actuators]) -> list[ContinuousModel]:
    """:func:`~aalc_gym.state_space.continuous_model` of each passive model with its actuators (all of one
    layout and lag), the matrices formed for all crafts at once."""
    n_u, tau = actuators[0].n_compartments, actuators[0].time_constant_s
    if any(a.n_compartments != n_u or a.time_constant_s != tau for a in actuators):
        raise ValueError("continuous_models takes actuators of one layout and time constant")
    crafts = CraftArrays.of(models)
    m_inv = np.linalg.inv(crafts.mass)
    force_maps = [a.force_map(m.craft) for m, a in zip(models, actuators, strict=True)]
    accel = np.concatenate([-m_inv @ crafts.stiffness, -m_inv @ crafts.damping, m_inv @ np.stack(force_maps)],
                           axis=2)
    n, n_x = len(models), 4 + n_u
    a = np.zeros((n, n_x, n_x))
    a[:, 0:2, 2:4] = np.eye(2)
    a[:, 2:4] = accel
    a[:, 4:, 4:] = -np.eye(n_u) / tau
    b_u = np.zeros((n, n_x, n_u))
    max_pressure_pa = np.array([act.max_pressure_pa(m.craft) for m, act in zip(models, actuators, strict=True)])
    b_u[:, 4:] = np.eye(n_u) * (max_pressure_pa / tau)[:, None, None]
    b_w = np.zeros((n, n_x, 2))
    b_w[:, 2:4] = m_inv
    return [ContinuousModel(a[i], b_u[i], b_w[i], accel[i], m_inv[i], m.craft.bow_x_m) for i, m in enumerate(models)]


def discretise_many(continuous: list[ContinuousModel], dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """phi (N, n_x, n_x) and gamma (N, n_x, n_u): :func:`~aalc_gym.state_space.discretise` of each model, the
    zero-order hold by one ``scipy.linalg.expm`` call on the stacked blocks."""
    if not dt_s > 0:
        raise ValueError(f"time step dt_s {dt_s!r} must be > 0")
    n, m = continuous[0].n_states, continuous[0].b_u.shape[1]
    block = np.zeros((len(continuous), n + m, n + m))
    for b, c in zip(block, continuous, strict=True):
        b[:n, :n] = c.a
        b[:n, n:] = c.b_u
    e = expm(block * dt_s)
    return e[:, :n, :n], e[:, :n, n:]


def wave_transfers(crafts: CraftArrays, phi: np.ndarray, accel_w: np.ndarray, dt_s: float,
                   omega_rad_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each craft's :class:`~aalc_gym.realisations.WaveTransfer` arrays at its wave frequencies ``omega_rad_s``
    (N, J) (rad/s): encounter frequencies (N, J), channels (N, J, 6) and initial states (N, J, 4), from its
    discrete ``phi`` (N, n_x, n_x) and ``accel_w`` (N, 2, 2) (accelerations per unit wave force) at ``dt_s``
    (s)."""
    we, force, motion = motion_frf(crafts, omega_rad_s)
    n, n_comp = we.shape
    state = np.empty((n, n_comp, 4), complex)  # [x_w, i w x_w]
    state[..., :2] = motion
    state[..., 2:].real = -we[..., None] * motion.imag
    state[..., 2:].imag = we[..., None] * motion.real
    increment = np.exp(1j * we * dt_s)[..., None] * state - state @ phi[:, :4, :4].transpose(0, 2, 1)
    bow = np.stack([np.ones_like(crafts.bow_x_m), -crafts.bow_x_m], axis=1)  # q_B = q_h - x_B q_theta
    accel = (force @ (bow[:, None] @ accel_w).transpose(0, 2, 1))[..., 0]
    wave_at_bow = np.exp(1j * wavenumber(omega_rad_s) * crafts.bow_x_m[:, None])
    return we, np.concatenate([increment, accel[..., None], wave_at_bow[..., None]], axis=-1), state

