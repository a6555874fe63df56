"""Physical constants and unit conversions (SI inside the package; knots and g only at the edges)."""

GRAVITY_M_S2 = 9.80665
"""Standard gravity, m/s^2 (also the unit 'g' used in reports)."""

SEA_WATER_DENSITY_KG_M3 = 1025.0
"""Sea-water density used by the prime system (docs/model.md section 1), kg/m^3."""

KNOT_M_S = 1852.0 / 3600.0
"""One knot in m/s."""


def knots_to_m_s(speed_kn: float) -> float:
    """Convert a speed in knots to m/s."""
    return speed_kn * KNOT_M_S

