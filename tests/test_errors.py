"""ftpin.errors: one root, subclasses that carry what was wrong and what would be valid."""

from __future__ import annotations

import inspect

import pinocchio as pin
import pytest

import ftpin
import ftpin.errors as errors
from ftpin.analysis.report import NotAnalysedError
from ftpin.errors import (
    FtpinError,
    FtpinKeyError,
    UnknownFrameError,
    UnknownJointError,
    UnknownRobotError,
    short_list,
)


def test_every_error_has_the_one_root_and_a_builtin_type():
    classes = [
        c for _, c in inspect.getmembers(errors, inspect.isclass) if c.__module__ == errors.__name__
    ]
    raised = [c for c in classes if issubclass(c, Exception) and not issubclass(c, Warning)]
    assert errors.FtpinError in raised and len(raised) >= 10
    for c in raised:
        assert issubclass(c, errors.FtpinError), c
        if c is not errors.FtpinError:  # callers may also catch the built-in kind
            assert any(b in c.__mro__ for b in (ValueError, KeyError, FileExistsError)), c
    assert issubclass(errors.FtpinWarning, UserWarning)


def test_unknown_frame_lists_the_frames_of_the_model():
    arm = ftpin.Arm.from_example("planar3r")
    with pytest.raises(errors.UnknownFrameError) as info:
        ftpin.Arm.from_urdf(ftpin.robots.planar_3r_urdf(), tip="no_such_frame")
    e = info.value
    full = pin.buildModelFromXML(ftpin.robots.planar_3r_urdf())  # an independent listing
    assert e.name == "no_such_frame" and set(e.available) >= {f.name for f in full.frames} - {
        "universe"
    }
    assert "tool" in e.available and "tool" in str(e) and not str(e).startswith("'")
    assert isinstance(e, KeyError) and arm.n == 3


def test_unknown_joint_lists_the_arm_joints():
    arm = ftpin.Arm.from_example("planar3r")
    with pytest.raises(errors.UnknownJointError) as info:
        arm.joint_index("elbow")
    assert info.value.available == arm.joint_names == ("joint1", "joint2", "joint3")
    assert "'elbow'" in str(info.value) and "joint1, joint2, joint3" in str(info.value)


def test_long_listings_are_shortened():
    e = errors.UnknownRobotError("x", [f"r{i}" for i in range(45)])
    assert "r39" in str(e) and "r40" not in str(e) and "(5 more)" in str(e)
    assert len(e.available) == 45


def test_urdf_error_names_source_element_and_line():
    e = errors.UrdfError("mass must be > 0", source="arm.urdf", element="link 'l1'", line=7)
    assert str(e) == "arm.urdf:7: link 'l1': mass must be > 0"
    assert (e.source, e.element, e.line, e.reason) == (
        "arm.urdf",
        "link 'l1'",
        7,
        "mass must be > 0",
    )
    assert str(errors.UrdfError("empty")) == "<string>: empty"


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


def _error_classes() -> dict[str, type]:
    """Every public exception and warning class defined in a module of ftpin, by qualified name
    (a ``_private`` one is a signal inside its module that never reaches a caller)."""
    import importlib
    import pkgutil

    found: dict[str, type] = {}
    names = [m.name for m in pkgutil.walk_packages(ftpin.__path__, prefix="ftpin.")]
    for name in ["ftpin", *names]:
        if name == "ftpin.__main__":
            continue
        module = importlib.import_module(name)
        for _, c in inspect.getmembers(module, inspect.isclass):
            if c.__module__ == name and issubclass(c, BaseException) and c.__name__[0] != "_":
                found[f"{name}.{c.__name__}"] = c
    return found


# Raised and caught inside one reader, never by a caller: the xacro reader turns every
# ExpressionError into a UrdfError naming the file (tests/test_xacro.py).
INTERNAL = {"ftpin.io.expressions.ExpressionError"}


def test_every_error_class_is_exported_from_ftpin_and_derives_from_the_root():
    """Every exception class defined anywhere in ftpin derives from FtpinError (every warning
    from FtpinWarning) and is ftpin.<its name>, listed in ftpin.__all__ (but the one signal
    the xacro reader keeps to itself)."""
    classes = {k: c for k, c in _error_classes().items() if k not in INTERNAL}
    assert INTERNAL <= set(_error_classes())
    assert len(classes) >= 30
    for where, c in classes.items():
        root = errors.FtpinWarning if issubclass(c, Warning) else errors.FtpinError
        assert issubclass(c, root), f"{where} does not derive from {root.__name__}"
        assert c.__name__ in ftpin.__all__, f"{where} is not in ftpin.__all__"
        assert getattr(ftpin, c.__name__) is c, f"ftpin.{c.__name__} is not {where}"
    assert ftpin.LimitError is ftpin.limits.LimitError
    assert issubclass(ftpin.ExecutionError, RuntimeError)


def test_no_two_error_classes_have_near_identical_names():
    """No two error class names one letter apart (LimitError and LimitsError were two)."""

    def one_apart(a: str, b: str) -> bool:
        if len(a) > len(b):
            a, b = b, a
        return len(b) == len(a) + 1 and any(b[:i] + b[i + 1 :] == a for i in range(len(b)))

    names = sorted({c.__name__ for c in _error_classes().values()})
    close = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :] if one_apart(a, b)]
    assert close == []
