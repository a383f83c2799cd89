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
        total: Work known so far (it may grow), or ``None`` when not known [``unit``].
        fraction: Share done in [0, 1], never decreasing within a run (the running maximum
            of ``done / total``), or ``None`` without a total [1].
        elapsed: Time since the run started [s].
        eta: Estimated time left for the work known, ``elapsed (total - done) / done``, or
            ``None`` before anything is done or without a total [s].
        unit: What the work is counted in (``"config"``, ``"sample"``, ``"start"``, ...).
        note: What the run says about itself so far (e.g. the best value of a search).
    """

    done: float
    total: float | None
    fraction: float | None
    elapsed: float
    eta: float | None
    unit: str = "chunk"
    note: str = ""


ProgressCallback = Callable[[Progress], None]
"""What every ``progress=`` of ftpin accepts besides ``True`` / ``False`` / ``None``: it is
called with a :class:`Progress` after each step of the run (from the calling thread)."""


class ProgressMeter:
    """Counts a run's work and reports it to a callback as :class:`Progress` values.

    Args:
        callback: Receives every report; ``None`` counts silently.
        total: Work known at the start (``None``: not known; :meth:`add` makes it known).
        unit: What the work is counted in.
        clock: Seconds of a monotonic clock (for tests).
    """

    def __init__(
        self,
        callback: ProgressCallback | None,
        total: float | None = None,
        *,
        unit: str = "chunk",
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if total is not None and not total >= 0:
            raise FtpinError(f"progress total must be >= 0 or None; got {total!r}")
        self.callback = callback
        self.unit = unit
        self._clock = clock
        self._start = clock()
        self._done = 0.0
        self._total = None if total is None else float(total)
        self._fraction = 0.0
        self._note = ""

    def add(self, work: float) -> None:
        """``work`` more is known (a round drawn): the total grows, the fraction stalls."""
        if not work >= 0:
            raise FtpinError(f"added work must be >= 0; got {work!r}")
        self._total = (self._total or 0.0) + float(work)
        self._report()

    def advance(self, work: float = 1, *, note: str | None = None) -> None:
        """``work`` more is done; ``note`` (if given) replaces what the run says about itself."""
        if not work >= 0:
            raise FtpinError(f"work done must be >= 0; got {work!r}")
        self._done += float(work)
        if note is not None:
            self._note = note
        self._report()

    def finish(self) -> None:
        """The run is over: work added and then not needed (a round drawn ahead and
        cancelled) leaves the total, and a last report says 100 %."""
        if self._total is not None:
            self._total = self._done
            self._fraction = 1.0
        self._report()

    def snapshot(self) -> Progress:
        """The progress now."""
        elapsed = self._clock() - self._start
        total, done = self._total, self._done
        if total is None:
            return Progress(done, None, None, elapsed, None, self.unit, self._note)
        if total > 0:
            self._fraction = max(self._fraction, min(done / total, 1.0))
        left = max(total - done, 0.0)
        eta = elapsed * left / done if done > 0 else None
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
        fmt = "{desc}: {percentage:3.0f}%|{bar}|{postfix}"
        self.bar = tqdm(
            total=100,
            desc=label,
            bar_format=fmt,
            delay=1.0,
            disable=disable,
            file=sys.stderr,
            leave=False,
        )
        self._unknown = False

    @property
    def shown(self) -> bool:
        """Whether the bar draws at all (it may still wait for its first second)."""
        return not self.bar.disable

    def __call__(self, p: Progress) -> None:
        """Draw ``p``: the share done, the counts, the time so far and left."""
        if self.bar.disable:
            return
        count = tqdm.format_sizeof(p.done)
        if p.total is not None:
            count += f"/{tqdm.format_sizeof(p.total)}"
        text = f"{count} {p.unit}, {tqdm.format_interval(p.elapsed)}"
        if p.eta is not None:
            text += f", ~{tqdm.format_interval(p.eta)} left"
        if p.note:
            text += f"; {p.note}"
        self.bar.set_postfix_str(text, refresh=False)
        if p.fraction is None:
            if not self._unknown:  # no total: a counter, without a percentage
                self._unknown = True
                self.bar.bar_format = "{desc}{postfix}"
            self.bar.update(0)
            self.bar.refresh()
            return
        step = 100 * p.fraction - self.bar.n
        if step > 0:
            self.bar.update(step)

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
    total: float | None = None,
    unit: str = "chunk",
) -> Iterator[ProgressMeter]:
    """The meter of one run, from what a caller passed as ``progress=``.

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
    if progress is None or isinstance(progress, bool):
        with ProgressBar(label, show=progress) as bar:
            meter = ProgressMeter(bar if bar.shown else None, total, unit=unit)
            yield meter
            meter.finish()
    elif callable(progress):
        meter = ProgressMeter(progress, total, unit=unit)
        yield meter
        meter.finish()
    else:
        raise FtpinError(
            f"progress must be True, False, None or a callable taking a Progress; got {progress!r}"
        )
