"""Ride-control agents for aalc-gym behind one interface (:class:`Controller`): the passive craft, LQR,
LQR with the bow wave probe, and trained PPO policies; the clairvoyant bound; plus PPO training and the Table 2
comparison."""

from .controllers.clairvoyant import Clairvoyant
from .controllers.controller import Controller, Passive
from .controllers.lqr import LQR, ProbeLQR

__all__ = ["LQR", "Clairvoyant", "Controller", "Passive", "ProbeLQR"]
