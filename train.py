"""Train a PPO ride-control policy for JEFF(B): ``python train.py --help`` (the command is :mod:`agents.cli.train`,
also ``aalc-gym train``)."""

from aalc_gym import extras
from agents.cli.train import main  # its parser needs no extra; its work may: one line naming it

if __name__ == "__main__":
    with extras.hint(exit=True):
        main()
