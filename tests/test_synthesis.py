"""Jacobian -> DH synthesis: the seed's tables (ch. 5, 7), exact round trips through URDF and
Pinocchio, column symmetries, fault tolerance preserved, and bad input."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings
from itertools import combinations

import numpy as np
import pytest
from conftest_dh import kabsch, pin_jacobian, random_lines, random_table, seed_table
from scipy.optimize import minimize

from ftpin.design.dh import DHTable
from ftpin.design.symmetry import (
    apply_symmetry,
    flip_columns,
    flip_joint,
    flip_joints,
    permute_columns,
    permute_joints,
    preserved_rows,
    structure_signature,
)
from ftpin.design.synthesis import (
    LineProjectionWarning,
    SingularDesignWarning,
    complete_jacobian,
    dh_from_jacobian,
    dh_from_lines,
    nearest_line,
    synthesize,
)
from ftpin.errors import DesignError
from ftpin.indices import relative_manipulabilities
from ftpin.io.urdf.emit import from_dh


def _synth(J: np.ndarray, **kw: object):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LineProjectionWarning)
        return synthesize(J, **kw)  # type: ignore[arg-type]


def _deg_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs((np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0)


# (Jacobian, table, |alpha| tolerance [deg], theta tolerance [deg]) -- tolerances are half a
# unit of the last digit the seed prints (Tables 5.1, 5.2: 0.1 deg; others 0.01 deg) plus the
# effect of the seed's rounding of its Jacobians to 4 decimals.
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
def test_seed_tables_from_jacobians(
    seed: dict, jac: str, tab: str, atol_alpha: float, atol_theta: float
) -> None:
    J = np.array(seed[jac]["J"], dtype=float)
    ref = np.array(seed[tab]["rows"], dtype=float)
    with pytest.warns(LineProjectionWarning, match="projected onto the nearest joint lines"):
        s = synthesize(J)
    t = s.table
    alpha = np.degrees(t.alpha)
    np.testing.assert_allclose(np.abs(alpha), np.abs(ref[:, 0]), atol=atol_alpha)
    # a to 0.001 (Table 5.6 prints a_1 = 1.4600, its sign-flipped twin Table 5.8 1.4609; the
    # synthesis gives 1.46096, so 5.6 has a typo in the last digits)
    np.testing.assert_allclose(t.a, ref[:, 1], atol=1e-3)
    # the synthesis uses the seed's frame choices, so signs, theta and d agree as well
    assert np.all(_deg_diff(alpha, ref[:, 0]) <= atol_alpha)
    assert np.all(_deg_diff(np.degrees(t.theta), ref[:, 2]) <= atol_theta)
    np.testing.assert_allclose(t.d, ref[:, 3], atol=3e-4)
    # the rounded input is accepted within the stated tolerance and projected
    assert 1e-5 < s.max_projection < 2e-4


@pytest.mark.parametrize(("jac", "tab", "atol_alpha", "atol_theta"), SEED_CASES)
def test_seed_round_trip_through_pinocchio(
    seed: dict, jac: str, tab: str, atol_alpha: float, atol_theta: float
) -> None:
    J = np.array(seed[jac]["J"], dtype=float)
    s = _synth(J)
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
def test_seed_tables_reproduce_seed_jacobians(
    seed: dict, tab: str, jac: str, theta: list | None, atol: float
) -> None:
    """The seed's tables, emitted as standard DH with the base at the world origin, give the
    seed's Jacobians up to a rotation of the base: R carries the base z axis onto the design's
    first axis (for (5.10)-(5.13), (7.16), (7.19) that axis is z, so R is about z)."""
    t = seed_table(seed[tab]["rows"], theta)
    B = np.array(seed[jac]["J"], dtype=float)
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


def test_table_7_1_published_theta_does_not_reproduce(seed: dict) -> None:
    # SPEC §5: the printed theta column (0, -106.10, -73.90) is not (7.16) under standard DH
    t = seed_table(seed["table_7_1"]["rows"])
    A = pin_jacobian(from_dh(t), t.q_nominal)[3:]
    B = np.array(seed["jacobian_7_16"]["J"])
    assert np.abs(kabsch(A, B) @ A - B).max() > 0.1


def test_sign_flip_rule_between_tables_5_6_and_5_8(seed: dict) -> None:
    # the seed's rule (sec. 5.4) applied to the seed's own Table 5.6 gives its Table 5.8
    t56 = np.array(seed["table_5_6"]["rows"], dtype=float)
    t58 = np.array(seed["table_5_8"]["rows"], dtype=float)
    j = 3  # column 4, 0-based
    expect = t56.copy()
    expect[j - 1, 0] += 180
    expect[j, 0] += 180
    expect[j, 2] *= -1
    expect[j, 3] *= -1
    assert np.all(_deg_diff(expect[:, 0], t58[:, 0]) < 0.011)
    np.testing.assert_allclose(expect[:, 2], t58[:, 2], atol=0.011)
    np.testing.assert_allclose(expect[:, 3], t58[:, 3], atol=1.5e-4)
    # and ftpin's flip_joint applied to the synthesis of (5.15) is the synthesis of (5.17)
    J15 = np.array(seed["jacobian_5_15"]["J"])
    J17 = np.array(seed["jacobian_5_17"]["J"])
    np.testing.assert_allclose(flip_columns(J15, [j]), J17, atol=0)
    a, b = _synth(J15).table, _synth(J17).table
    f = flip_joint(a, j)
    assert np.all(_deg_diff(np.degrees(f.alpha), np.degrees(b.alpha)) < 1e-9)
    np.testing.assert_allclose(f.theta, b.theta, atol=1e-9)
    np.testing.assert_allclose(f.d, b.d, atol=1e-9)
    np.testing.assert_allclose(f.a, b.a, atol=1e-9)


def test_permutation_rule_tables_5_6_and_5_7(seed: dict) -> None:
    order = [0, 2, 3, 4, 5, 6, 7, 1]  # (5.16): column 2 moved to the end
    J15 = np.array(seed["jacobian_5_15"]["J"])
    np.testing.assert_allclose(permute_columns(J15, order), seed["jacobian_5_16"]["J"], atol=0)
    pairs = preserved_rows(order)
    assert pairs == ((2, 3), (3, 4), (4, 5), (5, 6))  # seed: rows 3-6 of 5.7 = rows 4-7 of 5.6
    t56 = np.array(seed["table_5_6"]["rows"])
    t57 = np.array(seed["table_5_7"]["rows"])
    for k, o in pairs:
        np.testing.assert_allclose(t57[k], t56[o], atol=1e-3)
    t = _synth(J15).table
    p = permute_joints(t, order)
    for k, o in pairs:
        for col in ("alpha", "a", "theta", "d"):
            assert abs(getattr(p, col)[k] - getattr(t, col)[o]) < 1e-9
    np.testing.assert_allclose(
        pin_jacobian(from_dh(p), p.q_nominal), t.jacobian()[:, order], atol=1e-9
    )
    # (5.13): columns 2, 3 swapped keeps rows 5 and 6 (seed sec. 5.4)
    assert preserved_rows([0, 2, 1, 3, 4, 5]) == ((4, 4), (5, 5))


def test_permutation_keeps_fault_tolerance(seed: dict) -> None:
    t = _synth(np.array(seed["jacobian_5_15"]["J"])).table
    order = [3, 1, 7, 0, 6, 2, 5, 4]
    p = permute_joints(t, order)
    Jp = pin_jacobian(from_dh(p), p.q_nominal)
    J = t.jacobian()
    for f in (1, 2):
        sets = list(combinations(range(8), f))
        rho_new = relative_manipulabilities(Jp, f)
        rho_old = relative_manipulabilities(J, f)
        for k, S in enumerate(sets):
            old = tuple(sorted(order[i] for i in S))
            assert math.isclose(rho_new[k], rho_old[sets.index(old)], abs_tol=1e-9)


def test_flip_joint_rule_random_tables() -> None:
    rng = np.random.default_rng(5)
    for conv in ("standard", "modified"):
        for _ in range(3):
            t = random_table(rng, 6, conv)
            for j in (0, 2, 5):
                f = flip_joint(t, j)
                J = t.jacobian()
                J[:, j] *= -1
                np.testing.assert_allclose(f.jacobian(), J, atol=1e-12)
                np.testing.assert_allclose(pin_jacobian(from_dh(f), f.q_nominal), J, atol=1e-9)
            both = flip_joints(t, [1, 4])
            np.testing.assert_allclose(np.abs(both.jacobian()), np.abs(t.jacobian()), atol=1e-12)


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


def test_orientation_design_wrist_and_unit_completion(seed: dict) -> None:
    W = np.array(seed["jacobian_7_19"]["J"], dtype=float)  # 3 x 6, equally fault tolerant
    for comp in (None, "wrist", "unit"):
        s = _synth(W, kind="orientation", complement=comp)
        Jp = pin_jacobian(from_dh(s.table), s.q_nominal)
        np.testing.assert_allclose(Jp, s.jacobian, atol=1e-9)
        np.testing.assert_allclose(Jp[3:], W, atol=2e-4)  # the design rows, to rounding
        if comp != "unit":
            np.testing.assert_allclose(Jp[:3], 0, atol=1e-12)  # spherical wrist
            np.testing.assert_allclose(s.table.a, 0, atol=1e-12)
        # equally fault tolerant to two failures (seed (5.8)): rho_i = 1/sqrt2, rho_ij = 1/sqrt5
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


def test_position_design_completion(seed: dict) -> None:
    P = np.array(seed["jacobian_5_9"]["J"], dtype=float)  # 3 x 6 positional (5.9)
    s = _synth(P, kind="position")
    Jp = pin_jacobian(from_dh(s.table), s.q_nominal)
    np.testing.assert_allclose(Jp[:3], P, atol=1e-12)  # positional rows kept exactly
    np.testing.assert_allclose(np.linalg.norm(Jp[3:], axis=0), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(Jp[:3] * Jp[3:], axis=0), 0.0, atol=1e-12)
    for f in (1, 2, 3):
        np.testing.assert_allclose(
            relative_manipulabilities(Jp[:3], f), relative_manipulabilities(P, f), atol=1e-9
        )
    np.testing.assert_allclose(relative_manipulabilities(Jp[:3], 2), 1 / math.sqrt(5), atol=2e-4)
    # the seed's own completion (5.10) passes as a complement
    J510 = np.array(seed["jacobian_5_10"]["J"])
    s2 = _synth(J510[:3], kind="position", complement=J510[3:])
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
    with pytest.raises(DesignError, match="no columns"):
        synthesize(np.zeros((6, 0)))


def test_non_numeric_and_misshapen_input_names_the_argument() -> None:
    # every design entry point turns numpy's conversion / shape errors into a DesignError
    cases = [
        (lambda: synthesize([["a"] * 6] * 6), "design Jacobian must be numbers"),
        (lambda: synthesize([[1.0, 2.0], [3.0]]), "design Jacobian must be numbers"),
        (lambda: synthesize(_good(), tol="0.1"), "tol must be a finite number"),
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


def test_cli_design_from_jacobian(seed: dict, tmp_path) -> None:  # type: ignore[no-untyped-def]
    jf = tmp_path / "J.json"
    jf.write_text(json.dumps({"jacobian": seed["jacobian_5_11"]["J"]}))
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
        np.abs(np.array(seed["table_5_3"]["rows"])[:, 0]),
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


def test_cli_design_orientation_and_bad_input(seed: dict, tmp_path) -> None:  # type: ignore[no-untyped-def]
    jf = tmp_path / "W.json"
    jf.write_text(json.dumps(seed["jacobian_7_19"]["J"]))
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
    # the seed's own completion (5.11) of the same orientation rows, given as a file
    J511 = np.array(seed["jacobian_5_11"]["J"])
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


def test_modified_convention_output(seed: dict) -> None:
    J = np.array(seed["jacobian_5_15"]["J"])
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
    seed: dict, jac: str, tab: str, atol: float
) -> None:
    W = np.array(seed[jac]["J"], dtype=float)
    s = _synth(W, kind="orientation")
    ref = np.array(seed[tab]["rows"], dtype=float)
    np.testing.assert_allclose(np.abs(np.degrees(s.table.alpha)), np.abs(ref[:, 0]), atol=atol)
    np.testing.assert_allclose(s.table.a, 0, atol=1e-12)
    np.testing.assert_allclose(s.table.d, 0, atol=1e-12)
    np.testing.assert_allclose(pin_jacobian(from_dh(s.table), s.q_nominal)[3:], W, atol=2e-4)


def test_structure_signature_groups_sign_flips(seed: dict) -> None:
    t15 = _synth(np.array(seed["jacobian_5_15"]["J"])).table
    t17 = _synth(np.array(seed["jacobian_5_17"]["J"])).table
    t16 = _synth(np.array(seed["jacobian_5_16"]["J"])).table
    assert structure_signature(t15, decimals=6) == structure_signature(t17, decimals=6)
    assert structure_signature(t15, decimals=6) != structure_signature(t16, decimals=6)
    rng = np.random.default_rng(33)
    for conv in ("standard", "modified"):
        t = random_table(rng, 6, conv)
        for flips in ([0], [5], [1, 2, 4], list(range(6))):
            f = flip_joints(t, flips)
            assert structure_signature(f) == structure_signature(t)
            np.testing.assert_allclose(
                f.jacobian() @ np.diag([-1.0 if j in flips else 1.0 for j in range(6)]),
                t.jacobian(),
                atol=1e-12,
            )


def test_apply_symmetry(seed: dict) -> None:
    t = _synth(np.array(seed["jacobian_5_15"]["J"])).table
    order = [1, 0, 2, 3, 4, 5, 6, 7]
    new = apply_symmetry(t, order, flips=[3])
    J = t.jacobian()[:, order]
    J[:, 3] *= -1
    np.testing.assert_allclose(pin_jacobian(from_dh(new), new.q_nominal), J, atol=1e-9)
    assert apply_symmetry(t) == t


def test_permute_joints_of_an_arm_with_fewer_than_six_joints() -> None:
    # a 5-joint arm: its 6 x 5 Jacobian cannot be full rank, the permutation still is an arm
    rng = np.random.default_rng(11)
    t = DHTable.standard(
        alpha=rng.uniform(-2, 2, 5),
        a=rng.uniform(0.1, 1, 5),
        theta=rng.uniform(-2, 2, 5),
        d=rng.uniform(-0.5, 0.5, 5),
        joint_types="RRPRR",
    )
    order = [4, 2, 0, 3, 1]
    p = permute_joints(t, order)
    np.testing.assert_allclose(
        pin_jacobian(from_dh(p), p.q_nominal), t.jacobian()[:, order], atol=1e-9
    )


def test_permute_joints_of_a_planar_arm_singular_in_space() -> None:
    # a planar 7R arm: n >= 6 but its 6 x 7 Jacobian has rank 3, so there is no spatial
    # design to synthesise from; the permutation is still built straight from the lines
    t = DHTable.standard(alpha=[0.0] * 7, a=[1.0] * 7, theta=np.linspace(0.1, 0.7, 7), d=[0.0] * 7)
    assert np.linalg.matrix_rank(t.jacobian()) == 3
    order = [6, 5, 4, 3, 2, 1, 0]
    for conv in ("standard", "modified"):
        p = permute_joints(t, order, convention=conv)
        assert p.convention == conv
        np.testing.assert_allclose(
            pin_jacobian(from_dh(p), p.q_nominal), t.jacobian()[:, order], atol=1e-9
        )
