"""Batched index math (ftpin.analysis.batch_indices) against the single-matrix functions of
ftpin.indices (SVD / Householder QR), closed forms and identities."""

from __future__ import annotations

import numpy as np
import pytest
from _robots import random_arm_urdf

from ftpin import indices as ix
from ftpin.analysis import BatchIndices
from ftpin.arm import Arm
from ftpin.errors import ConfigurationError, DynamicsUnavailableError, MatrixError


def test_batch_indices_precision_on_well_conditioned_rows(panda):
    """Away from singularities the batched formulas agree with SVD/QR to ~1e-10."""
    Q = panda.sample(300, seed=11)
    J, H = panda.jacobian(Q), panda.inertia(Q)
    bi = BatchIndices(J, H)
    easy = ~bi.hard
    assert easy.mean() > 0.9
    np.testing.assert_allclose(bi.manipulability, ix.manipulability(J), rtol=1e-9)
    np.testing.assert_allclose(bi.min_singular_value, ix.min_singular_value(J), rtol=1e-9)
    np.testing.assert_allclose(
        bi.dynamic_manipulability, ix.dynamic_manipulability(J, H), rtol=1e-9
    )
    np.testing.assert_allclose(
        bi.relative(ix.failure_sets(7, 1)),
        ix.relative_manipulabilities(J, 1),
        rtol=1e-9,
        atol=1e-12,
    )


@pytest.mark.parametrize("task", ["orientation", "vx,vy,wz"])
def test_locked_dynamic_index_with_a_non_square_reduced_jacobian(task):
    """r = 3, f <= 2: J_A (H_AA)^-1 is wide and, with light links, of cond ~1e5; its wedge
    must not come from a Cholesky of its Gram matrix (that lost 6e-7 here). Second method:
    ftpin.indices (solve, SVD)."""
    from _robots import random_arm_urdf

    xml = random_arm_urdf(6, 4, prismatic=(2,)).replace(
        '<joint name="j1" type="revolute">', '<joint name="j1" type="continuous">'
    )
    arm = Arm.from_urdf(xml, tip="tool")
    Q = arm.sample(8, seed=6)
    J, H = arm.jacobian(Q, task), arm.inertia(Q)
    bi = BatchIndices(J, H)
    for f in (1, 2):
        sets = ix.failure_sets(6, f)
        for published, fn in ((False, ix.dynamic_locked), (True, ix.dynamic_locked_published)):
            got = bi.dynamic_locked(sets, published=published)
            ref = np.stack([fn(J, H, tuple(int(j) for j in s)) for s in sets], axis=1)
            np.testing.assert_allclose(got, ref, rtol=1e-9, atol=0)


def test_free_swinging_and_relative_dynamic_against_indices(panda):
    Q = panda.sample(40, seed=5)
    J, H = panda.jacobian(Q), panda.inertia(Q)
    bi = BatchIndices(J, H)
    for f in (1, 2):
        sets = ix.failure_sets(7, f)
        ref = np.stack([ix.dynamic_free(J, H, tuple(int(j) for j in s)) for s in sets], axis=1)
        got = bi.dynamic_free(sets)
        np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-14)
    d = bi.dynamic_manipulability
    vals = bi.dynamic_free(ix.failure_sets(7, 1))
    np.testing.assert_allclose(bi.relative_dynamic(vals), vals / d[:, None], rtol=1e-14)
    np.testing.assert_allclose(
        bi.inertia_inverse, np.linalg.inv(H), rtol=1e-9, atol=1e-9 * np.abs(np.linalg.inv(H)).max()
    )


def test_sets_of_size_zero_and_above_the_redundancy(panda):
    """rho of the empty set is 1 and w_S is w; sets larger than r = 1 are fault-intolerant."""
    Q = panda.sample(6, seed=1)
    bi = BatchIndices(panda.jacobian(Q), panda.inertia(Q))
    np.testing.assert_array_equal(bi.relative([()]), np.ones((6, 1)))
    np.testing.assert_array_equal(bi.reduced([()])[:, 0], bi.manipulability)
    assert (bi.relative([(0, 1)]) == 0).all() and (bi.reduced([(0, 1)]) == 0).all()
    assert (bi.dynamic_free([(0, 1)]) == 0).all()
    # identity (4.36): sum_i rho_i^2 = r for r = 1
    np.testing.assert_allclose((bi.relative(ix.failure_sets(7, 1)) ** 2).sum(axis=1), 1.0)


def test_random_3r_two_rows_against_det_and_svd():
    """A random 3-joint arm, task vx,vy (r = 1): w = sqrt(det J J^T) (4.1), cond from SVD."""
    xml = random_arm_urdf(3, 0)
    arm = Arm.from_urdf(xml, tip="tool")
    Q = arm.sample(30, seed=0)
    J = arm.jacobian(Q, "vx,vy")
    bi = BatchIndices(J)
    np.testing.assert_allclose(
        bi.manipulability, np.sqrt(np.linalg.det(J @ np.swapaxes(J, 1, 2))), rtol=1e-10
    )
    s = np.linalg.svd(J, compute_uv=False)
    np.testing.assert_allclose(bi.condition_number, s[:, 0] / s[:, -1], rtol=1e-9)


def test_bad_input():
    with pytest.raises(ConfigurationError, match=r"\(N, m, n\)"):
        BatchIndices(np.zeros((3, 4)))
    J = np.random.default_rng(0).normal(size=(4, 2, 3))
    with pytest.raises(ConfigurationError, match=r"\(4, 3, 3\)"):
        BatchIndices(J, np.zeros((4, 2, 2)))
    H = np.stack([np.eye(3)] * 4)
    H[2] = -np.eye(3)
    with pytest.raises(DynamicsUnavailableError, match="row 2"):
        BatchIndices(J, H)
    with pytest.raises(DynamicsUnavailableError, match="inertia"):
        BatchIndices(J).dynamic_free([(0,)])


@pytest.mark.parametrize("c", [1e80, 1e100])
def test_det_h_out_of_range_takes_the_reference_path(c):
    """Masses x c: det H overflows float64 (the batched formulas divide by it), but d scales
    exactly as c^-m (docs/theory.md §3: d = w(J H^-1)); the rows go to the reference."""
    # H is linear in the masses and inertias, so scaling them by c scales H by c (such a
    # URDF is refused at load: its links exceed ftpin.limits.MAX_LINK_MASS)
    base = Arm.from_urdf(random_arm_urdf(4, 1), tip="tool")
    Q = base.sample(6, seed=3)
    J = base.jacobian(Q, "vx,vy,vz")
    H = base.inertia(Q)
    b0 = BatchIndices(J, H)
    b1 = BatchIndices(J, c * H)
    with np.errstate(over="ignore"):
        assert not np.isfinite(np.prod(np.linalg.eigvalsh(c * H), axis=1)).all()
    assert b1.hard_dyn.all()
    np.testing.assert_allclose(
        b1.dynamic_manipulability, b0.dynamic_manipulability / c**3, rtol=1e-9
    )
    sets = ix.failure_sets(4, 1)
    np.testing.assert_allclose(b1.dynamic_free(sets), b0.dynamic_free(sets) / c**3, rtol=1e-9)
    np.testing.assert_allclose(
        b1.dynamic_locked(sets), b0.dynamic_locked(sets) / c**3, rtol=1e-9, atol=0
    )


def test_non_finite_matrices_are_refused_naming_the_row():
    J = np.random.default_rng(0).normal(size=(3, 2, 3))
    bad = J.copy()
    bad[1, 0, 2] = np.inf
    with pytest.raises(MatrixError, match="row 1"):
        BatchIndices(bad)
    H = np.stack([np.eye(3)] * 3)
    H[2, 0, 0] = np.inf
    with pytest.raises(DynamicsUnavailableError, match="row 2 has NaN or infinite"):
        BatchIndices(J, H)


@pytest.mark.parametrize("eps", [1e-3, 1e-5])
def test_tiny_but_full_rank_reduced_matrices_are_not_snapped_to_zero(eps):
    """J = R [eps I_3, 0, I_3] (R a rotation), H = diag(1..7): without the joints S = (4, 5, 6)
    the reduced matrices are R [eps diag(1, 1/2, 1/3), 0], of full rank (sigma_min / sigma_max
    = 1/3, far above SINGULAR_RTOL), so in closed form w(J_A) = eps^3 (4.3) and
    w(J_A (H_AA)^-1) = w(J_A (H^-1)_AA) = w((J H^-1)[:, A]) = eps^3 / 6 (4.19), although
    rho_S = eps^3 / (1 + eps^2)^(3/2) is below the batched formulas' round-off floor (1e-7).
    The free-swinging set is therefore not fault-intolerant (a Baxter wrist swinging free,
    orientation task, had a relative free index of 2.8e-8 and was reported 0 in a batch)."""
    R = np.linalg.qr(np.random.default_rng(4).normal(size=(3, 3)))[0]
    J = R @ np.hstack([eps * np.eye(3), np.zeros((3, 1)), np.eye(3)])
    H = np.diag(np.arange(1.0, 8.0))
    Js, Hs = np.stack([J, J]), np.stack([H, H])
    bi = BatchIndices(Js, Hs)
    S = [(4, 5, 6)]
    np.testing.assert_allclose(bi.reduced(S)[:, 0], eps**3, rtol=1e-9)
    np.testing.assert_allclose(bi.dynamic_free(S)[:, 0], eps**3 / 6, rtol=1e-9)
    np.testing.assert_allclose(bi.dynamic_locked(S)[:, 0], eps**3 / 6, rtol=1e-9)
    np.testing.assert_allclose(bi.dynamic_locked(S, published=True)[:, 0], eps**3 / 6, rtol=1e-9)
    assert (bi.relative(S) == 0).all()  # rho_S <= INTOLERANT_TOL: reported as 0
    # the single-configuration functions agree
    assert float(ix.dynamic_free(J, H, S[0])) == pytest.approx(eps**3 / 6, rel=1e-9)


def test_structurally_rank_deficient_sets_are_exactly_zero_as_in_indices():
    """Columns 0, 1, 2 of J lie in one plane: without the joints 3, 4, 5 the reduced matrices
    have rank 2 < m = 3 at every configuration, so its locked indices are exactly 0 (the
    rank rule of ftpin.indices; free-swinging ones are not: H^-1 couples every column);
    every index of every set of three agrees with ftpin.indices (solve, SVD) to 1e-9."""
    rng = np.random.default_rng(8)
    N = 6
    J = rng.normal(size=(N, 3, 6))
    J[:, 2, :3] = J[:, 0, :3] + 2 * J[:, 1, :3]  # row 2 = row 0 + 2 row 1 on columns 0..2
    A = rng.normal(size=(N, 6, 6))
    H = A @ np.swapaxes(A, 1, 2) + 6 * np.eye(6)
    bi = BatchIndices(J, H)
    sets = ix.failure_sets(6, 3)
    k = [tuple(s) for s in sets.tolist()].index((3, 4, 5))
    for got, fn, zero in (
        (bi.reduced(sets), lambda s: ix.reduced_manipulability(J, s), True),
        (bi.dynamic_free(sets), lambda s: ix.dynamic_free(J, H, s), False),
        (bi.dynamic_locked(sets), lambda s: ix.dynamic_locked(J, H, s), True),
        (
            bi.dynamic_locked(sets, published=True),
            lambda s: ix.dynamic_locked_published(J, H, s),
            True,
        ),
    ):
        ref = np.stack([fn(tuple(int(j) for j in s)) for s in sets], axis=1)
        assert (got[:, k] == 0).all() == zero and (ref[:, k] == 0).all() == zero
        np.testing.assert_allclose(got, ref, rtol=1e-9, atol=0)


@pytest.mark.parametrize("delta", [1e-4, 3e-5])
def test_small_relative_manipulability_keeps_its_digits_in_a_batch(delta):
    """The closed forms of tests/test_indices.py: J = [[1, 1, 2, 1, -1, 3],
    [0, 3, -1, delta, 2, 1]][:, :n] without every column but 0 and 3 leaves
    J_A = [[1, 1], [0, delta]], so rho_S = delta / w(J) (4.3)-(4.4), w(J)^2 the sum of the
    squared 2 x 2 minors (Cauchy-Binet). The batch's projector minors (4.34) keep only half of
    the digits of such a rho; w(N[S, :]) (4.33) keeps them, as ftpin.indices."""
    from itertools import combinations
    from math import sqrt

    full = np.array([[1, 1, 2, 1, -1, 3], [0, 3, -1, delta, 2, 1]])
    for n in (4, 5, 6):
        J = full[:, :n]
        w2 = sum(np.linalg.det(J[:, list(c)]) ** 2 for c in combinations(range(n), 2))
        S = tuple(i for i in range(n) if i not in (0, 3))
        sets = ix.failure_sets(n, len(S))
        k = [tuple(s) for s in sets.tolist()].index(S)
        rho = BatchIndices(np.stack([J, 3.0 * J])).relative(sets)  # rho is scale-free
        np.testing.assert_allclose(rho[:, k], delta / sqrt(w2), rtol=1e-9)
        np.testing.assert_allclose(
            rho, ix.relative_manipulabilities(np.stack([J, J]), len(S)), rtol=1e-9, atol=1e-13
        )


@pytest.mark.parametrize("n", [4, 5, 6])
def test_small_free_swinging_index_keeps_its_digits_in_a_batch(n):
    """H = diag(1..n) and J of the test above with delta = 1e-4: with the joints S swinging
    free, (J H^-1)[:, A] = [[1, 1/4], [0, delta/4]], so d^u_S = delta / 4 (4.19) in closed form,
    with rho_S(J H^-1) = 1.1e-5 to 1.2e-5, just above where the batch used to take the
    reference functions (1e-5): its projector minors had lost 4e-8 of it."""
    delta = 1e-4
    J = np.array([[1, 1, 2, 1, -1, 3], [0, 3, -1, delta, 2, 1]])[:, :n]
    H = np.diag(np.arange(1.0, n + 1))
    S = tuple(i for i in range(n) if i not in (0, 3))
    sets = ix.failure_sets(n, len(S))
    k = [tuple(s) for s in sets.tolist()].index(S)
    got = BatchIndices(np.stack([J, J]), np.stack([H, H])).dynamic_free(sets)
    np.testing.assert_allclose(got[:, k], delta / 4, rtol=1e-9)


@pytest.mark.parametrize("m", [3, 6])
def test_square_free_swinging_rank_decided_as_in_indices_across_the_threshold(m):
    """r = 1, one free joint i: K = J_A - J_i H_iA / H_ii is m x m. J is built from a K with
    chosen singular values (sigma_min / sigma_max from 0 through rtol = 1e-8 to 1e-4), so
    the batch's bounds on |det K| and ||K n_A|| are tried on both sides of the rank rule:
    its zeros are exactly those of ftpin.indices.dynamic_free (SVD of K) and its values
    agree to 1e-9."""
    rng = np.random.default_rng(31 + m)
    n, i = m + 1, m // 2
    A = [k for k in range(n) if k != i]
    ratios = [0.0, 1e-14, 1e-12, 1e-10, 5e-9, 1e-8, 2e-8, 5e-8, 1e-7, 2e-7, 1e-6, 1e-4]
    Js, Hs = [], []
    for ratio, spread in [(r, sp) for r in ratios for sp in (0.0, 0.5, 1.0)]:
        B = rng.normal(size=(n, n))
        H = B @ B.T + n * np.eye(n)
        U, _ = np.linalg.qr(rng.normal(size=(m, m)))
        V, _ = np.linalg.qr(rng.normal(size=(m, m)))
        s = np.r_[np.ones(m - 1), ratio]  # spectra with sigma_min / sigma_max = ratio
        if ratio > 0 and spread == 0.5:
            s = np.geomspace(1.0, ratio, m)
        elif ratio > 0 and spread == 1.0:  # det K = 1
            s = np.r_[ratio**-0.5, np.ones(m - 2), ratio**0.5]
        K = (U * s) @ V.T
        J = np.zeros((m, n))
        J[:, i] = rng.normal(size=m)
        J[:, A] = K + np.outer(J[:, i], H[i, A] / H[i, i])
        Js.append(J)
        Hs.append(H)
    J, H = np.stack(Js), np.stack(Hs)
    ref = ix.dynamic_free(J, H, i)
    got = BatchIndices(J, H).dynamic_free([(i,)])[:, 0]
    np.testing.assert_array_equal(got == 0, ref == 0)
    assert (ref == 0).sum() >= 15 and (ref > 0).sum() >= 15  # both sides are tried
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=0)


def test_structural_zero_of_a_free_last_joint_about_the_tool_axis(panda):
    """Panda, spatial task: the last joint turns about the flange axis and carries almost no
    inertia coupling, (H n)_7 is round-off at every configuration, K = J_A - J_7 H_7A / H_77
    is rank deficient: its free-swinging index is exactly 0 in the batch, as in
    ftpin.indices (which decides it by an SVD of K)."""
    Q = panda.sample(200, seed=3)
    J, H = panda.jacobian(Q), panda.inertia(Q)
    ref = ix.dynamic_free(J, H, 6)
    assert (ref == 0).all()
    assert (BatchIndices(J, H).dynamic_free([(6,)])[:, 0] == 0).all()


def test_small_single_locked_joint_indices_agree_to_1e10_when_r_is_1(panda):
    """r = 1 (Panda, spatial): one locked joint with rho = |n_i| below 3e-3 keeps the batched
    value down to 3e-6 cond(J) (no cancellation in |n_i|); reduced manipulability and both
    locked dynamic indices agree with ftpin.indices (SVD of J_A) to 1e-10 there."""
    Q = panda.sample(3000, seed=21)
    J, H = panda.jacobian(Q), panda.inertia(Q)
    bi = BatchIndices(J, H)
    sets = ix.failure_sets(7, 1)
    small = np.abs(bi.null_vector) < 3e-3
    assert small.sum() > 200  # the entries whose path changed
    for got, fn in (
        (bi.reduced(sets), lambda i: ix.reduced_manipulability(J, i)),
        (bi.dynamic_locked(sets), lambda i: ix.dynamic_locked(J, H, i)),
        (bi.dynamic_locked(sets, published=True), lambda i: ix.dynamic_locked_published(J, H, i)),
    ):
        ref = np.stack([fn(i) for i in range(7)], axis=1)
        np.testing.assert_allclose(got[small], ref[small], rtol=1e-10, atol=0)
        np.testing.assert_allclose(got, ref, rtol=1e-10, atol=0)
