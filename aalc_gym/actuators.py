"""Cushion compartment pressure actuators (docs/model.md section 8).

JEFF(B)'s cushion is divided by a longitudinal keel and a transverse stability skirt into four
compartments (fore-port, fore-starboard, aft-port, aft-starboard). In the vertical plane the port and
starboard cells of a pair act together; their centroids are at +-L/4. Each compartment's pressure change
dp_i (Pa) follows its command a_i dp_max (a_i in [-1, 1]) through a first-order lag, and acts on the craft as
a heave force Z_u = -sum(dp_i A_i) (N, down) and a pitch moment M_u = sum(dp_i A_i x_i) (N m, bow-up),
superposed on the passive derivative model (a linear assumption).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .craft import Craft
from .validation import one_of

LAYOUTS = {
    1: ("cushion",),
    2: ("fore", "aft"),
    4: ("fore_port", "fore_starboard", "aft_port", "aft_starboard"),
}
"""Compartment names for each supported number of compartments, in action order."""


@dataclass(frozen=True)
class Actuators:
    """Compartment layout and actuator dynamics.

    Attributes:
        n_compartments: 1 (undivided cushion: heave only), 2 (fore/aft) or 4 (JEFF(B)).
        max_pressure_ratio: dp_max / p_0, the pressure authority per compartment (vent-valve class: 0.2).
        time_constant_s: first-order lag tau of the pressure response, s.
        rate_limit_pa_s: optional limit on the rate of change of the pressure command, Pa/s (inf = none).
    """

    n_compartments: int = 4
    max_pressure_ratio: float = 0.2
    time_constant_s: float = 0.1
    rate_limit_pa_s: float = math.inf

    def __post_init__(self):
        one_of("n_compartments", self.n_compartments, tuple(LAYOUTS))
        if not 0 < self.max_pressure_ratio <= 1:
            raise ValueError(f"max_pressure_ratio {self.max_pressure_ratio!r} must be in (0, 1]")
        if not self.time_constant_s > 0:
            raise ValueError(f"time_constant_s {self.time_constant_s!r} must be > 0")
        if not self.rate_limit_pa_s > 0:
            raise ValueError(f"rate_limit_pa_s {self.rate_limit_pa_s!r} must be > 0 (inf for none)")

    @property
    def names(self) -> tuple[str, ...]:
        return LAYOUTS[self.n_compartments]

    def max_pressure_pa(self, craft: Craft) -> float:
        """dp_max = max_pressure_ratio * p_0, Pa."""
        return self.max_pressure_ratio * craft.cushion_pressure_pa

    def centroids_m(self, craft: Craft) -> np.ndarray:
        """Compartment centroids forward of the reference point, m."""
        if self.n_compartments == 1:
            return np.zeros(1)
        quarter = 0.25 * craft.length_m
        return np.repeat([quarter, -quarter], self.n_compartments // 2)

    def areas_m2(self, craft: Craft) -> np.ndarray:
        """Compartment plan areas (equal shares of the cushion area), m^2."""
        return np.full(self.n_compartments, craft.cushion_area_m2 / self.n_compartments)

    def force_map(self, craft: Craft) -> np.ndarray:
        """Matrix (2, n) from compartment pressure changes (Pa) to [Z (N, down), M (N m, bow-up)]."""
        areas = self.areas_m2(craft)
        return np.stack([-areas, areas * self.centroids_m(craft)])
