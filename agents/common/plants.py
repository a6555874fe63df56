"""The plants a comparison can run on: named sets of the env's actuator arguments (docs/environment.md).

Every entry of a comparison (classical designs, learned policies, the bound) runs on the same plant; a
controller's own ``env_kwargs`` add only its observation layout. :func:`differences` names the plant arguments
in which the env a policy was trained in departs from the plant it is compared on.
"""

from __future__ import annotations

from typing import Any

from aalc_gym.envs import ENV_KWARGS
from aalc_gym.envs.settings import VALVE_ARGUMENTS, EnvSettings
from aalc_gym.validation import one_of

PLANTS: dict[str, dict[str, Any]] = {
    "ideal": {},
    "valve": {"actuator": "linear"},
    "valve_slow": {"actuator": "linear", "valve": "slow"},
    "valve_nonlinear": {"actuator": "nonlinear"},
}
"""Plant name -> the env arguments that make it: the ideal pressure source of ``aalc_gym/JeffB-v1``; the
central linear vent valve (``aalc_gym/JeffBValve-v1``); the slow linear vent valve; the central orifice vent
valve (``aalc_gym/JeffBValveNonlinear-v1``)."""

PLANT_ARGUMENTS = ("n_compartments", "max_pressure_ratio", "actuator_time_constant_s", "rate_limit_pa_s", "actuator",
                   "valve", *VALVE_ARGUMENTS, "dt_s", "model_error_band", "sensor_noise_scale", "sensor_delay_steps")
"""The env arguments that make the plant (the compartments and their actuator, the control step, the true
craft's draw, the sensors), as against the task's (speeds, seas, loadings, reward) and the observation's layout."""


def plant_kwargs(plant: str) -> dict[str, Any]:
    """The env arguments of ``plant``: a name of :data:`PLANTS`, or a registered id (the :data:`PLANT_ARGUMENTS`
    among its arguments); ValueError naming the valid ones otherwise."""
    name = one_of("plant", plant, (*PLANTS, *ENV_KWARGS))
    if name in PLANTS:
        return dict(PLANTS[name])
    return {k: v for k, v in ENV_KWARGS[name].items() if k in PLANT_ARGUMENTS}


def plant_of(kwargs: dict[str, Any]) -> str:
    """The name of the :data:`PLANTS` entry whose actuator is that of an env made with ``kwargs`` (the true
    craft's draw and the sensors aside, so the randomised ids map to their nominal plant); ValueError if none."""
    ignored = ("model_error_band", "sensor_noise_scale", "sensor_delay_steps")
    for name, plant in PLANTS.items():
        if not set(differences(plant, kwargs)) - set(ignored):
            return name
    raise ValueError(f"the env's actuator ({describe(differences({}, kwargs))}) is none of the plants "
                     f"{', '.join(PLANTS)}")


IDEAL_ARGUMENTS = ("actuator_time_constant_s", "rate_limit_pa_s")
"""The plant arguments of the ideal actuator only (a vent valve's are ``valve`` and ``valve_*``)."""


def differences(trained: dict[str, Any], here: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
    """The :data:`PLANT_ARGUMENTS` in which an env made with the arguments ``trained`` differs from one made with
    ``here``: name -> (its value there, here), both as the env holds them (defaults and a valve preset's figures
    filled in), so that an argument left at its default and one given its default value agree. An actuator's own
    arguments count only where both envs have that kind of actuator (else ``actuator`` differs)."""
    there, ours = EnvSettings.from_arguments(trained), EnvSettings.from_arguments(here)

    def applies(settings: EnvSettings, name: str) -> bool:
        if name in IDEAL_ARGUMENTS:
            return settings.valve_model is None
        return settings.valve_model is not None or name not in ("valve", *VALVE_ARGUMENTS)

    return {name: (getattr(there, name), getattr(ours, name)) for name in PLANT_ARGUMENTS
            if applies(there, name) and applies(ours, name) and getattr(there, name) != getattr(ours, name)}


def describe(diff: dict[str, tuple[Any, Any]]) -> str:
    """``name trained A, here B; ...`` for the :func:`differences` ``diff``."""
    return "; ".join(f"{name} trained {there!r}, here {ours!r}" for name, (there, ours) in diff.items())
