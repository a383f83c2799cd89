"""The report of an analysis (ftpin.analysis.report), of one configuration and of a batch:
lookups, indexing, JSON and the printed text.

Independent sources: the values the report was built from (written here by hand), JSON's own
rules (no NaN), brute force over the failure sets, and the planar 3R's fault intolerance at
(0, 30, -60) deg (6.15).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import ftpin
from ftpin.analysis import batch_statistics
from ftpin.analysis.errors import NotAnalysedError, ScenarioNotAnalysedError
from ftpin.analysis.report import (
    FailureResult,
    Report,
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
        worst_case={
            1: WorstCaseResult(
                1,
                0.5,
                np.array([0]),
                0.57735,
                ("a", "b", "c"),
                np.array([0.5, 0.8, 0.9]),
                np.array([[0], [1], [2]]),
            )
        },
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
    assert r.worst_case[1].attaining == (("a",),) and r.shape == ()
    with pytest.raises(TypeError, match=r"shape is \(\)"):
        len(r)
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
    text = str(small_report())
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
    assert "SINGULAR" in str(small_report(singular=True))
    assert "worst case over all locked sets" in rep.summary() and "joint3 " not in rep.summary()


# --------------------------------------------------------------------------- batches
@pytest.fixture(scope="module")
def batch(panda) -> Report:
    return ftpin.analyze(panda, panda.sample(6, seed=3), task="position", failures=2)


def test_rows_are_the_single_configuration_results(panda, batch):
    for k in (0, 5, -1):
        single = ftpin.analyze(panda, batch.q[k], task="position", failures=2)
        for fr in single.failures:
            row = batch.failure(fr.locked, fr.free)[k]
            for name in ("relative_manipulability", "dynamic_locked", "dynamic_free"):
                a, b = getattr(row, name), getattr(fr, name)
                assert (a is None) == (b is None)
                if a is not None:
                    assert a == b  # the same computation
        for f, wc in single.worst_case.items():
            assert batch.worst_case[f][k].joints == wc.joints == batch[k].worst_case[f].joints
            assert batch.worst_case[f].joints[k] == wc.joints  # the same kind of object
            assert batch.worst_case[f].attaining[k] == wc.attaining


def test_worst_case_is_the_brute_force_minimum(batch):
    for f, wc in batch.worst_case.items():
        every = np.stack(
            [
                fr.relative_manipulability
                for fr in batch.failures
                if len(fr.locked) == f and not fr.free
            ],
            axis=1,
        )
        np.testing.assert_array_equal(wc.relative_manipulability, every.min(axis=1))
        np.testing.assert_array_equal(wc.all_values, every)
        assert wc.sets.shape == (every.shape[1], f)


def test_json_keys_and_values(panda, batch):
    d = batch.to_dict()
    single = ftpin.analyze(panda, batch.q[0], task="position", failures=2).to_dict()
    assert set(d) == (set(single) - {"jacobian", "inertia"}) | {"count"}
    assert d["count"] == len(batch) == 6 and batch.redundancy == 4
    json.dumps(d, allow_nan=False)  # nan/inf became null
    assert d["worst_case"]["1"]["relative_manipulability"] == pytest.approx(
        batch.worst_case[1].relative_manipulability.tolist()
    )


def test_statistics_of_the_batch(batch):
    st = batch.statistics()
    assert st.to_dict() == batch_statistics(batch).to_dict()
    assert st.count == 6
    assert st.indices["manipulability"].min == pytest.approx(batch.manipulability.min())
    assert "worst_relative:2" in batch.summary()


def test_errors_name_what_was_analysed(batch):
    with pytest.raises(ScenarioNotAnalysedError, match="size 1, 2") as err:
        batch.failure(locked=["panda_joint1", "panda_joint2", "panda_joint3"])
    assert isinstance(err.value, KeyError) and isinstance(err.value, FtpinError)
    with pytest.raises(ScenarioNotAnalysedError, match=r"free=\['nope'\]"):
        batch.failure(free=["nope"])
    with pytest.raises(NotAnalysedError, match=r"f in \[1, 2\]"):
        batch.worst_case[99]
    with pytest.raises(KeyError):
        batch.worst_case["1"]  # type: ignore[index]
    for bad in (6, -7, 1.0, True):
        with pytest.raises(IndexError, match="out of range for a batch of 6"):
            batch[bad]  # type: ignore[index]
    assert batch.failure(["panda_joint2", "panda_joint1"]).locked == (
        "panda_joint1",
        "panda_joint2",
    )
