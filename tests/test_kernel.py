"""The compiled index kernel (ftpin.kernel) against a second method and 40-digit arithmetic.

Independent sources: the definitions evaluated with numpy's SVD and solves
(tests/_reference_indices.py), mpmath at 40 digits on the same float64 J and H, closed forms,
and identities (the exact power-of-two scaling of H, one configuration against a stack).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
from _reference_indices import exact, reference
from _robots import random_mixed_urdf

from ftpin import kernel
from ftpin.arm import Arm
from ftpin.errors import DynamicsUnavailableError, MatrixError
from ftpin.indices import INTOLERANT_TOL, SINGULAR_RTOL

TOL = INTOLERANT_TOL


def run(J, H, failures):  # type: ignore[no-untyped-def]
    return kernel.evaluate(J, H, failures, rtol=SINGULAR_RTOL, tol=TOL)


def all_failures(n: int, fmax: int, mixed: bool = True) -> list:
    out: list = []
    for f in range(1, fmax + 1):
        for S in combinations(range(n), f):
            out += [(S, ()), ((), S)]
    if mixed and n >= 4:
        out += [((0,), (2,)), ((1, 3), (0,)), ((2,), (1, 3))]
    return out


def near_singular(arm: Arm, task: str, count: int, seed: int) -> np.ndarray:
    """The worst-conditioned configurations of a sample, and halfway to the reference's
    singular ones along a random direction (cond up to ~1e6)."""
    Q = arm.sample(600, seed=seed)
    s = np.linalg.svd(arm.jacobian(Q, task), compute_uv=False)
    return Q[np.argsort(s[:, -1] / s[:, 0])[:count]]


CASES = [
    ("panda", "spatial", 2),
    ("panda", "position", 2),
    ("so101", "planar", 2),
    ("so101", "vx,vy", 2),
    ("baxter_left", "orientation", 2),
    ("mixed", "position", 3),
]


@pytest.fixture(scope="module")
def arms() -> dict[str, Arm]:
    out = {}
    for name in {c[0] for c in CASES}:
        if name == "mixed":  # prismatic and continuous joints, r = 4
            out[name] = Arm.from_urdf(random_mixed_urdf(5), tip="tool")
        else:
            out[name] = Arm.from_example(name)
    return out


@pytest.mark.parametrize("name,task,fmax", CASES)
def test_every_index_agrees_with_the_second_method(arms, name, task, fmax):
    """Every index of every failure f <= 2 (3 for r = 4) and a few mixed ones, at sampled and
    badly conditioned configurations: the same singular rows and the same decisions as the
    definitions (where the reference's relative index is not within 1e-6 of the tolerance),
    values within 1e-8 relative of the reference, or, where the reference's own round-off is
    larger, of the 40-digit value."""
    arm = arms[name]
    Q = np.vstack([arm.q_ref, arm.sample(120, seed=7), near_singular(arm, task, 30, 3)])
    J, H = arm.jacobian(Q, task), arm.inertia(Q)
    fails = all_failures(arm.n, fmax)
    got = run(J, H, fails)
    ref0 = reference(J, H)
    np.testing.assert_array_equal(got.singular, ref0["singular"])
    ok = ~got.singular
    for key, field in (("w", "manipulability"), ("smin", "min_singular_value"),
                       ("cond", "condition_number"), ("d", "dynamic_manipulability")):  # fmt: skip
        np.testing.assert_allclose(getattr(got, field)[ok], ref0[key][ok], rtol=1e-10)
    checked = 0
    for c, (L, F) in enumerate(fails):
        ref = reference(J, H, L, F)
        rel = got.relative[:, c]
        assert np.all(np.isnan(rel) == got.singular)
        zero = ok & (rel == 0)
        near = np.abs(ref["relative"] / TOL - 1) <= 1e-6
        # one decision: zero exactly where the definitions' relative index is at most tol
        np.testing.assert_array_equal(zero[~near], (ok & (ref["relative"] <= TOL))[~near])
        for field in ("reduced", "dynamic", "published"):
            assert np.all(getattr(got, field)[:, c][zero] == 0)
        tolerant = ok & ~zero
        pairs = [("relative", "relative"), ("dynamic", "dynamic"), ("published", "published")]
        if not F:
            pairs.append(("reduced", "reduced"))
        for field, key in pairs:
            a, b = getattr(got, field)[:, c], ref[key]
            with np.errstate(divide="ignore", invalid="ignore"):
                err = np.where(tolerant, np.abs(a - b) / np.abs(b), 0.0)
            for k in np.flatnonzero(err > 1e-8):  # the reference's round-off: ask 40 digits
                x = exact(J[k], H[k], L, F, key)
                assert abs(a[k] - x) <= 1e-8 * abs(x), (L, F, field, k, a[k], b[k], x)
                checked += 1
    assert checked < 50  # arbitration is for the few badly conditioned entries


def test_one_configuration_gives_the_bits_of_its_row_in_a_stack(arms):
    """A configuration alone (N = 1, one lane of the Jacobi rotations) and inside stacks of
    every length (full and partial blocks of lanes): bit for bit the same numbers."""
    arm = arms["panda"]
    Q = np.vstack([arm.sample(37, seed=2), near_singular(arm, "spatial", 3, 4)])
    J, H = arm.jacobian(Q), arm.inertia(Q)
    fails = all_failures(arm.n, 2)
    whole = run(J, H, fails)
    for k in (0, 15, 16, 39):
        one = run(J[k : k + 1], H[k : k + 1], fails)
        part = run(J[k // 2 : k + 1], H[k // 2 : k + 1], fails)
        for field in ("manipulability", "condition_number", "relative", "dynamic", "published"):
            for res, row in ((one, 0), (part, k - k // 2)):
                np.testing.assert_array_equal(getattr(res, field)[row], getattr(whole, field)[k])


def test_singular_values_and_null_space_against_numpy():
    """Singular values (Jacobi) and the orthonormal null-space basis, n > m, n = m, n < m."""
    rng = np.random.default_rng(4)
    for m, n in ((3, 7), (6, 6), (5, 3), (2, 9)):
        J = rng.standard_normal((25, m, n))
        J[3] = 0.0  # a zero Jacobian: singular
        res = kernel.evaluate(
            J, None, (), rtol=SINGULAR_RTOL, tol=TOL, singular_values=True, null_space=True
        )
        np.testing.assert_allclose(
            res.singular_values, np.linalg.svd(J, compute_uv=False), rtol=1e-12, atol=1e-15
        )
        assert res.singular[3] and res.singular.all() == (n < m)
        if n > m:
            N = res.null_space[~res.singular]
            np.testing.assert_allclose(J[~res.singular] @ N, 0.0, atol=1e-13)
            np.testing.assert_allclose(
                np.swapaxes(N, 1, 2) @ N, np.broadcast_to(np.eye(n - m), (24, n - m, n - m)),
                atol=1e-14,
            )  # fmt: skip
            assert np.isnan(res.null_space[3]).all()


def test_scaling_the_inertia_scales_every_dynamic_index_exactly(arms):
    """H -> c H scales every dynamic index by c^-m (each is a w of m rows linear in H^-1): for
    c = 2^40 bit for bit (the kernel scales H by powers of two), for c = 1e80 and 1e100 (det H
    far beyond float64) to 1e-13."""
    arm = arms["panda"]
    Q = arm.sample(20, seed=9)
    J, H = arm.jacobian(Q, "position"), arm.inertia(Q)
    fails = all_failures(arm.n, 2)
    base = run(J, H, fails)
    m = 3
    two = run(J, 2.0**40 * H, fails)
    np.testing.assert_array_equal(two.dynamic, base.dynamic * 2.0 ** (-40 * m))
    np.testing.assert_array_equal(two.relative, base.relative)
    for c in (1e80, 1e100):
        big = run(J, c * H, fails)
        np.testing.assert_allclose(big.dynamic_manipulability, base.dynamic_manipulability / c**m,
                                   rtol=1e-13)  # fmt: skip
        np.testing.assert_allclose(big.dynamic, base.dynamic / c**m, rtol=1e-13)
        np.testing.assert_allclose(big.published, base.published / c**m, rtol=1e-13)


def test_bad_matrices_are_refused_naming_the_row():
    J = np.random.default_rng(0).normal(size=(3, 2, 3))
    bad = J.copy()
    bad[1, 0, 2] = np.inf
    with pytest.raises(MatrixError, match="row 1 has NaN or infinite"):
        run(bad, None, ())
    H = np.stack([np.eye(3)] * 3)
    H[2, 0, 0] = np.nan
    with pytest.raises(DynamicsUnavailableError, match="row 2 has NaN or infinite"):
        run(J, H, ())
    H[2] = -np.eye(3)
    with pytest.raises(DynamicsUnavailableError, match="row 2 is not positive definite"):
        run(J, H, ())
    with pytest.raises(DynamicsUnavailableError, match="row 0 overflows float64"):
        run(J, np.stack([np.eye(3) * 1e-300] * 3), ())
    with pytest.raises(MatrixError, match="row 0 overflows float64"):
        run(J * 1e200, None, ())


@pytest.mark.parametrize("eps", [1e-3, 2e-2])
def test_tiny_reduced_matrices_follow_the_one_rule(eps):
    """J = R [eps I_3, 0, I_3] (R a rotation), H = diag(1..7), locking (or freeing) S = (4, 5, 6)
    leaves R [eps diag(1, 1/2, 1/3), 0] of full rank: in closed form rho_S = eps^3 /
    (1 + eps^2)^(3/2) (4.33), w_S = eps^3 (4.3) and every dynamic index eps^3 / 6 (4.19).
    eps = 2e-2: rho_S = 8.0e-6 > tol, so every index is that closed form; eps = 1e-3: rho_S =
    1e-9 <= tol, so every index is exactly 0 (before the one rule, w_S and the dynamic indices
    were reported nonzero while rho_S was 0: two rules for one failure)."""
    R = np.linalg.qr(np.random.default_rng(4).normal(size=(3, 3)))[0]
    J = R @ np.hstack([eps * np.eye(3), np.zeros((3, 1)), np.eye(3)])
    H = np.diag(np.arange(1.0, 8.0))
    S = (4, 5, 6)
    res = run(np.stack([J, J]), np.stack([H, H]), [(S, ()), ((), S)])
    rho = eps**3 / (1 + eps**2) ** 1.5
    if rho > TOL:
        np.testing.assert_allclose(res.relative[:, 0], rho, rtol=1e-10)
        np.testing.assert_allclose(res.reduced[:, 0], eps**3, rtol=1e-10)
        for field in ("dynamic", "published"):
            np.testing.assert_allclose(getattr(res, field), eps**3 / 6, rtol=1e-10)
        np.testing.assert_allclose(
            res.relative[:, 1], res.dynamic[:, 1] / res.dynamic_manipulability, rtol=1e-13
        )
    else:
        for field in ("relative", "reduced", "dynamic", "published"):
            assert (getattr(res, field) == 0).all()


@pytest.mark.parametrize("factor", [0.5, 0.999, 1.001, 2.0])
def test_decisions_on_both_sides_of_the_tolerance(factor):
    """r = 1, J built from a chosen unit null vector n with n_0 = factor tol: the locked joint 0
    has rho = |n_0| (4.30), fault-intolerant exactly when factor <= 1; and with H = I the free
    joint 0 has rho^u = |(H n)_0| / |H n| = |n_0| too. Values against 40 digits."""
    rng = np.random.default_rng(int(factor * 1000))
    Js = []
    for _ in range(6):
        nv = rng.normal(size=6)
        nv[0] = 0.0
        nv *= np.sqrt(1 - (factor * TOL) ** 2) / np.linalg.norm(nv)
        nv[0] = factor * TOL
        Q, _ = np.linalg.qr(np.column_stack([nv, rng.normal(size=(6, 5))]))
        Js.append(rng.normal(size=(5, 5)) @ Q[:, 1:].T)
    J = np.stack(Js)
    H = np.broadcast_to(np.eye(6), (6, 6, 6))
    res = run(J, H, [((0,), ()), ((), (0,))])
    for k in range(6):
        for c, (L, F) in enumerate([((0,), ()), ((), (0,))]):
            x = exact(J[k], H[k], L, F, "relative")
            assert x == pytest.approx(factor * TOL, rel=1e-7)
            if factor <= 1:
                assert res.relative[k, c] == 0 and res.dynamic[k, c] == 0
            else:
                assert res.relative[k, c] == pytest.approx(x, rel=1e-8)
                assert res.dynamic[k, c] == pytest.approx(exact(J[k], H[k], L, F), rel=1e-8)


def test_structural_zero_of_a_free_last_joint_about_the_tool_axis(arms):
    """Panda, spatial task: the last joint turns about the flange axis, (H n)_7 is round-off at
    every configuration, so its free-swinging relative index is far below tol: exactly 0."""
    arm = arms["panda"]
    Q = arm.sample(200, seed=3)
    J, H = arm.jacobian(Q), arm.inertia(Q)
    ref = reference(J, H, (), (6,))
    assert (ref["relative"] < 1e-12).all()
    res = run(J, H, [((), (6,))])
    assert (res.relative == 0).all() and (res.dynamic == 0).all()


def test_structurally_rank_deficient_sets_are_exactly_zero():
    """Columns 0, 1, 2 of J lie in one plane: without the joints 3, 4, 5 the reduced matrices
    have rank 2 < m = 3, so rho = 0 exactly and every locked index is 0; swinging free, H^-1
    couples every column and the set stays tolerant. Values against the second method."""
    rng = np.random.default_rng(8)
    J = rng.normal(size=(6, 3, 6))
    J[:, 2, :3] = J[:, 0, :3] + 2 * J[:, 1, :3]  # row 2 = row 0 + 2 row 1 on columns 0..2
    A = rng.normal(size=(6, 6, 6))
    H = A @ np.swapaxes(A, 1, 2) + 6 * np.eye(6)
    S = (3, 4, 5)
    res = run(J, H, [(S, ()), ((), S)])
    assert (res.relative[:, 0] == 0).all() and (res.dynamic[:, 0] == 0).all()
    assert (res.published[:, 0] == 0).all() and (res.reduced[:, 0] == 0).all()
    ref = reference(J, H, (), S)
    assert (ref["relative"] > 1e-3).all()
    np.testing.assert_allclose(res.dynamic[:, 1], ref["dynamic"], rtol=1e-10)


@pytest.mark.parametrize("delta", [1e-4, 3e-5])
def test_small_relative_manipulability_keeps_its_digits(delta):
    """J = [[1, 1, 2, 1, -1, 3], [0, 3, -1, delta, 2, 1]][:, :n] without every column but 0 and
    3 leaves J_A = [[1, 1], [0, delta]], so rho_S = delta / w(J) (4.3)-(4.4), w(J)^2 the sum of
    the squared 2 x 2 minors (Cauchy-Binet): w(N[S, :]) from a QR (4.33) keeps its digits,
    where a projector minor (4.34) keeps half of them. With H = diag(1..n) and the joints S
    swinging free, (J H^-1)[:, A] = [[1, 1/4], [0, delta/4]]: d^u_S = delta / 4 (4.19)."""
    full = np.array([[1, 1, 2, 1, -1, 3], [0, 3, -1, delta, 2, 1]])
    for n in (4, 5, 6):
        J = full[:, :n]
        w2 = sum(np.linalg.det(J[:, list(c)]) ** 2 for c in combinations(range(n), 2))
        S = tuple(i for i in range(n) if i not in (0, 3))
        H = np.diag(np.arange(1.0, n + 1))
        res = run(np.stack([J, 3.0 * J]), np.stack([H, H]), [(S, ()), ((), S)])
        np.testing.assert_allclose(res.relative[:, 0], delta / np.sqrt(w2), rtol=1e-9)
        np.testing.assert_allclose(res.dynamic[0, 1], delta / 4, rtol=1e-9)
