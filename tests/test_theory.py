"""The claims of ``docs/theory.md`` hold: its numbers, identities and proofs, checked here.

Each test rebuilds a statement of the page from an independent source (the dissertation's
figures in ``tests/data``, a closed form written out here, an identity such as P² = P) and
checks that the page states the same number, so the page cannot drift from the math.
"""

from __future__ import annotations

import re
from math import comb, sqrt
from pathlib import Path

import numpy as np
import pytest

import ftpin
from ftpin import indices as ix
from ftpin.design import constructions as con

ROOT = Path(__file__).resolve().parents[1]
THEORY = (ROOT / "docs" / "theory.md").read_text(encoding="utf-8")
MY_ARM = (ROOT / "examples" / "my_arm.urdf").read_text(encoding="utf-8")


def _says(text: str) -> None:
    assert text in THEORY, f"docs/theory.md no longer says {text!r}"


# The dissertation's planar 3R (unit links, 10 kg uniform rods) at q = (0, 0, 60 deg), task
# vx, vy: its inertia matrix (6.22) and Jacobian (6.23), exact.
H_6_22 = np.array([[80, 235 / 6, 25 / 3], [235 / 6, 65 / 3, 35 / 6], [25 / 3, 35 / 6, 10 / 3]])
J_6_23 = np.array([[-sqrt(3) / 2] * 3, [2.5, 1.5, 0.5]])


def test_locked_joint_numbers_of_section_8_1() -> None:
    J, H = J_6_23, H_6_22  # joint 3 locked
    A = [0, 1]
    w = lambda M: sqrt(np.linalg.det(M @ M.T))  # noqa: E731  (4.1), written out
    published = w(J[:, A] @ np.linalg.inv(H)[np.ix_(A, A)])
    physical = w(J[:, A] @ np.linalg.inv(H[np.ix_(A, A)]))
    intact = w(J @ np.linalg.inv(H))
    for value in (published, physical, intact):
        _says(f"{value:.6f}".rstrip("0"))
    assert float(ix.dynamic_locked_published(J, H, 2)) == pytest.approx(published, rel=1e-12)
    assert float(ix.dynamic_locked(J, H, 2)) == pytest.approx(physical, rel=1e-12)
    # the block-inverse statement: (H^-1)_AA is the inverse of the Schur complement
    L = [2]
    schur = H[np.ix_(A, A)] - H[np.ix_(A, L)] @ np.linalg.inv(H[np.ix_(L, L)]) @ H[np.ix_(L, A)]
    np.testing.assert_allclose(np.linalg.inv(H)[np.ix_(A, A)], np.linalg.inv(schur), rtol=1e-12)
    # (4.9): d = w(J) w(N^T H) / det H
    N = np.linalg.svd(J)[2][2:].T
    assert w(J) * w(N.T @ H) / np.linalg.det(H) == pytest.approx(intact, rel=1e-12)


def test_q_for_m2_r4_of_section_8_2() -> None:
    m, r = 2, 4
    n = m + r
    a, b = r / n, -sqrt(r * (n - r) / (n - 1)) / n  # (5.3)
    q = (1 - 2 * a) / b  # (5.5)
    assert q == pytest.approx((r - m) * sqrt((r + m - 1) / (m * r)))  # (5.6)
    assert abs(q) == pytest.approx(sqrt(10) / 2)
    _says("√10/2")


def test_paley_proof_of_section_8_4() -> None:
    S = con.conference_matrix(10).astype(float)
    np.testing.assert_array_equal(S, S.T)
    np.testing.assert_allclose(S @ S, 9 * np.eye(10))
    P = np.eye(10) / 2 + S / 6
    np.testing.assert_allclose(P @ P, P, atol=1e-12)
    assert np.trace(P) == pytest.approx(5)
    minors = [P[i, i] * P[j, j] - P[i, j] ** 2 for i in range(10) for j in range(i + 1, 10)]
    np.testing.assert_allclose(minors, 2 / 9)
    assert 2 / 9 == pytest.approx(comb(5, 2) / comb(10, 2))
    _says("sqrt(10/45)\n  = 0.4714")


def test_clebsch_proof_of_section_8_4() -> None:
    S = con.seidel_from_graph(con.clebsch_graph()).astype(float)
    eig = np.round(np.linalg.eigvalsh(S), 9)
    assert sorted(set(eig)) == [-3, 5]
    assert (eig == 5).sum() == 6 and (eig == -3).sum() == 10
    P = (5 * np.eye(16) - S) / 8
    np.testing.assert_allclose(P @ P, P, atol=1e-12)
    assert np.trace(P) == pytest.approx(10)
    minors = [P[i, i] * P[j, j] - P[i, j] ** 2 for i in range(16) for j in range(i + 1, 16)]
    np.testing.assert_allclose(minors, 3 / 8)
    assert 3 / 8 == pytest.approx(comb(10, 2) / comb(16, 2))
    # a J whose rows span the eigenvalue-5 eigenspace has exactly this null-space projector
    vals, vecs = np.linalg.eigh(S)
    J = vecs[:, vals > 0].T
    np.testing.assert_allclose(ix.relative_manipulabilities(J, 2), sqrt(3 / 8), atol=1e-12)
    _says("sqrt(45/120) = 0.6124")


def test_parity_example_of_section_8_3() -> None:
    m, r = 3, 6
    n = m + r
    q = (r - m) * sqrt((r + m - 1) / (m * r))
    assert q == pytest.approx(2) and (m * m * (m - 1)) % r == 0  # the integer test passes
    assert (round(q) - n) % 2 == 1  # but q and n have different parities
    _says("m = 3, r = 6 (n = 9) passes the integer test with q = 2")


def _wrist(alpha: float, beta: float) -> np.ndarray:
    """The 3 x 4 wrist Jacobian (7.11), written out from the dissertation."""
    sa, ca = np.sin(alpha), np.cos(alpha)
    s2 = np.sin(alpha / 2)
    sb, cb2, sb2 = np.sin(beta), np.cos(beta / 2) ** 2, np.sin(beta / 2) ** 2
    return np.array(
        [
            [0, 0, s2 * sb, -s2 * sb],
            [0, -sa, sa * sb2, sa * cb2],
            [1, ca, -cb2 - sb2 * ca, -sb2 - cb2 * ca],
        ]
    )


@pytest.mark.parametrize(("alpha", "beta"), [(120, 120), (109.47, 90), (75, 40), (150, 170)])
def test_wrist_closed_forms_of_section_6(alpha: float, beta: float) -> None:
    a, b = np.radians(alpha), np.radians(beta)
    J = _wrist(a, b)
    np.testing.assert_allclose(np.linalg.norm(J, axis=0), 1, atol=1e-12)  # unit columns
    np.testing.assert_allclose(J.sum(axis=1), 0, atol=1e-12)  # they sum to zero
    sigma = [
        2 * np.sin(a / 2) * np.sin(b / 2),
        2 * np.sin(a / 2) * np.cos(b / 2),
        2 * np.cos(a / 2),
    ]
    np.testing.assert_allclose(
        np.sort(np.linalg.svd(J, compute_uv=False)), np.sort(np.abs(sigma)), atol=1e-12
    )  # (7.14)
    w = float(ix.manipulability(J))
    assert w == pytest.approx(abs(2 * np.sin(a / 2) * np.sin(a) * np.sin(b)), rel=1e-12)
    assert w <= 8 * sqrt(3) / 9 + 1e-12  # the isotropic maximum
    np.testing.assert_allclose(ix.relative_manipulabilities(J, 1), 0.5, atol=1e-12)
    if (alpha, beta) == (120, 120):
        assert w == pytest.approx(3 * sqrt(3) / 4)
        np.testing.assert_allclose(np.sort(sigma), [sqrt(3) / 2, 1, 3 / 2], atol=1e-12)
        _says("w = 3√3/4")


def _scaled_arm(s: float) -> ftpin.Arm:
    """my_arm.urdf with every length multiplied by s (so inertias by s²): a change of unit."""

    def scale(m: re.Match[str], power: int) -> str:
        return f'{m[1]}="{float(m[2]) * s**power:.12g}"'

    text = re.sub(r'(i[xyz]{2})="([-0-9.e]+)"', lambda m: scale(m, 2), MY_ARM)
    text = re.sub(
        r'xyz="([-0-9.e]+) ([-0-9.e]+) ([-0-9.e]+)"',
        lambda m: 'xyz="{} {} {}"'.format(*(f"{float(v) * s:.12g}" for v in m.groups())),
        text,
    )
    return ftpin.Arm.from_urdf(text, tip="tool")


def test_units_of_section_1() -> None:
    # task vx,vy on an all-revolute arm: k = 2 linear rows, so w ~ m^2 and d ~ 1/(kg m)^2;
    # rho is unit-free. A change of unit by s must scale them by s^2, s^-2 and 1.
    q = np.radians([0, 30, -60])
    s = 100.0  # metres -> centimetres
    base = ftpin.analyze(_scaled_arm(1.0), q, task="vx,vy", failures=1)
    cm = ftpin.analyze(_scaled_arm(s), q, task="vx,vy", failures=1)
    assert cm.manipulability == pytest.approx(base.manipulability * s**2, rel=1e-9)
    assert cm.dynamic_manipulability == pytest.approx(base.dynamic_manipulability / s**2, rel=1e-9)
    for j in ("joint1", "joint2", "joint3"):
        a, b = base.failure(locked=[j]), cm.failure(locked=[j])
        assert b.relative_manipulability == pytest.approx(a.relative_manipulability, abs=1e-12)
        assert b.dynamic_locked == pytest.approx(a.dynamic_locked / s**2, rel=1e-9)
    _says("[d] = (kg·m)^−k · (kg·m²)^−(m−k)")
    _says("`vx,vy` gives w in m² and d in 1/(kg²·m²)")


def test_tolerances_stated_are_the_code_s() -> None:
    def short(x: float) -> str:
        return f"{x:.0e}".replace("e-0", "e-")  # 1e-08 -> 1e-8, as the page writes it

    _says(f"SINGULAR_RTOL = {short(ix.SINGULAR_RTOL)}")
    _says(f"INTOLERANT_TOL = {short(ix.INTOLERANT_TOL)}")
    assert sqrt(np.finfo(float).eps) == pytest.approx(ix.SINGULAR_RTOL, rel=0.5)  # "about √ε"
