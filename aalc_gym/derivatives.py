"""JEFF(B) nondimensional stability derivatives (the paper's Table 1) and their speed dependence.

The paper tabulates the prime-system derivatives at 30 and 40 kn, themselves interpolated from tests at
35 and 50 kn. As the paper did, values at other speeds are linear in speed through the two tabulated
points; the model accepts 25-50 kn (the paper's Fig. 10 range) and refuses anything else.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, fields
from importlib import resources

SPEED_RANGE_KN = (25.0, 50.0)
"""Speeds (knots) over which the linear interpolation/extrapolation of Table 1 is accepted."""

TABLE1_SPEEDS_KN = (30.0, 40.0)


@dataclass(frozen=True)
class Derivatives:
    """Prime-system stability derivatives (dimensionless, docs/model.md section 1).

    Force derivatives are scaled by (rho/2) U^a L^b so that Z_h = Z'_h q U^2 L, Z_w = Z'_w q U L^2,
    Z_wdot = Z'_wdot q L^3, Z_theta = Z'_theta q U^2 L^2, Z_q = Z'_q q U L^3, Z_qdot = Z'_qdot q L^4;
    moment derivatives carry one more power of L.
    """

    Z_h: float
    Z_wdot: float
    Z_w: float
    Z_theta: float
    Z_q: float
    Z_qdot: float
    M_h: float
    M_wdot: float
    M_w: float
    M_theta: float
    M_qdot: float
    M_q: float


def _read_table1() -> dict[str, tuple[float, float]]:
    text = (resources.files("aalc_gym") / "data" / "table1_jeffb_derivatives.csv").read_text()
    rows = csv.DictReader(line for line in text.splitlines() if line and not line.startswith("#"))
    return {r["derivative"]: (float(r["speed_30kn"]), float(r["speed_40kn"])) for r in rows}


_TABLE1 = _read_table1()

UNIT_SCALE = Derivatives(*(1.0,) * len(fields(Derivatives)))
"""Every derivative's scale factor 1: the nominal model (:mod:`aalc_gym.parameters`)."""


def check_speed(speed_kn: float) -> float:
    """Return ``speed_kn`` as a float, or raise ValueError if it lies outside 25-50 kn."""
    lo, hi = SPEED_RANGE_KN
    speed_kn = float(speed_kn)
    if not lo <= speed_kn <= hi:  # also rejects NaN
        raise ValueError(f"speed {speed_kn!r} kn is outside the model's range [{lo:g}, {hi:g}] kn")
    return speed_kn


def derivatives_at(speed_kn: float, scale: Derivatives = UNIT_SCALE) -> Derivatives:
    """Table 1 derivatives at ``speed_kn`` (knots, 25-50), linear in speed through 30 and 40 kn, each times its
    factor in ``scale`` (default: none)."""
    speed_kn = check_speed(speed_kn)
    s0, s1 = TABLE1_SPEEDS_KN
    t = (speed_kn - s0) / (s1 - s0)
    return Derivatives(**{f.name: (_TABLE1[f.name][0] + t * (_TABLE1[f.name][1] - _TABLE1[f.name][0]))
                          * getattr(scale, f.name) for f in fields(Derivatives)})
