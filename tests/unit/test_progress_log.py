"""agents.common.progress.ProgressLog: a line at each tenth of the job and every 30 s between, with rate and time
left."""

import io
import re

import pytest

from agents.common.progress import INTERVAL_S, ProgressLog, duration


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def logged(total: int, **options) -> tuple[ProgressLog, io.StringIO, Clock]:
    stream, clock = io.StringIO(), Clock()
    return ProgressLog("job", total, "steps", stream=stream, clock=clock, **options), stream, clock


def counts(stream: io.StringIO) -> list[int]:
    return [int(re.match(r"job: ([\d,]+)/", line).group(1).replace(",", "")) for line in stream.getvalue().splitlines()]


@pytest.mark.parametrize(("total", "step"), [(1, 1), (7, 1), (10, 1), (99, 1), (1000, 1), (123_457, 16)])
def test_a_line_at_each_tenth_of_the_job(total, step):
    """The first update at or past each tenth prints, and no other (the job is quicker than the interval)."""
    log, stream, clock = logged(total)
    done = [*range(step, total, step), total]
    for count in done:
        clock.now += 1e-3
        log.update(count)
    tenths = [-(-k * total // 10) for k in range(1, 11)]
    assert counts(stream) == sorted({min(d for d in done if d >= tenth) for tenth in tenths})
    assert len(counts(stream)) == min(total, 10)


def test_a_line_every_interval_between_the_tenths():
    log, stream, clock = logged(1000)
    for seconds in range(1, 200):  # one step every second: 100 s per tenth
        clock.now += 1.0
        log.update(seconds)
    assert counts(stream) == [30, 60, 90, 100, 130, 160, 190]
    assert INTERVAL_S == 30.0


def test_the_line_reports_rate_elapsed_remaining_and_the_note():
    log, stream, clock = logged(1000, start=200)  # a resumed job: 200 steps done before
    clock.now += 40.0
    assert log.update(300, "held-out cost 0.41/step")
    assert stream.getvalue() == ("job: 300/1,000 steps (30%), 2.5 steps/s, elapsed 0:40, remaining ~4:40, "
                                 "held-out cost 0.41/step\n")
    clock.now += 3600.0
    log.update(1000)
    assert stream.getvalue().splitlines()[-1] == "job: 1,000/1,000 steps (100%), 0.22 steps/s, elapsed 1:00:40, " \
                                                 "remaining 0:00"


def test_a_time_budget_caps_the_remaining_time():
    """Remaining time: the units' estimate, or the budget's seconds left where those end the job sooner."""
    left = [100.0]
    log, stream, clock = logged(1000, seconds_left=lambda: left[0])
    clock.now += 10.0
    log.update(100, force=True)  # 10 steps/s: 90 s by the steps, within the budget's 100 s
    left[0] = 20.0
    clock.now += 10.0
    log.update(200, force=True)  # 80 s by the steps; the budget ends in 20 s
    left[0] = -1.0
    clock.now += 10.0
    log.update(300, force=True)  # the budget is spent: the job stops at its next step
    assert [line.split("remaining ")[1] for line in stream.getvalue().splitlines()] == [
        "~1:30", "~0:20 (time budget)", "~0:00 (time budget)"]


def test_force_and_show():
    log, stream, clock = logged(1000)
    assert not log.advance(5) and log.advance(0, "round 1 fitted", force=True)
    assert stream.getvalue().endswith(", remaining unknown, round 1 fitted\n")  # no time has passed
    quiet, silent, _ = logged(10, show=False)
    assert not quiet.update(10, force=True) and silent.getvalue() == ""


def test_bad_totals_are_refused():
    with pytest.raises(ValueError, match="total"):
        ProgressLog("job", 0, "steps")
    with pytest.raises(ValueError, match="start"):
        ProgressLog("job", 10, "steps", start=11)


def test_duration():
    assert [duration(s) for s in (0, 59.4, 61, 3599, 3600, 86_399)] == ["0:00", "0:59", "1:01", "59:59", "1:00:00",
                                                                         "23:59:59"]
