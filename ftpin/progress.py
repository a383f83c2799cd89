"""Progress bars of long computations: on a terminal only, and only after a second.

One bar for everything ftpin runs in chunks: the batched analysis, the sample statistics and
maps, and :meth:`ftpin.execution.Execution.map` over chunks in this process or on Dask
workers.
"""

from __future__ import annotations

import sys
from typing import Any

from tqdm import tqdm

__all__ = ["progress_bar"]


def progress_bar(
    total: int | None, *, desc: str, progress: bool | None = None, unit: str = "config"
) -> Any:
    """A tqdm bar on stderr that appears only after 1 s and only on a terminal.

    Args:
        total: Number of items (``None``: not known ahead).
        desc: Label.
        progress: ``False`` disables it; ``None`` (default) shows it when stderr is a tty;
            ``True`` shows it even when stderr is not a tty.
        unit: What an item is (e.g. ``"config"``, ``"chunk"``).
    """
    disable = (not sys.stderr.isatty()) if progress is None else not progress
    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        unit_scale=True,
        delay=1.0,
        disable=disable,
        file=sys.stderr,
        leave=False,
    )
