"""Progress lines a log can read: what a long job has done, how fast, and what is left.

Training on a terminal shows SB3's progress bar; everywhere else (stdout a file or a pipe, and the jobs
without a bar: the comparison, the imitation, the benchmarks) a :class:`ProgressLog` prints plain lines,
flushed, one at each tenth of the job and one every :data:`INTERVAL_S` between them, e.g.

    train: 40,960/200,000 steps (20%), 3,120 steps/s, elapsed 0:13, remaining ~0:51, held-out cost 0.412/step

A job of any length thus writes at most ten lines for its tenths plus one per half minute.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from typing import TextIO

from aalc_gym.validation import integer

INTERVAL_S = 30.0
"""Most time between two progress lines while the job advances, s."""

PARTS = 10
"""A line at each 1/PARTS of the job."""


def duration(seconds: float) -> str:
    """``seconds`` as m:ss, or h:mm:ss from an hour."""
    minutes, secs = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


def rate_text(rate: float) -> str:
    """A rate with the digits that matter: 3,120 or 4.2 or 0.052."""
    return f"{rate:,.0f}" if rate >= 100 else f"{rate:.2g}"


class ProgressLog:
    """Progress lines of a job of ``total`` ``unit``s (steps, episodes, ...) named ``label``.

    :meth:`update` records the units done; it prints a line when they reach the next tenth of ``total`` or the
    last line is :data:`INTERVAL_S` old, with the rate and the time remaining estimated from the units done
    since ``start`` (a resumed job's units done before), or the ``seconds_left()`` of a time budget where that
    is sooner. ``show=False`` prints nothing. Lines go to ``stream`` (default: ``sys.stdout`` at the time of
    printing); ``clock`` (s) is for tests.
    """

    def __init__(self, label: str, total: int, unit: str, *, start: int = 0, show: bool = True,
                 stream: TextIO | None = None, clock: Callable[[], float] = time.perf_counter,
                 seconds_left: Callable[[], float] | None = None):
        self.label, self.unit, self.show, self.stream, self.clock = label, unit, show, stream, clock
        self.seconds_left = seconds_left
        self.total = integer("total", total, 1, 10**15)
        self.start = integer("start", start, 0, self.total)
        self.done = self.start
        self.started = self.last_line = clock()
        self.next_mark = self.mark_after(self.start)

    def mark_after(self, done: int) -> float:
        """The first tenth of ``total`` above ``done`` (inf past the end)."""
        part = done * PARTS // self.total + 1
        return math.inf if part > PARTS else -(-part * self.total // PARTS)

    def update(self, done: int, note: str = "", force: bool = False) -> bool:
        """Record ``done`` units in all; print a line (ending with ``note``) if it is due or ``force``d.
        Returns whether a line was printed."""
        self.done = done
        now = self.clock()
        if not self.show or not (force or done >= self.next_mark or now - self.last_line >= INTERVAL_S):
            return False
        self.last_line, self.next_mark = now, self.mark_after(done)
        print(self.line(now, note), file=self.stream or sys.stdout, flush=True)
        return True

    def advance(self, units: int = 1, note: str = "", force: bool = False) -> bool:
        """:meth:`update` with ``units`` more done."""
        return self.update(self.done + units, note, force)

    def line(self, now: float, note: str = "") -> str:
        elapsed = now - self.started
        rate = (self.done - self.start) / elapsed if elapsed > 0 else 0.0
        left = self.total - self.done
        seconds = left / rate if rate > 0 else math.inf
        budget = math.inf if self.seconds_left is None else max(self.seconds_left(), 0.0)
        remaining = ("0:00" if left <= 0 else "unknown" if math.isinf(min(seconds, budget))
                     else f"~{duration(seconds)}" if seconds <= budget else f"~{duration(budget)} (time budget)")
        text = (f"{self.label}: {self.done:,}/{self.total:,} {self.unit} ({100 * self.done / self.total:.0f}%), "
                f"{rate_text(rate)} {self.unit}/s, elapsed {duration(elapsed)}, remaining {remaining}")
        return f"{text}, {note}" if note else text
