"""Progress of long computations: one value type, one callback type, one terminal bar.

Everything ftpin runs in chunks (sample statistics, maps, workspaces, optimiser starts, the
batched analysis) reports its progress the same way: a :class:`ProgressMeter` counts the work
done and the work known, and hands a frozen :class:`Progress` to a
:data:`ProgressCallback` after each step. :class:`ProgressBar` is the callback that draws the
bar on a terminal; a caller may pass any other callable (a GUI, a log, a test).

Work can be added while a run goes on (the sampled workspace draws a new round of samples
only when the last one has not settled), so the known total grows. The meter's
:attr:`Progress.fraction` is the running maximum of done / total: it never goes back, and
stalls while newly added work catches up.
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from tqdm import tqdm

from ftpin.errors import FtpinError

__all__ = [
    "Progress",
    "ProgressBar",
    "ProgressCallback",
    "ProgressMeter",
    "progress_meter",
]


@dataclass(frozen=True)
class Progress:
    """One report of a run's progress.

    Attributes:
        done: Work done so far [``unit``].
        total: Work known so far; it may grow as the run goes on [``unit``].
        fraction: Share done in [0, 1], never decreasing within a run: the running maximum
            of ``done / total`` [1].
        elapsed: Time since the run started [s].
        eta: Estimated time left for the work known, ``elapsed (total - done) / done``;
            ``None`` before anything is done [s].
        unit: What the work is counted in (``"config"``, ``"sample"``, ``"start"``, ...).
        note: What the run says about itself so far (e.g. the best value of a search).
    """

    done: float
    total: float
    fraction: float
    elapsed: float
    eta: float | None
    unit: str = "chunk"
    note: str = ""


ProgressCallback = Callable[[Progress], None]
"""What every ``progress=`` of ftpin accepts besides ``True`` / ``False`` / ``None``: it is
called with a :class:`Progress` after each step of the run (from the calling thread)."""


def _work(value: float) -> float:
    if not value >= 0:
        raise FtpinError(f"work must be a number >= 0; got {value!r}")
    return float(value)


class ProgressMeter:
    """Counts a run's work and reports it to a callback as :class:`Progress` values.

    Args:
        callback: Receives every report; ``None`` counts silently.
        total: Work known at the start (:meth:`add` adds more).
        unit: What the work is counted in.
        clock: Seconds of a monotonic clock (for tests).
    """

    def __init__(
        self,
        callback: ProgressCallback | None,
        total: float = 0,
        *,
        unit: str = "chunk",
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.callback = callback
        self.unit = unit
        self._clock = clock
        self._start = clock()
        self._done, self._total, self._fraction = 0.0, _work(total), 0.0
        self._note = ""

    def add(self, work: float) -> None:
        """``work`` more is known (a round drawn): the total grows, the fraction stalls."""
        self._total += _work(work)
        self._report()

    def advance(self, work: float = 1, *, note: str | None = None) -> None:
        """``work`` more is done; ``note`` (if given) replaces what the run says about itself."""
        self._done += _work(work)
        self._note = self._note if note is None else note
        self._report()

    def finish(self) -> None:
        """The run is over: work added and then not needed (a round drawn ahead and
        cancelled) leaves the total, and a last report says 100 %."""
        self._total, self._fraction = self._done, 1.0
        self._report()

    def snapshot(self) -> Progress:
        """The progress now."""
        elapsed, done, total = self._clock() - self._start, self._done, self._total
        if total > 0:
            self._fraction = max(self._fraction, min(done / total, 1.0))
        eta = elapsed * max(total - done, 0.0) / done if done > 0 else None
        return Progress(done, total, self._fraction, elapsed, eta, self.unit, self._note)

    def _report(self) -> None:
        if self.callback is not None:
            self.callback(self.snapshot())


class ProgressBar:
    """The terminal bar: a :data:`ProgressCallback` drawing on stderr with tqdm.

    It appears only after 1 s, and only on a terminal unless ``show=True``. Close it (or use
    it as a context manager) to take it off the terminal.

    Args:
        label: Text before the bar.
        show: ``False`` never, ``None`` on a terminal (stderr a tty), ``True`` always.
    """

    def __init__(self, label: str, *, show: bool | None = None) -> None:
        disable = (not sys.stderr.isatty()) if show is None else not show
        fmt = "{desc}: {percentage:3.0f}%|{bar}|{postfix}"  # tqdm writes to stderr
        self.bar = tqdm(
            total=100, desc=label, bar_format=fmt, delay=1.0, disable=disable, leave=False
        )

    def __call__(self, p: Progress) -> None:
        """Draw ``p``: the share done, the counts, the time so far and left."""
        if self.bar.disable:
            return
        size, time_of = tqdm.format_sizeof, tqdm.format_interval
        text = f"{size(p.done)}/{size(p.total)} {p.unit}, {time_of(p.elapsed)}"
        text += "" if p.eta is None else f", ~{time_of(p.eta)} left"
        self.bar.set_postfix_str(text + (f"; {p.note}" if p.note else ""), refresh=False)
        self.bar.update(max(100 * p.fraction - self.bar.n, 0))

    def close(self) -> None:
        """Take the bar off the terminal."""
        self.bar.close()

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@contextlib.contextmanager
def progress_meter(
    progress: bool | ProgressCallback | None,
    label: str,
    *,
    total: float = 0,
    unit: str = "chunk",
) -> Iterator[ProgressMeter]:
    """The meter of one run, from what a caller passed as ``progress=``; it reports 100 % when
    the block ends without an error.

    Args:
        progress: A :data:`ProgressCallback`; or the terminal bar (:class:`ProgressBar`,
            closed when the block ends): ``None`` on a terminal, ``True`` always, ``False``
            never (the meter then counts silently).
        label: The bar's label.
        total: Work known at the start.
        unit: What the work is counted in.

    Raises:
        FtpinError: ``progress`` is neither a bool, ``None`` nor callable.
    """
    if progress is not None and not isinstance(progress, bool) and not callable(progress):
        raise FtpinError(
            f"progress must be True, False, None or a callable taking a Progress; got {progress!r}"
        )
    with contextlib.ExitStack() as stack:
        if progress is None or isinstance(progress, bool):
            bar = stack.enter_context(ProgressBar(label, show=progress))
            progress = None if bar.bar.disable else bar
        meter = ProgressMeter(progress, total, unit=unit)
        yield meter
        meter.finish()
