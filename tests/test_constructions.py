"""Constructions: finite fields, conference matrices, graphs, the dissertation's pentagon (5.8)."""

from __future__ import annotations

import json
from itertools import permutations
from math import sqrt
from pathlib import Path

import numpy as np
import pytest

from ftpin.design import constructions as con
from ftpin.errors import DesignError
from ftpin.indices import null_projector, relative_manipulabilities

FIG = json.loads((Path(__file__).parent / "data" / "dissertation_figures.json").read_text())


@pytest.mark.parametrize("q", [5, 9, 13, 17, 25, 29])
def test_paley_conference(q):
    C = con.paley_conference_matrix(q)
    assert np.array_equal(C, C.T)
    assert np.all(np.diag(C) == 0)
    assert np.array_equal(C @ C, q * np.eye(q + 1, dtype=int))


def test_gf9_is_a_field():
    add, mul = con._gf_tables(9)
    nz = range(1, 9)
    assert all(any(mul[a, b] == 1 for b in nz) for a in nz)  # inverses
    for a in range(9):
        for b in range(9):
            for c in range(9):
                assert mul[a, add[b, c]] == add[mul[a, b], mul[a, c]]


@pytest.mark.parametrize("q", [7, 11, 6, 15, 1])
def test_paley_bad_q(q):
    with pytest.raises(DesignError):
        con.paley_conference_matrix(q)


def _srg(A, k, lam, mu):
    n = len(A)
    J = np.ones((n, n), dtype=int)
    return np.array_equal(
        A @ A, k * np.eye(n, dtype=int) + lam * A + mu * (J - np.eye(n, dtype=int) - A)
    )


def test_graphs_are_strongly_regular():
    assert _srg(con.clebsch_graph(), 5, 0, 2)
    assert _srg(con.triangular_graph(8), 12, 6, 4)
    S = con.seidel_from_graph(con.clebsch_graph())
    spec = dict((round(v), k) for v, k in con.seidel_spectrum(S))
    assert spec == {5: 6, -3: 10}


def test_pentagon_matches_dissertation_5_8():
    N = con.pentagon_null_space()
    assert np.allclose(N, np.array(FIG["null_space_5_8"]["N"]), atol=1e-12)
    assert np.allclose(N.T @ N, np.eye(3), atol=1e-14)
    J = con.task_jacobian_from_null_space(N)
    assert np.allclose(relative_manipulabilities(J, 1), 1 / sqrt(2), atol=1e-12)
    assert np.allclose(relative_manipulabilities(J, 2), 1 / sqrt(5), atol=1e-12)


def test_dissertation_5_9_has_the_pentagon_structure():
    J = np.array(FIG["jacobian_5_9"]["J"])  # rounded to 4 decimals
    P = null_projector(J)
    assert np.allclose(np.diag(P), 0.5, atol=2e-4)
    off = np.abs(P[~np.eye(6, dtype=bool)])
    assert np.allclose(off, 1 / (2 * sqrt(5)), atol=2e-4)


@pytest.mark.parametrize(("m", "n"), [(3, 6), (5, 10), (6, 16), (10, 16), (7, 28), (7, 14)])
def test_etf_projector_is_aI_plus_bS(m, n):
    N = con.etf_null_space(m, n)
    r = n - m
    P = N @ N.T
    assert np.allclose(N.T @ N, np.eye(r), atol=1e-12)
    assert np.allclose(np.diag(P), r / n, atol=1e-12)
    b = sqrt(r * m / (n - 1)) / n
    assert np.allclose(np.abs(P[~np.eye(n, dtype=bool)]), b, atol=1e-12)


def test_paley_10_projector():
    # the issue: P_N = I/2 +- S/6 for the conference matrix of order 10
    S = con.paley_conference_matrix(9)
    N = con.null_space_from_seidel(S, 5)
    P = N @ N.T
    assert np.allclose(P, np.eye(10) / 2 - S / 6, atol=1e-12) or np.allclose(
        P, np.eye(10) / 2 + S / 6, atol=1e-12
    )


def test_harmonic_frames():
    for n, r in [(5, 1), (7, 3), (8, 4), (9, 8)]:
        N = con.harmonic_null_space(n, r)
        assert np.allclose(N.T @ N, np.eye(r), atol=1e-12)
        assert np.allclose(np.sum(N**2, axis=1), r / n, atol=1e-12)
    with pytest.raises(DesignError):
        con.harmonic_null_space(4, 4)


def test_family_member_keeps_fault_tolerance():
    N = con.pentagon_null_space()
    J = con.task_jacobian_from_null_space(N)
    rho = relative_manipulabilities(J, 2)
    for perm in list(permutations(range(6)))[::97]:
        signs = [1, -1, 1, 1, -1, -1]
        N2 = con.family_member(N, perm, signs)
        J2 = con.task_jacobian_from_null_space(N2)
        assert np.allclose(np.sort(relative_manipulabilities(J2, 2)), np.sort(rho), atol=1e-12)
    with pytest.raises(DesignError):
        con.family_member(N, [0, 0, 1, 2, 3, 4])
    with pytest.raises(DesignError):
        con.family_member(N, range(6), [1, 2, 1, 1, 1, 1])


def test_bad_seidel_and_missing_construction():
    with pytest.raises(DesignError, match="two"):
        path = np.diag([1, 1, 1, 1], 1) + np.diag([1, 1, 1, 1], -1)  # path graph on 5 vertices
        con.null_space_from_seidel(con.seidel_from_graph(path), 2)
    with pytest.raises(DesignError, match="Seidel"):
        con.null_space_from_seidel(np.eye(3), 1)
    with pytest.raises(DesignError, match="no Seidel-matrix construction"):
        con.seidel_matrix(4, 8)
