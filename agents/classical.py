"""The classical designs a comparison fields, each with its weights for the plant (:mod:`agents.plants`)."""

from __future__ import annotations

from .controller import Controller
from .lqr import LQR, ProbeLQR
from .mpc import ProbeMPC


def classical_controllers(plant: str = "ideal") -> list[Controller]:
    """Fresh instances of every classical design for ``plant``, in the comparison's order."""
    return [LQR(), ProbeLQR(), ProbeMPC()]
