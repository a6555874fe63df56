"""The craft's uncertain parameters as one value: :class:`ModelParameters` (docs/model.md section 11).

Table 1 was measured on a model at Froude-scaled speeds, and the paper warns that the cushion and skirt
dynamics do not follow Froude scaling alone: the full-scale craft's derivatives are known only to within a
band. A :class:`ModelParameters` holds the deviations of one craft (the *true* plant) from the nominal model:
a scale factor per Table 1 derivative, the mass, the centre of gravity and the actuators' authority.
:data:`NOMINAL` is the craft of the package's calibrated model (every factor 1, no shift). The physics core builds a
:class:`~aalc_gym.responses.PassiveModel` from it (:func:`aalc_gym.presets.passive_model`); the wave
excitation, built from the same derivatives, follows it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from .craft import CRAFT_LENGTH_M, Craft
from .derivatives import UNIT_SCALE, Derivatives
from .validation import real

DERIVATIVE_NAMES = tuple(f.name for f in fields(Derivatives))
"""The twelve Table 1 derivatives, in the order of :class:`~aalc_gym.derivatives.Derivatives`."""

DERIVATIVE_GROUPS = {
    "stiffness": ("Z_h", "Z_theta", "M_h", "M_theta"),
    "damping": ("Z_w", "Z_q", "M_w", "M_q"),
    "acceleration": ("Z_wdot", "Z_qdot", "M_wdot", "M_qdot"),
}
"""The derivatives by the part of the equations of motion they make (docs/model.md section 2)."""

DERIVATIVE_SCALE_RANGE = (0.5, 1.5)
"""Accepted scale factor of a derivative (true / nominal)."""

MASS_SCALE_RANGE = (0.8, 1.2)
"""Accepted mass scale factor (true / nominal): at the same radius of gyration, so the pitch inertia and the
cushion pressure p_0 = m g / A_c scale with it."""

AUTHORITY_SCALE_RANGE = (0.5, 1.5)
"""Accepted actuator authority factor (true / nominal pressure change per unit command)."""

LCG_SHIFT_RANGE_M = (-0.05 * CRAFT_LENGTH_M, 0.05 * CRAFT_LENGTH_M)
"""Accepted shift of the centre of gravity forward of the loading condition's, m (+-5% of the craft length,
the size of Table 2's LCG-forward row)."""

DERIVATIVE_BAND = 0.2
"""Default half-width of a derivative's uncertainty band (a factor drawn in 1 +- 0.2): an engineering estimate
of the Froude-scaling uncertainty of a model-scale measurement (docs/model.md section 11)."""

MASS_BAND = 0.05
"""Default half-width of the mass band (1 +- 0.05: fuel and payload within a mission), dimensionless."""

LCG_BAND_M = 0.5
"""Default half-width of the centre of gravity's band, m."""


@dataclass(frozen=True)
class ModelParameters:
    """The deviations of one craft from the nominal model.

    Attributes:
        derivative_scale: factor on each Table 1 derivative (true / nominal), a
            :class:`~aalc_gym.derivatives.Derivatives` of factors, each in :data:`DERIVATIVE_SCALE_RANGE`.
        mass_scale: factor on the loading condition's mass, in :data:`MASS_SCALE_RANGE`.
        lcg_shift_m: centre of gravity forward of the loading condition's, m, in :data:`LCG_SHIFT_RANGE_M`.
        authority_scale: factor on the compartment pressure change per unit command (the true dp_max over the
            nominal one), in :data:`AUTHORITY_SCALE_RANGE`. :meth:`draw` leaves it at 1 unless given a band.
    """

    derivative_scale: Derivatives = UNIT_SCALE
    mass_scale: float = 1.0
    lcg_shift_m: float = 0.0
    authority_scale: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.derivative_scale, Derivatives):
            raise TypeError(f"derivative_scale must be a Derivatives of factors, got {type(self.derivative_scale)}")
        lo, hi = DERIVATIVE_SCALE_RANGE
        scale = Derivatives(**{n: real(f"derivative_scale.{n}", getattr(self.derivative_scale, n), lo, hi)
                               for n in DERIVATIVE_NAMES})
        object.__setattr__(self, "derivative_scale", scale)
        object.__setattr__(self, "mass_scale", real("mass_scale", self.mass_scale, *MASS_SCALE_RANGE))
        object.__setattr__(self, "lcg_shift_m", real("lcg_shift_m", self.lcg_shift_m, *LCG_SHIFT_RANGE_M,
                                                     unit="m"))
        object.__setattr__(self, "authority_scale", real("authority_scale", self.authority_scale,
                                                         *AUTHORITY_SCALE_RANGE))

    @classmethod
    def scaled(cls, factors: dict[str, float] | None = None, **others: float) -> ModelParameters:
        """Parameters with the derivatives or groups named in ``factors`` scaled, e.g.
        ``scaled({"stiffness": 0.8})``, ``scaled({"all": 1.2})`` or ``scaled({"M_q": 0.9}, mass_scale=1.05)``."""
        scale = dict.fromkeys(DERIVATIVE_NAMES, 1.0)
        for name, factor in (factors or {}).items():
            names = DERIVATIVE_NAMES if name == "all" else DERIVATIVE_GROUPS.get(name, (name,))
            for n in names:
                if n not in scale:
                    raise ValueError(f"unknown derivative or group {name!r}; valid: 'all', "
                                     f"{', '.join(DERIVATIVE_GROUPS)} or one of {', '.join(DERIVATIVE_NAMES)}")
                scale[n] = factor
        return cls(Derivatives(**scale), **others)

    @classmethod
    def draw(cls, rng: np.random.Generator, derivative_band: float = DERIVATIVE_BAND, mass_band: float = MASS_BAND,
             lcg_band_m: float = LCG_BAND_M, authority_band: float = 0.0) -> ModelParameters:
        """A craft drawn from the bands: each derivative's factor, the mass factor, the CG shift and the
        authority factor uniform and independent in 1 +- ``derivative_band``, 1 +- ``mass_band``, +-
        ``lcg_band_m`` (m) and 1 +- ``authority_band`` (drawn only if the band is above 0, so that the draws
        without it keep their random stream)."""
        real("derivative_band", derivative_band, 0.0, DERIVATIVE_SCALE_RANGE[1] - 1)
        real("mass_band", mass_band, 0.0, MASS_SCALE_RANGE[1] - 1)
        real("lcg_band_m", lcg_band_m, 0.0, LCG_SHIFT_RANGE_M[1], unit="m")
        real("authority_band", authority_band, 0.0, AUTHORITY_SCALE_RANGE[1] - 1)
        factors = 1 + rng.uniform(-derivative_band, derivative_band, len(DERIVATIVE_NAMES))
        mass = 1 + rng.uniform(-mass_band, mass_band)
        lcg = rng.uniform(-lcg_band_m, lcg_band_m)
        authority = 1 + rng.uniform(-authority_band, authority_band) if authority_band > 0 else 1.0
        return cls(Derivatives(*factors.tolist()), float(mass), float(lcg), float(authority))

    @property
    def is_nominal(self) -> bool:
        return self == NOMINAL

    def apply_to(self, craft: Craft) -> Craft:
        """``craft`` with this mass factor (same radius of gyration) and CG shift applied."""
        if self.mass_scale == 1 and self.lcg_shift_m == 0:
            return craft
        return replace(craft, mass_kg=craft.mass_kg * self.mass_scale,
                       lcg_shift_m=craft.lcg_shift_m + self.lcg_shift_m)

    def as_dict(self) -> dict[str, float]:
        """Flat ``{"scale_Z_h": ..., "mass_scale": ..., "lcg_shift_m": ..., "authority_scale": ...}``, for
        records and infos."""
        out = {f"scale_{n}": getattr(self.derivative_scale, n) for n in DERIVATIVE_NAMES}
        return out | {"mass_scale": self.mass_scale, "lcg_shift_m": self.lcg_shift_m,
                      "authority_scale": self.authority_scale}

    @classmethod
    def from_dict(cls, values: dict[str, float]) -> ModelParameters:
        """The inverse of :meth:`as_dict`; missing keys keep their nominal value, unknown keys are refused."""
        known = {f"scale_{n}" for n in DERIVATIVE_NAMES} | {"mass_scale", "lcg_shift_m", "authority_scale"}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown model parameter(s) {', '.join(map(repr, unknown[:5]))}; valid: "
                             f"scale_<derivative> for {', '.join(DERIVATIVE_NAMES)}, mass_scale, lcg_shift_m, "
                             f"authority_scale")
        scale = {n: values.get(f"scale_{n}", 1.0) for n in DERIVATIVE_NAMES}
        return cls(Derivatives(**scale), values.get("mass_scale", 1.0), values.get("lcg_shift_m", 0.0),
                   values.get("authority_scale", 1.0))


NOMINAL = ModelParameters()
"""The nominal craft: the package's calibrated model as documented."""
