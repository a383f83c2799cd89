"""ftpin.indices against the dissertation's figures, closed forms, identities and brute force."""

from __future__ import annotations

from itertools import combinations
from math import comb, sqrt

import numpy as np
import pytest

from ftpin import indices as ix
from ftpin.errors import DynamicsUnavailableError, FailureSetError, MatrixError


def brute_rho(J: np.ndarray, S: tuple[int, ...]) -> float:
    """rho_S as the ratio of determinants of the definition (4.3)-(4.4), the naive way."""
    keep = [i for i in range(J.shape[1]) if i not in S]
    JS = J[:, keep]
    if JS.shape[1] < J.shape[0]:
        return 0.0
    return sqrt(max(np.linalg.det(JS @ JS.T), 0.0)) / sqrt(np.linalg.det(J @ J.T))


def random_spd(rng: np.random.Generator, n: int) -> np.ndarray:
    A = rng.standard_normal((n, n))
    return A @ A.T + n * np.eye(n)


# ---------------------------------------------------------------- dissertation figures
def test_planar3r_jacobian_null_vector_and_fault_intolerant_joint3(dissertation):
    fig = dissertation["planar3r"]
    J = np.array(fig["J_6_14"])
    nJ = np.array(fig["nJ_6_15"])
    N = ix.null_space(J)[:, 0]
    # (6.15): the null vector direction, up to sign and scale
    assert abs(abs(N @ nJ) / np.linalg.norm(nJ)) == pytest.approx(1.0, abs=1e-12)
    rho = ix.relative_manipulabilities(J, 1)
    # (4.30): for r = 1, rho_i = |n_i| of the unit null vector
    np.testing.assert_allclose(rho, np.abs(nJ) / np.linalg.norm(nJ), atol=1e-12)
    assert rho[2] == 0.0  # joint 3 is fault-intolerant, reported as exactly 0


def test_planar3r_dynamic_indices_locked_vs_free(dissertation):
    fig = dissertation["planar3r"]
    J = np.array(fig["J_6_23"])
    H = np.array(fig["H_6_22"])
    # free-swinging joint 3: (H n_J)_3 = 0 (6.25) so the index is exactly 0
    assert float(ix.dynamic_free(J, H, 2)) == 0.0
    np.testing.assert_allclose(H @ np.array(fig["nJ_6_24"]), fig["HnJ_6_25"], atol=1e-12)
    # locked joint 3: published (6.20) and physical (docs/theory.md §3 and §8)
    assert float(ix.dynamic_locked_published(J, H, 2)) == pytest.approx(0.011765, abs=5e-7)
    assert float(ix.dynamic_locked(J, H, 2)) == pytest.approx(0.004345, abs=5e-7)


def test_condition_number_can_improve_after_failure(dissertation):
    ex = dissertation["condition_number_example"]
    J = np.array(ex["J"], dtype=float)
    assert float(ix.condition_number(J)) == pytest.approx(ex["cond"], rel=1e-12)
    assert float(ix.condition_number(J[:, :2])) == pytest.approx(ex["cond_without_joint_3"])


def test_equally_fault_tolerant_null_space_5_8(dissertation):
    N = np.array(dissertation["null_space_5_8"]["N"])
    # any J with this null space: its orthogonal complement
    Q, _ = np.linalg.qr(np.hstack([N, np.eye(6)]))
    J = Q[:, 3:6].T
    exp = dissertation["null_space_5_8"]["expect"]
    np.testing.assert_allclose(ix.relative_manipulabilities(J, 1), exp["rho_single"], atol=1e-12)
    np.testing.assert_allclose(ix.relative_manipulabilities(J, 2), exp["rho_double"], atol=1e-12)
    assert ix.worst_case(J, 2).value == pytest.approx(ix.worst_case_bound(6, 3, 2), abs=1e-12)


# ---------------------------------------------------------------- identities
@pytest.mark.parametrize(
    ("m", "n", "f"), [(2, 3, 1), (3, 6, 2), (3, 7, 3), (6, 7, 1), (5, 9, 2), (6, 10, 4), (2, 5, 3)]
)
def test_identity_4_36_bound_4_37_and_brute_force(m, n, f):
    rng = np.random.default_rng(m * 100 + n * 10 + f)
    for _ in range(5):
        J = rng.standard_normal((m, n))
        rho = ix.relative_manipulabilities(J, f)
        r = n - m
        assert np.sum(rho**2) == pytest.approx(comb(r, f), rel=1e-10)  # (4.36)
        wc = ix.worst_case(J, f)
        assert wc.value <= ix.worst_case_bound(n, m, f) + 1e-12  # (4.37)
        brute = [brute_rho(J, S) for S in combinations(range(n), f)]
        np.testing.assert_allclose(rho, brute, atol=1e-9)
        k = int(np.argmin(brute))
        assert tuple(wc.joints) == tuple(combinations(range(n), f))[k]
        assert wc.value == pytest.approx(min(brute), abs=1e-9)


def test_invariance_left_multiplication_and_sign_flips():
    rng = np.random.default_rng(7)
    J = rng.standard_normal((4, 8))
    A = rng.standard_normal((4, 4)) + 4 * np.eye(4)
    D = np.diag(rng.choice([-1.0, 1.0], size=8))
    for f in (1, 2, 3):
        base = ix.relative_manipulabilities(J, f)
        np.testing.assert_allclose(ix.relative_manipulabilities(A @ J, f), base, atol=1e-10)
        np.testing.assert_allclose(ix.relative_manipulabilities(J @ D, f), base, atol=1e-12)


def test_reduced_and_relative_agree_with_definition():
    rng = np.random.default_rng(3)
    J = rng.standard_normal((3, 6))
    w = float(ix.manipulability(J))
    assert w == pytest.approx(sqrt(np.linalg.det(J @ J.T)), rel=1e-12)
    assert w == pytest.approx(np.prod(np.linalg.svd(J, compute_uv=False)), rel=1e-12)
    for S in [(0,), (2, 4), (1, 3, 5)]:
        wS = float(ix.reduced_manipulability(J, S))
        assert float(ix.relative_manipulability(J, S)) == pytest.approx(wS / w, rel=1e-9)


def test_dynamic_manipulability_4_9_and_free_4_20():
    rng = np.random.default_rng(11)
    for m, n in [(2, 3), (3, 4), (6, 7)]:
        J = rng.standard_normal((m, n))
        H = random_spd(rng, n)
        N = ix.null_space(J)
        d = float(ix.dynamic_manipulability(J, H))
        # (4.9): d = w(J) w(N^T H) / det H
        w_NH = sqrt(np.linalg.det((N.T @ H) @ (N.T @ H).T))
        assert d == pytest.approx(float(ix.manipulability(J)) * w_NH / np.linalg.det(H), rel=1e-9)
        if n - m == 1:
            n_hat = N[:, 0]
            for i in range(n):
                expect = float(ix.manipulability(J)) * abs((H @ n_hat)[i]) / np.linalg.det(H)
                assert float(ix.dynamic_free(J, H, i)) == pytest.approx(expect, rel=1e-9)


def test_locked_physical_equals_reduced_inertia_and_mixed_reduces():
    rng = np.random.default_rng(5)
    J = rng.standard_normal((3, 6))
    H = random_spd(rng, 6)
    L, A = [1, 4], [0, 2, 3, 5]
    JA, HAA = J[:, A], H[np.ix_(A, A)]
    M = JA @ np.linalg.inv(HAA)
    assert float(ix.dynamic_locked(J, H, L)) == pytest.approx(
        sqrt(np.linalg.det(M @ M.T)), rel=1e-10
    )
    Mp = JA @ np.linalg.inv(H)[np.ix_(A, A)]
    assert float(ix.dynamic_locked_published(J, H, L)) == pytest.approx(
        sqrt(np.linalg.det(Mp @ Mp.T)), rel=1e-10
    )
    # mixed with no free joints is the locked index; with no locked joints the free one
    assert float(ix.dynamic_mixed(J, H, L, [])) == pytest.approx(float(ix.dynamic_locked(J, H, L)))
    assert float(ix.dynamic_mixed(J, H, [], L)) == pytest.approx(float(ix.dynamic_free(J, H, L)))
    assert float(ix.dynamic_mixed_published(J, H, [], L)) == pytest.approx(
        float(ix.dynamic_free(J, H, L))
    )
    assert float(ix.relative_dynamic_index(J, H, L)) == pytest.approx(
        float(ix.dynamic_locked(J, H, L)) / float(ix.dynamic_manipulability(J, H))
    )


# ---------------------------------------------------------------- batching and singularity
def test_broadcast_over_leading_axes_matches_loop():
    rng = np.random.default_rng(2)
    Js = rng.standard_normal((4, 5, 3, 6))
    Hs = np.array([[random_spd(rng, 6) for _ in range(5)] for _ in range(4)])
    rho = ix.relative_manipulabilities(Js, 2)
    d = ix.dynamic_locked(Js, Hs, [0])
    assert rho.shape == (4, 5, 15)
    for a in range(4):
        for b in range(5):
            np.testing.assert_allclose(rho[a, b], ix.relative_manipulabilities(Js[a, b], 2))
            assert d[a, b] == pytest.approx(float(ix.dynamic_locked(Js[a, b], Hs[a, b], [0])))
    wc = ix.worst_case(Js, 2)
    assert wc.value.shape == (4, 5) and wc.joints.shape == (4, 5, 2)


def test_singular_reported_as_singular_not_round_off():
    # a planar 2R stretched out: rows vx, vy; rank 1
    q1 = 0.3
    J = np.array([[-2 * np.sin(q1), -np.sin(q1), 0.0], [2 * np.cos(q1), np.cos(q1), 0.0]])
    J[:, 2] = J[:, 1] * 0.5
    assert bool(ix.is_singular(J))
    assert float(ix.manipulability(J)) == 0.0
    assert float(ix.min_singular_value(J)) == 0.0
    assert float(ix.condition_number(J)) == np.inf
    assert np.all(np.isnan(ix.relative_manipulabilities(J, 1)))
    assert np.isnan(ix.worst_case(J, 1).value)
    # a nearly singular but genuine configuration is not flagged
    J2 = np.array([[1.0, 0.0, 0.0], [0.0, 1e-6, 1e-6]])
    assert not bool(ix.is_singular(J2))


def test_more_failures_than_redundancy_gives_zero():
    J = np.random.default_rng(0).standard_normal((3, 4))
    assert np.all(ix.relative_manipulabilities(J, 2) == 0.0)
    assert ix.worst_case_bound(4, 3, 2) == 0.0


# ---------------------------------------------------------------- bad input
def test_bad_input():
    J = np.ones((2, 3))
    with pytest.raises(FailureSetError, match="out of range"):
        ix.relative_manipulability(np.eye(2, 3), [3])
    with pytest.raises(FailureSetError, match="repeat"):
        ix.relative_manipulability(np.eye(2, 3), [1, 1])
    with pytest.raises(FailureSetError, match=r"1\.\.3"):
        ix.failure_sets(3, 4)
    with pytest.raises(MatrixError, match="NaN"):
        ix.manipulability(np.array([[np.nan, 1.0]]))
    with pytest.raises(MatrixError, match="shape"):
        ix.manipulability(np.ones(3))
    with pytest.raises(DynamicsUnavailableError, match="positive definite"):
        ix.dynamic_manipulability(np.eye(2, 3), np.diag([1.0, 0.0, 1.0]))
    with pytest.raises(MatrixError, match="shape"):
        ix.dynamic_manipulability(J, np.eye(2))
    with pytest.raises(FailureSetError, match="both locked and free"):
        ix.dynamic_mixed(np.eye(2, 4), np.eye(4), [1], [1])


@pytest.mark.parametrize("delta", [1e-4, 3e-5])
def test_small_relative_manipulability_keeps_its_digits(delta):
    """Closed forms near fault intolerance. Locking every column but 0 and 3 of
    J = [[1, 1, 2, 1, -1, 3], [0, 3, -1, delta, 2, 1]][:, :n] leaves J_A = [[1, 1], [0, delta]],
    so rho_S = delta / w(J) (4.3)-(4.4) with w(J)^2 the sum of the squared 2 x 2 minors
    (Cauchy-Binet), none of them small but det J_A. docs/theory.md §2 promises about eight
    correct digits: a square root of det(P_N[S, S]) (4.34) keeps only half of them there
    (its round-off is eps / rho^2 relative), w(N[S, :]) (4.33) keeps them."""
    full = np.array([[1, 1, 2, 1, -1, 3], [0, 3, -1, delta, 2, 1]])
    for n in (4, 5, 6):
        J = full[:, :n]
        w2 = sum(np.linalg.det(J[:, list(c)]) ** 2 for c in combinations(range(n), 2))
        exact = delta / sqrt(w2)
        S = tuple(i for i in range(n) if i not in (0, 3))
        f = len(S)
        assert float(ix.relative_manipulability(J, S)) == pytest.approx(exact, rel=1e-9)
        k = list(combinations(range(n), f)).index(S)
        assert ix.relative_manipulabilities(J, f)[k] == pytest.approx(exact, rel=1e-9)
        assert ix.worst_case(J, f).all_values[k] == pytest.approx(exact, rel=1e-9)


@pytest.mark.parametrize("f", [2, 3, 4])
def test_relative_manipulabilities_equal_the_wedge_of_the_basis_rows(f):
    """Every rho_S, whichever way it is computed (Gram determinant above 1e-2, QR below),
    equals the product of the singular values of N[S, :] (4.33), an SVD of each row block
    taken here, to 1e-11 relative or 1e-15 absolute (both stable ways err by about eps in
    rho); random 2 x 7 Jacobians, a third of them with columns 2..6
    nearly parallel, so that locking joints 0 and 1 (and more) leaves a tiny rho."""
    rng = np.random.default_rng(11)
    J = rng.standard_normal((400, 2, 7))
    v, c = rng.standard_normal((134, 2, 1)), rng.standard_normal((134, 1, 5))
    J[::3, :, 2:] = v * c + 1e-5 * rng.standard_normal((134, 2, 5))  # rank 1 but for 1e-5
    rho = ix.relative_manipulabilities(J, f, tol=0.0)
    N = ix.null_space(J)
    sets = ix.failure_sets(7, f)
    want = np.prod(np.linalg.svd(N[:, sets, :], compute_uv=False), axis=-1)
    assert np.any(want < 1e-2) and np.any(want > 1e-2)  # both paths are exercised
    np.testing.assert_allclose(rho, want, rtol=1e-11, atol=1e-15)


@pytest.mark.parametrize("J", [[["a", "b"]], [[1.0, 2.0], [3.0]]])
def test_a_matrix_that_is_not_numbers_is_a_matrix_error(J: object) -> None:
    # strings and ragged rows escaped as numpy's ValueError
    with pytest.raises(MatrixError, match="must be numbers"):
        ix.manipulability(J)  # type: ignore[arg-type]
    with pytest.raises(MatrixError, match="must be numbers"):
        ix.relative_manipulability(J, [0])  # type: ignore[arg-type]
