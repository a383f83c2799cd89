"""The analysis request (ftpin.analysis.request): one frozen value, checked when it is made and
once against the arm (bind).

Independent facts: r = n - m from the arm and task, the default f = min(2, r) (at least 1),
and the rules every analysis entry point shares (one message per rule).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ftpin
from ftpin.analysis import AnalysisRequest, default_failures
from ftpin.analysis.request import check_chunk
from ftpin.arm import Arm
from ftpin.errors import (
    ConfigurationError,
    DynamicsUnavailableError,
    FailureSetError,
    FtpinError,
    TaskError,
    UnknownJointError,
)
from ftpin.robots import planar_3r_urdf


@pytest.fixture(scope="module")
def r3() -> Arm:
    return Arm.from_example("planar3r")


@pytest.mark.parametrize(
    "task,m,f", [("spatial", 6, 1), ("position", 3, 2), ("orientation", 3, 2), ("wz", 1, 2)]
)
def test_defaults_follow_the_redundancy(panda, task, m, f):
    req = AnalysisRequest(task=task).bind(panda)
    assert req.task.m == m and req.failures == f == default_failures(7, m)
    assert req.dynamics is panda.has_dynamics is True
    assert req.locked == req.free == () and not req.has_scenario
    assert req.tolerances == {"singular_rtol": 1e-8, "intolerant_tol": 1e-6}


def test_default_task_is_the_arms(r3):
    assert AnalysisRequest().bind(r3).task.rows == ("vx", "vy")  # planar3r's own task
    assert default_failures(3, 6) == 1  # never below 1, even for r < 0


def test_scenario_joints_by_name_or_column_keep_their_order(panda):
    req = AnalysisRequest(locked=["panda_joint4", 1], free=6).bind(panda)
    assert req.locked == (3, 1) and req.free == (6,) and req.has_scenario
    for value in (AnalysisRequest(failures=2), req):
        with pytest.raises(dataclasses.FrozenInstanceError):
            value.failures = 3  # type: ignore[misc]


def test_one_message_per_rule(panda, r3):
    with pytest.raises(FailureSetError, match="panda_joint2 are both locked and free"):
        AnalysisRequest(locked=["panda_joint2"], free=[1]).bind(panda)
    with pytest.raises(FailureSetError, match="panda_joint3 is named twice"):
        AnalysisRequest(locked=["panda_joint3", 2]).bind(panda)
    with pytest.raises(UnknownJointError, match="panda_joint1"):
        AnalysisRequest(locked=["elbow"]).bind(panda)
    for bad in (True, 1.5, "2"):  # not a failure count, whatever the arm
        with pytest.raises(FailureSetError, match="failures must be an integer"):
            AnalysisRequest(failures=bad)  # type: ignore[arg-type]
    for bad in (0, 8):
        with pytest.raises(FailureSetError, match=r"1\.\.7"):
            AnalysisRequest(failures=bad).bind(panda)
    with pytest.raises(FailureSetError, match="fails all 3 joints"):
        AnalysisRequest(locked=[0, 1], free=[2]).bind(r3)
    # the same rules through the public entry points
    with pytest.raises(FailureSetError, match="both locked and free"):
        ftpin.analyze(panda, locked=[1], free=[1])
    with pytest.raises(FailureSetError, match=r"1\.\.7"):
        ftpin.analyze(panda, np.zeros((2, 7)), failures=9)


def test_dynamics_rules(panda):
    massless = Arm.from_urdf(planar_3r_urdf(with_inertia=False), tip="tool")
    assert AnalysisRequest(task="vx,vy").bind(massless).dynamics is False
    with pytest.raises(DynamicsUnavailableError, match="planar3r"):
        AnalysisRequest(task="vx,vy", dynamics=True).bind(massless)
    with pytest.raises(DynamicsUnavailableError):
        AnalysisRequest(task="vx,vy", free=[1]).bind(massless)
    with pytest.raises(FailureSetError, match="only dynamic indices"):
        AnalysisRequest(free=[1], dynamics=False).bind(panda)
    with pytest.raises(FtpinError, match="True, False or None"):
        AnalysisRequest(dynamics="yes")  # type: ignore[arg-type]
    assert AnalysisRequest(dynamics=False).bind(panda).dynamics is False


def test_tasks_and_tolerances(panda):
    assert AnalysisRequest(task=["vx", "wz"]).bind(panda).task.name == "vx,wz"
    for bad in (123, 4.5, [1, 2], object()):
        with pytest.raises(TaskError, match="task is a name"):
            AnalysisRequest(task=bad)  # type: ignore[arg-type]
    with pytest.raises(TaskError, match="unknown task row"):
        AnalysisRequest(task="vq")
    req = AnalysisRequest(rtol=1e-6, tol=0)
    assert (req.rtol, req.tol) == (1e-6, 0.0)
    for bad in (-1e-9, 1.0, float("nan"), float("inf"), "1e-8", None, True):
        with pytest.raises(FtpinError, match=r"rtol must be a real number in \[0, 1\)"):
            AnalysisRequest(rtol=bad)  # type: ignore[arg-type]
    assert AnalysisRequest(tol=np.float32(0.5)).tol == 0.5


def test_request_or_keywords_not_both(panda):
    """A request given as a value gives what the same keywords give, bit for bit; both at once
    are refused, naming the keywords."""
    req = AnalysisRequest(task="position", failures=2, locked=["panda_joint4"])
    q = panda.sample(3, seed=1)
    a = ftpin.analyze(panda, q, request=req)
    b = ftpin.analyze(panda, q, task="position", failures=2, locked=["panda_joint4"])
    assert a.to_dict() == b.to_dict()
    with pytest.raises(FtpinError, match="give request= or the settings failures, task"):
        ftpin.analyze(panda, q, request=req, task="spatial", failures=1)
    with pytest.raises(FtpinError, match=r"unknown setting.* taks; the settings of an analysis"):
        ftpin.analyze(panda, q, taks="spatial")  # type: ignore[call-overload]
    with pytest.raises(FtpinError, match="request must be an AnalysisRequest"):
        ftpin.analyze(panda, q, request={"task": "spatial"})  # type: ignore[arg-type]
    st = ftpin.sample_statistics(panda, 50, request=AnalysisRequest(failures=1), progress=False)
    assert st.failures == 1


def test_chunk():
    assert check_chunk(np.int64(7)) == 7
    for bad in (0, -3, 2.0, True, None):
        with pytest.raises(ConfigurationError, match="chunk must be a positive integer"):
            check_chunk(bad)


def test_the_arm_must_be_an_arm():
    for call in (
        lambda: ftpin.analyze("panda"),
        lambda: ftpin.analyze(None),
        lambda: ftpin.sample_statistics("panda", 10),
        lambda: ftpin.analysis.configuration_map("panda", "manipulability", [0, 1]),
    ):
        with pytest.raises(FtpinError, match=r"must be an ftpin\.Arm; got .*Arm\.load"):
            call()  # type: ignore[arg-type]
