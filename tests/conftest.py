"""Shared fixtures: the dissertation's figures (copied into tests/data), the Panda, the
primitive-geometry chain of the viz tests, and Python's default Ctrl-C handler."""

from __future__ import annotations

import json
import signal
import warnings
from pathlib import Path

import pytest
from viz_helpers import chain_urdf

import ftpin

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def dissertation() -> dict:
    """Figures transcribed from the dissertation (tests/data/dissertation_figures.json)."""
    with open(DATA / "dissertation_figures.json") as fh:
        return json.load(fh)


@pytest.fixture(scope="module")
def panda() -> ftpin.Arm:
    """The Franka Panda from example-robot-data, one per test module."""
    return ftpin.Arm.from_example("panda")


@pytest.fixture(scope="module")
def chain() -> ftpin.Arm:
    """The 8R primitive-geometry chain of tests/viz_helpers.py (tip frame ``tool``)."""
    return ftpin.Arm.from_urdf(chain_urdf(), tip="tool")


@pytest.fixture
def default_sigint():  # type: ignore[no-untyped-def]
    """Python's default Ctrl-C handler for the test (what a user's process has), whatever an
    earlier test or plugin left installed; a warning names it, to find who left it."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    if before is not signal.default_int_handler:
        warnings.warn(f"SIGINT handler before this test: {before!r}", stacklevel=1)
    yield
    signal.signal(signal.SIGINT, before)
