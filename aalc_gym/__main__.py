"""aalc-gym (also python -m aalc_gym): the quickest way in, from any folder once installed.

    aalc-gym demo                # one minute: passive craft vs the shipped policy, a table and a GIF
    aalc-gym passive             # Table 2 and the paper's figures (= python evaluate.py passive)
    aalc-gym compare             # passive, LQR, probe LQR, learned (= python evaluate.py compare)
    aalc-gym train --timesteps 20000 --out runs/quick   # (= python train.py ...)

Each sub-command has --help; outputs go under the current folder (reports/, runs/) unless --out says otherwise.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import extras


def main(argv: list[str] | None = None) -> None:
    """Run the sub-command of ``argv`` (default: the command line's). The commands live in ``agents/``, imported
    only here: the physics package does not import the agents."""
    prog = "aalc-gym" if Path(sys.argv[0]).name == "aalc-gym" else "python -m aalc_gym"
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n", 1)[1])
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    with extras.hint(exit=True):  # a missing extra: one line naming it
        from agents.cli.evaluate import SUBCOMMANDS
        from agents.cli.train import add_train
        from agents.demo import add_demo

        for add in (add_demo, *SUBCOMMANDS, add_train):
            add(subparsers)
        args = parser.parse_args(argv)
        args.func(args)


if __name__ == "__main__":
    main()
