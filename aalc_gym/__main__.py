"""python -m aalc_gym (also the aalc-gym command): the quickest way in.

    python -m aalc_gym demo                # one minute: passive craft vs the shipped policy, a table and a GIF
    python -m aalc_gym passive             # = python evaluate.py passive (Table 2 and the paper's figures)
    python -m aalc_gym compare             # = python evaluate.py compare (passive, LQR, probe LQR, learned)
    python -m aalc_gym train --timesteps 20000 --out runs/quick   # = python train.py ...

``passive``, ``compare`` and ``train`` run the repository's ``evaluate.py`` and ``train.py`` with the
remaining arguments (``python -m aalc_gym train --help``): run them from a clone of the repository.
"""

from __future__ import annotations

import argparse
import runpy
import sys
from pathlib import Path

from . import extras

SCRIPTS = {"passive": ("evaluate.py", ["passive"]), "compare": ("evaluate.py", ["compare"]), "train": ("train.py", [])}
"""Sub-command -> (the repository's script, its leading arguments)."""


def find_script(name: str) -> Path:
    """The repository's ``name`` beside this package's source, or in the working directory."""
    for folder in (Path(__file__).resolve().parents[1], Path.cwd()):
        if (folder / name).is_file() and (folder / "agents").is_dir():
            return folder / name
    raise SystemExit(f"{name} is not beside the installed package nor in {Path.cwd()}: run this from a clone of the "
                     f"aalc-gym repository")


def run_script(command: str, argv: list[str]) -> None:
    name, lead = SCRIPTS[command]
    script = find_script(name)
    sys.path.insert(0, str(script.parent))
    sys.argv = [f"{Path(sys.argv[0]).name} {command}", *lead, *argv]
    runpy.run_path(str(script), run_name="__main__")


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(prog="python -m aalc_gym", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n", 1)[1])
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    with extras.hint(exit=True):  # a missing extra: one line naming it
        from agents.demo import add_demo

        add_demo(subparsers)
        for command, (name, _) in SCRIPTS.items():
            subparsers.add_parser(command, add_help=False, help=f"python {name} {' '.join(SCRIPTS[command][1])} ...")
        if argv and argv[0] in SCRIPTS:
            return run_script(argv[0], argv[1:])
        args = parser.parse_args(argv)
        args.func(args)


if __name__ == "__main__":
    main()
