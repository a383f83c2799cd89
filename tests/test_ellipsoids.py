"""Tests of ftpin.viz.ellipsoids: the matrices of the drawn ellipsoids and their scale.

The acceleration matrix after a failure is checked against the inverse of the inertia with
the locked rows and columns struck out (an identity of block inverses, docs/theory.md §3),
the velocity one against column deletion, the scale against the largest singular value.
"""

from __future__ import annotations

import numpy as np
import pytest

from ftpin.viz.ellipsoids import acceleration_pair, velocity_pair


def _spd(n: int, rng: np.random.Generator) -> np.ndarray:
    A = rng.normal(size=(n, n))
    return A @ A.T + n * np.eye(n)


def test_velocity_pair_is_the_working_columns_at_one_scale() -> None:
    rng = np.random.default_rng(1)
    J = rng.normal(size=(6, 7))
    pair = velocity_pair(J, slice(0, 3), [0, 2, 3, 5, 6], 0.2)
    np.testing.assert_array_equal(pair.before, J[:3])
    np.testing.assert_array_equal(pair.after, np.delete(J[:3], [1, 4], axis=1))
    top = max(np.sqrt(np.linalg.eigvalsh(J[:3] @ J[:3].T)))  # largest semi-axis, by eigenvalues
    assert pair.scale * top == pytest.approx(0.2, rel=1e-12)
    rot = velocity_pair(J, slice(3, 6), range(7), 0.2)
    np.testing.assert_array_equal(rot.before, J[3:])


def test_acceleration_pair_strikes_out_the_locked_joints() -> None:
    rng = np.random.default_rng(2)
    n, locked, free = 7, [1], [4]
    J, H = rng.normal(size=(6, n)), _spd(n, rng)
    active = [i for i in range(n) if i not in locked + free]
    pair = acceleration_pair(J, H, slice(0, 3), locked, active, 0.3)
    np.testing.assert_allclose(pair.before, (J @ np.linalg.inv(H))[:3], atol=1e-12)
    R = [i for i in range(n) if i not in locked]
    # the locked joint's torque is whatever holds it: H restricted to R, inverted, columns A
    Hr = np.delete(np.delete(H, locked, axis=0), locked, axis=1)
    expected = (J[:, R] @ np.linalg.inv(Hr))[:3][:, [R.index(i) for i in active]]
    np.testing.assert_allclose(pair.after, expected, atol=1e-12)
    smax = np.linalg.svd(pair.before, compute_uv=False)[0]
    assert pair.scale == pytest.approx(0.3 / smax, rel=1e-12)
