"""Evaluate aalc-gym, one report per subcommand: ``python evaluate.py --help`` (the commands are
:mod:`agents.cli.evaluate`, also ``aalc-gym passive`` and ``aalc-gym compare``)."""

from aalc_gym import extras
from agents.cli.evaluate import main  # its parser needs no extra; its work may: one line naming it

if __name__ == "__main__":
    with extras.hint(exit=True):
        main()
