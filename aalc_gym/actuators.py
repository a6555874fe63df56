"""Cushion compartment pressure actuators (docs/model.md section 8).

JEFF(B)'s cushion is divided by a longitudinal keel and a transverse stability skirt into four
compartments (fore-port, fore-starboard, aft-port, aft-starboard). In the vertical plane the port and
starboard cells of a pair act together; their centroids are at +-L/4. Each compartment's pressure change
dp_i (Pa) follows its command a_i dp_max (a_i in [-1, 1]) through a first-order lag, and acts on the craft as
a heave force Z_u = -sum(dp_i A_i) (N, down) and a pitch moment M_u = sum(dp_i A_i x_i) (N m, bow-up),
superposed on the passive derivative model (a linear assumption).

The command path, from the controller's command to the command the lag follows, is a component of its own
(:class:`CommandPath`), batched over N crafts: :class:`IdealActuator` clips the command to its bounds and
limits its change per step (the rate limit), and holds the last applied command; the vent valves of
:mod:`aalc_gym.valves` are command paths too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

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

    def slew_per_step(self, craft: Craft, dt_s: float) -> float:
        """The rate limit as the largest change of the command per step of ``dt_s`` (s), a fraction of dp_max
        (inf: none)."""
        return self.rate_limit_pa_s * dt_s * (1 / self.max_pressure_pa(craft))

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


class CommandPath(Protocol):
    """The path from a controller's command to the applied command the pressures' lag follows, for N crafts
    at once: commands and applied commands are (n, N) fractions of dp_max, one column per craft.

    Attributes:
        lower, upper: (n,) the bounds of the applied command.
        slew_per_step: (N or 1,) the largest change of the applied command per step (inf: none).
        applied: (n, N) the last applied command (zero after :meth:`reset`).
        position: (n, N) the path's own state, in action units: what a controller must know besides the
            pressures for the plant to be Markov (the last applied command, or a valve's position).
    """

    lower: np.ndarray
    upper: np.ndarray
    slew_per_step: np.ndarray
    applied: np.ndarray

    @property
    def position(self) -> np.ndarray: ...

    def reset(self, n_crafts: int) -> None:
        """Begin N crafts' episodes: nothing applied yet."""

    def apply(self, command: np.ndarray) -> np.ndarray:
        """The applied command (n, N) of the step commanded ``command`` (n, N), kept as :attr:`applied`."""


class IdealActuator:
    """A command path without dynamics of its own: the command is clipped to [lower, upper] (default
    [-1, 1]), then to within ``slew_per_step`` of the last applied command, and applied as it is.

    ``slew_per_step`` is per craft ((N,) or one value; :meth:`Actuators.slew_per_step`).
    """

    def __init__(self, n_compartments: int, slew_per_step: float | np.ndarray = math.inf, lower: float = -1.0,
                 upper: float = 1.0):
        if not lower < upper:
            raise ValueError(f"command bounds [{lower!r}, {upper!r}] are empty")
        self.lower = np.full(n_compartments, float(lower))
        self.upper = np.full(n_compartments, float(upper))
        self.slew_per_step = np.atleast_1d(np.asarray(slew_per_step, dtype=float))
        if not np.all(self.slew_per_step > 0):
            raise ValueError(f"slew_per_step {slew_per_step!r} must be > 0 (inf for none)")
        self._slew = self.slew_per_step[None, :]  # a row: one value per craft's column
        self._limited = bool(np.isfinite(self.slew_per_step).any())
        self._bounds = float(lower), float(upper)
        self.applied = np.zeros((n_compartments, 0))

    @property
    def position(self) -> np.ndarray:
        """(n, N) the last applied command: the state of the slew limit."""
        return self.applied

    def reset(self, n_crafts: int) -> None:
        self.applied = np.zeros((self.lower.size, n_crafts))

    def apply(self, command: np.ndarray) -> np.ndarray:
        u = self.applied
        if self._limited:
            low, high = u - self._slew, u + self._slew
        u[:] = command
        clip(u, *self._bounds)
        if self._limited:
            clip(u, low, high)
        return u


def clip(x: np.ndarray, low, high) -> np.ndarray:
    """``x`` clipped to [low, high] in place by the two ufuncs (``np.clip``'s values without its Python
    wrapper, which costs more than the clipping on a craft's few numbers)."""
    return np.minimum(np.maximum(x, low, out=x), high, out=x)
