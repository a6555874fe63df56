"""The commands: ``train`` (:mod:`agents.cli.train`) and ``passive`` / ``compare`` (:mod:`agents.cli.evaluate`),
run by the repository's ``train.py`` and ``evaluate.py`` and by ``aalc-gym`` (``python -m aalc_gym``), which
works from an installed package in any folder; and what their arguments share."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")


def checked(check: Callable[[float], T]) -> Callable[[str], T]:
    """An argparse type: the number in the text (ASCII; integer if it reads as one:
    :func:`aalc_gym.validation.argument_number`), passed through ``check`` (one of :mod:`aalc_gym.validation`'s, whose
    message becomes argparse's)."""
    from aalc_gym.validation import argument_number

    def parse(text: str) -> T:
        value = argument_number(text)
        try:
            return check(value)
        except (TypeError, ValueError) as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    return parse


def add_workers(p: argparse.ArgumentParser) -> None:
    """``--workers``: the processes that share a comparison's rollouts
    (:func:`agents.evaluation.rollouts.rollouts`)."""
    from aalc_gym.validation import integer

    from ..common.machine import cores
    from ..evaluation.rollouts import MAX_WORKERS

    p.add_argument("--workers", type=checked(lambda v: integer("--workers", v, 1, MAX_WORKERS)), default=cores(),
                   help="processes that share the rollouts, one per CPU core by default (the same results with any "
                   "number)")


def rerun(prog: str) -> str:
    """The command line that runs the command of parser ``prog`` again: ``python train.py`` for a script."""
    return f"python {prog}" if prog.endswith(".py") else prog
