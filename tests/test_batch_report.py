"""Batch results (ftpin.analysis.batch_report): each row is the single-configuration result.

Independent sources: ftpin.analyze at each configuration, brute force over the failure sets,
and the keys of Report.to_dict.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import ftpin
from ftpin.analysis import BatchReport, batch_statistics
from ftpin.analysis.report import NotAnalysedError, ScenarioNotAnalysedError
from ftpin.errors import FtpinError


@pytest.fixture(scope="module")
def batch(panda) -> BatchReport:
    return ftpin.analyze(panda, panda.sample(6, seed=3), task="position", failures=2)


def test_rows_are_the_single_configuration_results(panda, batch):
    for k in (0, 5, -1):
        single = ftpin.analyze(panda, batch.q[k], task="position", failures=2)
        for fr in single.failures:
            row = batch.failure(fr.locked, fr.free).row(k % 6)
            for name in ("relative_manipulability", "dynamic_locked", "dynamic_free"):
                a, b = getattr(row, name), getattr(fr, name)
                assert (a is None) == (b is None)
                if a is not None:
                    assert a == pytest.approx(b, rel=1e-8, abs=1e-14)
        for f, wc in single.worst_case.items():
            assert batch.worst_case[f].row(k % 6).joints == wc.joints
            assert batch.worst_case[f].joints(k % 6) == wc.joints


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
