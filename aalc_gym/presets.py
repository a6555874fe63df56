"""The package defaults: the calibrated passive craft and the sea-state presets.

The calibrated values of the free parameters live in ``data/calibration.json``, written by
``python -m aalc_gym.calibration --out aalc_gym/data`` (see that module for the fit and its rules, and
docs/model.md section 7).
"""

from __future__ import annotations

import json
from dataclasses import replace
from functools import lru_cache
from importlib import resources

from .craft import CONDITIONS, Craft, with_condition
from .derivatives import check_speed
from .excitation import Excitation
from .parameters import NOMINAL, ModelParameters
from .responses import PassiveModel
from .validation import one_of
from .waves import Sea

CALIBRATION_FILE = "calibration.json"

SIGNIFICANT_HEIGHTS_M = {2: 0.67, 3: 1.01, 4: 1.98}
"""Preset significant wave height of each sea state, m: the paper's Table 2 basin seas (sea state 2 as in the
40-kn runs)."""

BALES_MODAL_PERIODS_S = {2: 7.5, 3: 7.5, 4: 8.8}
"""Most probable North Atlantic modal period of each sea state (Bales, 1983), s."""

BALES_MODAL_PERIOD_RANGES_S = {2: (3.3, 12.8), 3: (5.0, 14.8), 4: (6.1, 15.2)}
"""Bales's (1983) 5-95% range of the modal period of each sea state, s."""


@lru_cache(maxsize=1)
def calibration() -> dict:
    """The stored calibration: ``{"free_parameters": {name: {"value", "lower", "upper"}}, "rms_log_error",
    "loo_rms_log_error", ...}`` (written by :func:`aalc_gym.calibration.calibrate`)."""
    text = (resources.files("aalc_gym") / "data" / CALIBRATION_FILE).read_text()
    return json.loads(text)


def calibrated_parameters() -> dict[str, float]:
    """Values of the calibrated free parameters, by name."""
    return {name: p["value"] for name, p in calibration()["free_parameters"].items()}


def apply_parameters(params: dict[str, float]) -> tuple[Craft, Excitation]:
    """The design craft and the excitation model with the free parameters ``params`` applied.

    Names: ``radius_of_gyration_ratio`` (k_yy / L), ``bow_x_m`` (m), ``lag_time_constant_s`` (s); the sea's
    ``tp_scale`` is applied by :func:`modal_period_s`.
    """
    base = Craft()
    craft = replace(
        base,
        radius_of_gyration_m=params["radius_of_gyration_ratio"] * base.length_m,
        bow_x_m=params["bow_x_m"],
    )
    return craft, Excitation(params["lag_time_constant_s"])


def modal_period_s(number: int, tp_scale: float | None = None) -> float:
    """Preset modal period of sea state ``number``, s: Bales's most probable value times ``tp_scale`` (default:
    the calibrated scale, which stands for the unpublished basin spectra; docs/model.md section 4)."""
    _check_sea_state(number)
    scale = calibrated_parameters()["tp_scale"] if tp_scale is None else tp_scale
    return scale * BALES_MODAL_PERIODS_S[number]


def _check_sea_state(number: int) -> None:
    one_of("sea state", number, tuple(SIGNIFICANT_HEIGHTS_M))


SEA_STATES = {n: (hs, modal_period_s(n)) for n, hs in SIGNIFICANT_HEIGHTS_M.items()}
"""Sea-state presets: (significant wave height m, modal period s), the modal period from the calibrated Tp
rule (:func:`modal_period_s`)."""


def passive_model(speed_kn: float = 40.0, condition: str = "design",
                  parameters: ModelParameters = NOMINAL) -> PassiveModel:
    """The calibrated passive craft at ``speed_kn`` (knots, 25-50) in a Table 2 ``condition``, off the nominal
    model by ``parameters`` (default: the nominal craft)."""
    one_of("condition", condition, CONDITIONS)
    craft, excitation = apply_parameters(calibrated_parameters())
    craft = parameters.apply_to(with_condition(craft, condition))
    return PassiveModel(craft, check_speed(speed_kn), excitation, parameters.derivative_scale)


def sea_state(number: int, spectrum: str = "bretschneider", hs_m: float | None = None,
              tp_scale: float | None = None) -> Sea:
    """The preset sea for sea state ``number`` (2, 3 or 4); ``hs_m`` (m) replaces the preset Hs if given
    (e.g. a measured basin height), and ``tp_scale`` the calibrated scale on the Bales modal period."""
    _check_sea_state(number)
    preset_hs_m = SIGNIFICANT_HEIGHTS_M[number]
    return Sea(preset_hs_m if hs_m is None else hs_m, modal_period_s(number, tp_scale), spectrum)
