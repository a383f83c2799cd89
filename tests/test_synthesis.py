"""Jacobian -> DH synthesis: the dissertation's tables (ch. 5, 7), exact round trips through
URDF and Pinocchio, fault tolerance preserved, and bad input."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest
from dh_tables import (
    deg_diff,
    dissertation_table,
    kabsch,
    pin_jacobian,
    quiet_synthesis,
    random_lines,
)
from scipy.optimize import minimize

from ftpin.design import (
    LineProjectionWarning,
    SingularDesignWarning,
    complete_jacobian,
    dh_from_jacobian,
    dh_from_lines,
    nearest_line,
    synthesize,
)
from ftpin.design.symmetry import (
    flip_columns,
    permute_columns,
)
from ftpin.dh import DHTable
from ftpin.errors import DesignError
from ftpin.indices import relative_manipulabilities
from ftpin.io.urdf.emit import from_dh

# (Jacobian, table, |alpha| tolerance [deg], theta tolerance [deg]) -- tolerances are half a
# unit of the last digit the dissertation prints (Tables 5.1, 5.2: 0.1 deg; others 0.01 deg)
# plus the effect of the dissertation's rounding of its Jacobians to 4 decimals.
SEED_CASES = [
    ("jacobian_5_10", "table_5_1", 0.06, 0.06),
    ("jacobian_5_11", "table_5_2", 0.06, 0.06),
    ("jacobian_5_11", "table_5_3", 0.01, 0.02),
    ("jacobian_5_13", "table_5_4", 0.01, 0.01),
    ("jacobian_5_15", "table_5_6", 0.01, 0.01),
    ("jacobian_5_16", "table_5_7", 0.01, 0.01),
    ("jacobian_5_17", "table_5_8", 0.01, 0.01),
]


@pytest.mark.parametrize(("jac", "tab", "atol_alpha", "atol_theta"), SEED_CASES)
def test_dissertation_tables_from_jacobians(
    dissertation: dict, jac: str, tab: str, atol_alpha: float, atol_theta: float
) -> None:
    J = np.array(dissertation[jac]["J"], dtype=float)
    ref = np.array(dissertation[tab]["rows"], dtype=float)
    with pytest.warns(LineProjectionWarning, match="projected onto the nearest joint lines"):
        s = synthesize(J)
    t = s.table
    alpha = np.degrees(t.alpha)
    np.testing.assert_allclose(np.abs(alpha), np.abs(ref[:, 0]), atol=atol_alpha)
    # a to 0.001 (Table 5.6 prints a_1 = 1.4600, its sign-flipped twin Table 5.8 1.4609; the
    # synthesis gives 1.46096, so 5.6 has a typo in the last digits)
    np.testing.assert_allclose(t.a, ref[:, 1], atol=1e-3)
    # the synthesis uses the dissertation's frame choices, so signs, theta and d agree as well
    assert np.all(deg_diff(alpha, ref[:, 0]) <= atol_alpha)
    assert np.all(deg_diff(np.degrees(t.theta), ref[:, 2]) <= atol_theta)
    np.testing.assert_allclose(t.d, ref[:, 3], atol=3e-4)
    # the rounded input is accepted within the stated tolerance and projected
    assert 1e-5 < s.max_projection < 2e-4


@pytest.mark.parametrize(("jac", "tab", "atol_alpha", "atol_theta"), SEED_CASES)
def test_dissertation_round_trip_through_pinocchio(
    dissertation: dict, jac: str, tab: str, atol_alpha: float, atol_theta: float
) -> None:
    J = np.array(dissertation[jac]["J"], dtype=float)
    s = quiet_synthesis(J)
    Jp = pin_jacobian(from_dh(s.table), s.q_nominal)
    # exactly the projected lines, and the rounded input to the size of the projection
    np.testing.assert_allclose(Jp, s.jacobian, atol=1e-9)
    assert np.abs(Jp - J).max() <= s.max_projection + 1e-12
    # relative manipulabilities of the Pinocchio arm = the design's, every failure set
    r = J.shape[1] - 6
    for f in range(1, J.shape[1] + 1):
        np.testing.assert_allclose(
            relative_manipulabilities(Jp, f), relative_manipulabilities(s.jacobian, f), atol=1e-9
        )
    assert r >= 0


@pytest.mark.parametrize(
    ("tab", "jac", "theta", "atol"),
    [
        ("table_5_1", "jacobian_5_10", None, 2e-3),
        ("table_5_2", "jacobian_5_11", None, 2e-3),
        ("table_5_3", "jacobian_5_11", None, 1e-3),
        ("table_5_4", "jacobian_5_13", None, 1e-3),
        ("table_5_6", "jacobian_5_15", None, 1e-3),
        ("table_5_7", "jacobian_5_16", None, 1e-3),
        ("table_5_8", "jacobian_5_17", None, 1e-3),
        ("table_7_2", "jacobian_7_19", None, 2e-3),
        ("table_7_1", "jacobian_7_16", [0.0, 73.90, 106.10, 0.0], 1e-4),
    ],
)
def test_dissertation_tables_reproduce_its_jacobians(
    dissertation: dict, tab: str, jac: str, theta: list | None, atol: float
) -> None:
    """The dissertation's tables, emitted as standard DH with the base at the world origin,
    give its Jacobians up to a rotation of the base: R carries the base z axis onto the
    design's first axis (for (5.10)-(5.13), (7.16), (7.19) that axis is z, so R is about z)."""
    t = dissertation_table(dissertation[tab]["rows"], theta)
    B = np.array(dissertation[jac]["J"], dtype=float)
    Jp = pin_jacobian(from_dh(t), t.q_nominal)
    if B.shape[0] == 6:
        A, Bs = np.hstack([Jp[:3], Jp[3:]]), np.hstack([B[:3], B[3:]])
        axis1 = B[3:, 0] / np.linalg.norm(B[3:, 0])
    else:
        A, Bs = Jp[3:], B
        axis1 = B[:, 0] / np.linalg.norm(B[:, 0])
    R = kabsch(A, Bs)
    assert np.abs(R @ A - Bs).max() < atol
    np.testing.assert_allclose(R[:, 2], axis1, atol=2e-3)
    if abs(axis1[2]) > 0.999:  # a rotation about z
        np.testing.assert_allclose(R[2], [0, 0, 1], atol=2e-3)


def test_table_7_1_published_theta_does_not_reproduce(dissertation: dict) -> None:
    # docs/theory.md §5: the printed theta column (0, -106.10, -73.90) is not (7.16) under
    # standard DH
    t = dissertation_table(dissertation["table_7_1"]["rows"])
    A = pin_jacobian(from_dh(t), t.q_nominal)[3:]
    B = np.array(dissertation["jacobian_7_16"]["J"])
    assert np.abs(kabsch(A, B) @ A - B).max() > 0.1


@pytest.mark.parametrize("seed_value", range(12))
def test_random_line_sets_round_trip_exact(seed_value: int) -> None:
    rng = np.random.default_rng(seed_value)
    n = int(rng.integers(6, 10))
    J, types = random_lines(rng, n, prismatic=0.25 if seed_value % 3 else 0.0, special=0.6)
    with warnings.catch_warnings():
        warnings.simplefilter("error", LineProjectionWarning)  # exact input: no projection
        s = synthesize(J, allow_singular=True, joint_types=types if seed_value % 2 else None)
    assert s.joint_types == types
    np.testing.assert_allclose(s.table.jacobian(), J, atol=1e-12)
    np.testing.assert_allclose(pin_jacobian(from_dh(s.table), s.q_nominal), J, atol=1e-9)
    assert min(s.table.a) >= 0


def test_special_neighbours_give_special_dh_rows() -> None:
    # axis 1: z through (1, 0, 0); axis 2 parallel through (2, 0, 0); axis 3 perpendicular
    # and intersecting axis 2 at (2, 0, 0.5); axis 4 intersecting axis 3 obliquely
    z1, p1 = np.array([0, 0, 1.0]), np.array([1.0, 0, 0])
    z2, p2 = z1, np.array([2.0, 0, 0])
    z3, p3 = np.array([0, 1.0, 0]), np.array([2.0, 0, 0.5])
    z4 = np.array([1.0, 1.0, 0]) / math.sqrt(2)
    p4 = p3 + 0.3 * z3
    # two generic axes complete a 6-joint arm
    z5, p5 = np.array([0.6, 0, 0.8]), np.array([0.3, -0.4, 1.0])
    z6, p6 = np.array([0, 0.8, -0.6]), np.array([-0.5, 0.2, 0.7])
    lines = ((p1, z1), (p2, z2), (p3, z3), (p4, z4), (p5, z5), (p6, z6))
    J = np.array([np.r_[np.cross(p, z), z] for p, z in lines]).T
    t, q = dh_from_jacobian(J)
    assert math.isclose(t.a[0], 1.0) and math.isclose(t.alpha[0], 0.0, abs_tol=1e-12)  # parallel
    assert math.isclose(t.a[1], 0.0, abs_tol=1e-12)  # intersecting
    assert math.isclose(abs(t.alpha[1]), math.pi / 2)  # perpendicular
    assert math.isclose(t.a[2], 0.0, abs_tol=1e-12)
    assert math.isclose(abs(t.alpha[2]), math.pi / 4)
    np.testing.assert_allclose(pin_jacobian(from_dh(t), q), J, atol=1e-12)


def test_prismatic_columns() -> None:
    # a Cartesian PPP arm with a spherical wrist centred at c (tool point at the origin)
    c = np.array([0.2, 0.1, 0.3])
    J = np.zeros((6, 6))
    J[:3, :3] = np.eye(3)
    for k, z in enumerate(np.eye(3)[[2, 1, 0]]):
        J[:, 3 + k] = np.r_[np.cross(c, z), z]
    s = synthesize(J)
    assert s.joint_types == "PPPRRR"
    np.testing.assert_allclose(pin_jacobian(from_dh(s.table), s.q_nominal), J, atol=1e-12)


def test_orientation_design_wrist_and_unit_completion(dissertation: dict) -> None:
    W = np.array(dissertation["jacobian_7_19"]["J"], dtype=float)  # 3 x 6, equally fault tolerant
    for comp in (None, "wrist", "unit"):
        s = quiet_synthesis(W, kind="orientation", complement=comp)
        Jp = pin_jacobian(from_dh(s.table), s.q_nominal)
        np.testing.assert_allclose(Jp, s.jacobian, atol=1e-9)
        np.testing.assert_allclose(Jp[3:], W, atol=2e-4)  # the design rows, to rounding
        if comp != "unit":
            np.testing.assert_allclose(Jp[:3], 0, atol=1e-12)  # spherical wrist
            np.testing.assert_allclose(s.table.a, 0, atol=1e-12)
        # equally fault tolerant to two failures (dissertation (5.8)):
        # rho_i = 1/sqrt2, rho_ij = 1/sqrt5
        np.testing.assert_allclose(
            relative_manipulabilities(Jp[3:], 1), 1 / math.sqrt(2), atol=2e-4
        )
        np.testing.assert_allclose(
            relative_manipulabilities(Jp[3:], 2), 1 / math.sqrt(5), atol=2e-4
        )
        np.testing.assert_allclose(
            relative_manipulabilities(Jp[3:], 2),
            relative_manipulabilities(s.jacobian[3:], 2),
            atol=1e-9,
        )


def test_position_design_completion(dissertation: dict) -> None:
    P = np.array(dissertation["jacobian_5_9"]["J"], dtype=float)  # 3 x 6 positional (5.9)
    s = quiet_synthesis(P, kind="position")
    Jp = pin_jacobian(from_dh(s.table), s.q_nominal)
    np.testing.assert_allclose(Jp[:3], P, atol=1e-12)  # positional rows kept exactly
    np.testing.assert_allclose(np.linalg.norm(Jp[3:], axis=0), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(Jp[:3] * Jp[3:], axis=0), 0.0, atol=1e-12)
    for f in (1, 2, 3):
        np.testing.assert_allclose(
            relative_manipulabilities(Jp[:3], f), relative_manipulabilities(P, f), atol=1e-9
        )
    np.testing.assert_allclose(relative_manipulabilities(Jp[:3], 2), 1 / math.sqrt(5), atol=2e-4)
    # the dissertation's own completion (5.10) passes as a complement
    J510 = np.array(dissertation["jacobian_5_10"]["J"])
    s2 = quiet_synthesis(J510[:3], kind="position", complement=J510[3:])
    np.testing.assert_allclose(s2.jacobian, J510, atol=2e-4)
    np.testing.assert_allclose(
        complete_jacobian(J510[:3], "position", complement=J510[3:])[3:], J510[3:]
    )


def test_nearest_line_is_the_nearest() -> None:
    rng = np.random.default_rng(2)
    for _ in range(10):
        m = rng.normal(size=3)
        z = rng.normal(size=3)
        mp, zp, dist = nearest_line(m, z)
        assert math.isclose(np.linalg.norm(zp), 1.0) and abs(mp @ zp) < 1e-12

        def cost(x: np.ndarray, m: np.ndarray = m, z: np.ndarray = z) -> float:
            th, ph = x
            u = np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])
            mm = m - (m @ u) * u
            return float(np.sum((mm - m) ** 2) + np.sum((u - z) ** 2))

        best = min(
            (
                minimize(cost, x0, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-14})
                for x0 in rng.uniform(0, math.pi, (8, 2)) * [1, 2]
            ),
            key=lambda r: r.fun,
        )
        assert dist**2 <= best.fun + 1e-9


def test_singular_design_refused_or_emitted_with_warning() -> None:
    J = np.zeros((6, 6))
    for i in range(6):  # all axes parallel: rank 3
        J[:, i] = np.r_[np.cross([i * 0.3, 0.1 * i * i, 0], [0, 0, 1.0]), 0, 0, 1]
    with pytest.raises(DesignError, match=r"singular \(rank 3 < 6.*allow_singular=True"):
        synthesize(J)
    with pytest.warns(SingularDesignWarning, match="singular"):
        s = synthesize(J, allow_singular=True)
    assert s.singular and s.rank == 3
    np.testing.assert_allclose(pin_jacobian(from_dh(s.table), s.q_nominal), J, atol=1e-9)


def _good() -> np.ndarray:
    J, _ = random_lines(np.random.default_rng(0), 7)
    return J


@pytest.mark.parametrize(
    ("mutate", "kwargs", "match"),
    [
        (
            lambda J: J.__setitem__((slice(3, 6), 2), J[3:, 2] * 1.1),
            {},
            r"column 3 \(revolute\) is .* away from the nearest joint line.*\|z\| = 1.1",
        ),
        (
            lambda J: J.__setitem__((slice(0, 3), 4), J[:3, 4] + 0.05 * J[3:, 4]),
            {},
            r"column 5 .* away from the nearest joint line",
        ),
        (
            lambda J: J.__setitem__((slice(None), 1), [0.3, 0, 0, 0.2, 0, 0]),
            {},
            "column 2 .* is not a joint line",
        ),
        (lambda J: J.__setitem__((0, 0), np.nan), {}, r"entry \(1, 1\) is nan"),
        (lambda J: J.__setitem__((2, 3), np.inf), {}, r"entry \(3, 4\) is inf"),
        (None, {"kind": "planar"}, "unknown design kind 'planar'"),
        (None, {"joint_types": "RRR"}, "has 3 letters for 7 columns"),
        (None, {"joint_types": "RRXRRRR"}, "unknown joint type 'X'"),
        (None, {"tol": -1.0}, "tol must be"),
        (None, {"kind": "position"}, "a position design Jacobian has 3 rows"),
    ],
)
def test_bad_jacobians(mutate, kwargs: dict, match: str) -> None:  # type: ignore[no-untyped-def]
    J = _good()
    if mutate is not None:
        mutate(J)
    with pytest.raises(DesignError, match=match):
        synthesize(J, **kwargs)


def test_bad_shapes() -> None:
    with pytest.raises(DesignError, match=r"6 rows .*got shape \(6,\)"):
        synthesize(np.zeros(6))
    with pytest.raises(DesignError, match=r"got shape \(5, 7\)"):
        synthesize(np.zeros((5, 7)))
    with pytest.raises(DesignError, match="kind='position' or kind='orientation'"):
        synthesize(np.zeros((3, 7)))
    with pytest.raises(DesignError, match="has 4 joints but the spatial task has 6 rows"):
        synthesize(_good()[:, :4])
    with pytest.raises(DesignError, match="has 2 joints but the orientation task has 3 rows"):
        synthesize(np.eye(3)[:, :2], kind="orientation")
    with pytest.raises(DesignError, match=r"complement has shape \(3, 2\)"):
        synthesize(np.eye(3), kind="orientation", complement=np.zeros((3, 2)))
    with pytest.raises(DesignError, match="unknown complement 'wrist' for a position design"):
        synthesize(np.eye(3), kind="position", complement="wrist")
    with pytest.raises(DesignError, match=r"number of columns \(joints\) must be an integer >= 1"):
        synthesize(np.zeros((6, 0)))


def test_non_numeric_and_misshapen_input_names_the_argument() -> None:
    # every design entry point turns numpy's conversion / shape errors into a DesignError
    cases = [
        (lambda: synthesize([["a"] * 6] * 6), "design Jacobian must be numbers"),
        (lambda: synthesize([[1.0, 2.0], [3.0]]), "design Jacobian must be numbers"),
        (lambda: synthesize(_good(), tol="0.1"), "tol must be a non-negative finite number"),
        (lambda: complete_jacobian(np.zeros(3), "position"), r"3 rows .*got shape \(3,\)"),
        (lambda: complete_jacobian(np.zeros((6, 4)), "position"), r"got shape \(6, 4\)"),
        (lambda: nearest_line([1.0, 2.0], [0, 0, 1]), "moment and axis are 3-vectors"),
        (lambda: nearest_line([np.nan, 0, 0], [0, 0, 1]), "must be finite"),
        (lambda: dh_from_lines(np.eye(3), np.zeros((3, 2)), "RRR"), r"shape \(3, n\)"),
        (lambda: dh_from_lines(np.zeros((3, 2)), np.zeros((3, 2)), "RR"), "joint 1 has a zero"),
        (lambda: dh_from_lines(np.eye(3), np.zeros((3, 3)), "RRR", origin="x"), "origin 'x'"),
        (lambda: flip_columns("ab", [0]), "the Jacobian must be numbers"),
        (lambda: permute_columns([[1], [2, 3]], [0]), "the Jacobian must be numbers"),
    ]
    for call, match in cases:
        with pytest.raises(DesignError, match=match):
            call()


def test_cli_design_from_jacobian(dissertation: dict, tmp_path) -> None:  # type: ignore[no-untyped-def]
    jf = tmp_path / "J.json"
    jf.write_text(json.dumps({"jacobian": dissertation["jacobian_5_11"]["J"]}))
    out = tmp_path / "arm.urdf"
    cmd = [
        sys.executable,
        "-m",
        "ftpin",
        "design",
        "from-jacobian",
        str(jf),
        "-o",
        str(out),
        "--json",
        "--save-table",
        str(tmp_path / "arm.yaml"),
    ]
    r = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert "projected onto the nearest joint lines" in r.stderr
    doc = json.loads(r.stdout)
    assert {"convention", "rows", "q_nominal", "urdf", "srdf", "task"} <= set(doc)
    assert doc["convention"] == "standard" and doc["task"] == "spatial"
    assert set(doc["rows"][0]) >= {"alpha", "a", "theta", "d", "type"}
    np.testing.assert_allclose(
        np.abs(np.degrees([r_["alpha"] for r_ in doc["rows"]])),
        np.abs(np.array(dissertation["table_5_3"]["rows"])[:, 0]),
        atol=0.01,
    )
    assert out.read_text() == doc["urdf"] and out.with_suffix(".srdf").read_text() == doc["srdf"]
    Jp = pin_jacobian(doc["urdf"], np.array(doc["q_nominal"]))
    np.testing.assert_allclose(Jp, doc["jacobian"], atol=1e-9)
    # the saved table emits the same arm
    from ftpin.io.tables import read_table

    t = read_table(tmp_path / "arm.yaml")
    np.testing.assert_allclose(t.jacobian(), Jp, atol=1e-9)
    # an existing output is refused, exit status 2, no traceback, nothing rewritten
    before = out.stat().st_mtime_ns
    r2 = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert r2.returncode == 2 and "Traceback" not in r2.stderr
    assert "exists; pass force=True (CLI: --force)" in r2.stderr
    assert out.stat().st_mtime_ns == before


def test_cli_design_orientation_and_bad_input(dissertation: dict, tmp_path) -> None:  # type: ignore[no-untyped-def]
    jf = tmp_path / "W.json"
    jf.write_text(json.dumps(dissertation["jacobian_7_19"]["J"]))
    base = [sys.executable, "-m", "ftpin", "design", "from-jacobian"]
    r = subprocess.run(
        [*base, str(jf), "--kind", "orientation", "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["task"] == "orientation" and doc["urdf_path"] is None
    np.testing.assert_allclose([row["a"] for row in doc["rows"]], 0, atol=1e-12)
    r = subprocess.run([*base, str(jf)], capture_output=True, text=True, check=False)
    assert r.returncode == 2 and "kind='position' or kind='orientation'" in r.stderr
    assert "Traceback" not in r.stderr
    # the dissertation's own completion (5.11) of the same orientation rows, given as a file
    J511 = np.array(dissertation["jacobian_5_11"]["J"])
    np.save(tmp_path / "rows.npy", J511[3:])
    np.save(tmp_path / "moments.npy", J511[:3])
    r = subprocess.run(
        [
            *base,
            str(tmp_path / "rows.npy"),
            "--kind",
            "orientation",
            "--complement",
            str(tmp_path / "moments.npy"),
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    np.testing.assert_allclose(json.loads(r.stdout)["jacobian"], J511, atol=2e-4)
    sing = tmp_path / "sing.json"  # six parallel axes: rank 3
    cols = [[0, -0.1 * i, 0, 0, 0, 1.0] for i in range(6)]  # axes z through (0.1 i, 0, 0)
    sing.write_text(json.dumps(np.array(cols).T.tolist()))
    r = subprocess.run(
        [*base, str(sing), "--joint-types", "RRRRRR"], capture_output=True, text=True, check=False
    )
    assert r.returncode == 2 and "singular (rank" in r.stderr and "--allow-singular" in r.stderr
    r = subprocess.run(
        [*base, str(sing), "--allow-singular", "-o", str(tmp_path / "s.urdf")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0 and "warning: the spatial design Jacobian is singular" in r.stderr
    assert (tmp_path / "s.urdf").exists()
    bad = tmp_path / "bad.json"
    bad.write_text("[[1, 2], [3]]")
    r = subprocess.run([*base, str(bad)], capture_output=True, text=True, check=False)
    assert r.returncode == 2 and "rows have different lengths" in r.stderr


def test_dh_table_constructed_by_hand_equals_synthesis() -> None:
    # a known arm: its nominal Jacobian synthesised back gives the same kinematics
    t = DHTable.standard(
        alpha=[90, -90, 90, -90, 90, 0],
        a=[0.1, 0.4, 0.05, 0.3, 0.2, 0.1],
        theta=[10, 20, 30, 40, 50, 60],
        d=[0.3, 0.1, -0.2, 0.25, 0.0, 0.1],
        degrees=True,
    )
    s = synthesize(t.jacobian())
    np.testing.assert_allclose(s.table.alpha[:-1], t.alpha[:-1], atol=1e-12)
    np.testing.assert_allclose(s.table.a, t.a, atol=1e-12)
    # theta_i, d_i locate the normals along each axis: intrinsic except row 1 (frame 0 is
    # placed at the foot of normal 1 with x_0 = x_1: theta_1 = d_1 = 0)
    np.testing.assert_allclose(s.table.theta[1:], t.theta[1:], atol=1e-12)
    np.testing.assert_allclose(s.table.d[1:], t.d[1:], atol=1e-12)
    assert s.table.theta[0] == 0 and s.table.d[0] == 0
    np.testing.assert_allclose(s.table.jacobian(), t.jacobian(), atol=1e-12)


def test_modified_convention_output(dissertation: dict) -> None:
    J = np.array(dissertation["jacobian_5_15"]["J"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LineProjectionWarning)
        t, q = dh_from_jacobian(J, convention="modified")
        s = synthesize(J)
    assert t.convention == "modified"
    np.testing.assert_allclose(t.jacobian(q), s.jacobian, atol=1e-12)
    np.testing.assert_allclose(pin_jacobian(from_dh(t), q), s.jacobian, atol=1e-9)
    # Craig's alpha_{i-1}, a_{i-1} are the standard alpha_i, a_i shifted down one row
    np.testing.assert_allclose(t.a[1:], s.table.a[:-1], atol=1e-12)
    with pytest.raises(DesignError, match="unknown DH convention 'dh'"):
        dh_from_jacobian(J, convention="dh")
    with pytest.raises(DesignError, match="unknown origin 'world'"):
        dh_from_jacobian(J, origin="world")


def test_completion_keeps_design_rows_exactly() -> None:
    # a slightly inconsistent complement is fixed in the complement, never in the design
    rng = np.random.default_rng(8)
    Z = rng.normal(size=(3, 6))
    Z /= np.linalg.norm(Z, axis=0)
    M = np.cross(rng.normal(size=(6, 3)), Z.T).T + 1e-5 * Z  # moments nearly perpendicular
    with pytest.warns(LineProjectionWarning):
        s = synthesize(Z, kind="orientation", complement=M)
    np.testing.assert_array_equal(s.jacobian[3:], Z)
    np.testing.assert_allclose(np.sum(s.jacobian[:3] * Z, axis=0), 0, atol=1e-15)
    V = rng.normal(size=(3, 6))
    A = np.cross(rng.normal(size=(6, 3)), V.T).T
    A = A / np.linalg.norm(A, axis=0) + 1e-5 * V
    with pytest.warns(LineProjectionWarning):
        s = synthesize(V, kind="position", complement=A)
    np.testing.assert_array_equal(s.jacobian[:3], V)
    np.testing.assert_allclose(pin_jacobian(from_dh(s.table), s.q_nominal)[:3], V, atol=1e-9)
    with pytest.raises(DesignError, match="completing axis is parallel"):
        synthesize(V, kind="position", complement=V)


def _rcol(p: list[float], z: list[float]) -> np.ndarray:
    u = np.array(z, dtype=float) / np.linalg.norm(z)
    return np.r_[np.cross(p, u), u]


def _pcol(z: list[float]) -> np.ndarray:
    return np.r_[np.array(z, dtype=float) / np.linalg.norm(z), 0, 0, 0]


_GENERIC = [
    _rcol([0, 1, 0], [1, 0, 0]),
    _rcol([0, 0, 1], [0, 1, 0]),
    _rcol([0.3, 0.2, 0], [1, 1, 0]),
]
EDGE_CASES = {
    "coincident axes 1, 2 (opposite)": [
        _rcol([1, 0, 0], [0, 0, 1]),
        _rcol([1, 0, 0], [0, 0, -1]),
        *_GENERIC,
        _rcol([0, 0, 0.5], [0, 1, 1]),
    ],
    "last axis through the tool point": [
        _rcol([1, 0, 0], [0, 0, 1]),
        *_GENERIC,
        _rcol([0, 0, 0.5], [0, 1, 1]),
        _rcol([0, 0, 0], [1, 0, 1]),
    ],
    "first axis through the tool point": [
        _rcol([0, 0, 0], [0, 0, 1]),
        *_GENERIC,
        _rcol([0, 0, 0.5], [0, 1, 1]),
        _rcol([0.2, 0, 0], [1, 0, 1]),
    ],
    "prismatic first, parallel prismatic pair, prismatic last": [
        _pcol([0, 0, 1]),
        _pcol([0, 0, 1]),
        *_GENERIC,
        _rcol([0, 0, 0.5], [0, 1, 1]),
        _pcol([1, 0, 0]),
    ],
    "three parallel axes": [
        _rcol([1, 0, 0], [0, 0, 1]),
        _rcol([2, 0, 0], [0, 0, 1]),
        _rcol([3, 1, 0], [0, 0, -1]),
        *_GENERIC,
    ],
    "Cartesian base and a wrist at the tool point": [
        _pcol([1, 0, 0]),
        _pcol([0, 1, 0]),
        _pcol([0, 0, 1]),
        _rcol([0, 0, 0], [0, 0, 1]),
        _rcol([0, 0, 0], [0, 1, 0]),
        _rcol([0, 0, 0], [1, 0, 0]),
    ],
}


@pytest.mark.parametrize("case", list(EDGE_CASES))
def test_edge_case_structures_round_trip(case: str) -> None:
    J = np.array(EDGE_CASES[case]).T
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SingularDesignWarning)
        s = synthesize(J, allow_singular=True)
    assert s.joint_types == "".join("R" if np.linalg.norm(c[3:]) > 0 else "P" for c in J.T)
    np.testing.assert_allclose(s.table.jacobian(), J, atol=1e-12)
    np.testing.assert_allclose(pin_jacobian(from_dh(s.table), s.q_nominal), J, atol=1e-12)
    assert min(s.table.a) >= 0


@pytest.mark.parametrize(
    ("jac", "tab", "atol"),
    [("jacobian_7_16", "table_7_1", 0.01), ("jacobian_7_19", "table_7_2", 0.06)],
)
def test_wrist_tables_from_orientational_jacobians(
    dissertation: dict, jac: str, tab: str, atol: float
) -> None:
    W = np.array(dissertation[jac]["J"], dtype=float)
    s = quiet_synthesis(W, kind="orientation")
    ref = np.array(dissertation[tab]["rows"], dtype=float)
    np.testing.assert_allclose(np.abs(np.degrees(s.table.alpha)), np.abs(ref[:, 0]), atol=atol)
    np.testing.assert_allclose(s.table.a, 0, atol=1e-12)
    np.testing.assert_allclose(s.table.d, 0, atol=1e-12)
    np.testing.assert_allclose(pin_jacobian(from_dh(s.table), s.q_nominal)[3:], W, atol=2e-4)


def test_joint_limit_refused_before_synthesis() -> None:
    from ftpin.limits import MAX_URDF_JOINTS, LimitError

    n = MAX_URDF_JOINTS + 1
    z = np.tile([[0.0], [0.0], [1.0]], n)
    J = np.vstack([np.cross(np.random.default_rng(0).standard_normal((n, 3)), z.T).T, z])
    with pytest.raises(LimitError, match=rf"number of columns \(joints\) is {n}, over the limit"):
        synthesize(J)


def test_complete_jacobian_refuses_nan_and_wrong_joint_types() -> None:
    A = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    with pytest.raises(DesignError, match="non-finite"):  # was a (6, 2) of NaN
        complete_jacobian(np.where(A == 1, np.nan, A), "position")
    with pytest.raises(DesignError, match="2 letters R or P"):  # 'P' then nothing was used
        complete_jacobian(A, "position", joint_types="P")
    np.testing.assert_array_equal(complete_jacobian(A, "position", joint_types="pp")[3:], 0)


def test_a_complement_of_a_spatial_design_is_refused() -> None:
    # complete_jacobian returned the 6 x n design and dropped the complement without a word
    # (ftpin design from-jacobian J.json --complement wrist)
    J = np.vstack([np.zeros((3, 2)), np.eye(3)[:, :2]])
    np.testing.assert_array_equal(complete_jacobian(J, "spatial"), J)
    for complement in ("wrist", "unit", np.ones((3, 2))):
        with pytest.raises(DesignError, match=r"a spatial .* design is complete"):
            complete_jacobian(J, "spatial", complement=complement)
