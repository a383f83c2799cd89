"""Ranking by workspace (ftpin/workspace/rank.py): a design family's structures made into
arms and sorted by FTW, checked against the FTW of each arm computed on its own, the sampled
method, mirror images and a local Dask cluster."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ftpin
from ftpin.design import flip_columns, structure_family
from ftpin.errors import DesignError
from ftpin.limits import MAX_RANKED_ARMS, LimitError
from ftpin.workspace import failure_tolerant_workspace, family_arms, rank_by_workspace

# a planar 3R design: three joint lines about z through these points, tool point at the origin
FEET = np.array([[-1.0, 0.15, 0.0], [-0.6, -0.2, 0.0], [-0.25, 0.1, 0.0]])
LIMITS = {f"joint{k}": (-1.0, 1.0) for k in (1, 2, 3)}
H = 0.1


def _planar_design() -> np.ndarray:
    z = np.array([0.0, 0.0, 1.0])
    J = np.zeros((6, 3))
    for i, p in enumerate(FEET):
        J[:3, i] = np.cross(p, z)  # moment m = p x z (the velocity of the tool point)
        J[3:, i] = z
    return J


@pytest.fixture(scope="module")
def design() -> np.ndarray:
    return _planar_design()


@pytest.fixture(scope="module")
def arms(design: np.ndarray) -> list:
    return family_arms(design, structure_family(design))


@pytest.fixture(scope="module")
def ranking(arms: list) -> list:
    return rank_by_workspace([a.urdf for a in arms], LIMITS, task="vx,vy", resolution=H)


def test_each_structure_becomes_an_arm_with_its_jacobian_and_link_parameters(design, arms):
    """The arm of group g has, at its nominal configuration, the spatial Jacobian
    J[:, representative] (tool point at the origin) and the group's link lengths a_i."""
    fam = structure_family(design)
    assert len(arms) == fam.structures == 6  # 3! orders of three distinct lines
    for fa in arms:
        arm = ftpin.Arm.from_urdf(fa.urdf)
        q = np.array(fa.table.q_nominal)
        np.testing.assert_allclose(arm.tip_placement(q).translation, 0.0, atol=1e-9)
        np.testing.assert_allclose(arm.jacobian(q), design[:, list(fa.permutation)], atol=1e-9)
        g = fam.groups[fa.group]
        np.testing.assert_allclose(np.abs(fa.table.a), g.links[:, 1], atol=1e-6)
        # consecutive feet: the link lengths are the distances between them (parallel axes)
        feet = FEET[list(fa.permutation)]
        dist = [*np.linalg.norm(np.diff(feet, axis=0), axis=1), np.linalg.norm(feet[-1])]
        np.testing.assert_allclose(g.links[:, 1], dist, atol=1e-6)


def test_ranking_sorts_the_ftw_of_each_arm_computed_on_its_own(arms, ranking):
    direct = [
        failure_tolerant_workspace(
            ftpin.Arm.from_urdf(a.urdf), LIMITS, task="vx,vy", resolution=H, progress=False
        )
        for a in arms
    ]
    order = sorted(range(len(arms)), key=lambda i: (-direct[i].ftw_measure, f"structure{i + 1}"))
    assert [r.index for r in ranking] == order
    assert [r.rank for r in ranking] == [1, 2, 3, 4, 5, 6]
    for r in ranking:
        d = direct[r.index]
        assert r.name == f"structure{r.index + 1}"
        assert r.measure == d.ftw_measure and r.w_measure == d.w_measure and r.share == d.share
        assert r.limits.to_dict() == {k: list(v) for k, v in LIMITS.items()}
    # the structures are globally different: the best has a non-empty FTW, some have none
    assert ranking[0].measure > 0.2 and ranking[-1].measure == 0.0


def test_ranked_measures_agree_with_the_sampled_method(arms, ranking):
    """The ranking uses the exact planar method; the general sampled method (a second method)
    gives each arm's FTW within the boundary band of the cells."""
    for r in ranking[:3]:
        arm = ftpin.Arm.from_urdf(arms[r.index].urdf)
        s = failure_tolerant_workspace(
            arm, LIMITS, task="vx,vy", resolution=H, method="sampled", progress=False
        )
        assert s.method == "sampled"
        assert abs(s.ftw_measure - r.measure) <= max(s.band, 2 * H * H)
        # the sampled W counts a cell when its centre is in W (the corner rule of
        # docs/theory.md §7.3), up to centres within about a millimetre of W's boundary (13
        # of structure 4's 447 cells at 10 cm lie that close, at corners of A): within W's
        # boundary band of the exact W, and only boundary cells differ
        e = failure_tolerant_workspace(arm, LIMITS, task="vx,vy", resolution=H, progress=False)
        edge = e.grid.boundary(e.w)
        assert e.w_measure == r.w_measure
        assert abs(s.w_measure - e.w_measure) <= np.count_nonzero(edge) * H * H
        assert not np.any((s.w ^ e.w) & ~edge & ~e.grid.boundary(s.w))


def test_mirror_images_have_equal_ftw(design, arms, ranking):
    """Negating every column (all joint axes reversed) gives the mirror image of each
    structure: with limits symmetric about 0 its FTW is the same."""
    mirrored = family_arms(flip_columns(design, [0, 1, 2]), structure_family(design))
    assert [m.permutation for m in mirrored] == [a.permutation for a in arms]
    ranked = rank_by_workspace([m.urdf for m in mirrored], LIMITS, task="vx,vy", resolution=H)
    assert [(r.index, r.measure) for r in ranked] == [(r.index, r.measure) for r in ranking]


def test_physical_limits_keep_the_full_circle(arms):
    """With the physical (full-circle) limits the FTW of every structure is empty here and W
    is the disk of radius a1 + a2 + a3 (its cells, within the boundary band)."""
    got = rank_by_workspace([a.urdf for a in arms[:2]], "physical", task="vx,vy", resolution=H)
    for r in got:
        assert r.limits.to_dict() == {k: [-math.pi, math.pi] for k in LIMITS}
        radius = float(np.sum(np.abs(arms[r.index].table.a)))
        ring = 2 * math.pi * radius * H * 1.5
        assert abs(r.w_measure - math.pi * radius**2) < ring
        assert r.measure == 0.0


def test_same_ranking_on_a_two_worker_local_cluster(arms, ranking):
    pytest.importorskip("distributed")
    got = rank_by_workspace(
        [a.urdf for a in arms], LIMITS, task="vx,vy", resolution=H, workers=2, progress=False
    )
    assert got == ranking


def test_bad_input_fails_before_any_work():
    with pytest.raises(LimitError, match="MAX_RANKED_ARMS"):
        rank_by_workspace(["not-a-robot"] * (MAX_RANKED_ARMS + 1))  # refused before loading
    with pytest.raises(ftpin.FtpinError, match="at least one arm"):
        rank_by_workspace([])
    with pytest.raises(ftpin.FtpinError, match="'optimal', 'physical'"):
        rank_by_workspace(["planar3r"], "best")
    for kwargs, match in (
        ({"task": "vx,wz"}, "not positional"),
        ({"failures": 3}, "1 or 2"),
        ({"failures": 1.0}, "1 or 2"),
        ({"resolution": 0.0}, "positive"),
    ):
        with pytest.raises(ftpin.FtpinError, match=match):
            rank_by_workspace(["not-a-robot"], **kwargs)  # refused before loading
    with pytest.raises(ftpin.FtpinError, match="6 x 3"):
        family_arms(np.zeros((6, 4)), structure_family(_planar_design()))


def test_optimal_limits_are_each_structures_own_search(arms):
    """limits="optimal": every structure gets the limits of its own search (the same
    optimal_limits call made here), and its FTW is the FTW of those limits."""
    from ftpin.workspace import optimal_limits

    urdfs = [arms[3].urdf, arms[0].urdf]
    got = rank_by_workspace(urdfs, "optimal", task="vx,vy", resolution=0.2, starts=8)
    for r in got:
        arm = ftpin.Arm.from_urdf(urdfs[r.index])
        own = optimal_limits(arm, task="vx,vy", resolution=0.2, starts=8, polish=1, seed=0)
        assert r.limits == own.limits
        direct = failure_tolerant_workspace(
            arm, own.limits, task="vx,vy", resolution=0.2, progress=False
        )
        assert r.measure == direct.ftw_measure  # the grid's, as for given limits
        assert abs(own.measure - direct.ftw_measure) <= direct.band  # the polar quadrature's
    assert got[0].measure > 0 and got[0].measure >= got[1].measure


def test_optimal_limits_ranking_on_two_workers_searches_in_process_there(arms):
    """limits="optimal" on a 2-worker local cluster: each worker runs its structure's search
    in-process (no cluster inside a worker) and the ranking equals the in-process one."""
    pytest.importorskip("distributed")
    urdfs = [arms[3].urdf, arms[0].urdf]
    kw = {"task": "vx,vy", "resolution": 0.2, "starts": 8}
    here = rank_by_workspace(urdfs, "optimal", **kw)
    there = rank_by_workspace(urdfs, "optimal", workers=2, progress=False, **kw)
    assert there == here and here[0].measure > 0


def test_family_arms_refuses_a_family_that_is_not_one_and_a_nan_jacobian(design) -> None:
    with pytest.raises(DesignError, match="family must be a FamilyResult"):
        family_arms(design, None)  # type: ignore[arg-type]  # was an AttributeError
    family = structure_family(design)
    bad = np.array(design, dtype=float)
    bad[0, 0] = np.nan
    with pytest.raises(DesignError, match="non-finite"):  # named the Jacobian, not dh_from_lines
        family_arms(bad, family)
