"""Structure family of column permutations and sign flips (dissertation sec. 5.4)."""

from __future__ import annotations

import json
import warnings
from itertools import permutations
from math import factorial
from pathlib import Path

import numpy as np
import pytest

from ftpin.design import equal_ft_design, synthesize
from ftpin.design.family import jacobian_variant, line_tables, structure_family, structure_of
from ftpin.design.wrist import six_joint_wrist
from ftpin.errors import DesignError
from ftpin.limits import MAX_FAMILY_GROUPS, MAX_FAMILY_SAMPLES, LimitError

FIG = json.loads((Path(__file__).parent / "data" / "dissertation_figures.json").read_text())


def _lines(J):
    J = np.asarray(J, float)
    z = J[3:] / np.linalg.norm(J[3:], axis=0)
    m = J[:3] - z * np.sum(J[:3] * z, axis=0)
    return np.vstack([m, z])


def _dh_alpha_a(J):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = synthesize(J[:3], kind="position", complement=J[3:]).table
    al = np.degrees(np.abs(np.array(t.alpha)))
    return np.minimum(al, 180 - al), np.array(t.a)


def test_structure_equals_dh_synthesis_for_random_variants():
    J = equal_ft_design(3, kind="orientation").jacobian
    rng = np.random.default_rng(0)
    for _ in range(5):
        p, s = rng.permutation(6), rng.choice([-1, 1], 6)
        al, a = _dh_alpha_a(jacobian_variant(J, p, s))
        st = structure_of(J, p)
        assert np.allclose(al[:-1], st[:-1, 0], atol=1e-8)
        assert np.allclose(a, st[:, 1], atol=1e-9)


def test_dissertation_table_5_6_from_5_15():
    st = structure_of(_lines(FIG["jacobian_5_15"]["J"]))
    ref = np.array(FIG["table_5_6"]["rows"])
    al = np.abs(ref[:, 0])
    assert np.allclose(st[:-1, 0], np.minimum(al, 180 - al)[:-1], atol=0.02)
    assert np.allclose(st[:, 1], ref[:, 1], atol=2e-3)


def test_dissertation_run_rule_swap_2_3():
    # (5.12) -> (5.13): swapping columns 2 and 3 keeps links 5 and 6 (Table 5.3 vs 5.4)
    J = _lines(FIG["jacobian_5_11"]["J"])
    a = structure_of(J)
    b = structure_of(J, [0, 2, 1, 3, 4, 5])
    assert np.allclose(a[4:], b[4:], atol=1e-12)
    assert not np.allclose(a[:3], b[:3], atol=1e-3)
    ref = np.array(FIG["table_5_4"]["rows"])
    al = np.abs(ref[:, 0])
    assert np.allclose(b[:-1, 0], np.minimum(al, 180 - al)[:-1], atol=0.02)
    assert np.allclose(b[:, 1], ref[:, 1], atol=2e-3)


def test_counts_and_symmetric_wrist():
    J = equal_ft_design(3, kind="position").jacobian
    fam = structure_family(J)
    assert fam.variants == factorial(6) * 2**6 == 46080
    assert sum(g.permutations for g in fam.groups) == 720
    assert 1 <= fam.structures <= 720
    # the 6-joint wrist: all axes through one point, pairwise at arccos(1/sqrt 5): one structure
    W = np.vstack([np.zeros((3, 6)), six_joint_wrist()])
    fw = structure_family(W)
    assert fw.structures == 1
    _twist, dist, tool = line_tables(W)
    assert np.allclose(dist, 0) and np.allclose(tool, 0)
    json.dumps(fam.to_dict())
    assert "distinct structures" in str(fam)


def test_n8_is_fast():
    import time

    rng = np.random.default_rng(1)
    z = rng.standard_normal((3, 8))
    z /= np.linalg.norm(z, axis=0)
    p = rng.standard_normal((3, 8))
    J = np.vstack([np.cross(p.T, z.T).T, z])
    t = time.perf_counter()
    fam = structure_family(J)
    assert time.perf_counter() - t < 5.0
    assert fam.permutations == 40320 and fam.structures == 40320  # generic lines: all distinct


def test_bad_input():
    with pytest.raises(DesignError, match="6 x n"):
        structure_family(np.ones((3, 4)))
    J = np.vstack([np.zeros((3, 4)), np.eye(3, 4)])
    J[:, 3] = [1, 0, 0, 0, 0, 0]
    with pytest.raises(DesignError, match="prismatic"):
        structure_family(J)
    J[:, 3] = [0, 0, 0, 0, 0, 2]
    with pytest.raises(DesignError, match="not a revolute joint line"):
        structure_family(J)
    with pytest.raises(DesignError, match="too many"):
        structure_family(
            np.vstack([np.zeros((3, 10)), np.tile([[0], [0], [1.0]], 10)]), method="enumerate"
        )
    with pytest.raises(DesignError, match="the Jacobian must be numbers"):
        structure_family([["x"] * 4] * 6)
    with pytest.raises(DesignError, match=r"2-D .*got shape \(3,\)"):
        jacobian_variant(np.zeros(3), [0, 1, 2])


def _generic_lines(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((3, n))
    z /= np.linalg.norm(z, axis=0)
    p = rng.standard_normal((3, n))
    return np.vstack([np.cross(p.T, z.T).T, z])


def test_enumeration_equals_brute_force_grouping():
    # (3, 6) position design: group all 720 permutations by structure_of, one at a time
    J = equal_ft_design(3, kind="position").jacobian
    brute: dict[tuple, list] = {}
    for perm in permutations(range(6)):
        key = tuple(np.round(structure_of(J, perm), 6).ravel() + 0.0)
        brute.setdefault(key, []).append(perm)
    fam = structure_family(J, limit=None)
    assert fam.method == "enumerated" and fam.examined == 720 and fam.seed is None
    assert fam.structures == len(brute)
    for g in fam.groups:
        key = tuple(np.round(structure_of(J, g.representative), 6).ravel() + 0.0)
        assert g.permutations == len(brute[key])
        assert g.representative == min(brute[key])
        np.testing.assert_allclose(g.links, np.array(key).reshape(6, 2))
    counts = [g.permutations for g in fam.groups]
    assert counts == sorted(counts, reverse=True)


def test_ten_joints_are_sampled_reproducibly_and_limit_bounds_the_output():
    J = equal_ft_design(5).jacobian  # the README's 10-joint arm
    a = structure_family(J, limit=5, samples=3000, seed=7)
    b = structure_family(J, limit=5, samples=3000, seed=7)
    c = structure_family(J, limit=5, samples=3000, seed=8)
    assert a.method == "sampled" and a.examined == 3000 and a.seed == 7
    assert a.permutations == factorial(10) and len(a.groups) == 5 and a.limit == 5
    assert a.to_dict() == b.to_dict()
    assert [g.representative for g in a.groups] != [g.representative for g in c.groups]
    assert a.structures <= 3000
    for g in a.groups:  # each group's links are its representative's structure
        np.testing.assert_allclose(g.links, structure_of(J, g.representative), atol=1e-6)
    assert "sampled 3000 of the 10! = 3628800 column permutations (seed 7" in str(a)
    d = structure_family(J)  # auto: too many to enumerate, so sampled with the defaults
    assert d.method == "sampled" and d.examined == 100_000 and len(d.groups) == 1000
    assert len(json.dumps(d.to_dict())) < 1_000_000
    # asking for at least n! samples enumerates
    small = structure_family(_generic_lines(5, 0), method="sample", samples=500)
    assert small.method == "enumerated" and small.examined == 120


def test_sampled_permutations_are_distinct_and_counted():
    J = _generic_lines(7, 2)  # generic lines: every permutation its own structure
    fam = structure_family(J, method="sample", samples=4000, seed=1, limit=None)
    assert fam.examined == 4000 and fam.structures == 4000
    assert sum(g.permutations for g in fam.groups) == 4000
    assert len({g.representative for g in fam.groups}) == 4000


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"limit": -1}, DesignError, "limit must be an integer >= 1; got -1"),
        ({"limit": 0}, DesignError, "limit must be an integer >= 1; got 0"),
        ({"limit": 2.5}, DesignError, "limit must be an integer"),
        ({"limit": MAX_FAMILY_GROUPS + 1}, LimitError, "MAX_FAMILY_GROUPS"),
        ({"samples": MAX_FAMILY_SAMPLES + 1}, LimitError, "MAX_FAMILY_SAMPLES"),
        ({"samples": 10**5000}, LimitError, "samples is an integer of about 5001 digits"),
        ({"samples": 0}, DesignError, "samples must be an integer >= 1"),
        ({"seed": -1}, DesignError, "seed must be an integer >= 0; got -1"),
        ({"method": "all"}, DesignError, "unknown family method 'all'"),
        ({"decimals": 13}, DesignError, "decimals must be an integer 0..12; got 13"),
    ],
)
def test_bad_family_arguments(kwargs: dict, error: type, match: str):
    with pytest.raises(error, match=match):
        structure_family(_generic_lines(4, 0), **kwargs)


def test_joint_count_bound():
    from ftpin.limits import MAX_FAMILY_JOINTS

    with pytest.raises(LimitError, match="MAX_FAMILY_JOINTS"):
        structure_family(_generic_lines(MAX_FAMILY_JOINTS + 1, 0))
    # memory: samples x joints is bounded too (1e6 samples of 100 joints would need ~2 GB)
    with pytest.raises(LimitError, match=r"MAX_FAMILY_ENTRIES.*sample at most 200000"):
        structure_family(_generic_lines(100, 0), samples=MAX_FAMILY_SAMPLES)
