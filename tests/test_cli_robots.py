"""``ftpin robots`` (ftpin/cli/robots.py)."""

from __future__ import annotations

import json

from cli_helpers import run


def test_robots_lists_panda(capsys):
    code, out, _ = run(capsys, "robots", "--json")
    assert code == 0
    names = [r["name"] for r in json.loads(out)]
    assert "panda" in names and all(r["installed"] for r in json.loads(out))
