"""The plants a comparison can run on: named sets of the env's actuator arguments (docs/environment.md).

Every entry of a comparison (classical designs, learned policies, the bound) runs on the same plant; a
controller's own ``env_kwargs`` add only its observation layout.
"""

from __future__ import annotations

from typing import Any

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


def plant_kwargs(name: str) -> dict[str, Any]:
    """The env arguments of plant ``name`` (ValueError naming the valid plants otherwise)."""
    return dict(PLANTS[one_of("plant", name, tuple(PLANTS))])
