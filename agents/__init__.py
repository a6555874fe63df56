"""Ride-control agents for aalc-gym behind one interface (:class:`Controller`): the passive craft, LQR,
LQR with the bow wave probe, and trained PPO policies; plus PPO training and the Table 2 comparison."""

from .controller import Controller, Passive
from .lqr import LQR, ProbeLQR

__all__ = ["LQR", "Controller", "Passive", "ProbeLQR"]
