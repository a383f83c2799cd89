"""The report of one analysis (ftpin.analysis.report): lookups, JSON and the printed table.

Independent sources: the values the report was built from (written here by hand), JSON's own
rules (no NaN), and the planar 3R's fault intolerance at (0, 30, -60) deg (6.15).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import ftpin
from ftpin.analysis.report import (
    FailureResult,
    NotAnalysedError,
    Report,
    ScenarioNotAnalysedError,
    WorstCaseMap,
    WorstCaseResult,
    find_failure,
    jsonable,
)
from ftpin.errors import FtpinError


def small_report(**kw) -> Report:
    fr = FailureResult(locked=("a",), relative_manipulability=0.5, fault_intolerant=False)
    free = FailureResult(locked=(), free=("b",), dynamic_free=0.0, fault_intolerant=True)
    base = dict(
        robot="toy",
        tip="tool",
        task="vx,vy",
        task_rows=("vx", "vy"),
        joints=("a", "b", "c"),
        q=np.array([0.0, math.pi / 2, 0.25]),
        m=2,
        n=3,
        jacobian=np.eye(2, 3),
        inertia=None,
        manipulability=1.0,
        min_singular_value=1.0,
        condition_number=float("inf"),
        dynamic_manipulability=None,
        singular=False,
        failures=(fr, free),
        worst_case={1: WorstCaseResult(1, ("a",), 0.5, 0.57735, (("a",),))},
        joint_types=("revolute", "continuous", "prismatic"),
    )
    base.update(kw)
    return Report(**base)


def test_lookups():
    r = small_report()
    assert r.failure(["a"]).relative_manipulability == 0.5
    assert r.failure(free=("b",)).fault_intolerant is True
    assert r.redundancy == 1 and isinstance(r.worst_case, WorstCaseMap)
    assert r.worst_case[1].joints == ("a",) and list(r.worst_case) == [1]
    with pytest.raises(ScenarioNotAnalysedError, match=r"locked=\[\] free=\['nope'\]") as e:
        r.failure(free=["nope"])
    assert isinstance(e.value, KeyError) and isinstance(e.value, FtpinError)
    assert "'" not in str(e.value)[:1]  # a message, not a quoted key
    for bad in (99, 0, "1", None):
        with pytest.raises(NotAnalysedError, match=r"computed f in \[1\]"):
            r.worst_case[bad]  # type: ignore[index]
    assert r.worst_case.get(99) is None  # Mapping.get still works


def test_find_failure_order_insensitive_then_the_scenario():
    ab = FailureResult(locked=("a", "b"), free=("c",), relative_manipulability=0.25)
    named = FailureResult(locked=("c",), free=("a",), relative_manipulability=0.75)
    assert find_failure([ab], named, ["b", "a"], ["c"]) is ab
    assert find_failure((x for x in [ab]), named, iter(["c"]), ("a",)) is named
    with pytest.raises(ScenarioNotAnalysedError, match=r"locked=\['a'\] free=\[\]") as e:
        find_failure([ab], None, iter(["a"]), ())
    assert "holds failure sets of size 3 (" in str(e.value)  # no scenario to name


def test_json():
    d = small_report().to_dict()
    text = json.dumps(d, allow_nan=False)  # inf became null
    back = json.loads(text)
    assert back["condition_number"] is None and back["q"][2] == 0.25
    assert back["units"]["q"] == ["rad", "rad", "m"]
    assert back["units"]["manipulability"] == "mixed"  # both joint types, r = 1
    assert back["failures"][0] == {
        "locked": ["a"],
        "free": [],
        "relative_manipulability": 0.5,
        "fault_intolerant": False,
    }
    assert jsonable(np.array([1.0, np.nan])) == [1.0, None]
    assert jsonable({np.int64(2): np.bool_(True)}) == {"2": True}
    assert jsonable((np.float32(0.5), float("-inf"))) == [0.5, None]


def test_text_table():
    text = small_report().to_text()
    assert "q [deg; m for prismatic]: a=0  b=90  c=0.25 m" in text
    assert "condition number            inf [mixed]" in text
    assert "dynamic manipulability d    -" in text
    r3 = ftpin.Arm.from_example("planar3r")
    rep = ftpin.analyze(r3, np.radians([0, 30, -60]))
    out = str(rep)
    assert "q [deg]: joint1=0  joint2=30  joint3=-60" in out
    assert f"manipulability w            {rep.manipulability:.6g} [m^2]" in out
    assert "[kg^-2 m^-2]" in out
    # joint 3 locked is fault intolerant there (6.15): marked with "!"
    assert any(line.startswith("! joint3") for line in out.splitlines())
    assert "SINGULAR" in small_report(singular=True).to_text()
