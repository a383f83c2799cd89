"""Column symmetries of a design and their DH tables: the dissertation's sign-flip and
permutation rules (sec. 5.4, Tables 5.6-5.8), checked against Pinocchio on the emitted URDF."""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np
import pytest
from dh_tables import deg_diff, pin_jacobian, quiet_synthesis, random_table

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
from ftpin.dh import DHTable
from ftpin.errors import DesignError
from ftpin.indices import relative_manipulabilities
from ftpin.io.urdf.emit import from_dh


def test_sign_flip_rule_between_tables_5_6_and_5_8(dissertation: dict) -> None:
    # the dissertation's rule (sec. 5.4) applied to its own Table 5.6 gives its Table 5.8
    t56 = np.array(dissertation["table_5_6"]["rows"], dtype=float)
    t58 = np.array(dissertation["table_5_8"]["rows"], dtype=float)
    j = 3  # column 4, 0-based
    expect = t56.copy()
    expect[j - 1, 0] += 180
    expect[j, 0] += 180
    expect[j, 2] *= -1
    expect[j, 3] *= -1
    assert np.all(deg_diff(expect[:, 0], t58[:, 0]) < 0.011)
    np.testing.assert_allclose(expect[:, 2], t58[:, 2], atol=0.011)
    np.testing.assert_allclose(expect[:, 3], t58[:, 3], atol=1.5e-4)
    # and ftpin's flip_joint applied to the synthesis of (5.15) is the synthesis of (5.17)
    J15 = np.array(dissertation["jacobian_5_15"]["J"])
    J17 = np.array(dissertation["jacobian_5_17"]["J"])
    np.testing.assert_allclose(flip_columns(J15, [j]), J17, atol=0)
    a, b = quiet_synthesis(J15).table, quiet_synthesis(J17).table
    f = flip_joint(a, j)
    assert np.all(deg_diff(np.degrees(f.alpha), np.degrees(b.alpha)) < 1e-9)
    np.testing.assert_allclose(f.theta, b.theta, atol=1e-9)
    np.testing.assert_allclose(f.d, b.d, atol=1e-9)
    np.testing.assert_allclose(f.a, b.a, atol=1e-9)


def test_permutation_rule_tables_5_6_and_5_7(dissertation: dict) -> None:
    order = [0, 2, 3, 4, 5, 6, 7, 1]  # (5.16): column 2 moved to the end
    J15 = np.array(dissertation["jacobian_5_15"]["J"])
    np.testing.assert_allclose(
        permute_columns(J15, order), dissertation["jacobian_5_16"]["J"], atol=0
    )
    pairs = preserved_rows(order)
    assert pairs == (
        (2, 3),
        (3, 4),
        (4, 5),
        (5, 6),
    )  # dissertation: rows 3-6 of 5.7 = rows 4-7 of 5.6
    t56 = np.array(dissertation["table_5_6"]["rows"])
    t57 = np.array(dissertation["table_5_7"]["rows"])
    for k, o in pairs:
        np.testing.assert_allclose(t57[k], t56[o], atol=1e-3)
    t = quiet_synthesis(J15).table
    p = permute_joints(t, order)
    for k, o in pairs:
        for col in ("alpha", "a", "theta", "d"):
            assert abs(getattr(p, col)[k] - getattr(t, col)[o]) < 1e-9
    np.testing.assert_allclose(
        pin_jacobian(from_dh(p), p.q_nominal), t.jacobian()[:, order], atol=1e-9
    )
    # (5.13): columns 2, 3 swapped keeps rows 5 and 6 (dissertation sec. 5.4)
    assert preserved_rows([0, 2, 1, 3, 4, 5]) == ((4, 4), (5, 5))


def test_permutation_keeps_fault_tolerance(dissertation: dict) -> None:
    t = quiet_synthesis(np.array(dissertation["jacobian_5_15"]["J"])).table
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


def test_structure_signature_groups_sign_flips(dissertation: dict) -> None:
    t15 = quiet_synthesis(np.array(dissertation["jacobian_5_15"]["J"])).table
    t17 = quiet_synthesis(np.array(dissertation["jacobian_5_17"]["J"])).table
    t16 = quiet_synthesis(np.array(dissertation["jacobian_5_16"]["J"])).table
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


def test_apply_symmetry(dissertation: dict) -> None:
    t = quiet_synthesis(np.array(dissertation["jacobian_5_15"]["J"])).table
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


def test_the_table_functions_refuse_what_is_not_a_table() -> None:
    # a Jacobian or None passed for the table escaped as AttributeError ('no attribute n')
    J = np.eye(6)
    for call in (
        lambda: flip_joint(None, 0),  # type: ignore[arg-type]
        lambda: flip_joints(J, [0]),  # type: ignore[arg-type]
        lambda: permute_joints(J, [1, 0]),  # type: ignore[arg-type]
        lambda: apply_symmetry(J, [1, 0]),  # type: ignore[arg-type]
        lambda: structure_signature(J),  # type: ignore[arg-type]
    ):
        with pytest.raises(DesignError, match="expected a DHTable"):
            call()
    table = DHTable.standard(alpha=[0, 0], a=[1, 1], theta=[0, 0], d=[0, 0])
    with pytest.raises(DesignError, match="decimals must be an integer"):
        structure_signature(table, decimals=1.5)  # type: ignore[arg-type]


@pytest.mark.parametrize("decimals", [13, -1, 2.5, 10**400])
def test_structure_signature_refuses_a_bad_rounding(decimals: object) -> None:
    # 10**400 made 10.0**-decimals raise OverflowError before the check existed
    table = random_table(np.random.default_rng(0), 4)
    with pytest.raises(DesignError, match=r"decimals must be an integer 0\.\.12"):
        structure_signature(table, decimals=decimals)  # type: ignore[arg-type]
