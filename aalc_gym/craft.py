"""JEFF(B) craft parameters (SI) and the loading conditions of the paper's Table 2.

Defaults and their sources are in docs/model.md section 3; the calibrated values of the free parameters
(pitch radius of gyration, bow point) are applied by :func:`aalc_gym.presets.apply_parameters`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .constants import GRAVITY_M_S2
from .validation import one_of

REFERENCE_LENGTH_M = 24.3
"""Cushion (reference) length L of the prime system, m: Fn = U/sqrt(g L) = 1.0 at 30 kn."""

CRAFT_LENGTH_M = 26.4
"""Overall craft length, m: the base of the paper's 'LCG forward 5% of craft length'."""


@dataclass(frozen=True)
class Craft:
    """Rigid-body and geometric parameters of the craft, SI units.

    Attributes:
        mass_kg: craft mass (design gross weight 325,000 lb = 147 t).
        radius_of_gyration_m: pitch radius of gyration k_yy about the centre of gravity.
        bow_x_m: distance of the bow point (forward end of the hard structure's underside) forward of the
            reference point (design LCG), m.
        lcg_shift_m: x_G, centre of gravity forward of the reference point, m.
        length_m: reference (cushion) length L, m.
        cushion_height_m: cushion height H_c (5 ft), m: the bow clearance above the wave troughs.
        cushion_area_m2: cushion plan area A_c, m^2.
    """

    mass_kg: float = 147.0e3
    radius_of_gyration_m: float = 0.25 * REFERENCE_LENGTH_M
    bow_x_m: float = 0.5 * REFERENCE_LENGTH_M
    lcg_shift_m: float = 0.0
    length_m: float = REFERENCE_LENGTH_M
    cushion_height_m: float = 1.524
    cushion_area_m2: float = 320.0

    def __post_init__(self):
        for name in ("mass_kg", "radius_of_gyration_m", "bow_x_m", "length_m", "cushion_height_m", "cushion_area_m2"):
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"Craft.{name} must be > 0, got {value!r}")

    @property
    def pitch_inertia_kg_m2(self) -> float:
        """Pitch moment of inertia about the reference point, m k_yy^2 + m x_G^2, kg m^2."""
        return self.mass_kg * (self.radius_of_gyration_m**2 + self.lcg_shift_m**2)

    @property
    def cushion_pressure_pa(self) -> float:
        """Design cushion pressure p_0 = m g / A_c, Pa."""
        return self.mass_kg * GRAVITY_M_S2 / self.cushion_area_m2


OVERWEIGHT_MASS_KG = 15.0e3
"""Extra mass of the 'overweight' Table 2 row (125% of the 60-t payload, about +15 t), kg."""

CONDITIONS = ("design", "lcg_fwd_5pct", "overweight")
"""Loading conditions of the paper's Table 2."""


def with_condition(craft: Craft, condition: str) -> Craft:
    """The craft in one of the Table 2 loading conditions.

    ``design``: as given; ``lcg_fwd_5pct``: centre of gravity 5% of the craft length (1.32 m) forward;
    ``overweight``: 15 t more mass at the same radius of gyration.
    """
    one_of("condition", condition, CONDITIONS)
    if condition == "lcg_fwd_5pct":
        return replace(craft, lcg_shift_m=0.05 * CRAFT_LENGTH_M)
    if condition == "overweight":
        return replace(craft, mass_kg=craft.mass_kg + OVERWEIGHT_MASS_KG)
    return craft
