"""Shared fixtures: the seed's figures (copied into tests/data) and small URDF builders."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def seed() -> dict:
    """Figures transcribed from the seed dissertation (tests/data/seed_figures.json)."""
    with open(DATA / "seed_figures.json") as fh:
        return json.load(fh)
