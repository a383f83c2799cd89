"""The ``ftpin design`` group (ftpin/cli/design.py): bad input in every subcommand."""

from __future__ import annotations

import pytest

from ftpin.cli.main import main


@pytest.mark.parametrize(
    "argv",
    [
        ["design", "equal-ft", "--m", "0"],
        ["design", "equal-ft", "--m", "3", "--n", "3"],
        ["design", "equal-ft", "--m", "3", "--n", "6", "-f", "4"],
        ["design", "equal-ft", "--m", "3", "--kind", "elbow"],
        ["design", "wrist", "--beta", "0"],
        ["design", "optimize", "--m", "2", "--n", "2"],
        ["design", "family", "missing.json"],
    ],
)
def test_bad_input_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("ftpin: error:") and "Traceback" not in err
