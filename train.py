"""Train a PPO ride-control policy for JEFF(B): ``python train.py --help`` (the command is :mod:`agents.cli.train`,
also ``aalc-gym train``)."""

from aalc_gym import extras

with extras.hint(exit=True):  # without the train extra: one line naming it
    from agents.cli.train import main

if __name__ == "__main__":
    main()
