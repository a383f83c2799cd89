"""What makes a run repeat bit for bit wherever its chunks run: the random stream of each
chunk comes from the caller's seed, never from the worker, and a multi-start search picks
its winner by a rule that rounding in another process cannot change."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ftpin.checks import check_int
from ftpin.execution.errors import ExecutionError
from ftpin.limits import MAX_TASKS, limit_error

__all__ = ["best_starts", "check_task_count", "draw_seed", "spawn_seeds"]


def draw_seed(seed: int | None) -> int:
    """``seed`` checked, or fresh entropy when it is ``None`` (returned, so it can be reported
    and the run repeated).

    Raises:
        ExecutionError: ``seed`` is not a non-negative integer or ``None``.
    """
    if seed is None:
        return int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ExecutionError(f"seed must be a non-negative integer or None; got {seed!r}")
    return int(seed)


def spawn_seeds(seed: int | None, n: int) -> list[np.random.SeedSequence]:
    """``n`` independent random streams for ``n`` chunks: ``SeedSequence(seed).spawn(n)``.

    Chunk ``i`` draws from ``numpy.random.default_rng(children[i])``, wherever it runs. With
    ``seed=None`` one seed is drawn; every child carries it as ``child.entropy`` (report it
    to repeat the run).

    Raises:
        ExecutionError: A bad ``seed`` or ``n`` (a negative or non-integer count).
        LimitError: ``n`` over :data:`ftpin.limits.MAX_TASKS`.
    """
    n = check_int(n, "number of random streams", 0, error=ExecutionError)
    check_task_count(n)
    return np.random.SeedSequence(draw_seed(seed)).spawn(n)


def check_task_count(n: int) -> None:
    """Refuse ``n`` chunks over :data:`ftpin.limits.MAX_TASKS` (a LimitError)."""
    if n > MAX_TASKS:
        raise limit_error("number of chunks", n, "MAX_TASKS", hint="use larger chunks")


def best_starts(values: Sequence[float], k: int = 1, *, rtol: float) -> list[int]:
    """The ``k`` best of ``values`` (one per start, in start order), best first, with ties
    resolved by position: the one rule by which a multi-start search picks its winner.

    Each pick is the first remaining index whose value is within ``rtol`` of the best
    remaining one, ``v >= best - rtol * |best|``. The same start evaluated in another process
    can round its last bits differently (another BLAS, another thread layout), so a plain
    argmax could pick a different winner on Dask than in-process; with the tolerance it
    cannot.

    Args:
        values: One measure per start, in start order (larger is better).
        k: How many to pick (at most ``len(values)``).
        rtol: Relative tolerance of a tie [1].
    """
    left = list(range(len(values)))
    out: list[int] = []
    while left and len(out) < k:
        top = max(values[i] for i in left)
        pick = next(i for i in left if values[i] >= top - rtol * abs(top))
        out.append(pick)
        left.remove(pick)
    return out
