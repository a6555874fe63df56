"""The package defaults: the calibrated passive craft and the sea-state presets.

The calibrated values of the free parameters live in ``data/calibration.json``, written by
``python -m aalc_gym.calibration`` (see that module for the fit and its rules).
"""

from __future__ import annotations

import json
from dataclasses import replace
from functools import lru_cache
from importlib import resources

from .craft import CONDITIONS, Craft, with_condition
from .derivatives import check_speed
from .excitation import Excitation
from .responses import PassiveModel
from .waves import Sea

CALIBRATION_FILE = "calibration.json"

SEA_STATES = {2: (0.67, 7.5), 3: (1.01, 7.5), 4: (1.98, 8.8)}
"""Sea-state presets: (significant wave height m, modal period s). Hs: the paper's Table 2 basin seas
(sea state 2 as in the 40-kn runs); Tp: most probable North Atlantic modal periods (Bales, 1983)."""


@lru_cache(maxsize=1)
def calibration() -> dict:
    """The stored calibration: ``{"free_parameters": {name: {"value", "lower", "upper"}}, "rms_log_error",
    "loo_rms_log_error", ...}`` (written by :func:`aalc_gym.calibration.calibrate`)."""
    text = resources.files("aalc_gym").joinpath("data", CALIBRATION_FILE).read_text()
    return json.loads(text)


def calibrated_parameters() -> dict[str, float]:
    """Values of the calibrated free parameters, by name."""
    return {name: p["value"] for name, p in calibration()["free_parameters"].items()}


def apply_parameters(params: dict[str, float]) -> tuple[Craft, Excitation]:
    """The design craft and the excitation model with the free parameters ``params`` applied.

    Names: ``radius_of_gyration_ratio`` (k_yy / L), ``bow_x_m``, ``high_frequency_gain``,
    ``corner_frequency_rad_s``.
    """
    base = Craft()
    craft = replace(
        base,
        radius_of_gyration_m=params["radius_of_gyration_ratio"] * base.length_m,
        bow_x_m=params["bow_x_m"],
    )
    excitation = Excitation(params["high_frequency_gain"], params["corner_frequency_rad_s"])
    return craft, excitation


def passive_model(speed_kn: float = 40.0, condition: str = "design") -> PassiveModel:
    """The calibrated passive craft at ``speed_kn`` (knots, 25-50) in a Table 2 ``condition``."""
    if condition not in CONDITIONS:
        raise ValueError(f"unknown condition {condition!r}; valid conditions: {', '.join(CONDITIONS)}")
    craft, excitation = apply_parameters(calibrated_parameters())
    return PassiveModel(with_condition(craft, condition), check_speed(speed_kn), excitation)


def sea_state(number: int, spectrum: str = "bretschneider", hs_m: float | None = None) -> Sea:
    """The preset sea for sea state ``number`` (2, 3 or 4); ``hs_m`` (m) replaces the preset Hs if given
    (e.g. a measured basin height), keeping the preset modal period."""
    if number not in SEA_STATES:
        raise ValueError(f"unknown sea state {number!r}; valid sea states: {', '.join(map(str, SEA_STATES))}")
    preset_hs_m, tp_s = SEA_STATES[number]
    return Sea(preset_hs_m if hs_m is None else hs_m, tp_s, spectrum)
