"""One decision per failure (docs/theory.md §3): a failure is fault-intolerant exactly when its
unit-free relative index (rho_L, d^u_F / d, rho_L rho^u_F) is at most INTOLERANT_TOL, and then
every index of it is 0; otherwise every index is its value however the inertia scales it
(never 0 because J H^-1 mixes the scales of the inertia into it).

Independent sources: closed forms, exact rational arithmetic (fractions.Fraction) and 40-digit
arithmetic (mpmath) on the float64 J and H, and Pinocchio's reduced model (buildReducedModel +
crba) for H_AA.
"""

from __future__ import annotations

import warnings
from fractions import Fraction
from math import sqrt

import numpy as np
import pytest
from _reference_indices import exact as exact40

import ftpin
from ftpin import indices as ix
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

    Every relative index is far above INTOLERANT_TOL, while J_A X has cond ~ 1e9 (SX and
    1 / E): a rank rule on J_A X (two rounds ago) reported all of them as 0."""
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
    # stacked (two rows): the same
    Js, Hs = np.stack([J, J]), np.stack([H, H])
    np.testing.assert_allclose(ix.dynamic_locked(Js, Hs, [2, 3]), locked, rtol=1e-9)
    np.testing.assert_allclose(ix.dynamic_mixed_published(Js, Hs, [3], [2]), pub_mixed, rtol=1e-9)


def test_rank_deficient_kinematic_matrix_gives_exactly_zero():
    """a c = SX: K = [[0, 0], [-b c, 1]] has rank 1, so the free-swinging joint 2 (joint 3
    locked) leaves the task direction x without any acceleration: its relative index is 0 (in
    exact arithmetic; round-off in float64) and every index exactly 0. Locking the same joints
    keeps J_A = diag(SX, 1) of full rank: SX / E."""
    c = 0.5
    J, H = _closed(SX / c, 1.0, c, 0.1)
    assert float(ix.dynamic_mixed(J, H, [3], [2])) == 0.0
    assert float(ix.dynamic_mixed_published(J, H, [3], [2])) == 0.0
    assert float(ix.dynamic_locked(J, H, [2, 3])) == pytest.approx(SX / E, rel=1e-9)
    J3, H3 = J[:, :3], H[:3, :3]  # joint 3 removed from the arm: joint 2 free alone
    assert float(ix.dynamic_free(J3, H3, 2)) == 0.0
    assert (ix.dynamic_free(np.stack([J3, J3]), np.stack([H3, H3]), 2) == 0.0).all()


# --------------------------------------------------------------------------- SO-101
@pytest.fixture(scope="module")
def so101() -> Arm:
    return Arm.from_example("so101")


def test_so101_locked_base_joint_is_not_snapped_to_zero(so101):
    """SO-101 at its reference configuration, task planar (vx vy wz), shoulder_pan locked:
    rho = 1.28e-6 > INTOLERANT_TOL, so the failure is tolerant and d^l is its value,
    299.749 (a rank rule on J_A (H_AA)^-1 itself, whose sigma_min / sigma_max is 4.7e-9 with
    the light wrist links, reported 0 two rounds ago). The value against exact arithmetic on
    the same float J and H, and against H_AA of Pinocchio's reduced model (buildReducedModel +
    crba); rho against 40 digits."""
    q = so101.q_ref
    J, H = so101.jacobian(q, "planar"), so101.inertia(q)
    rho = float(ix.relative_manipulability(J, 0))
    assert ix.INTOLERANT_TOL < rho < 2e-6
    assert rho == pytest.approx(exact40(J, H, (0,), (), "relative"), rel=1e-8)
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
    about eps cond(K) with cond(K) up to 3e6 for these light wrist links), or exactly 0 where
    the failure's relative index (40 digits) is at most INTOLERANT_TOL."""
    for q in np.vstack([so101.q_ref, so101.sample(3, seed=1)]):
        J, H = so101.jacobian(q, task), so101.inertia(q)
        intolerant = exact40(J, H, locked, free, "relative") <= ix.INTOLERANT_TOL
        for published in (False, True):
            fn = ix.dynamic_mixed_published if published else ix.dynamic_mixed
            got = float(fn(J, H, locked, free))
            want = 0.0 if intolerant else exact_index(J, H, locked, free, published)
            assert got == pytest.approx(want, rel=1e-8)


def test_every_index_is_zero_exactly_where_the_relative_index_is(so101):
    """One decision per failure: at SO-101 configurations, task planar (the base and wrist
    roll joints are nearly parallel to z, so both sides of the tolerance occur), every locked
    set has rho = 0, w_L = 0, d^l = 0 and the published form 0 together, and every free set
    d^u = 0 with its relative index d^u / d; where they are 0 the relative index of the
    definitions (40 digits, at the ones closest to the tolerance) is at most INTOLERANT_TOL."""
    Q = so101.sample(300, seed=7)
    rep = ftpin.analyze(so101, Q, task="planar", failures=2)
    zeros = 0
    for fr in rep.failures:
        z = fr.fault_intolerant
        zeros += int(z.sum())
        fields = (
            [fr.relative_manipulability, fr.reduced_manipulability, fr.dynamic_locked,
             fr.dynamic_locked_published]
            if not fr.free
            else [fr.dynamic_free, fr.relative_dynamic, fr.relative_index]
        )  # fmt: skip
        for v in fields:
            np.testing.assert_array_equal(v == 0, z)
    assert 0 < zeros < len(rep.failures) * 300
    names = so101.joint_names
    entries = []  # (rho, configuration, locked columns) of every locked failure
    for fr in rep.failures:
        if not fr.free:
            L = tuple(names.index(j) for j in fr.locked)
            entries += [(float(v), k, L) for k, v in enumerate(fr.relative_manipulability)]
    tolerant = sorted(e for e in entries if e[0] > 0)[:4]  # the closest to the tolerance
    for rho, k, L in tolerant:
        x = exact40(rep.jacobian[k], rep.inertia[k], L, (), "relative")
        assert x > ix.INTOLERANT_TOL and rho == pytest.approx(x, rel=1e-8)
    for _, k, L in [e for e in entries if e[0] == 0][:: max(1, zeros // 8)]:
        assert exact40(rep.jacobian[k], rep.inertia[k], L, (), "relative") <= ix.INTOLERANT_TOL


def test_xarm7_reference_posture_one_decision_per_failure():
    """Issue 22 item 3, xArm7 at its reference posture (spatial task): joint 6 locked has the
    relative manipulability 1.5085e-7 (40 digits), at most INTOLERANT_TOL, so every index of
    that failure is 0 (its locked dynamic index was reported 1.36 next to rho = 0, by a second
    rule); joints 2 and 4 (rho 4.38e-6 and 2.57e-6) are tolerant, with every index against 40
    digits. The text and the JSON state the tolerance."""
    arm = Arm.from_example("xarm7")
    rep = ftpin.analyze(arm)
    J, H = rep.jacobian, rep.inertia
    j6 = rep.failure(locked=["joint6"])
    assert exact40(J, H, (5,), (), "relative") == pytest.approx(1.5085e-7, rel=1e-4)
    assert j6.fault_intolerant is True
    for v in (j6.relative_manipulability, j6.reduced_manipulability, j6.dynamic_locked,
              j6.dynamic_locked_published, j6.relative_dynamic):  # fmt: skip
        assert v == 0.0
    for i, rho in ((1, 4.382e-6), (3, 2.567e-6)):
        fr = rep.failure(locked=[f"joint{i + 1}"])
        assert fr.fault_intolerant is False
        assert exact40(J, H, (i,), (), "relative") == pytest.approx(rho, rel=1e-3)
        for field, kind in (("relative_manipulability", "relative"), ("reduced_manipulability",
                            "reduced"), ("dynamic_locked", "dynamic"),
                            ("dynamic_locked_published", "published")):  # fmt: skip
            assert getattr(fr, field) == pytest.approx(exact40(J, H, (i,), (), kind), rel=1e-8)
    assert "relative index <= 1e-06; all its indices 0" in str(rep)
    d = rep.to_dict()
    assert d["tolerances"]["intolerant_tol"] == 1e-6
    assert d["failures"][5]["locked"] == ["joint6"] and d["failures"][5]["relative_index"] == 0
