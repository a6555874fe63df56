"""Continuous and exactly discretised state-space form of the controlled craft (docs/model.md section 10).

State x = [h (m), theta (rad), dh/dt (m/s), dtheta/dt (rad/s), dp_1..dp_n (Pa)]; inputs: the normalised
compartment command u in [-1, 1]^n (held over a step) and the wave force F = [Z (N), M (N m)]. The wave
force is a sum of sinusoids, so its contribution over a step is integrated exactly, component by
component (:meth:`DiscreteModel.wave_input`): the discrete model neither lags nor attenuates the wave.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from .actuators import Actuators
from .responses import PassiveModel


@dataclass(frozen=True)
class ContinuousModel:
    """dx/dt = A x + B_u u + B_w F, with the bow outputs as linear maps of (x, F).

    Attributes:
        a: (n_x, n_x) system matrix.
        b_u: (n_x, n_u) command input (u dimensionless, in [-1, 1]).
        b_w: (n_x, 2) wave force input (N, N m).
        accel: (2, n_x) and accel_w (2, 2): accelerations [d2h/dt2 (m/s^2), d2theta/dt2 (rad/s^2)] =
            accel @ x + accel_w @ F.
        bow_x_m: bow point forward of the reference, m.
    """

    a: np.ndarray
    b_u: np.ndarray
    b_w: np.ndarray
    accel: np.ndarray
    accel_w: np.ndarray
    bow_x_m: float

    @property
    def n_states(self) -> int:
        return self.a.shape[0]

    @property
    def bow(self) -> np.ndarray:
        """Row vector (2,) giving a bow quantity from (heave, pitch) ones: q_B = q_h - x_B q_theta."""
        return np.array([1.0, -self.bow_x_m])


def continuous_model(model: PassiveModel, actuators: Actuators) -> ContinuousModel:
    """State-space form of the passive ``model`` with the compartment ``actuators``."""
    eq, craft = model.equations, model.craft
    n = actuators.n_compartments
    m_inv = np.linalg.inv(eq.mass)
    t_u = actuators.force_map(craft)
    accel = np.hstack([-m_inv @ eq.stiffness, -m_inv @ eq.damping, m_inv @ t_u])
    a = np.zeros((4 + n, 4 + n))
    a[0:2, 2:4] = np.eye(2)
    a[2:4] = accel
    a[4:, 4:] = -np.eye(n) / actuators.time_constant_s
    b_u = np.zeros((4 + n, n))
    b_u[4:] = np.eye(n) * actuators.max_pressure_pa(craft) / actuators.time_constant_s
    b_w = np.zeros((4 + n, 2))
    b_w[2:4] = m_inv
    return ContinuousModel(a, b_u, b_w, accel, m_inv, craft.bow_x_m)


@dataclass(frozen=True)
class DiscreteModel:
    """x_{k+1} = phi x_k + gamma u_k + d_k, exact for u held over the step and sinusoidal waves."""

    continuous: ContinuousModel
    dt_s: float
    phi: np.ndarray
    gamma: np.ndarray

    def wave_input(self, omega_e_rad_s: np.ndarray, force: np.ndarray) -> np.ndarray:
        """Per-step state increments of harmonic wave forces, as complex amplitudes.

        For F(t) = Re[F_j e^{i w_j t}] (``force`` (n, 2), N and N m; ``omega_e_rad_s`` (n,)) the increment over
        [t_k, t_k + dt] is d_k = Re[G_j e^{i w_j t_k}], G_j = (i w_j I - A)^-1 (e^{i w_j dt} I - phi) B_w F_j.
        Returns G, shape (n, n_x).
        """
        c = self.continuous
        eye = np.eye(c.n_states)
        w = np.asarray(omega_e_rad_s, dtype=float)[:, None, None]
        lhs = 1j * w * eye - c.a
        rhs = (np.exp(1j * w * self.dt_s) * eye - self.phi) @ (c.b_w @ force[:, :, None])
        return np.linalg.solve(lhs, rhs)[:, :, 0]


def discretise(continuous: ContinuousModel, dt_s: float) -> DiscreteModel:
    """Zero-order-hold discretisation of the command input by the matrix exponential."""
    if not dt_s > 0:
        raise ValueError(f"time step dt_s {dt_s!r} must be > 0")
    n, m = continuous.n_states, continuous.b_u.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n] = continuous.a
    block[:n, n:] = continuous.b_u
    e = expm(block * dt_s)
    return DiscreteModel(continuous, float(dt_s), e[:n, :n], e[:n, n:])
