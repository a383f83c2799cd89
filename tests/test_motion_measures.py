"""The fault-tolerance measures and their analytic gradients: the kinematic Hessian from the
Jacobian's columns against finite differences of Pinocchio's Jacobian, the values against
ftpin.indices and Pinocchio's reduced (locked) models, the gradients against finite
differences, and the smooth minimum's bounds."""

from __future__ import annotations

import numpy as np
import pytest
from _robots import random_mixed_urdf

import ftpin
from ftpin.motion.measures import (
    SMOOTH_POWER,
    jacobian_derivatives,
    measure_gradient,
    measure_values,
)

H = 1e-5  # central differences: truncation ~ h^2, round-off ~ eps / h


@pytest.fixture(scope="module")
def mixed() -> ftpin.Arm:
    """7 joints with random axes: one continuous, one prismatic."""
    return ftpin.Arm.from_urdf(random_mixed_urdf(3), tip="tool")


def _fd(fun, q):
    return np.stack([(fun(q + H * e) - fun(q - H * e)) / (2 * H) for e in np.eye(q.shape[0])])


@pytest.mark.parametrize("name", ["panda", "mixed"])
def test_kinematic_hessian_is_the_derivative_of_the_jacobian(name, panda, mixed):
    arm = panda if name == "panda" else mixed
    rng = np.random.default_rng(7)
    for q in arm.sample(3, rng=rng):
        D = jacobian_derivatives(arm.jacobian(q))
        Dfd = _fd(lambda x: arm.jacobian(x, warn_limits=False), q)  # [k] = dJ/dq_k
        assert np.abs(D - Dfd).max() < 1e-8 * max(1.0, np.abs(D).max())


def test_values_against_the_indices_and_locked_models(panda):
    q = panda.q_ref + 0.2
    J6 = panda.jacobian(q)
    for rows, f in (([0, 1, 2, 3, 4, 5], 1), ([0, 1, 2], 1), ([0, 1, 2], 2)):
        M = measure_gradient(J6, rows, "relative", f)
        ref = ftpin.indices.relative_manipulabilities(J6[rows], f)  # QR null-space route
        assert np.allclose(M.values, ref, rtol=1e-9, atol=1e-12)
        assert M.value == pytest.approx(ref.min(), rel=1e-9)
        S = ftpin.indices.failure_sets(7, f)[int(np.argmin(ref))]
        assert M.worst == tuple(int(j) for j in S)
    M = measure_gradient(J6, [0, 1, 2, 3, 4, 5], "sigma", 1)
    for i in range(7):  # sigma_min of the Jacobian of Pinocchio's model with joint i locked
        locked = panda.locked([i], q)
        s = np.linalg.svd(locked.jacobian(locked.q_ref), compute_uv=False)
        assert M.values[i] == pytest.approx(s[-1], rel=1e-9, abs=1e-14)
    assert np.allclose(M.values, measure_values(J6, "sigma", 1), rtol=1e-12)


@pytest.mark.parametrize("measure", ["relative", "sigma"])
@pytest.mark.parametrize(("task", "f"), [("spatial", 1), ("position", 1), ("position", 2)])
@pytest.mark.parametrize("name", ["panda", "mixed"])
def test_gradient_against_finite_differences(measure, task, f, name, panda, mixed):
    arm = panda if name == "panda" else mixed
    rows = ftpin.Task.parse(task).indices
    rng = np.random.default_rng(11)
    for q in arm.sample(3, rng=rng):
        M = measure_gradient(arm.jacobian(q), rows, measure, f)

        def smooth(x):
            return measure_gradient(arm.jacobian(x, warn_limits=False), rows, measure, f).smooth

        g = _fd(smooth, q)
        scale = max(np.abs(g).max(), 1e-12)
        assert np.abs(M.gradient - g).max() <= 1e-5 * scale + 1e-10, (q, M.gradient, g)
        if M.value > 0:
            C = len(M.values)
            assert C ** (-1 / SMOOTH_POWER) * M.value - 1e-15 <= M.smooth <= M.value + 1e-15


def test_relative_gradient_is_the_worst_sets_where_it_is_clearly_the_worst():
    # planar 3R (r = 1): rho_i = |n_i| of the unit null vector n ~ j1 x j2 (rows of J)
    arm = ftpin.Arm.from_example("planar3r")
    q = np.array([0.3, 1.4, 0.2])
    J6 = arm.jacobian(q)
    M = measure_gradient(J6, [0, 1], "relative", 1)
    nvec = np.cross(J6[0], J6[1])
    assert np.allclose(M.values, np.abs(nvec) / np.linalg.norm(nvec), rtol=1e-12)
    k = M.worst[0]
    second = np.sort(M.values)[1]
    assert (M.value / second) ** SMOOTH_POWER < 1e-6  # clearly the worst set

    def rho_k(x):
        J = arm.jacobian(x)
        n = np.cross(J[0], J[1])
        return abs(n[k]) / np.linalg.norm(n)

    assert np.allclose(M.gradient, _fd(rho_k, q), rtol=1e-4, atol=1e-8)


def test_singular_jacobian_gives_zero_and_no_gradient(panda):
    q = np.zeros(7)
    q[3] = -0.07  # nearly stretched, still within limits
    J6 = panda.jacobian(q)
    J6[:, 1] = J6[:, 3] = 0.0  # two dead columns: rank < 6
    for measure in ("relative", "sigma"):
        M = measure_gradient(J6, range(6), measure, 1)
        assert M.value == 0.0 and M.smooth == 0.0 and not np.any(M.gradient)
    with pytest.raises(ftpin.FtpinError, match="unknown measure 'size'"):
        measure_gradient(J6, range(6), "size", 1)


@pytest.mark.parametrize("measure", ["relative", "sigma"])
def test_at_an_intolerant_posture_the_gradient_is_a_one_sided_ascent(measure, panda):
    # the reference posture is planar (q1 = q3 = q5 = 0): joints 2, 4, 6 are parallel and
    # fault-intolerant for the spatial task, so the worst case is 0 and not differentiable;
    # the gradient returned is c d, the worst case growing as c t along t d
    q = panda.q_ref
    J6 = panda.jacobian(q)
    M = measure_gradient(J6, range(6), measure, 1)
    zero = np.flatnonzero(measure_values(J6, measure, 1) == 0.0)  # ftpin.indices' tolerances
    assert zero.tolist() == [1, 3, 5] and np.flatnonzero(M.values == 0.0).tolist() == [1, 3, 5]
    c = np.linalg.norm(M.gradient)
    d = M.gradient / c
    assert M.value == 0.0 and c > 0.02

    def worst(x):
        return measure_values(panda.jacobian(x), measure, 1).min()

    for h in (1e-3, 1e-4):  # one-sided differences: rho_S ~ c t, both ways along d
        assert worst(q + h * d) / h == pytest.approx(c, rel=1e-3)
        assert worst(q - h * d) / h == pytest.approx(c, rel=1e-3)
    # no better direction among random ones, by one-sided differences
    u = np.random.default_rng(3).normal(size=(2000, 7))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    h = 1e-4
    best = max(worst(q + h * e) / h for e in u)
    assert best <= 1.001 * c
