"""Batched analysis: the same numbers as the single-configuration analysis, much faster.

Independent sources: ftpin.analyze at each configuration (SVD / Householder QR based
ftpin.indices), Arm.jacobian / Arm.inertia (Pinocchio computeFrameJacobian / crba LOCAL),
identities (4.36), and the seed's planar 3R figures.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import ftpin
from ftpin import indices as ix
from ftpin.analysis import BatchIndices, BatchReport, analyze_batch, fill_matrices
from ftpin.analysis.batch_linalg import extreme_eigenvalues_bl
from ftpin.arm import Arm, FtpinWarning
from ftpin.errors import ConfigurationError, FailureSetError, FtpinError, UnknownJointError
from ftpin.robots import planar_3r_urdf


# --------------------------------------------------------------------------- fixtures
def random_urdf(seed: int, n: int = 7) -> str:
    """A random serial arm: random axes and offsets, one continuous and one prismatic joint,
    physical box inertias."""
    rng = np.random.default_rng(seed)
    parts = ['<?xml version="1.0"?>\n<robot name="rand">\n<link name="base"/>\n']
    for k in range(n):
        m = rng.uniform(0.5, 5.0)
        a, b, c = rng.uniform(0.05, 0.4, 3)
        ixx, iyy, izz = m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12
        com = rng.uniform(-0.1, 0.1, 3)
        parts.append(
            f'<link name="l{k}"><inertial><origin xyz="{com[0]} {com[1]} {com[2]}"/>'
            f'<mass value="{m}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" '
            f'izz="{izz}"/></inertial></link>\n'
        )
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        xyz = rng.uniform(-0.3, 0.3, 3) if k else np.zeros(3)
        kind = "continuous" if k == 2 else "prismatic" if k == 4 else "revolute"
        limit = (
            ""
            if kind == "continuous"
            else (
                '<limit lower="-0.3" upper="0.3" effort="1" velocity="1"/>'
                if kind == "prismatic"
                else '<limit lower="-2.8" upper="2.8" effort="1" velocity="1"/>'
            )
        )
        parent = "base" if k == 0 else f"l{k - 1}"
        parts.append(
            f'<joint name="j{k}" type="{kind}"><parent link="{parent}"/><child link="l{k}"/>'
            f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rng.uniform(-1, 1)} 0 0"/>'
            f'<axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>{limit}</joint>\n'
        )
    parts.append(
        f'<link name="tool"/><joint name="tj" type="fixed"><parent link="l{n - 1}"/>'
        '<child link="tool"/><origin xyz="0.1 0.05 0.2"/></joint>\n</robot>\n'
    )
    return "".join(parts)


@pytest.fixture(scope="module")
def panda() -> Arm:
    return Arm.from_example("panda")


@pytest.fixture(scope="module")
def rand_arm() -> Arm:
    return Arm.from_urdf(random_urdf(3), tip="tool")


@pytest.fixture(scope="module")
def r3() -> Arm:
    return Arm.from_urdf(planar_3r_urdf(), tip="tool")


def near_singular_rows(arm: Arm, task: str, count: int, seed: int = 0) -> np.ndarray:
    """Configurations with badly conditioned J: the worst of a sample, pushed further toward
    the singularity by a few Gauss-Newton steps on sigma_min."""
    Q = arm.sample(400, seed=seed)
    cond = ix.condition_number(arm.jacobian(Q, task))
    picked = Q[np.argsort(cond)[-count:]].copy()
    out = [picked]
    for q in picked[: count // 2]:
        q = q.copy()
        for _ in range(6):  # descend sigma_min by finite differences
            J = arm.jacobian(q, task)
            s0 = np.linalg.svd(J, compute_uv=False)[-1]
            g = np.array(
                [
                    (np.linalg.svd(arm.jacobian(q + 1e-7 * e, task), compute_uv=False)[-1] - s0)
                    / 1e-7
                    for e in np.eye(arm.n)
                ]
            )
            if np.linalg.norm(g) == 0:
                break
            q = q - s0 * g / (g @ g)
        out.append(q[None, :])
    return np.vstack(out)


def assert_same(a, b, path: str = "", rtol: float = 1e-8) -> None:
    """Recursive comparison of two Report.to_dict() trees."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            if k in ("jacobian", "inertia") and a[k] is not None:  # round-off of Pinocchio
                A, B = np.array(a[k], float), np.array(b[k], float)
                np.testing.assert_allclose(A, B, rtol=0, atol=1e-12 * np.abs(B).max())
                continue
            assert_same(a[k], b[k], f"{path}.{k}", rtol)
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{path}[{i}]", rtol)
    elif isinstance(a, float) and isinstance(b, float):
        scale = max(abs(a), abs(b))
        assert abs(a - b) <= rtol * scale + 1e-300, f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def _reports(arm: Arm, Q: np.ndarray, task: str, failures: int) -> tuple[BatchReport, list]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FtpinWarning)
        batch = ftpin.analyze(arm, Q, task=task, failures=failures)
        singles = [ftpin.analyze(arm, q, task=task, failures=failures) for q in Q]
    return batch, singles


# --------------------------------------------------------------------------- agreement
@pytest.mark.parametrize("task,failures", [("spatial", 2), ("position", 2)])
def test_panda_batch_equals_single_configuration_reports(panda, task, failures):
    Q = np.vstack([panda.sample(12, seed=5), near_singular_rows(panda, task, 4)])
    batch, singles = _reports(panda, Q, task, failures)
    assert isinstance(batch, BatchReport) and len(batch) == len(Q)
    assert batch.worst_case[2].relative_manipulability.shape == (len(Q),)
    for k, rep in enumerate(singles):
        b = batch[k].to_dict()
        r = rep.to_dict()
        assert_same(b, r, f"row {k}")


def test_random_urdf_batch_equals_single_configuration_reports(rand_arm):
    Q = np.vstack([rand_arm.sample(10, seed=1), near_singular_rows(rand_arm, "spatial", 4, 2)])
    batch, singles = _reports(rand_arm, Q, "spatial", 2)
    for k, rep in enumerate(singles):
        assert_same(batch[k].to_dict(), rep.to_dict(), f"row {k}")


def test_exactly_singular_rows_are_reported_singular(r3):
    Q = np.radians([[0, 0, 0], [10, 180, 180], [0, 90, 0], [0, 30, -60]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FtpinWarning)
        b = ftpin.analyze(r3, Q, task="vx,vy", failures=1)
    assert b.singular.tolist() == [True, True, False, False]
    assert np.isnan(b.worst_case[1].relative_manipulability[:2]).all()
    assert (b.worst_case[1].joint_indices[:2] == -1).all()
    assert (b.manipulability[:2] == 0).all() and np.isinf(b.condition_number[:2]).all()
    assert (b.dynamic_manipulability[:2] == 0).all()
    # (0, 30, -60) is fault intolerant to joint 3 locked (6.15)
    assert b.failure(locked=["joint3"]).fault_intolerant.tolist() == [False, False, False, True]


def test_fill_matrices_equals_arm_jacobian_and_inertia(rand_arm, panda):
    for arm, task in ((rand_arm, "spatial"), (panda, "vx,vy,wz")):
        Q = arm.sample(6, seed=9)
        J, H = fill_matrices(arm, Q, task, dynamics=True)
        np.testing.assert_allclose(J, arm.jacobian(Q, task), rtol=0, atol=1e-12)
        np.testing.assert_allclose(H, arm.inertia(Q), rtol=0, atol=1e-10)


def test_identity_4_36_and_bound_on_the_batch(rand_arm):
    Q = rand_arm.sample(200, seed=4)
    b = ftpin.analyze(rand_arm, Q, task="position", failures=2, dynamics=False)
    r = b.redundancy
    for f in (1, 2):
        rho = b.worst_case[f].all_values
        np.testing.assert_allclose((rho**2).sum(axis=1), math.comb(r, f), rtol=1e-9)
        assert np.all(b.worst_case[f].relative_manipulability <= b.worst_case[f].bound + 1e-12)


def test_dynamic_indices_against_reduced_model_and_formula(r3, seed):
    """Physical locked index = w(J_A H_AA^-1) with H_AA from Pinocchio's reduced model
    (buildReducedModel + crba), and the seed's free (6.19) and published locked (6.20)."""
    rng = np.random.default_rng(2)
    Q = np.column_stack([rng.uniform(-3, 3, 25), rng.uniform(-3, 3, 25), rng.uniform(-3, 3, 25)])
    b = ftpin.analyze(r3, Q, task="vx,vy", failures=1)
    for k in range(0, 25, 6):
        locked = r3.locked(["joint3"], Q[k])
        JA = locked.jacobian(Q[k, :2], "vx,vy")
        HA = locked.inertia(Q[k, :2])
        ref = abs(np.linalg.det(JA @ np.linalg.inv(HA)))
        assert b.failure(locked=["joint3"]).dynamic_locked[k] == pytest.approx(ref, rel=1e-9)
    t2, t3 = Q[:, 1], Q[:, 2]
    c2, c3, c23 = np.cos(t2), np.cos(t3), np.cos(t2 + t3)
    den = 112 / 9 - 9 * c2**2 - 7 * c3**2 - 4 * c23**2 + 9 * c2 * c3 * c23
    np.testing.assert_allclose(
        b.failure(free=["joint3"]).dynamic_free, np.abs(np.sin(t2)) / (50 * den), rtol=1e-9
    )
    np.testing.assert_allclose(
        b.failure(locked=["joint3"]).dynamic_locked_published,
        np.abs(np.sin(t2) + np.sin(t2 + t3)) / (25 * den),
        rtol=1e-9,
    )
    # and the SPEC §3 erratum figures at q = (0, 0, 60 deg)
    one = ftpin.analyze(r3, np.radians([[0, 0, 60], [0, 0, 60]]), task="vx,vy", failures=1)
    assert one.failure(locked=["joint3"]).dynamic_locked[0] == pytest.approx(0.004345, abs=5e-7)
    assert one.failure(locked=["joint3"]).dynamic_locked_published[0] == pytest.approx(
        0.011765, abs=5e-7
    )
    assert one.failure(free=["joint3"]).fault_intolerant[0]  # (6.25): (H n)_3 = 0


def test_mixed_and_named_scenarios(panda):
    Q = panda.sample(5, seed=3)
    b = ftpin.analyze(
        panda, Q, task="position", failures=1, locked=["panda_joint2"], free=["panda_joint5"]
    )
    J, H = panda.jacobian(Q, "position"), panda.inertia(Q)
    np.testing.assert_allclose(
        b.scenario.dynamic_mixed, ix.dynamic_mixed(J, H, [1], [4]), rtol=1e-10
    )
    b2 = ftpin.analyze(
        panda, Q, task="position", failures=1, locked=["panda_joint2", "panda_joint6"]
    )
    np.testing.assert_allclose(
        b2.scenario.dynamic_locked, ix.dynamic_locked(J, H, [1, 5]), rtol=1e-9
    )
    np.testing.assert_allclose(
        b2.scenario.relative_manipulability, ix.relative_manipulability(J, [1, 5]), rtol=1e-9
    )


def test_chunks_give_the_same_report(rand_arm):
    Q = rand_arm.sample(50, seed=8)
    a = analyze_batch(rand_arm, Q, failures=2, chunk=7, progress=False)
    b = analyze_batch(rand_arm, Q, failures=2, chunk=4096, progress=False)
    assert_same(a.to_dict(), b.to_dict(), rtol=1e-13)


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


# --------------------------------------------------------------------------- bad input
def test_bad_input(panda):
    Q = panda.sample(4, seed=0)
    bad = Q.copy()
    bad[2, 3] = np.nan
    with pytest.raises(ConfigurationError, match="row 2"):
        ftpin.analyze(panda, bad)
    with pytest.raises(ConfigurationError, match="N = 0"):
        analyze_batch(panda, np.zeros((0, 7)))
    with pytest.raises(ConfigurationError, match="7 joints"):
        ftpin.analyze(panda, np.zeros((3, 5)))
    with pytest.raises(ConfigurationError, match="positive integer"):
        panda.sample(0)
    with pytest.raises(UnknownJointError, match="panda_joint1"):
        ftpin.analyze(panda, Q, locked=["elbow"])
    with pytest.raises(FailureSetError):
        ftpin.analyze(panda, Q, failures=9)
    with pytest.raises(ConfigurationError, match="chunk"):
        analyze_batch(panda, Q, chunk=0)
    with pytest.raises(ConfigurationError, match="7 joints"):
        fill_matrices(panda, np.zeros((3, 2)))
    with pytest.raises(ConfigurationError, match="row 2"):
        fill_matrices(panda, bad)
    b = ftpin.analyze(panda, Q, failures=1)
    with pytest.raises(IndexError):
        b[4]
    with pytest.raises(KeyError):
        b.failure(locked=["panda_joint1", "panda_joint2"])
    assert issubclass(ConfigurationError, FtpinError)


@pytest.mark.parametrize("task", ["spatial", "vx,vy,wz", "wz"])
def test_redundancy_negative_zero_and_two(r3, task):
    """n < m (always singular), r = 0 (no failure tolerated) and r = 2 (general projector)."""
    Q = r3.sample(6, seed=1)
    batch, singles = _reports(r3, Q, task, 2)
    for k, rep in enumerate(singles):
        assert_same(batch[k].to_dict(), rep.to_dict(), f"{task} row {k}")


def test_streaming_chunks_and_progress_bar(rand_arm):
    from ftpin.analysis import iter_analyze
    from ftpin.analysis.progress import progress_bar

    Q = rand_arm.sample(20, seed=2)
    parts = list(iter_analyze(rand_arm, Q, failures=1, chunk=6, progress=False))
    assert [len(p) for p in parts] == [6, 6, 6, 2]
    whole = analyze_batch(rand_arm, Q, failures=1)
    np.testing.assert_allclose(
        np.concatenate([p.manipulability for p in parts]), whole.manipulability, rtol=1e-13
    )
    with progress_bar(5, desc="x") as bar:  # stderr is not a terminal under pytest
        assert bar.disable
    with progress_bar(5, desc="x", progress=False) as bar:
        assert bar.disable


@pytest.mark.parametrize("task,failures", [("position", 3), ("orientation", 4)])
def test_three_and_four_failures_general_paths(task, failures):
    """r = 4: projector minors by det for f >= 3, Schur-downdated (H_AA)^-1 for locked sets
    leaving a non-square J_A, K = H N projector for free sets."""
    arm = Arm.from_urdf(random_urdf(5), tip="tool")
    batch, singles = _reports(arm, arm.sample(4, seed=2), task, failures)
    for k, rep in enumerate(singles):
        assert_same(batch[k].to_dict(), rep.to_dict(), f"row {k}")
