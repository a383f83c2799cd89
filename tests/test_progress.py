"""Progress bars (ftpin.progress): shown only on a terminal unless asked for."""

from __future__ import annotations

import io

from ftpin.progress import progress_bar


def test_progress_bar_is_off_without_a_terminal():
    with progress_bar(5, desc="x") as bar:  # stderr is not a terminal under pytest
        assert bar.disable
    with progress_bar(5, desc="x", progress=False) as bar:
        assert bar.disable


def test_progress_bar_forced_on_counts_and_labels(monkeypatch):
    err = io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    with progress_bar(4, desc="sample r3", progress=True, unit="cell") as bar:
        assert not bar.disable
        bar.update(3)
        assert bar.n == 3 and bar.total == 4 and bar.unit == "cell"
        assert bar.desc.startswith("sample r3")
