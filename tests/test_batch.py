"""Batched analysis: one configuration is a batch of one, so ``analyze(arm, Q)[k]`` and
``analyze(arm, Q[k])`` are the same numbers and the same decisions.

Independent sources: Arm.jacobian / Arm.inertia (Pinocchio computeFrameJacobian / crba),
Pinocchio's reduced model, identities (4.36), the second method of
tests/_reference_indices.py, and the dissertation's planar 3R figures.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import fields

import numpy as np
import pytest
from _compare import assert_same
from _reference_indices import reference
from _robots import random_mixed_urdf

import ftpin
from ftpin import indices as ix
from ftpin.analysis import Report, iter_analyze
from ftpin.arm import Arm, FtpinWarning
from ftpin.errors import ConfigurationError, FailureSetError, FtpinError, UnknownJointError
from ftpin.robots import planar_3r_urdf


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def rand_arm() -> Arm:
    return Arm.from_urdf(random_mixed_urdf(3), tip="tool")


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


def _reports(arm: Arm, Q: np.ndarray, task: str, failures: int) -> tuple[Report, list]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FtpinWarning)
        batch = ftpin.analyze(arm, Q, task=task, failures=failures)
        singles = [ftpin.analyze(arm, q, task=task, failures=failures) for q in Q]
    return batch, singles


# --------------------------------------------------------------------------- agreement
def assert_rows_are(batch, singles) -> None:  # type: ignore[no-untyped-def]
    """Every number and decision of ``batch[k]`` is that of ``singles[k]``, exactly."""

    def same(values, column, what):  # type: ignore[no-untyped-def]
        if column is None:
            assert all(v is None for v in values), what
            return
        got = np.array([np.nan if v is None else v for v in values], dtype=float)
        want = np.asarray(column, dtype=float)
        if "fault_intolerant" in what:  # None (singular) in a report of one, False in a batch
            got = np.nan_to_num(got, nan=0.0)
        np.testing.assert_array_equal(got, want, err_msg=what)

    for name in ("q", "jacobian", "inertia"):
        np.testing.assert_array_equal(np.stack([getattr(s, name) for s in singles]),
                                      getattr(batch, name))  # fmt: skip
    for name in ("manipulability", "min_singular_value", "condition_number",
                 "dynamic_manipulability", "singular"):  # fmt: skip
        same([getattr(s, name) for s in singles], getattr(batch, name), name)
    for c, fr in enumerate(batch.failures):
        assert all((s.failures[c].locked, s.failures[c].free) == (fr.locked, fr.free)
                   for s in singles)  # fmt: skip
        for field in fields(fr)[2:]:
            same([getattr(s.failures[c], field.name) for s in singles],
                 getattr(fr, field.name), f"{fr.locked} {fr.free} {field.name}")  # fmt: skip
    for f, wc in batch.worst_case.items():
        same([s.worst_case[f].relative_manipulability for s in singles],
             wc.relative_manipulability, f"worst case {f}")  # fmt: skip
        assert [s.worst_case[f].joints for s in singles] == list(wc.joints)


@pytest.mark.parametrize("robot", ["panda", "so101", "xarm7", "ur5", "baxter_left"])
def test_batch_rows_are_the_single_configuration_reports(robot):
    """2000 configurations each (random, and pushed toward singularities), f <= 2, dynamics
    on: every number of ``analyze(arm, Q)[k]`` equals that of ``analyze(arm, Q[k])`` (the
    requirement is 1e-14 relative; they are the same computation, so equal bit for bit), with
    the same decisions (singular, fault-intolerant)."""
    arm = Arm.from_example(robot)
    task = arm.default_task
    Q = np.vstack([arm.sample(1985, seed=5), near_singular_rows(arm, task, 10)])
    batch, singles = _reports(arm, Q, task, 2)
    assert batch.shape == (2000,) and batch.worst_case[1].relative_manipulability.shape == (2000,)
    assert_rows_are(batch, singles)
    for k in (0, 1999):
        assert_same(batch[k].to_dict(), singles[k].to_dict(), f"row {k}", rtol=0)


@pytest.mark.parametrize("task,failures", [("spatial", 2), ("position", 2)])
def test_panda_batch_against_the_second_method(panda, task, failures):
    """The batch report's numbers against the definitions (tests/_reference_indices.py) on
    Pinocchio's own J and H: agreement to 1e-9 where the failure is tolerant, 0 where its
    relative index is at most the tolerance."""
    Q = np.vstack([panda.sample(30, seed=5), near_singular_rows(panda, task, 4)])
    batch = ftpin.analyze(panda, Q, task=task, failures=failures)
    J, H = panda.jacobian(Q, task), panda.inertia(Q)
    np.testing.assert_allclose(batch.jacobian, J, rtol=0, atol=1e-12)
    names = panda.joint_names
    for fr in batch.failures:
        L = [names.index(j) for j in fr.locked]
        F = [names.index(j) for j in fr.free]
        ref = reference(J, H, L, F)
        tolerant = ~np.asarray(fr.fault_intolerant) & ~batch.singular
        value = fr.dynamic_free if F else fr.dynamic_locked
        np.testing.assert_allclose(value[tolerant], ref["dynamic"][tolerant], rtol=1e-9)
        assert (ref["relative"][np.asarray(fr.fault_intolerant)] <= 1e-6 * (1 + 1e-6)).all()


def test_random_urdf_batch_equals_single_configuration_reports(rand_arm):
    Q = np.vstack([rand_arm.sample(10, seed=1), near_singular_rows(rand_arm, "spatial", 4, 2)])
    batch, singles = _reports(rand_arm, Q, "spatial", 2)
    assert_rows_are(batch, singles)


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


def test_identity_4_36_and_bound_on_the_batch(rand_arm):
    Q = rand_arm.sample(200, seed=4)
    b = ftpin.analyze(rand_arm, Q, task="position", failures=2, dynamics=False)
    r = b.redundancy
    for f in (1, 2):
        rho = b.worst_case[f].all_values
        np.testing.assert_allclose((rho**2).sum(axis=1), math.comb(r, f), rtol=1e-9)
        assert np.all(b.worst_case[f].relative_manipulability <= b.worst_case[f].bound + 1e-12)


def test_dynamic_indices_against_reduced_model_and_formula(r3, dissertation):
    """Physical locked index = w(J_A H_AA^-1) with H_AA from Pinocchio's reduced model
    (buildReducedModel + crba), and the dissertation's free (6.19) and published locked (6.20)."""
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
    # and the docs/theory.md §3 and §8 figures at q = (0, 0, 60 deg)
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
    a = ftpin.analyze(rand_arm, Q, failures=2, chunk=7, progress=False)
    b = ftpin.analyze(rand_arm, Q, failures=2, chunk=4096, progress=False)
    assert_same(a.to_dict(), b.to_dict(), rtol=0)


# --------------------------------------------------------------------------- bad input
def test_bad_input(panda):
    Q = panda.sample(4, seed=0)
    bad = Q.copy()
    bad[2, 3] = np.nan
    with pytest.raises(ConfigurationError, match="row 2"):
        ftpin.analyze(panda, bad)
    with pytest.raises(ConfigurationError, match="N = 0"):
        ftpin.analyze(panda, np.zeros((0, 7)))
    with pytest.raises(ConfigurationError, match="7 joints"):
        ftpin.analyze(panda, np.zeros((3, 5)))
    with pytest.raises(ConfigurationError, match="positive integer"):
        panda.sample(0)
    with pytest.raises(UnknownJointError, match="panda_joint1"):
        ftpin.analyze(panda, Q, locked=["elbow"])
    with pytest.raises(FailureSetError):
        ftpin.analyze(panda, Q, failures=9)
    with pytest.raises(ConfigurationError, match="chunk"):
        ftpin.analyze(panda, Q, chunk=0)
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


def test_streaming_chunks(rand_arm):
    Q = rand_arm.sample(20, seed=2)
    parts = list(iter_analyze(rand_arm, Q, failures=1, chunk=6, progress=False))
    assert [len(p) for p in parts] == [6, 6, 6, 2]
    whole = ftpin.analyze(rand_arm, Q, failures=1)
    np.testing.assert_array_equal(
        np.concatenate([p.manipulability for p in parts]), whole.manipulability
    )


@pytest.mark.parametrize("task,failures", [("position", 3), ("orientation", 4)])
def test_three_and_four_failures_general_paths(task, failures):
    """r = 4, f = 3 and 4: QRs of N[S, :]^T for f >= 3, non-square reduced systems."""
    arm = Arm.from_urdf(random_mixed_urdf(5), tip="tool")
    batch, singles = _reports(arm, arm.sample(4, seed=2), task, failures)
    for k, rep in enumerate(singles):
        assert_same(batch[k].to_dict(), rep.to_dict(), f"row {k}")


def test_streaming_checks_its_input_before_the_first_chunk(rand_arm):
    Q = rand_arm.sample(4, seed=0)
    Q[2, 1] = np.nan
    with pytest.raises(ConfigurationError, match="row 2"):
        iter_analyze(rand_arm, Q)  # not only when iterated
    with pytest.raises(ConfigurationError, match="chunk"):
        iter_analyze(rand_arm, rand_arm.sample(4, seed=0), chunk=0)
    with pytest.raises(FailureSetError):
        iter_analyze(rand_arm, rand_arm.sample(4, seed=0), failures=99)
