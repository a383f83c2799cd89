"""The exceptions (ftpin.errors): one root, and lookup errors that are ``KeyError`` too.

Independent source: Python's own ``KeyError``, whose ``str`` quotes its argument.
"""

from __future__ import annotations

import pytest

from ftpin.analysis.report import NotAnalysedError
from ftpin.errors import (
    FtpinError,
    FtpinKeyError,
    UnknownFrameError,
    UnknownJointError,
    UnknownRobotError,
    short_list,
)


@pytest.mark.parametrize(
    ("error", "message"),
    [
        (UnknownFrameError("tool", ["base", "flange"]), "unknown frame 'tool'; frames in"),
        (UnknownJointError("j9", ["j1", "j2"]), "unknown arm joint 'j9'; the arm's joints"),
        (UnknownRobotError("r2d2", ["ur5"]), "unknown robot 'r2d2': not a URDF file"),
        (NotAnalysedError("computed f in [1]"), "computed f in [1]"),
    ],
)
def test_lookup_errors_are_key_errors_with_unquoted_messages(error, message):
    assert isinstance(error, FtpinKeyError) and isinstance(error, FtpinError)
    assert isinstance(error, KeyError)
    assert str(error).startswith(message)
    assert str(KeyError(error.args[0])) == repr(error.args[0])  # what KeyError prints
    with pytest.raises(KeyError):
        raise error


def test_available_names_are_listed_and_a_long_list_is_cut():
    e = UnknownJointError("x", [f"j{i}" for i in range(50)])
    assert e.name == "x" and len(e.available) == 50
    assert str(e).endswith("j39, ... (10 more)")
    assert str(UnknownFrameError("x", [])).endswith("frames in this model: (none)")
    assert str(FtpinKeyError()) == ""


def test_short_list_names_the_first_and_counts_the_rest():
    names = [f"l{i}" for i in range(25)]
    assert short_list(names) == ", ".join(names[:20]) + ", ... (5 more)"
    assert short_list(names, 25) == ", ".join(names)
    assert short_list(iter(["a", "b"]), 1) == "a, ... (1 more)"
    assert short_list([]) == ""
