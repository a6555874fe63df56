"""Evaluate aalc-gym, one report per subcommand: ``python evaluate.py --help`` (the commands are
:mod:`agents.cli.evaluate`, also ``aalc-gym passive`` and ``aalc-gym compare``)."""

from aalc_gym import extras

with extras.hint(exit=True):  # a missing extra: one line naming it
    from agents.cli.evaluate import main

if __name__ == "__main__":
    main()
