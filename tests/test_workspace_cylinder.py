"""The cylindrical tables of the general workspace method (ftpin.workspace.cylinder).

Checked against brute force (bit sweeps, packed bits), against closed-form inverse
kinematics of a spatial 4R (yaw, then three pitch joints in the vertical plane) and against
the grid-cell tables of the same method (docs/theory.md §7.3).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import ftpin
from ftpin.workspace import failure_tolerant_workspace
from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.cylinder import Cylinder
from ftpin.workspace.grid import TaskGrid
from ftpin.workspace.joint_limits import artificial_limits, physical_limits
from ftpin.workspace.marks import pack_bits
from ftpin.workspace.sampled import reach_bound, sample_sets

LINKS = (0.5, 0.4, 0.2)  # shoulder -> elbow -> wrist -> tool [m]
BASE_Z = 0.3
URDF = f"""<?xml version="1.0"?>
<robot name="spatial4r"><link name="base"/>
<joint name="yaw" type="revolute"><parent link="base"/><child link="l1"/>
<origin xyz="0 0 {BASE_Z}"/><axis xyz="0 0 1"/>
<limit lower="-1.2" upper="2.4" effort="1" velocity="1"/></joint><link name="l1"/>
<joint name="shoulder" type="revolute"><parent link="l1"/><child link="l2"/>
<axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="1" velocity="1"/></joint>
<link name="l2"/>
<joint name="elbow" type="revolute"><parent link="l2"/><child link="l3"/>
<origin xyz="0 0 {LINKS[0]}"/><axis xyz="0 1 0"/>
<limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint><link name="l3"/>
<joint name="wrist" type="revolute"><parent link="l3"/><child link="l4"/>
<origin xyz="0 0 {LINKS[1]}"/><axis xyz="0 1 0"/>
<limit lower="-2.0" upper="2.0" effort="1" velocity="1"/></joint><link name="l4"/>
<joint name="t" type="fixed"><parent link="l4"/><child link="tool"/>
<origin xyz="0 0 {LINKS[2]}"/></joint><link name="tool"/></robot>"""
LIMITS = {"yaw": (-0.8, 1.5), "shoulder": (-0.8, 0.8), "elbow": (0.3, 1.5), "wrist": (-1.0, 1.0)}


def test_sweep_matches_its_definition_on_random_masks() -> None:
    # bin j is swept iff some marked bin j' has j - j' in [floor(lo / d), ceil(hi / d)]
    cyl = Cylinder.around(np.zeros(3), np.array([0.0, 0.0, 1.0]), 1.0, 0.05, 3)
    n = cyl.azimuths
    rng = np.random.default_rng(1)
    for lo, hi in ((-2.9, 2.9), (-0.3, 0.5), (0.2, 0.21), (-3.2, 3.2)):
        bits = rng.random((6, n)) < rng.uniform(0.002, 0.05, (6, 1))
        words = np.packbits(bits, axis=1, bitorder="little").view(np.uint64)
        got = np.unpackbits(
            cyl.sweep(words, lo, hi).view(np.uint8), axis=1, bitorder="little"
        ).astype(bool)
        d = np.arange(math.floor(lo / cyl.bin_width), math.ceil(hi / cyl.bin_width) + 1)
        want = np.zeros_like(bits)
        for j in range(n):
            want[:, j] = bits[:, (j - d) % n].any(axis=1)
        np.testing.assert_array_equal(got, want)


def test_keys_and_packed_bits() -> None:
    cyl = Cylinder.around(np.array([0.0, 0.0, 0.3]), np.array([0.0, 0.0, 1.0]), 1.0, 0.05, 3)
    rng = np.random.default_rng(2)
    rho, phi, z = (
        rng.uniform(0, 0.99, 500),
        rng.uniform(-np.pi, np.pi, 500),
        rng.uniform(-1, 1, 500),
    )
    P = np.stack([rho * np.cos(phi), rho * np.sin(phi), 0.3 + z], axis=1)
    ring, az = cyl.keys(P)
    assert np.all(ring >= 0)
    np.testing.assert_array_equal(ring // cyl.shape[1], np.floor(rho / 0.05))
    np.testing.assert_array_equal(ring % cyl.shape[1], np.floor(z / 0.05) + cyl.shape[1] // 2)
    # azimuth 0 is cyl.u, and a rotation about the axis by one bin moves one bin
    assert np.all(
        np.abs((az + 0.5) * cyl.bin_width - np.mod(phi - math.atan2(cyl.u[1], cyl.u[0]), 2 * np.pi))
        <= cyl.bin_width / 2 + 1e-9
    )
    keys = rng.integers(0, 64 * 40, 3000)
    for size in (64 * 40, 64 * 40 * 100):  # dense words, then (word, bits) pairs
        part = pack_bits(keys, size)
        table = np.zeros(-(-size // 64), dtype=np.uint64)
        if isinstance(part, tuple):
            table[part[0]] |= part[1]
        else:
            table |= part
        got = np.flatnonzero(np.unpackbits(table.view(np.uint8), bitorder="little"))
        np.testing.assert_array_equal(got, np.unique(keys))


def _reachable_2r(p: np.ndarray, l1: float, l2: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """Both branches (A, beta) of l1 u(A) + l2 u(A + beta) = p, u(a) = (sin a, cos a) in
    (r, z); NaN where unreachable."""
    d2 = np.einsum("ij,ij->i", p, p)
    c = (d2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    ok = np.abs(c) <= 1
    out = []
    for sign in (1.0, -1.0):
        g = sign * np.arccos(np.clip(c, -1, 1))  # standard 2R: angle of link 2 w.r.t. link 1
        alpha = np.arctan2(p[:, 1], p[:, 0]) - np.arctan2(l2 * np.sin(g), l1 + l2 * np.cos(g))
        A = np.where(ok, np.pi / 2 - alpha, np.nan)
        out.append((A, np.where(ok, -g, np.nan)))
    return out


def _inside(a: np.ndarray, lo: float, hi: float) -> np.ndarray:
    w = np.mod(a - lo, 2 * np.pi)
    return w <= hi - lo + 1e-12


def _exact_tolerant(P: np.ndarray, joint: int, art, phys, locks: int = 241) -> np.ndarray:
    """Points P (N, 3) reachable with ``joint`` (1..3) locked at every one of ``locks`` angles
    of A_joint, the others in Φ: the yaw turns the arm's vertical plane onto P (two ways),
    then closed-form 2R inverse kinematics in that plane."""
    lo, hi = phys.lo, phys.hi
    rho, psi = np.hypot(P[:, 0], P[:, 1]), np.arctan2(P[:, 1], P[:, 0])
    ok = np.ones(len(P), dtype=bool)
    for th in np.linspace(art.lower[joint], art.upper[joint], locks):
        hit = np.zeros(len(P), dtype=bool)
        for yaw, r in ((psi, rho), (psi + np.pi, -rho)):
            yaw_ok = _inside(yaw, lo[0], hi[0])
            p = np.stack([r, P[:, 2] - BASE_Z], axis=1)
            l1, l2, l3 = LINKS
            if joint == 1:  # shoulder locked: 2R from the elbow point
                p = p - l1 * np.array([np.sin(th), np.cos(th)])
                sols = [((A - th, b), (2, 3)) for A, b in _reachable_2r(p, l2, l3)]
            elif joint == 2:  # elbow locked: links 1 and 2 rigid (length L, angle gam)
                v = l1 * np.array([0.0, 1.0]) + l2 * np.array([np.sin(th), np.cos(th)])
                L, gam = np.hypot(*v), np.arctan2(v[0], v[1])
                sols = [((A - gam, b - th + gam), (1, 3)) for A, b in _reachable_2r(p, L, l3)]
            else:  # wrist locked: links 2 and 3 rigid
                v = l2 * np.array([0.0, 1.0]) + l3 * np.array([np.sin(th), np.cos(th)])
                L, gam = np.hypot(*v), np.arctan2(v[0], v[1])
                sols = [((A, b - gam), (1, 2)) for A, b in _reachable_2r(p, l1, L)]
            for (qa, qb), (ja, jb) in sols:
                good = ~np.isnan(qa) & _inside(qa, lo[ja], hi[ja]) & _inside(qb, lo[jb], hi[jb])
                hit |= yaw_ok & good
        ok &= hit
    return ok


@pytest.fixture(scope="module")
def spatial4r() -> dict:
    arm = ftpin.Arm.from_urdf(URDF, tip="tool")
    chain = KinematicChain.from_arm(arm)
    phys, art = physical_limits(arm), artificial_limits(arm, LIMITS)
    h = 0.15
    grid = TaskGrid.around((0, 1, 2), chain.base_point, reach_bound(chain, phys) + h, h)
    kw = dict(failures=1, progress=False)
    return {
        "arm": arm,
        "grid": grid,
        "art": art,
        "phys": phys,
        "cyl": sample_sets(chain, grid, art, phys, **kw),
        "cells": sample_sets(chain, grid, art, phys, cylinder=False, **kw),
    }


def test_closed_form_check_of_the_kinematics_helper(spatial4r: dict) -> None:
    # the exact test accepts the arm's own points with the joint locked at each lock angle
    arm, art, phys = spatial4r["arm"], spatial4r["art"], spatial4r["phys"]
    Q = arm.sample(300, seed=3)
    chain = KinematicChain.from_arm(arm)
    for k in (1, 2, 3):
        Qk = Q.copy()
        Qk[:, k] = art.lower[k]
        assert _exact_tolerant(chain.positions(Qk), k, art, phys, locks=1).all()


def test_cylinder_tables_agree_with_closed_form_within_the_band(spatial4r: dict) -> None:
    grid, cyl = spatial4r["grid"], spatial4r["cyl"]
    assert "cylinder" in cyl.symmetry and cyl.samples["cylinder"] > 0
    cells = np.flatnonzero(cyl.w)
    centres = grid.centres(cells)
    for k in (1, 2, 3):
        exact = np.zeros(grid.size, dtype=bool)
        exact[cells] = _exact_tolerant(centres, k, spatial4r["art"], spatial4r["phys"])
        got = cyl.tolerant[(k,)]
        assert exact.sum() > 0
        # an over-approximation by part of its boundary band (rings, lock bins and azimuth
        # bins each widen the sets by up to about a cell), with cells missed by sampling only
        # on the exact set's boundary (docs/theory.md §7.3: under-sampling near boundaries).
        # Joint 2's set here is thin (every cell a boundary cell): some of them go unhit, a
        # number that depends on the random seed (a centre of the set is kept only when every
        # cell about it is marked): of its 34, seeds 0, 1, 2 miss 15, 18, 8 (since the ring
        # tables' first round counts every ring in reach; 8, 15, 15 before, when the bound
        # here was a quarter, met by seed 0 alone)
        assert not np.any(got & ~exact & ~grid.boundary(got))
        missed = exact & ~got
        assert not np.any(missed & ~grid.boundary(exact))
        assert np.count_nonzero(missed) <= 0.55 * np.count_nonzero(grid.boundary(exact))


def test_cylinder_tables_agree_with_grid_cell_tables(spatial4r: dict) -> None:
    # both tables test each centre by the corner rule, the grid-cell ones on the cells about
    # it, the cylinder on the rings and azimuth bins about it: they agree up to the band
    grid, cyl, cells = spatial4r["grid"], spatial4r["cyl"], spatial4r["cells"]
    assert "cylinder" not in cells.symmetry and cells.samples.get("cylinder", 0) == 0
    np.testing.assert_array_equal(cyl.w, cells.w)
    for k in (1, 2, 3):
        a, b = cyl.tolerant[(k,)], cells.tolerant[(k,)]
        edge = grid.boundary(a) | grid.boundary(b)
        assert not np.any((a ^ b) & ~edge)  # they differ only on their boundaries
        assert abs(int(a.sum()) - int(b.sum())) <= int(edge.sum())


def test_panda_elbow_lock_leaves_nothing() -> None:
    # with artificial = physical limits, the Panda's elbow (joint 4) folded at -3.07 rad keeps
    # the tool within 0.43 m of the shoulder, stretched at -0.07 rad beyond 0.49 m (sampled
    # bounds below): no point is reachable at both, so the tolerant set is empty up to the
    # method's band, and every cell it keeps lies within that band of the gap between them
    arm = ftpin.Arm.from_example("panda")
    chain = KinematicChain.from_arm(arm)
    phys = physical_limits(arm)
    shoulder = np.array([0.0, 0.0, 0.333])
    rng = np.random.default_rng(0)
    reach = []
    for th in (phys.lower[3], phys.upper[3]):
        Q = rng.uniform(phys.lo, phys.hi, (400_000, 7))
        Q[:, 3] = th
        reach.append(np.linalg.norm(chain.positions(Q) - shoulder, axis=1))
    folded_max, stretched_min = reach[0].max(), reach[1].min()
    assert folded_max < stretched_min - 0.05
    res = failure_tolerant_workspace(arm, resolution=0.15, progress=False)
    assert "cylinder" in res.symmetry
    tol = res.tolerant[("panda_joint4",)]
    assert np.count_nonzero(tol) <= np.count_nonzero(res.grid.boundary(tol))
    d = np.linalg.norm(res.grid.centres(np.flatnonzero(tol)) - shoulder, axis=1)
    h = res.grid.resolution
    assert np.all((d > folded_max - h) & (d < stretched_min + h))
    assert res.ftw_measure <= res.band


def test_cylinder_tables_same_on_a_local_cluster() -> None:
    # chunks send (word, bits) pairs; OR-reduced in chunk order they give the same sets
    pytest.importorskip("distributed")
    arm = ftpin.Arm.from_urdf(URDF, tip="tool")
    kw = dict(task="position", resolution=0.25, method="sampled", progress=False)
    here = failure_tolerant_workspace(arm, LIMITS, **kw)
    there = failure_tolerant_workspace(arm, LIMITS, workers=1, **kw)
    assert "cylinder" in here.symmetry and here.samples["cylinder"] > 0
    assert here.samples == there.samples
    np.testing.assert_array_equal(here.w, there.w)
    for k in here.tolerant:
        np.testing.assert_array_equal(here.tolerant[k], there.tolerant[k])
    assert any(v.any() for v in here.tolerant.values())


def test_rings_within_a_radius_count_the_disc_or_the_half_disc() -> None:
    # 2-D: rings of the segment [0, r]; 3-D: (ρ, z) rings of the half disc ρ >= 0 of radius
    # r, area π r² / 2 (up to the rings its edge cuts, about its length π r + 2 r over step)
    step, r = 0.01, 1.0
    point, axis = np.zeros(3), np.array([0.0, 0.0, 1.0])
    flat = Cylinder.around(point, axis, r + 0.2, step, 2, full=True)
    assert flat.rings_within(r) == round(r / step)
    solid = Cylinder.around(point, axis, r + 0.2, step, 3, full=True)
    edge = (math.pi * r + 2 * r) / step
    assert abs(solid.rings_within(r) - math.pi * r**2 / 2 / step**2) <= edge
