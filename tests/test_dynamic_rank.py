"""The rank rule of the dynamic indices (docs/theory.md §3): a dynamic index is 0 when its
kinematic matrix K (J_A, or J_A - J_F (H_FF)^-1 H_FA with free-swinging joints) is rank
deficient by SINGULAR_RTOL, never because J H^-1 mixes the scales of the inertia into it.

Independent sources: closed forms, exact rational arithmetic (fractions.Fraction) on the
float64 J and H, and Pinocchio's reduced model (buildReducedModel + crba) for H_AA.
"""

from __future__ import annotations

import warnings
from fractions import Fraction
from math import sqrt

import numpy as np
import pytest

import ftpin
from ftpin import indices as ix
from ftpin.analysis import BatchIndices
from ftpin.arm import Arm, FtpinWarning

Matrix = list[list[Fraction]]


# --------------------------------------------------------------------------- exact arithmetic
def _exact(A: np.ndarray) -> Matrix:
    return [[Fraction(float(x)) for x in row] for row in np.atleast_2d(A)]


def _mul(A: Matrix, B: Matrix) -> Matrix:
    return [
        [
            sum((a * b for a, b in zip(row, col, strict=True)), Fraction(0))
            for col in zip(*B, strict=True)
        ]
        for row in A
    ]


def _inv(A: Matrix) -> Matrix:
    """Gauss-Jordan elimination in exact rational arithmetic."""
    k = len(A)
    M = [row[:] + [Fraction(int(i == j)) for j in range(k)] for i, row in enumerate(A)]
    for c in range(k):
        p = next(r for r in range(c, k) if M[r][c] != 0)
        M[c], M[p] = M[p], M[c]
        piv = M[c][c]
        M[c] = [x / piv for x in M[c]]
        for r in range(k):
            if r != c and M[r][c] != 0:
                f = M[r][c]
                M[r] = [x - f * y for x, y in zip(M[r], M[c], strict=True)]
    return [row[k:] for row in M]


def _det(A: Matrix) -> Fraction:
    M = [row[:] for row in A]
    k, det = len(M), Fraction(1)
    for c in range(k):
        p = next((r for r in range(c, k) if M[r][c] != 0), None)
        if p is None:
            return Fraction(0)
        if p != c:
            M[c], M[p] = M[p], M[c]
            det = -det
        det *= M[c][c]
        for r in range(c + 1, k):
            f = M[r][c] / M[c][c]
            M[r] = [x - f * y for x, y in zip(M[r], M[c], strict=True)]
    return det


def exact_index(J: np.ndarray, H: np.ndarray, locked=(), free=(), published=False) -> float:
    """w(J_R X) with X = ((H_RR)^-1)[R, A] (physical) or (H^-1)[R, A] (published (4.23)),
    R = joints not locked, A = joints that work: the definitions of docs/theory.md §3,
    evaluated exactly (det(M M^T) as a fraction) and rounded once."""
    n = J.shape[1]
    R = [j for j in range(n) if j not in locked]
    A = [j for j in R if j not in free]
    He = _exact(H)
    if published:
        Hi = _inv(He)
        X = [[Hi[i][j] for j in A] for i in R]
    else:
        HRi = _inv([[He[i][j] for j in R] for i in R])
        X = [[HRi[R.index(i)][R.index(j)] for j in A] for i in R]
    JR = [[Fraction(float(J[r, j])) for j in R] for r in range(J.shape[0])]
    M = _mul(JR, X)
    return sqrt(float(_det(_mul(M, [list(c) for c in zip(*M, strict=True)]))))


# --------------------------------------------------------------------------- closed forms
E = 1e-6  # the second link's inertia [kg m^2]
SX = 1e-3  # the first joint's rate gain [m/rad]


def _closed(a: float, b: float, c: float, d: float) -> tuple[np.ndarray, np.ndarray]:
    """J = [[SX, 0, a, 0], [0, 1, b, 0]], H = [[1, 0, c, d], [0, E, 0, 0], [c, 0, 1, 0],
    [d, 0, 0, 1]] (positive definite for c^2 + d^2 < 1)."""
    J = np.array([[SX, 0.0, a, 0.0], [0.0, 1.0, b, 0.0]])
    H = np.array([[1.0, 0.0, c, d], [0.0, E, 0.0, 0.0], [c, 0.0, 1.0, 0.0], [d, 0.0, 0.0, 1.0]])
    return J, H


@pytest.mark.parametrize("b,c,d", [(2.0, 0.5, 0.3), (-1.5, 0.4, -0.5)])
def test_full_rank_kinematic_matrix_with_a_badly_scaled_inertia(b, c, d):
    """In closed form (a = 0), joints 2 and 3 failed, A = (0, 1):

    * locked 2, 3: J_A = diag(SX, 1), H_AA = diag(1, E): d^l = SX / E; published
      (H^-1)_AA = S^-1 with S = H_AA - H_AC H_CC^-1 H_CA = diag(1 - c^2 - d^2, E):
      SX / ((1 - c^2 - d^2) E);
    * joint 3 locked, joint 2 free (mixed): K = J_A - J_2 H_22^-1 H_2A = [[SX, 0], [-bc, 1]],
      X = diag(1 - c^2, E)^-1: SX / ((1 - c^2) E); published: SX / ((1 - c^2 - d^2) E);
    * joint 2 free, 3 working: its definition evaluated exactly.

    Every K has cond(K) ~ 1e3, far from rank deficient, while J_A X has cond ~ 1e9 (SX and
    1 / E): the rule on J_A X (before) reported all of them as 0."""
    J, H = _closed(0.0, b, c, d)
    g = 1 - c * c - d * d
    locked, pub_locked = SX / E, SX / (g * E)
    mixed, pub_mixed = SX / ((1 - c * c) * E), SX / (g * E)
    for got, want in (
        (ix.dynamic_locked(J, H, [2, 3]), locked),
        (ix.dynamic_locked_published(J, H, [2, 3]), pub_locked),
        (ix.dynamic_mixed(J, H, [3], [2]), mixed),
        (ix.dynamic_mixed_published(J, H, [3], [2]), pub_mixed),
        (ix.dynamic_free(J, H, 2), exact_index(J, H, free=(2,))),
    ):
        assert float(got) == pytest.approx(want, rel=1e-9)
    # the batch agrees (same J and H, two rows)
    bi = BatchIndices(np.stack([J, J]), np.stack([H, H]))
    np.testing.assert_allclose(bi.dynamic_locked([(2, 3)])[:, 0], locked, rtol=1e-9)
    np.testing.assert_allclose(
        bi.dynamic_locked([(2, 3)], published=True)[:, 0], pub_locked, rtol=1e-9
    )
    np.testing.assert_allclose(bi.dynamic_mixed([3], [2]), mixed, rtol=1e-9)
    np.testing.assert_allclose(
        bi.dynamic_free([(2,)])[:, 0], exact_index(J, H, free=(2,)), rtol=1e-9
    )


def test_rank_deficient_kinematic_matrix_gives_exactly_zero():
    """a c = SX: K = [[0, 0], [-b c, 1]] has rank 1, so the free-swinging joint 2 (joint 3
    locked) leaves the task direction x without any acceleration: the index is exactly 0,
    by the rule, in the single functions and in the batch. Locking the same joints keeps
    J_A = diag(SX, 1) of full rank: SX / E."""
    c = 0.5
    J, H = _closed(SX / c, 1.0, c, 0.1)
    assert float(ix.dynamic_mixed(J, H, [3], [2])) == 0.0
    assert float(ix.dynamic_mixed_published(J, H, [3], [2])) == 0.0
    assert float(ix.dynamic_locked(J, H, [2, 3])) == pytest.approx(SX / E, rel=1e-9)
    J3, H3 = J[:, :3], H[:3, :3]  # joint 3 removed from the arm: joint 2 free alone
    assert float(ix.dynamic_free(J3, H3, 2)) == 0.0
    bi = BatchIndices(np.stack([J3, J3]), np.stack([H3, H3]))
    assert (bi.dynamic_free([(2,)]) == 0.0).all()


# --------------------------------------------------------------------------- SO-101
@pytest.fixture(scope="module")
def so101() -> Arm:
    return Arm.from_example("so101")


def test_so101_locked_base_joint_is_not_snapped_to_zero(so101):
    """SO-101 at its reference configuration, task planar (vx vy wz), shoulder_pan locked:
    rho = 1.28e-6 > INTOLERANT_TOL (kinematically tolerant) and J_A has
    sigma_min / sigma_max = 3e-7 > SINGULAR_RTOL, so J_A (H_AA)^-1 has rank 3 = m
    (H_AA is positive definite). Before, the rule on J_A (H_AA)^-1 itself (its
    sigma_min / sigma_max = 4.7e-9, light wrist links) reported d^l = 0: dynamically
    intolerant. The value against exact arithmetic on the same float J and H, and against
    H_AA of Pinocchio's reduced model (buildReducedModel + crba)."""
    q = so101.q_ref
    J, H = so101.jacobian(q, "planar"), so101.inertia(q)
    rho = float(ix.relative_manipulability(J, 0))
    assert ix.INTOLERANT_TOL < rho < 2e-6
    exact = exact_index(J, H, locked=(0,))
    assert exact == pytest.approx(299.749136, rel=1e-6)
    assert float(ix.dynamic_locked(J, H, 0)) == pytest.approx(exact, rel=1e-8)
    # H_AA from the reduced model, not from deleting rows and columns of H
    red = so101.locked(["shoulder_pan"], q)
    qA = q[1:]
    JA, HA = red.jacobian(qA, "planar"), red.inertia(qA)
    np.testing.assert_allclose(HA, H[1:, 1:], rtol=0, atol=1e-12 * np.abs(H).max())
    # w(J_A (H_AA)^-1) of the reduced model's own matrices, exactly (the float det of
    # M M^T loses 7e-5 of it here); the two models' round-off differ by ~1e-16
    assert float(ix.dynamic_locked(J, H, 0)) == pytest.approx(exact_index(JA, HA), rel=1e-8)
    # the published form, and the report of ftpin.analyze, single and batched
    assert float(ix.dynamic_locked_published(J, H, 0)) == pytest.approx(
        exact_index(J, H, locked=(0,), published=True), rel=1e-8
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FtpinWarning)
        one = ftpin.analyze(so101, q, task="planar", failures=1)
        many = ftpin.analyze(so101, np.stack([q, q]), task="planar", failures=1)
    fr = one.failure(locked=["shoulder_pan"])
    assert not fr.fault_intolerant
    assert fr.dynamic_locked == pytest.approx(exact, rel=1e-8)
    np.testing.assert_allclose(
        many.failure(locked=["shoulder_pan"]).dynamic_locked, exact, rtol=1e-8
    )


@pytest.mark.parametrize(
    "task,locked,free",
    [
        ("planar", (0,), ()),
        ("planar", (4,), ()),
        ("planar", (0, 1), ()),
        ("planar", (), (0,)),
        ("planar", (0,), (3,)),
        ("position", (), (4,)),
        ("vx,vy", (1,), (0,)),
    ],
)
def test_so101_every_form_against_exact_arithmetic(so101, task, locked, free):
    """Every form at a few SO-101 configurations, physical and published, against their
    definitions evaluated exactly: relative error within 1e-8 (the measured worst is 3e-9,
    about eps cond(K) with cond(K) up to 3e6 for these light wrist links)."""
    for q in np.vstack([so101.q_ref, so101.sample(3, seed=1)]):
        J, H = so101.jacobian(q, task), so101.inertia(q)
        for published in (False, True):
            fn = ix.dynamic_mixed_published if published else ix.dynamic_mixed
            got = float(fn(J, H, locked, free))
            assert got == pytest.approx(exact_index(J, H, locked, free, published), rel=1e-8)


@pytest.mark.parametrize("task", ["planar", "position", "vx,vy", "orientation"])
def test_so101_batch_agrees_with_the_single_functions(so101, task):
    """On the same J and H, every index of the batch agrees with ftpin.indices to 1e-10
    relative (the claim of ftpin.analysis.batch_indices; measured worst 1.4e-11), with the
    same zeros."""
    Q = np.vstack([so101.q_ref, so101.sample(150, seed=3)])
    J, H = so101.jacobian(Q, task), so101.inertia(Q)
    bi = BatchIndices(J, H)
    for f in range(1, min(2, bi.r) + 1):
        sets = ix.failure_sets(so101.n, f)

        def each(fn, sets=sets):
            return np.stack([fn(tuple(int(j) for j in s)) for s in sets], axis=1)

        pairs = [
            (bi.relative(sets), ix.relative_manipulabilities(J, f)),
            (bi.reduced(sets), each(lambda s: ix.reduced_manipulability(J, s))),
            (bi.dynamic_locked(sets), each(lambda s: ix.dynamic_locked(J, H, s))),
            (
                bi.dynamic_locked(sets, published=True),
                each(lambda s: ix.dynamic_locked_published(J, H, s)),
            ),
            (bi.dynamic_free(sets), each(lambda s: ix.dynamic_free(J, H, s))),
        ]
        for got, ref in pairs:
            np.testing.assert_array_equal(got == 0, ref == 0)
            np.testing.assert_allclose(got, ref, rtol=1e-10, atol=0)


def test_locked_dynamic_zero_exactly_where_the_reduced_manipulability_is(so101):
    """The rank rule is the kinematic one: for locked sets d^l_L = 0 and w(J_A (H^-1)_AA) = 0
    exactly where w_L = w(J_A) = 0 (4.3) by SINGULAR_RTOL, on SO-101 configurations where
    both happen (task planar: the base and wrist roll joints are nearly parallel to z), and
    in the batch too. Before, 41 of these 4500 physical entries were nonzero with w_L = 0 and 863
    were 0 with w_L > 0."""
    Q = so101.sample(300, seed=7)
    J, H = so101.jacobian(Q, "planar"), so101.inertia(Q)
    bi = BatchIndices(J, H)
    zeros = 0
    for f in (1, 2):
        sets = ix.failure_sets(so101.n, f)
        for k, s in enumerate(sets):
            S = tuple(int(j) for j in s)
            w0 = ix.reduced_manipulability(J, S) == 0
            zeros += int(w0.sum())
            np.testing.assert_array_equal(ix.dynamic_locked(J, H, S) == 0, w0)
            np.testing.assert_array_equal(ix.dynamic_locked_published(J, H, S) == 0, w0)
            np.testing.assert_array_equal(bi.dynamic_locked(sets)[:, k] == 0, w0)
            np.testing.assert_array_equal(bi.reduced(sets)[:, k] == 0, w0)
    assert 0 < zeros < 4500
