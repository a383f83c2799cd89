"""Progress (ftpin.progress): the meter's reports against counts and a clock of the test's
own, and the terminal bar, shown only on a terminal unless asked for."""

from __future__ import annotations

import io

import pytest

from ftpin.errors import FtpinError
from ftpin.progress import Progress, ProgressBar, ProgressMeter, progress_meter


class _Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_the_meter_reports_counts_time_and_the_time_left() -> None:
    seen: list[Progress] = []
    clock = _Clock()
    meter = ProgressMeter(seen.append, 10, unit="config", clock=clock)
    clock.t += 2.0
    meter.advance(4)
    clock.t += 1.0
    meter.advance(1, note="best 0.5")
    p = seen[-1]
    assert (p.done, p.total, p.unit, p.note) == (5, 10, "config", "best 0.5")
    assert p.elapsed == 3.0 and p.fraction == 0.5
    assert p.eta == 3.0  # elapsed x left / done = 3 x 5 / 5
    assert seen[0].eta == pytest.approx(2.0 * 6 / 4)


def test_the_share_done_never_goes_back_when_work_is_added() -> None:
    seen: list[Progress] = []
    meter = ProgressMeter(seen.append, 4)
    meter.advance(3)  # 3/4
    meter.add(4)  # 3/8 known now: the share stalls at 3/4
    meter.advance(2)  # 5/8 < 3/4: still 3/4
    meter.advance(2)  # 7/8
    assert [p.fraction for p in seen] == [0.75, 0.75, 0.75, 0.875]
    assert [p.total for p in seen] == [4, 8, 8, 8]
    assert seen[1].eta is not None and seen[1].eta > seen[0].eta  # more work, more time
    meter.add(100)
    meter.finish()  # the run is over: work added and not needed leaves the total
    assert (seen[-1].done, seen[-1].total, seen[-1].fraction) == (7, 7, 1.0)


def test_without_a_total_yet_the_share_is_zero_and_nothing_is_estimated() -> None:
    seen: list[Progress] = []
    meter = ProgressMeter(seen.append)
    meter.advance(0)
    assert (seen[-1].total, seen[-1].fraction, seen[-1].eta) == (0, 0, None)
    meter.add(5)
    meter.advance(3)
    assert seen[-1].fraction == pytest.approx(0.6)


@pytest.mark.parametrize("bad", [-1, float("nan")])
def test_negative_work_is_refused(bad: float) -> None:
    meter = ProgressMeter(None)
    for step in (meter.advance, meter.add, lambda w: ProgressMeter(None, w)):
        with pytest.raises(FtpinError, match="work must be a number >= 0"):
            step(bad)


def test_progress_meter_takes_a_callback_or_the_bar() -> None:
    seen: list[Progress] = []
    with progress_meter(seen.append, "x", total=2, unit="start") as meter:
        meter.advance()
    assert [(p.done, p.fraction) for p in seen] == [(1, 0.5), (1, 1.0)] and seen[0].unit == "start"
    for quiet in (None, False):  # stderr is not a terminal under pytest: no bar
        with progress_meter(quiet, "x", total=2) as meter:
            assert meter.callback is None
            meter.advance(2)
    with pytest.raises(FtpinError, match="progress must be True, False, None or a callable"):
        with progress_meter("yes", "x"):  # type: ignore[arg-type]
            pass


def test_the_bar_draws_the_share_counts_and_time_left(monkeypatch) -> None:
    err = io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    with ProgressBar("sample r3", show=True) as bar:
        bar.bar.delay = 0  # draw at once
        bar(Progress(2500, 10_000, 0.25, 65.0, 195.0, "config", "best 3.5"))
        assert bar.bar.n == 25
        text = str(bar.bar)
        bar(Progress(2000, 10_000, 0.25, 66.0, 200.0, "config"))  # never backwards
        assert bar.bar.n == 25
    assert "sample r3:  25%" in text and "|, 2.50k/10.0k config, " in text
    assert "01:05" in text and "~03:15 left" in text and "best 3.5" in text
    with ProgressBar("x") as off:  # not a terminal
        assert off.bar.disable
        off(Progress(1, 2, 0.5, 1.0, 1.0))
