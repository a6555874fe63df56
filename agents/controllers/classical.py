"""The classical designs a comparison fields, each with its weights for the plant (:mod:`agents.common.plants`)."""

from __future__ import annotations

import json

from .controller import Controller
from .lqr import LQR, TUNED_DIR, ProbeLQR, RateProbeLQR
from .mpc import TUNED, ProbeMPC
from .sea_estimate import EstimatedProbeLQR


def classical_controllers(plant: str = "ideal") -> list[Controller]:
    """Fresh instances of every classical design for ``plant``, in the comparison's order: LQR, the probe LQR,
    the probe LQR with the longer predictor and the backcast (``probe_lqr_long``), the rate-penalised probe LQR
    (with its weights tuned for ``plant``), the probe MPC (the reward's own weights, horizon 10 steps, the 30-tap
    predictor), the probe MPC with the long predictor, the backcast and its horizon and weights tuned for
    ``plant`` (``probe_mpc_long``) and the probe LQR that estimates the sea; a tuned design is left out of a
    plant it was not tuned for."""
    tuned = json.loads((TUNED_DIR / f"{RateProbeLQR.name}.json").read_text())
    rate = [RateProbeLQR.tuned(plant)] if plant in tuned else []
    long = [ProbeMPC.tuned(plant)] if plant in json.loads(TUNED.read_text()) else []
    return [LQR(), ProbeLQR(), ProbeLQR.long(), *rate, ProbeMPC(), *long, EstimatedProbeLQR()]
