"""The classical designs a comparison fields, each with its weights for the plant (:mod:`agents.common.plants`)."""

from __future__ import annotations

import json

from .controller import Controller
from .lqr import LQR, TUNED_DIR, ProbeLQR, RateProbeLQR
from .mpc import ProbeMPC
from .sea_estimate import EstimatedProbeLQR


def classical_controllers(plant: str = "ideal") -> list[Controller]:
    """Fresh instances of every classical design for ``plant``, in the comparison's order: LQR, the probe LQR,
    the rate-penalised probe LQR (with its weights tuned for ``plant``; left out of a plant it was not tuned
    for), the probe MPC (the reward's own weights, horizon 10 steps) and the probe LQR that estimates the sea."""
    tuned = json.loads((TUNED_DIR / f"{RateProbeLQR.name}.json").read_text())
    rate = [RateProbeLQR.tuned(plant)] if plant in tuned else []
    return [LQR(), ProbeLQR(), *rate, ProbeMPC(), EstimatedProbeLQR()]
