"""Batched linear algebra (ftpin.analysis.batch_linalg) against LAPACK through numpy."""

from __future__ import annotations

import numpy as np
import pytest

from ftpin.analysis.batch_linalg import (
    cholesky_bl,
    det_small,
    extreme_eigenvalues_bl,
    forward_solve,
    forward_solve_bl,
    tridiagonal_bl,
    wedge,
)


def batch_last(A: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(np.moveaxis(A, 0, -1))


def spd(rng: np.random.Generator, N: int, m: int) -> np.ndarray:
    A = rng.normal(size=(N, m, m))
    return A @ np.swapaxes(A, 1, 2) + 0.1 * np.eye(m)


@pytest.mark.parametrize("m", [1, 2, 3, 6])
def test_extreme_eigenvalues_equal_lapack(m):
    """Tridiagonalisation + Laguerre give LAPACK's (eigvalsh) extreme eigenvalues to round-off
    on Gram matrices with spread, clustered, repeated, tiny and zero eigenvalues."""
    rng = np.random.default_rng(m)
    K = 200
    U = np.linalg.qr(rng.normal(size=(5 * K, m, m)))[0]
    ev = np.concatenate(
        [
            rng.uniform(0.1, 10.0, (K, m)),  # spread
            10.0 ** rng.uniform(-6.0, 0.0, (K, m)),  # cond(G) up to 1e6
            np.full((K, m), 2.0),  # isotropic: one m-fold eigenvalue
            np.where(np.arange(m) == m - 1, 3.0, 0.0) * np.ones((K, 1)),  # rank 1
            np.zeros((K, m)),
        ]
    )
    G = (U * ev[:, None, :]) @ np.swapaxes(U, 1, 2)
    G = 0.5 * (G + np.swapaxes(G, 1, 2))
    lam = np.linalg.eigvalsh(G)
    lmin, lmax, done = extreme_eigenvalues_bl(np.ascontiguousarray(np.moveaxis(G, 0, -1)))
    assert done.all()
    scale = np.maximum(lam[:, -1], 1e-300)
    assert np.max(np.abs(lmin - lam[:, 0]) / scale) < 1e-14
    assert np.max(np.abs(lmax - lam[:, -1]) / scale) < 1e-14
    nan = np.full((m, m, 2), np.nan)
    assert not extreme_eigenvalues_bl(nan)[2].any()  # left to eigvalsh


@pytest.mark.parametrize("m", [1, 2, 4, 7])
def test_cholesky_equals_lapack_and_marks_indefinite_rows(m):
    rng = np.random.default_rng(m)
    G = spd(rng, 50, m)
    L = np.moveaxis(cholesky_bl(batch_last(G)), -1, 0)
    np.testing.assert_allclose(L, np.linalg.cholesky(G), rtol=1e-12, atol=1e-12)
    bad = G.copy()
    bad[3] = -np.eye(m)  # negative definite: no factor
    Lb = np.moveaxis(cholesky_bl(batch_last(bad)), -1, 0)
    assert np.isnan(Lb[3]).any() and np.isfinite(Lb[np.arange(50) != 3]).all()


@pytest.mark.parametrize("m,k", [(1, 1), (3, 2), (6, 7)])
def test_forward_solve_equals_solve(m, k):
    rng = np.random.default_rng(10 * m + k)
    L = np.linalg.cholesky(spd(rng, 20, m))
    B = rng.normal(size=(20, m, k))
    ref = np.linalg.solve(L, B)
    np.testing.assert_allclose(forward_solve(L, B), ref, rtol=1e-10, atol=1e-12)
    X = forward_solve_bl(batch_last(L), batch_last(B))
    np.testing.assert_allclose(np.moveaxis(X, -1, 0), ref, rtol=1e-10, atol=1e-12)
    Xb = forward_solve(L, np.eye(m), batch_last=True)  # one B broadcast over the batch
    np.testing.assert_allclose(np.moveaxis(Xb, -1, 0), np.linalg.inv(L), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("m", [1, 2, 3, 6])
def test_tridiagonalisation_keeps_the_spectrum(m):
    """T = Q^T G Q has G's eigenvalues (eigvalsh of the rebuilt tridiagonal T)."""
    rng = np.random.default_rng(m)
    G = spd(rng, 30, m)
    a, e = tridiagonal_bl(batch_last(G))
    T = np.zeros((30, m, m))
    idx = np.arange(m)
    T[:, idx, idx] = a.T
    if m > 1:
        T[:, idx[:-1], idx[1:]] = e.T
        T[:, idx[1:], idx[:-1]] = e.T
    np.testing.assert_allclose(np.linalg.eigvalsh(T), np.linalg.eigvalsh(G), rtol=1e-12, atol=1e-12)


def test_wedge_equals_sqrt_det_and_rank_rule():
    """w(M) = sqrt(det(M M^T)) (4.1); 0 for fewer columns than rows or rank deficiency."""
    rng = np.random.default_rng(4)
    M = rng.normal(size=(25, 3, 5))
    ref = np.sqrt(np.linalg.det(M @ np.swapaxes(M, 1, 2)))
    np.testing.assert_allclose(wedge(M, 1e-8), ref, rtol=1e-12)
    assert (wedge(rng.normal(size=(4, 3, 2)), 1e-8) == 0).all()
    D = M.copy()
    D[:, 2] = D[:, 0] + D[:, 1]  # rank 2
    assert (wedge(D, 1e-8) == 0).all()
    assert wedge(np.zeros((0, 3, 5)), 1e-8).shape == (0,)


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_det_small_equals_det(k):
    A = np.random.default_rng(k).normal(size=(12, k, k))
    np.testing.assert_allclose(det_small(A), np.linalg.det(A), rtol=1e-12, atol=1e-14)
