"""Existence of equally fault-tolerant Jacobians: theory vs constructions vs exhaustive search."""

from __future__ import annotations

import json
from itertools import combinations
from math import comb, sqrt

import numpy as np
import pytest

from ftpin.design import constructions as con
from ftpin.design.existence import (
    candidate_redundancies,
    equal_ft_existence,
    equal_ft_summary,
    existence_table,
    seidel_eigenvalue_sum,
    seidel_search,
)
from ftpin.errors import DesignError, FtpinError
from ftpin.indices import relative_manipulabilities


def _rho_all(J, f):
    return relative_manipulabilities(J, f)


def test_table_m2_to_6_agrees_with_constructions():
    table = existence_table(range(2, 7), 20, (1, 2, 3))
    ex2 = {(e.m, e.n) for e in table if e.f == 2 and e.exists}
    # the dissertation's (3, 6), the Paley (5, 10) and the Clebsch (6, 16): nothing else for n <= 20
    assert ex2 == {(3, 6), (5, 10), (6, 16)}
    assert all(e.status != "open" for e in table)
    for e in table:
        if not e.exists:
            continue
        # a construction is run for every "exists": build it again here and measure it
        r = e.n - e.m
        N = con.harmonic_null_space(e.n, r) if e.f == 1 else con.etf_null_space(e.m, e.n)
        J = con.task_jacobian_from_null_space(N)
        for k in range(1, e.f + 1):
            target = sqrt(comb(r, k) / comb(e.n, k))
            assert np.allclose(_rho_all(J, k), target, atol=1e-9), (e.m, e.n, k)
        assert e.check_error is not None and e.check_error < 1e-9
    # f >= 3: none for m >= 2
    assert not any(e.exists for e in table if e.f >= 3)


def test_exhaustive_search_agrees_with_every_f2_claim():
    for e in existence_table(range(2, 7), 20, (2,)):
        q = seidel_eigenvalue_sum(e.m, e.r)
        if abs(q - round(q)) < 1e-9:
            assert e.search == ("found" if e.exists else "none"), (e.m, e.n)
            S = seidel_search(e.n, round(q))
            assert (S is not None) == bool(e.exists)
            if S is not None:
                # a found S has the two eigenvalues with multiplicities (m, r)
                spec = dict(con.seidel_spectrum(S))
                assert sorted(spec.values()) == sorted([e.m, e.r])


def test_seidel_search_against_brute_force_small_orders():
    # independent: enumerate every Seidel matrix with row 0 all +1 (no symmetry breaking)
    for n in (4, 5, 6, 7):
        iu = list(combinations(range(1, n), 2))
        k = len(iu)
        bits = (np.arange(2**k)[:, None] >> np.arange(k)) & 1
        S = np.ones((2**k, n, n))
        for c, (i, j) in enumerate(iu):
            S[:, i, j] = S[:, j, i] = 1 - 2 * bits[:, c]
        S[:, np.arange(n), np.arange(n)] = 0
        S2 = S @ S
        for q in range(-(n - 2), n - 1):
            resid = S2 - q * S - (n - 1) * np.eye(n)
            brute = bool(np.any(np.all(np.abs(resid) < 1e-9, axis=(1, 2))))
            assert (seidel_search(n, q) is not None) == brute, (n, q)


def test_dissertation_candidates_and_integer_test():
    # dissertation ch. 5: m = 3 candidates 2, 3, 6, 9, 18 (and 1), integer q for r = 3, 6
    assert candidate_redundancies(3) == (1, 2, 3, 6, 9, 18)
    assert equal_ft_summary(3).integer_candidates == (1, 3, 6)
    # m = 4: ten candidates, only r = 4 (besides r = 1) passes (5.6)
    assert len(candidate_redundancies(4)) == 10
    assert equal_ft_summary(4).integer_candidates == (1, 4)
    # m = 5: nine candidates, r = 1 and 5 pass
    assert len(candidate_redundancies(5)) == 9
    assert equal_ft_summary(5).integer_candidates == (1, 5)
    # q = 0 for r = m, the closed form (5.6)
    assert seidel_eigenvalue_sum(5, 5) == 0.0
    assert seidel_eigenvalue_sum(6, 10) == pytest.approx(2.0)


def test_summary_per_m():
    assert not equal_ft_summary(2).exists
    assert not equal_ft_summary(4).exists
    assert equal_ft_summary(3).n_exists == (6,)
    assert equal_ft_summary(5).n_exists == (10,)
    assert equal_ft_summary(6).n_exists == (16,)
    assert "conference" in equal_ft_summary(4).reason


def test_reasons_name_the_argument():
    assert "parity" in equal_ft_existence(3, 9).reason
    assert "(5.5)" in equal_ft_existence(3, 8).reason  # r = 5 does not divide 18
    assert "conference" in equal_ft_existence(4, 8).reason
    assert "3" in equal_ft_existence(3, 7, 3).reason
    assert equal_ft_existence(5, 10).construction == "paley"
    assert equal_ft_existence(6, 16).construction == "clebsch"
    assert equal_ft_existence(3, 6).construction == "pentagon"


def test_m1_row_of_ones_all_f():
    # independent: brute force on the row of ones
    J = np.ones((1, 7))
    for f in range(1, 7):
        e = equal_ft_existence(1, 7, f)
        assert e.exists
        assert np.allclose(_rho_all(J, f), sqrt(1 - f / 7), atol=1e-12)


def test_beyond_table_open_and_known():
    assert equal_ft_existence(7, 28).exists  # T(8)
    assert equal_ft_existence(13, 26).exists  # Paley GF(25)
    assert equal_ft_existence(11, 22, search_max_n=0).exists is False  # 21 not a sum of squares
    assert equal_ft_existence(33, 66, search_max_n=0).status == "open"


def test_to_dict_and_text():
    e = equal_ft_existence(5, 10)
    d = json.loads(json.dumps(e.to_dict()))
    assert d["exists"] is True and d["m"] == 5 and d["candidates"]
    assert "EXISTS" in str(e)
    assert "NOT" in str(equal_ft_existence(4, 8))
    json.dumps(equal_ft_summary(4).to_dict())


@pytest.mark.parametrize(
    ("m", "n", "f", "needle"),
    [
        (0, 3, 1, "m must be"),
        (3, 3, 1, "must exceed"),
        (3, 2, 1, "must exceed"),
        (3, 6, 4, "fewer joints than task dimensions"),
        (3, 6, 0, "f must be"),
        (2.5, 6, 1, "integer"),
        (True, 6, 1, "integer"),
    ],
)
def test_bad_input(m, n, f, needle):
    with pytest.raises(DesignError, match=needle) as info:
        equal_ft_existence(m, n, f)
    assert isinstance(info.value, FtpinError)


def test_planar_arm_with_orientation_impossible_for_pentagon():
    # dissertation after (5.9): no sign pattern s with N^T s = 0 for the pentagon null space
    assert con.pentagon_null_space().shape == (6, 3)
    from ftpin.design.existence import planar_sign_vectors

    assert planar_sign_vectors(con.pentagon_null_space()) == ()
    # control: a null space orthogonal to (1, -1, 1, -1) by construction does admit it
    N = np.array([[1.0, 1, 0, 0], [0, 0, 1, 1]]).T / sqrt(2)
    assert (1, -1, 1, -1) in planar_sign_vectors(N) or (1, 1, -1, -1) in planar_sign_vectors(N)
    with pytest.raises(DesignError):
        planar_sign_vectors(np.ones((30, 2)))


def test_dissertation_m2_q_values():
    # the dissertation prints q in {0, sqrt(5)/2} for m = 2, r in {2, 4};
    # (5.6) gives 0 and sqrt(10)/2
    assert seidel_eigenvalue_sum(2, 2) == 0.0
    assert seidel_eigenvalue_sum(2, 4) == pytest.approx(sqrt(10) / 2)
