"""Checks of user input, raised early with a message that names the argument, the value and what is valid.

Wrong types raise TypeError (a bool, string or complex number where a real number belongs, a float where an
integer belongs); wrong values of the right type raise ValueError (NaN, infinity, out of range, not one of
the choices). Values are echoed by :func:`show`, whose text is short whatever the value's size or depth.
"""

from __future__ import annotations

import math
import numbers
import reprlib
from typing import Any


class _ShortRepr(reprlib.Repr):
    """reprlib's bounded repr (a few items of a container, a few levels deep), integers by their size when long."""

    def __init__(self) -> None:
        super().__init__()
        self.maxlevel, self.maxlist, self.maxtuple, self.maxdict, self.maxset = 3, 4, 4, 4, 4
        self.maxstring = self.maxother = 60

    def repr_int(self, x: int, level: int) -> str:
        bits = abs(x).bit_length()
        return super().repr_int(x, level) if bits <= 128 else f"<an integer of about {int(bits * 0.30103)} digits>"


_SHORT_REPR = _ShortRepr()


def show(value: Any, limit: int = 80) -> str:
    """``value`` for an error message: its repr, at most ``limit`` characters, whatever its size or depth (a
    bounded repr: a few items of a container, a few levels deep)."""
    try:
        text = _SHORT_REPR.repr(value)
    except Exception:  # noqa: BLE001  (a value whose repr fails is still named by its type)
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def real(name: str, value: Any, low: float = -math.inf, high: float = math.inf, unit: str = "",
         low_open: bool = False, high_open: bool = False, allow_inf: bool = False) -> float:
    """``value`` as a float if it is a real number (not a bool) in the interval from ``low`` to ``high`` (open
    at an end if ``low_open`` / ``high_open``), finite unless ``allow_inf``; ``unit`` is for the message."""
    opening = "(" if low_open or (math.isinf(low) and not allow_inf) else "["
    closing = ")" if high_open or (math.isinf(high) and not allow_inf) else "]"  # inf itself refused: open
    interval = f"{opening}{low:g}, {high:g}{closing}{' ' + unit if unit else ''}"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number in {interval}, got {show(value)} "
                        f"({type(value).__name__})")
    try:
        x = float(value)
    except OverflowError:  # an integer beyond the float range
        raise ValueError(f"{name} must be in {interval}, got {show(value)}") from None
    if math.isnan(x) or (math.isinf(x) and not allow_inf):
        raise ValueError(f"{name} must be a finite number in {interval}, got {show(value)}")
    if x < low or x > high or (low_open and x == low) or (high_open and x == high):
        raise ValueError(f"{name} must be in {interval}, got {show(value)}")
    return x


def integer(name: str, value: Any, low: int = 1, high: int | None = None) -> int:
    """``value`` as an int if it is an integer (not a bool, not a float) in [low, high]."""
    interval = f"[{low}, {high}]" if high is not None else f">= {low}"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer {interval}, got {show(value)} ({type(value).__name__})")
    n = int(value)
    if n < low or (high is not None and n > high):
        raise ValueError(f"{name} must be an integer {interval}, got {show(n)}")
    return n


def boolean(name: str, value: Any) -> bool:
    """``value`` if it is a bool."""
    if not isinstance(value, bool):
        raise TypeError(f"{name} must be true or false, got {show(value)} ({type(value).__name__})")
    return value


def one_of(name: str, value: Any, valid: tuple) -> Any:
    """``value`` if it is one of ``valid`` and of the same type (``True`` is not ``1``, ``2.0`` is not ``2``)."""
    for v in valid:
        if type(v) is type(value) or (isinstance(v, numbers.Integral) and isinstance(value, numbers.Integral)
                                       and not isinstance(value, bool)):
            if v == value:
                return v
    raise ValueError(f"unknown {name} {show(value)}; valid values: {', '.join(map(str, valid))}")


MAX_NUMBER_CHARS = 500
"""Longest text :func:`number` reads (Python converts at most 4300 digits to an int, slowly near that)."""


def number(name: str, text: str) -> int | float:
    """The number written in ``text``: an int if it reads as one, else a float ("1e-3", "nan" and "inf" too, for
    the range checks to name); ValueError naming ``name`` for text that is not a number in ASCII (Python's
    ``int`` and ``float`` would read full-width and other Unicode digits) or longer than
    :data:`MAX_NUMBER_CHARS`."""
    stripped = text.strip()
    if not stripped.isascii() or len(stripped) > MAX_NUMBER_CHARS:
        raise ValueError(f"{name}: not a number in ASCII digits: {show(text)}")
    for convert in (int, float):
        try:
            return convert(stripped)
        except ValueError:
            continue
    raise ValueError(f"{name}: not a number: {show(text)}")


def argument_number(text: str) -> int | float:
    """An argparse type: :func:`number` of the text, its range checked where it is used;
    ``argparse.ArgumentTypeError`` (argparse's one-line error) for text that is not a number."""
    import argparse

    try:
        return number("the value", text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number in ASCII digits: {show(text)}") from None
