"""Probability of task completion: identities of the sum over failure sets."""

from __future__ import annotations

import numpy as np
import pytest

import ftpin
from ftpin.workspace import (
    ProbabilityError,
    completion_probability,
    failure_probabilities,
    failure_tolerant_workspace,
)

LIMITS = {"joint1": (-0.38, 0.38), "joint2": (-1.8, 1.35), "joint3": (-1.83, -1.16)}


@pytest.fixture(scope="module")
def ftw() -> object:
    arm = ftpin.Arm.from_example("planar3r")
    return failure_tolerant_workspace(arm, LIMITS, resolution=0.05, progress=False)


def test_probability_on_the_ftw_is_that_of_at_most_one_failure(ftw) -> None:  # type: ignore[no-untyped-def]
    p = np.array([0.1, 0.2, 0.05])
    cm = completion_probability(ftw, p)
    none = np.prod(1 - p)
    one = sum(p[i] * np.prod(np.delete(1 - p, i)) for i in range(3))
    on_ftw = cm.probability[ftw.ftw]
    np.testing.assert_allclose(on_ftw, none + one, rtol=1e-12)
    inside = cm.probability[ftw.w]
    assert np.all(inside >= none - 1e-15) and np.all(inside <= none + one + 1e-15)
    assert np.all(np.isnan(cm.probability[~ftw.w]))


def test_probability_brute_force_over_failure_outcomes(ftw) -> None:  # type: ignore[no-untyped-def]
    # enumerate all 2^3 outcomes (which joints fail): completed iff at most one failure and
    # the point tolerates it
    p = np.array([0.3, 0.1, 0.25])
    cm = completion_probability(ftw, p)
    names = ftw.artificial.joint_names
    expected = np.zeros(ftw.w.shape)
    for mask in range(8):
        failed = [k for k in range(3) if mask >> k & 1]
        prob = np.prod([p[k] if k in failed else 1 - p[k] for k in range(3)])
        if not failed:
            ok = ftw.w
        elif len(failed) == 1:
            ok = ftw.tolerant[(names[failed[0]],)]
        else:
            continue
        expected[ok] += prob
    np.testing.assert_allclose(cm.probability[ftw.w], expected[ftw.w], rtol=1e-12)


def test_no_failures_means_certain_completion(ftw) -> None:  # type: ignore[no-untyped-def]
    cm = completion_probability(ftw, 0.0)
    assert cm.minimum == 1.0 and cm.mean == 1.0


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan"), "x"])
def test_probabilities_outside_the_unit_interval_are_refused(bad: object) -> None:
    with pytest.raises(ProbabilityError, match=r"\[0, 1\]|number"):
        failure_probabilities(("a", "b"), bad)  # type: ignore[arg-type]


def test_probability_of_an_unknown_joint_is_refused() -> None:
    with pytest.raises(ProbabilityError, match="not an arm joint"):
        failure_probabilities(("a", "b"), {"c": 0.1})


def test_bad_probability_containers_and_workspace() -> None:
    names = ("joint1", "joint2", "joint3")
    with pytest.raises(ProbabilityError, match="one number, one per joint"):
        failure_probabilities(names, True)  # type: ignore[arg-type]  # was a TypeError
    with pytest.raises(ProbabilityError, match="one number, one per joint"):
        failure_probabilities(names, None)  # type: ignore[arg-type]
    with pytest.raises(ftpin.FtpinError, match="needs a FailureTolerantWorkspace"):
        completion_probability(None, 0.1)  # type: ignore[arg-type]  # was an AttributeError
