"""DHTable: both conventions, forward kinematics and Jacobian against closed forms and finite
differences, conversion, printing and bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from dh_tables import random_table

from ftpin.dh import DHTable, rot_x, rot_z, trans_x, trans_z
from ftpin.errors import ConfigurationError, DesignError, FtpinError


def _log_so3(R: np.ndarray) -> np.ndarray:
    c = (np.trace(R) - 1) / 2
    ang = math.acos(min(1.0, max(-1.0, c)))
    if ang < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w * ang / (2 * math.sin(ang))


def _fd_jacobian(table: DHTable, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central finite differences of the tool pose: linear velocity and world angular rate."""
    J = np.zeros((6, table.n))
    T0 = table.forward_kinematics(q)
    for i in range(table.n):
        dq = np.zeros(table.n)
        dq[i] = h
        Tp, Tm = table.forward_kinematics(q + dq), table.forward_kinematics(q - dq)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, i] = (_log_so3(Tp[:3, :3] @ T0[:3, :3].T) - _log_so3(Tm[:3, :3] @ T0[:3, :3].T)) / (
            2 * h
        )
    return J


def test_planar_3r_closed_form() -> None:
    # planar 3R, link lengths 1.0, 0.7, 0.4 -- closed-form forward kinematics and Jacobian
    L = np.array([1.0, 0.7, 0.4])
    q = np.array([0.3, -0.8, 1.1])
    t = DHTable.standard(alpha=[0, 0, 0], a=L, theta=q, d=[0, 0, 0])
    s = np.cumsum(q)
    x = float(np.sum(L * np.cos(s)))
    y = float(np.sum(L * np.sin(s)))
    T = t.forward_kinematics()
    np.testing.assert_allclose(T[:3, 3], [x, y, 0], atol=1e-14)
    np.testing.assert_allclose(T[:2, 0], [math.cos(s[-1]), math.sin(s[-1])], atol=1e-14)
    J = t.jacobian()
    for i in range(3):
        np.testing.assert_allclose(J[0, i], -np.sum(L[i:] * np.sin(s[i:])), atol=1e-14)
        np.testing.assert_allclose(J[1, i], np.sum(L[i:] * np.cos(s[i:])), atol=1e-14)
    np.testing.assert_allclose(J[5], 1.0)
    np.testing.assert_allclose(J[[2, 3, 4]], 0.0, atol=1e-15)


def test_modified_planar_closed_form() -> None:
    # Craig: rows (alpha_{i-1}, a_{i-1}, theta_i, d_i); the last link length is a tool offset
    q = np.array([0.5, 0.25])
    t = DHTable.modified(alpha=[0, 0], a=[0, 1.0], theta=q, d=[0, 0], tool=trans_x(0.5))
    x = math.cos(0.5) + 0.5 * math.cos(0.75)
    y = math.sin(0.5) + 0.5 * math.sin(0.75)
    np.testing.assert_allclose(t.forward_kinematics()[:3, 3], [x, y, 0], atol=1e-14)
    np.testing.assert_allclose(t.jacobian()[:2, 0], [-y, x], atol=1e-14)


def test_prismatic_cylindrical_arm_closed_form() -> None:
    # RPP cylindrical arm: base rotation q1, lift d2 = q2 along z, reach d3 = q3 along
    # z_2 = Rx(-90 deg) z_1 = y_1 = (-sin q1, cos q1, 0)
    q = np.array([0.7, 0.4, 0.9])
    t = DHTable.standard(
        alpha=[0, -math.pi / 2, 0],
        a=[0, 0, 0],
        theta=[q[0], 0, 0],
        d=[0.2, q[1], q[2]],
        joint_types="RPP",
    )
    p = t.forward_kinematics()[:3, 3]
    c, s = math.cos(q[0]), math.sin(q[0])
    np.testing.assert_allclose(p, [-q[2] * s, q[2] * c, 0.2 + q[1]], atol=1e-14)
    J = t.jacobian()
    np.testing.assert_allclose(J[:, 1], [0, 0, 1, 0, 0, 0], atol=1e-14)
    np.testing.assert_allclose(J[:, 2], [-s, c, 0, 0, 0, 0], atol=1e-14)
    np.testing.assert_allclose(J[:, 0], [-p[1], p[0], 0, 0, 0, 1], atol=1e-14)


def test_row_transforms_follow_the_formula() -> None:
    rng = np.random.default_rng(1)
    al, a, th, d = rng.uniform(-3, 3, 4)
    s = DHTable.standard(alpha=[al], a=[abs(a)], theta=[th], d=[d])
    m = DHTable.modified(alpha=[al], a=[abs(a)], theta=[th], d=[d])
    np.testing.assert_allclose(
        s.row_transforms()[0], rot_z(th) @ trans_z(d) @ trans_x(abs(a)) @ rot_x(al), atol=1e-15
    )
    np.testing.assert_allclose(
        m.row_transforms()[0], rot_x(al) @ trans_x(abs(a)) @ rot_z(th) @ trans_z(d), atol=1e-15
    )


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_jacobian_matches_finite_differences(convention: str) -> None:
    rng = np.random.default_rng(7)
    for _ in range(5):
        t = random_table(rng, 6, convention)
        q = rng.uniform(-2, 2, 6)
        np.testing.assert_allclose(t.jacobian(q), _fd_jacobian(t, q), atol=1e-7)


def test_batched_jacobian() -> None:
    rng = np.random.default_rng(3)
    t = random_table(rng, 5)
    Q = rng.uniform(-1, 1, (4, 5))
    J = t.jacobian(Q)
    assert J.shape == (4, 6, 5)
    np.testing.assert_allclose(J[2], t.jacobian(Q[2]))


def test_convention_conversion_keeps_kinematics() -> None:
    rng = np.random.default_rng(11)
    for conv in ("standard", "modified"):
        t = random_table(rng, 6, conv)
        other = t.to_convention("modified" if conv == "standard" else "standard")
        assert other.convention != t.convention
        q = rng.uniform(-2, 2, 6)
        np.testing.assert_allclose(other.forward_kinematics(q), t.forward_kinematics(q), atol=1e-12)
        np.testing.assert_allclose(other.jacobian(q), t.jacobian(q), atol=1e-12)
        back = other.to_convention(conv)
        np.testing.assert_allclose(back.jacobian(q), t.jacobian(q), atol=1e-12)


def test_offset_and_nominal_semantics() -> None:
    # theta = q + offset (R), d = q + offset (P); the theta/d columns are nominal values
    t = DHTable.standard(
        alpha=[0, 0],
        a=[1, 0],
        theta=[math.radians(50), 0.0],
        d=[0, 0.8],
        joint_types="RP",
        offset=[math.radians(20), 0.3],
    )
    np.testing.assert_allclose(t.q_nominal, [math.radians(30), 0.5])
    q = np.array([math.radians(10), 0.1])
    same = DHTable.standard(
        alpha=[0, 0], a=[1, 0], theta=[math.radians(30), 0], d=[0, 0.4], joint_types="RP"
    )
    np.testing.assert_allclose(t.forward_kinematics(q), same.forward_kinematics(), atol=1e-15)


def test_nominal_wraps_into_limits() -> None:
    t = DHTable.standard(alpha=[0], a=[1], theta=[190.0], d=[0], degrees=True)
    assert math.isclose(math.degrees(t.q_nominal[0]), -170.0)
    np.testing.assert_allclose(t.jacobian(), t.jacobian(np.radians([190.0])), atol=1e-15)


def test_default_and_given_limits() -> None:
    t = DHTable.standard(alpha=[0, 0], a=[1, 0], theta=[0, 0], d=[0, 2.5], joint_types="RP")
    lo, hi = t.limits()
    np.testing.assert_allclose(lo, [-math.pi, -5.0])
    np.testing.assert_allclose(hi, [math.pi, 5.0])
    g = DHTable.standard(alpha=[0], a=[1], theta=[10], d=[0], lower=[-90], upper=[45], degrees=True)
    np.testing.assert_allclose(np.degrees(g.limits()[0]), [-90])
    with pytest.raises(DesignError, match="outside its limits"):
        DHTable.standard(alpha=[0], a=[1], theta=[60], d=[0], lower=[-90], upper=[45], degrees=True)


def test_str_names_convention_and_rows() -> None:
    t = DHTable.standard(
        alpha=[90, 0], a=[0.5, 1], theta=[0, 30], d=[0.1, 0], degrees=True, joint_types="RP"
    )
    text = str(t)
    assert "standard DH" in text and "Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)" in text
    assert "90.0000" in text and "30.0000" in text
    lines = text.splitlines()
    assert lines[-2].split()[:2] == ["1", "R"] and lines[-1].split()[:2] == ["2", "P"]
    m = t.to_convention("modified")
    assert "modified DH" in str(m) and "alpha_i-1" in str(m)


def test_frozen() -> None:
    t = DHTable.standard(alpha=[0], a=[1], theta=[0], d=[0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.a = (2.0,)  # type: ignore[misc]
    assert t == DHTable.standard(alpha=[0], a=[1], theta=[0], d=[0])


def test_normalize_negative_lengths_is_equivalent() -> None:
    # a UR-style table with negative a: the textbook product with a < 0 is the reference
    al = [math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0]
    a = [0, -0.425, -0.392, 0, 0, 0]
    d = [0.163, 0, 0, 0.134, 0.1, 0.1]
    th = [0.1, -0.5, 0.7, 0.2, -0.3, 0.4]
    T_ref = np.eye(4)
    for i in range(6):
        T_ref = T_ref @ rot_z(th[i]) @ trans_z(d[i]) @ trans_x(a[i]) @ rot_x(al[i])
    with pytest.raises(DesignError, match=r"row 2: link length a = -0.425 < 0.*normalize"):
        DHTable.standard(alpha=al, a=a, theta=th, d=d)
    t = DHTable.standard(alpha=al, a=a, theta=th, d=d, normalize_lengths=True)
    assert min(t.a) >= 0
    np.testing.assert_allclose(t.forward_kinematics(np.array(th)), T_ref, atol=1e-12)
    q = np.array([0.3, 0.1, -0.2, 0.5, 0.9, -1.0])
    T_q = np.eye(4)
    for i in range(6):
        T_q = T_q @ rot_z(q[i]) @ trans_z(d[i]) @ trans_x(a[i]) @ rot_x(al[i])
    np.testing.assert_allclose(t.forward_kinematics(q), T_q, atol=1e-12)


def test_concatenate_and_mixed_conventions() -> None:
    s1 = DHTable.standard(alpha=[0], a=[1], theta=[0], d=[0])
    s2 = DHTable.standard(alpha=[0], a=[0.5], theta=[0.3], d=[0])
    both = DHTable.concatenate([s1, s2])
    assert both.n == 2
    np.testing.assert_allclose(
        both.forward_kinematics()[:2, 3], [1 + 0.5 * math.cos(0.3), 0.5 * math.sin(0.3)]
    )
    m = DHTable.modified(alpha=[0], a=[0], theta=[0], d=[0])
    with pytest.raises(DesignError, match="mixed conventions"):
        DHTable.concatenate([s1, m])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"joint_types": "RX"}, "unknown joint type 'X'"),
        ({"joint_types": "RRR"}, "names 3 joints but the table has 2 rows"),
        ({"a": [1.0, float("nan")]}, r"'a': row 2 is nan"),
        ({"d": [0.0, float("inf")]}, r"'d': row 2 is inf"),
        ({"theta": [0.0]}, r"'theta' has shape \(1,\)"),
        ({"mass": [1.0, 0.0]}, "link2: mass 0.0 kg is not positive"),
        ({"mass": [1.0, -2.0]}, "link2: mass -2.0 kg is not positive"),
        ({"lower": [0.5, -1.0], "upper": [0.2, 1.0]}, "joint1: lower limit 0.5 >= upper"),
        ({"base": np.eye(3)}, r"base transform has shape \(3, 3\)"),
        ({"tool": np.diag([1.0, 1.0, -1.0, 1.0])}, "tool transform is not a rigid motion"),
        ({"name": "a<b"}, "robot name"),
        ({"alpha": ["x", 0.0]}, "DH column 'alpha' must be numbers"),
        ({"a": [[1.0, 2.0], [3.0]]}, "DH column 'a' must be numbers"),
        ({"lower": ["low", -1.0]}, "DH column 'lower' must be numbers"),
        ({"upper": [1.0, float("inf")]}, r"'upper': row 2 is inf"),
        ({"tool": "identity"}, "DH tool transform must be numbers"),
    ],
)
def test_bad_input(kwargs: dict, match: str) -> None:
    base = {"alpha": [0.0, 0.0], "a": [1.0, 1.0], "theta": [0.0, 0.0], "d": [0.0, 0.0]}
    base.update(kwargs)
    with pytest.raises(DesignError, match=match) as info:
        DHTable.standard(**base)
    assert isinstance(info.value, FtpinError)


def test_unknown_convention_and_bad_configuration() -> None:
    with pytest.raises(
        DesignError, match="unknown DH convention 'craig'; valid: standard, modified"
    ):
        DHTable(convention="craig", alpha=(0.0,), a=(1.0,), theta=(0.0,), d=(0.0,), joint_types="R")
    t = DHTable.standard(alpha=[0], a=[1], theta=[0], d=[0])
    with pytest.raises(ConfigurationError, match=r"shape \(2,\)"):
        t.jacobian(np.zeros(2))
    with pytest.raises(ConfigurationError, match="non-finite"):
        t.forward_kinematics(np.array([np.nan]))
    with pytest.raises(DesignError, match="unknown DH convention"):
        t.to_convention("dh")


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_normalize_all_negative_lengths_against_textbook_product(convention: str) -> None:
    rng = np.random.default_rng(21)
    al, th, d = rng.uniform(-3, 3, 5), rng.uniform(-3, 3, 5), rng.uniform(-1, 1, 5)
    a = -rng.uniform(0.1, 1, 5)  # every row negative, including modified a_0
    types = "RPRPR"
    build = DHTable.standard if convention == "standard" else DHTable.modified
    t = build(alpha=al, a=a, theta=th, d=d, joint_types=types, normalize_lengths=True)
    assert min(t.a) >= 0
    for q in rng.uniform(-1, 1, (3, 5)):
        T = np.eye(4)
        for i in range(5):
            ti = q[i] if types[i] == "R" else th[i]
            di = q[i] if types[i] == "P" else d[i]
            if convention == "standard":
                T = T @ rot_z(ti) @ trans_z(di) @ trans_x(a[i]) @ rot_x(al[i])
            else:
                T = T @ rot_x(al[i]) @ trans_x(a[i]) @ rot_z(ti) @ trans_z(di)
        np.testing.assert_allclose(t.forward_kinematics(q), T, atol=1e-12)


def test_row_limit_refused_before_work(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from ftpin.io.tables import read_table
    from ftpin.limits import MAX_URDF_JOINTS, LimitError

    n = MAX_URDF_JOINTS + 1
    with pytest.raises(LimitError, match=rf"number of rows \(joints\) is {n}, over the limit"):
        DHTable.standard(alpha=[0] * n, a=[0.1] * n, theta=[0] * n, d=[0] * n)
    with pytest.raises(LimitError, match="MAX_URDF_JOINTS"):
        DHTable(convention="standard", alpha=(), a=(), theta=(), d=(), joint_types="R" * 5000)
    # the 5000-row table that once made `ftpin dh` write a URDF that crashes Pinocchio
    csv = tmp_path / "long.csv"
    csv.write_text("alpha,a,theta,d\n" + "0,0.1,0,0\n" * 5000)
    with pytest.raises(LimitError, match=f"5000, over the limit of {MAX_URDF_JOINTS}"):
        read_table(csv)
    # at the limit a table is fine
    t = DHTable.standard(alpha=[0] * MAX_URDF_JOINTS, a=[0.01] * MAX_URDF_JOINTS, theta=0, d=0)
    assert t.n == MAX_URDF_JOINTS


@pytest.mark.parametrize(
    ("name", "match"),
    [
        (5, "robot name must be a string; got 5 of type int"),
        (None, "robot name must be a string"),
        ("a\x00b", "no control characters"),  # XML 1.0 cannot hold U+0000
        ("line\nbreak", "no control characters"),
        ("\ud800", "no control characters"),  # a lone surrogate: not encodable as UTF-8
        ("x" * 1001, "1001 characters, over the limit of 1000"),
    ],
)
def test_robot_name_must_be_text_an_xml_attribute_can_hold(name: object, match: str) -> None:
    # the name goes into <robot name="..."> of the URDF and SRDF; a name that is not a string
    # used to escape emission as a TypeError, and a control character made a URDF that no XML
    # parser reads back
    with pytest.raises(FtpinError, match=match):
        DHTable.standard(alpha=[0], a=[1], theta=[0], d=[0], name=name)  # type: ignore[arg-type]


def test_robot_name_at_the_length_limit_round_trips_through_the_urdf() -> None:
    from ftpin.arm import Arm
    from ftpin.io.urdf.emit import from_dh

    name = "r" * 1000  # ftpin.limits.MAX_NAME_CHARS: the URDF reader's bound
    t = DHTable.standard(alpha=[0, 0], a=[1, 1], theta=[0, 0], d=[0, 0], name=name)
    assert Arm.from_urdf(from_dh(t)).name == name
