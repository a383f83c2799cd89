"""``ftpin.analyze`` at one configuration (ftpin.analysis.analyze) against the planar 3R in
closed form: J and H written by hand (tests/_robots.py), every index from determinants.

For r = 1 the null space of the 2 x 3 Jacobian is spanned by the cross product of its rows,
so rho_i = |n_i| (4.30); every other index is a determinant of a square or 2 x k matrix.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from _robots import planar_3r_closed_form

import ftpin
from ftpin.analysis import Report, SingularReferenceWarning
from ftpin.arm import Arm


def wedge(M: np.ndarray) -> float:
    return float(np.sqrt(np.linalg.det(M @ M.T)))


@pytest.fixture(scope="module")
def r3() -> Arm:
    return Arm.from_example("planar3r")


@pytest.mark.parametrize("q_deg", [(0, 30, -60), (20, 70, 45), (-100, 10, 120)])
def test_every_index_against_the_closed_form(r3, q_deg):
    q = np.radians(q_deg)
    _, J, H = planar_3r_closed_form(q)
    rep = ftpin.analyze(r3, q)
    cross = np.cross(J[0], J[1])
    w = np.linalg.norm(cross)  # sqrt(det J J^T) for a 2 x 3 J
    assert rep.manipulability == pytest.approx(w, rel=1e-12)
    s = np.linalg.svd(J, compute_uv=False)
    assert rep.condition_number == pytest.approx(s[0] / s[1], rel=1e-10)
    M = J @ np.linalg.inv(H)
    d = wedge(M)
    assert rep.dynamic_manipulability == pytest.approx(d, rel=1e-10)
    Hinv = np.linalg.inv(H)
    for i in range(3):
        A = [j for j in range(3) if j != i]
        name = f"joint{i + 1}"
        locked, free = rep.failure(locked=[name]), rep.failure(free=[name])
        rho = abs(cross[i]) / w
        assert locked.relative_manipulability == pytest.approx(rho, abs=1e-12)
        assert locked.reduced_manipulability == pytest.approx(
            abs(np.linalg.det(J[:, A])), abs=1e-12
        )
        dl = abs(np.linalg.det(J[:, A] @ np.linalg.inv(H[np.ix_(A, A)])))
        dp = abs(np.linalg.det(J[:, A] @ Hinv[np.ix_(A, A)]))
        du = abs(np.linalg.det(M[:, A]))
        assert locked.dynamic_locked == pytest.approx(dl, rel=1e-9, abs=1e-14)
        assert locked.dynamic_locked_published == pytest.approx(dp, rel=1e-9, abs=1e-14)
        assert free.dynamic_free == pytest.approx(du, rel=1e-9, abs=1e-14)
        assert free.relative_dynamic == pytest.approx(du / d, rel=1e-9, abs=1e-14)
        assert locked.fault_intolerant is bool(rho <= 1e-6)
    worst = rep.worst_case[1]
    assert worst.relative_manipulability == pytest.approx(np.min(np.abs(cross)) / w, abs=1e-12)
    assert worst.bound == pytest.approx(np.sqrt(1 / 3))  # sqrt(C(1,1) / C(3,1)) (4.37)


def test_named_scenarios(r3):
    q = np.radians([20, 70, 45])
    _, J, H = planar_3r_closed_form(q)
    rep = ftpin.analyze(r3, q, task="vx", locked=["joint1"], free=["joint3"])
    # mixed: joints R = {2, 3} move, joint 3 swings free, joint 2 is the only active one
    R, act = [1, 2], [0]
    MR = J[:1, R] @ np.linalg.inv(H[np.ix_(R, R)])
    sc = rep.scenario
    assert sc is not None and sc.locked == ("joint1",) and sc.free == ("joint3",)
    assert sc.dynamic_mixed == pytest.approx(abs(MR[0, act[0]]), rel=1e-10)
    Hinv = np.linalg.inv(H)
    assert sc.dynamic_mixed_published == pytest.approx(abs((J[:1, R] @ Hinv[R][:, [1]])[0, 0]))
    two = ftpin.analyze(r3, q, task="vx", locked=["joint3", "joint1"]).scenario
    assert two is not None and two.locked == ("joint3", "joint1")  # the order named
    assert two.reduced_manipulability == pytest.approx(abs(J[0, 1]), rel=1e-12)


def test_a_batch_of_configurations_gives_a_batch_report(r3):
    Q = np.radians([[0, 30, -60], [20, 70, 45]])
    b = ftpin.analyze(r3, Q)
    assert isinstance(b, Report) and b.shape == (2,) and len(b) == 2
    one = ftpin.analyze(r3, Q[1])
    assert isinstance(one, Report) and one.shape == ()
    assert b[1].manipulability == pytest.approx(one.manipulability, rel=1e-12)


def test_singular_reference_warns(r3):
    straight = r3.with_reference(np.zeros(3), "straight")
    with pytest.warns(SingularReferenceWarning, match="singular") as rec:
        rep = ftpin.analyze(straight)
    w = rec[0].message
    assert isinstance(w, ftpin.FtpinWarning)
    assert (w.robot, w.task, w.reference_source) == ("planar3r", "vx,vy", "straight")
    assert rep.singular and rep.manipulability == 0.0
    assert np.isnan(rep.worst_case[1].relative_manipulability)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a given singular configuration: no warning
        assert ftpin.analyze(straight, np.zeros(3)).singular


@pytest.mark.parametrize(
    "c,message",
    [(1e307, "MAX_LINK_MASS"), (1e-200, "overflows float64"), (1e300, "MAX_LINK_MASS")],
)
def test_out_of_range_inertia_is_a_clear_error_not_a_linalg_traceback(c, message):
    """Masses x c: a link over MAX_LINK_MASS is refused at load (1e308, 1e301: H would
    overflow) or d = d0 c^-2 overflows (1e-200)."""
    from _robots import scale_inertia

    from ftpin.errors import DynamicsUnavailableError

    arm = Arm.from_urdf(scale_inertia(ftpin.robots.planar_3r_urdf(), c), tip="tool")
    q = np.radians([0, 30, -60])
    for qq in (q, np.stack([q, q + 0.1])):
        with pytest.raises(DynamicsUnavailableError, match=message):
            ftpin.analyze(arm, qq, task="vx,vy", dynamics=True)
    kin = ftpin.analyze(arm, q, task="vx,vy", dynamics=False)  # kinematics still fine
    assert kin.manipulability > 0
