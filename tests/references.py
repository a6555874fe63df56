"""Comparisons of computed figures with references recorded on another machine (files under tests/data, the
stored calibration, documents a command generated). Another CPU or math library rounds in another order, so
its floats differ from the recording machine's in the last bits: such references are met within a tolerance
the arithmetic justifies, never exactly. A rerun within one process (the determinism tests) stays exact.
"""

from __future__ import annotations

import re

import numpy as np

FLOAT32_RTOL = 1e-5
FLOAT32_ATOL = 16 * float(np.finfo(np.float32).eps)  # 1.9e-6
"""Tolerance of a float32 network's outputs of order 1 (actions in [-1, 1]). Each layer sums products of
order 1, so the rounding error is absolute, some float32 ulps of 1 (eps = 1.19e-7) whatever the output's size,
and another summation order (SIMD width, fused multiply-add) moves an output by up to about 1e-6: the shipped
policies' actions differ by up to 9.5e-7 between a batched and a one-at-a-time forward pass on one machine,
and by up to 7.3e-7 between an AMD EPYC and the recording machine. Hence 16 ulps of 1, and 1e-5 relative."""


def assert_float32_close(actual, reference, err_msg: str = "") -> None:
    """``actual`` float32 network outputs agree with the recorded ``reference`` to float32 rounding."""
    np.testing.assert_allclose(actual, reference, rtol=FLOAT32_RTOL, atol=FLOAT32_ATOL, err_msg=err_msg)


def assert_within_last_digit(value: float, reference: float, digits: int) -> None:
    """``value`` and ``reference``, both rounded to ``digits`` significant digits from nearly equal numbers,
    differ by at most one unit in that digit (the most two roundings of a last-bit difference can differ)."""
    unit = 10.0 ** (np.floor(np.log10(abs(reference))) - digits + 1) if reference else 0.0
    assert abs(value - reference) <= unit * (1 + 1e-9), f"{value} differs from {reference} by more than {unit}"


NUDGE = 1e-9
"""Relative change of the computed figures behind a printout that stands for another machine's last bits. The
model's float64 figures are sums over spectral grids of 4000 points, which another summation order moves by
at most about 4000 x 1.1e-16 = 4e-13 relative; 1e-9 covers that and stays far below the 3-4 digits printed."""

_NUMBER = re.compile(r"([-+]?\d+(?:\.\d+)?)")


def assert_printout_matches(recorded: str, printed: str, nudged: tuple[str, str], hint: str = "") -> None:
    """``recorded`` (a generated document) says what ``printed`` (the command's output now) says. A rounded
    number flips under a last-bit change only where its figure lies next to a rounding boundary, so a number
    (or a text between numbers, e.g. pass/FAIL) may instead be the one ``nudged``, the output from the figures
    changed by -:data:`NUDGE` and +:data:`NUDGE`, prints there. ``hint`` ends each complaint."""
    parts = [_NUMBER.split(text) for text in (recorded, printed, *nudged)]
    assert len({len(p) for p in parts[1:]}) == 1, "the nudged outputs are laid out differently"
    assert len(parts[0]) == len(parts[1]), f"the recorded text is laid out differently: {hint}"
    for i, (mine, *allowed) in enumerate(zip(*parts, strict=True)):
        assert mine in allowed, f"recorded {mine!r} where the output prints {allowed[0]!r} (part {i}): {hint}"
