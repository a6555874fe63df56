"""Dimensional pitch-heave equations of motion (the paper's Eqs. 1-3, corrected as in docs/model.md section 2).

Coordinates: heave h (m, positive down) and pitch theta (rad, positive bow-up) of the reference point
(design LCG). With body-axis vertical velocity w = dh/dt + U theta and q = dtheta/dt, the linear
equations are

    M x'' + B x' + C x = F,    x = [h, theta],  F = [Z (N, down), M (N m, bow-up)],

where M = rigid-body mass (with the m x_G couplings of a CG forward of the reference point) + A, and the
added mass A (the hydrodynamic acceleration derivatives), B and C follow the paper's corrected Eq. (3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constants import SEA_WATER_DENSITY_KG_M3, knots_to_m_s
from .craft import Craft
from .derivatives import UNIT_SCALE, Derivatives, derivatives_at


@dataclass(frozen=True)
class MotionEquations:
    """Mass, damping and stiffness matrices of the pitch-heave equations at one speed.

    Rows/columns are (heave, pitch). Units: mass and added_mass [[kg, kg m], [kg m, kg m^2]], damping
    [[N s/m, N s], [N s, N m s]], stiffness [[N/m, N], [N, N m]]. ``mass`` is the total (rigid body plus
    added); ``added_mass`` is its hydrodynamic part alone, [[-Z_wdot, -Z_qdot], [-M_wdot, -M_qdot]].
    """

    mass: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    speed_m_s: float

    def dynamic_stiffness(self, omega_rad_s) -> np.ndarray:
        """C - omega^2 M + i omega B for each frequency (rad/s); shape (..., 2, 2), complex."""
        w = np.asarray(omega_rad_s, dtype=float)[..., None, None]
        return self.stiffness - w**2 * self.mass + 1j * w * self.damping


def motion_equations(craft: Craft, speed_kn: float, derivative_scale: Derivatives = UNIT_SCALE) -> MotionEquations:
    """The dimensional equations of motion of ``craft`` at ``speed_kn`` (knots, 25-50), with Table 1's
    derivatives times ``derivative_scale`` (:mod:`aalc_gym.parameters`)."""
    d = derivatives_at(speed_kn, derivative_scale)
    u = knots_to_m_s(speed_kn)
    q = 0.5 * SEA_WATER_DENSITY_KG_M3
    ell = craft.length_m
    # Prime system -> dimensional derivatives (docs/model.md section 1).
    z_h, z_w, z_wdot = d.Z_h * q * u**2 * ell, d.Z_w * q * u * ell**2, d.Z_wdot * q * ell**3
    z_th, z_q, z_qdot = d.Z_theta * q * u**2 * ell**2, d.Z_q * q * u * ell**3, d.Z_qdot * q * ell**4
    m_h, m_w, m_wdot = d.M_h * q * u**2 * ell**2, d.M_w * q * u * ell**3, d.M_wdot * q * ell**4
    m_th, m_q, m_qdot = d.M_theta * q * u**2 * ell**3, d.M_q * q * u * ell**4, d.M_qdot * q * ell**5

    m, x_g = craft.mass_kg, craft.lcg_shift_m
    rigid = np.array([[m, -m * x_g], [-m * x_g, craft.pitch_inertia_kg_m2]])
    added = np.array([[-z_wdot, -z_qdot], [-m_wdot, -m_qdot]])
    damping = np.array([[-z_w, -(z_q + u * z_wdot)], [-m_w, -(m_q + u * m_wdot)]])
    stiffness = np.array([[-z_h, -(z_th + u * z_w)], [-m_h, -(m_th + u * m_w)]])
    return MotionEquations(rigid + added, added, damping, stiffness, u)
