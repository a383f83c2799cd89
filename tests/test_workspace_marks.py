"""The mark tables of the sampled workspace method (ftpin/workspace/marks.py, docs/theory.md
§7.3): lock keys against a per-sample search over the bin edges, the required bins and the
sampling share in closed form (and the share by Monte Carlo), and the two OR-reductions
against ``np.logical_or`` of their parts read bit by bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from word_bits import pairs_bits, table_bits

import ftpin
from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.chunks import (
    MIXTURE,
    LockSet,
    SamplingProblem,
    failure_columns,
    lock_share,
)
from ftpin.workspace.grid import TaskGrid
from ftpin.workspace.joint_limits import JointLimits
from ftpin.workspace.marks import Lattice, Marks, lock_keys, pack_bits, required_bins

NAMES = ("joint1", "joint2", "joint3")
PHYS = JointLimits(NAMES, (-math.pi, -2.0, -math.pi), (math.pi, 2.0, math.pi), (True,) * 3)
ART = JointLimits(NAMES, (-1.0, -0.5, -math.pi), (0.5, 1.5, 2.0), (True,) * 3)


def _lattices(joints: tuple[int, ...], bins: tuple[int, ...]) -> list[Lattice]:
    """The bins of A_k and one beyond each end, per joint."""
    return [
        Lattice.around(ART.lower[k], ART.upper[k], b) for k, b in zip(joints, bins, strict=True)
    ]


def _brute_key(q_row: np.ndarray, cell: int, joints: tuple[int, ...], bins: tuple[int, ...]):
    """(key, counts) of one sample by searching the B + 3 bin edges of each locked joint:
    edge e_j = a - Δ + j Δ, bin j holds [e_j, e_{j+1}); the key is the mixed-radix number
    (cell, bin_1, ..., bin_k) with radices (B_i + 2)."""
    if cell < 0:
        return None
    digits, radices = [cell], [None]
    for k, b in zip(joints, bins, strict=True):
        a, z = ART.lower[k], ART.upper[k]
        step = (z - a) / b
        edges = [a - step + j * step for j in range(b + 3)]
        q = q_row[k]
        if not edges[0] <= q <= edges[-1]:
            return None
        j = max(i for i in range(b + 2) if edges[i] <= q)
        digits.append(j)
        radices.append(b + 2)
    key = 0
    for digit, radix in zip(digits, radices, strict=True):
        key = digit if radix is None else key * radix + digit
    return key


@pytest.mark.parametrize(("joints", "bins"), [((0,), (4,)), ((0, 2), (3, 5)), ((1, 2), (2, 7))])
def test_lock_keys_match_a_per_sample_search(joints, bins):
    rng = np.random.default_rng(7)
    N = 400
    Q = np.column_stack(
        [rng.uniform(lo - 0.6, hi + 0.6, N) for lo, hi in zip(ART.lower, ART.upper, strict=True)]
    )
    base = rng.integers(-1, 9, N).astype(np.int64)  # -1: the sample's point is off the grid
    key, ok = lock_keys(_lattices(joints, bins), joints, base, Q)
    expected = [_brute_key(Q[i], int(base[i]), joints, bins) for i in range(N)]
    np.testing.assert_array_equal(ok, [e is not None for e in expected])
    assert 0 < ok.sum() < N
    np.testing.assert_array_equal(key[ok], [e for e in expected if e is not None])


def test_lock_keys_put_the_limits_in_the_inner_bins():
    """q just inside [a, b] falls in bins 1 and B; the outer bins 0 and B + 1 hold
    [a - Δ, a) and [b, b + Δ]; beyond them a sample does not count."""
    b = 4
    a, z = ART.lower[0], ART.upper[0]
    step = (z - a) / b
    eps = 1e-9
    q = np.array([a + eps, z - eps, a - 0.5 * step, z + 0.5 * step, a + 1.5 * step])
    q = np.append(q, [a - step - eps, z + step + eps])
    Q = np.zeros((q.size, 3))
    Q[:, 0] = q
    key, ok = lock_keys(_lattices((0,), (b,)), (0,), np.full(q.size, 2, dtype=np.int64), Q)
    np.testing.assert_array_equal(ok, [True] * 5 + [False] * 2)
    np.testing.assert_array_equal(key[:5], 2 * (b + 2) + np.array([1, b, 0, b + 1, 2]))


def test_required_bins_drop_only_outer_bins_beyond_the_physical_limits():
    # joint 2's artificial lower limit is its physical one: its bin 0 lies beyond Φ
    joints, bins = (0, 2), (3, 2)

    def required(art: JointLimits, joints: tuple[int, ...], bins: tuple[int, ...]) -> np.ndarray:
        lat = [
            Lattice.around(art.lower[k], art.upper[k], b) for k, b in zip(joints, bins, strict=True)
        ]
        ranges = [(art.lower[k], art.upper[k], PHYS.lower[k], PHYS.upper[k]) for k in joints]
        return required_bins(lat, ranges)

    req = required(ART, joints, bins)
    assert req.shape == ((3 + 2) * (2 + 2),)
    grid = req.reshape(5, 4)
    for i in range(5):
        for j in range(4):
            assert grid[i, j] == (j != 0), (i, j)
    inside = JointLimits(NAMES, (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0), (True,) * 3)
    assert required(inside, (0, 1), (2, 3)).all()
    flush = JointLimits(NAMES, PHYS.lower, PHYS.upper, (True,) * 3)
    grid = required(flush, (0,), (5,))
    np.testing.assert_array_equal(grid, [False, True, True, True, True, True, False])


def test_lock_share_closed_form_and_monte_carlo():
    """The failure passes draw joint k from its lock range R_k (A_k and its widest outer bin)
    with probability MIXTURE, else from Φ_k: the share of draws with q_F ∈ A_F in closed
    form against the draws themselves."""
    arm = ftpin.Arm.from_example("planar3r")
    chain = KinematicChain.from_arm(arm)
    grid = TaskGrid.around((0, 1), chain.base_point, 3.1, 0.1)
    sets = (
        LockSet("cells", (0,), tuple(_lattices((0,), (5,)))),
        LockSet("cells", (0, 1), tuple(_lattices((0, 1), (4, 6)))),
    )
    p = SamplingProblem(chain, grid, grid, ART, PHYS, sets=sets)
    lo, hi = p.lock_ranges()
    d0, d1 = 1.5 / 4, 2.0 / 6  # the widest bins of joints 0 and 1 (the pair's)
    np.testing.assert_allclose(lo, [-1.0 - d0, -0.5 - d1, -math.pi])
    np.testing.assert_allclose(hi, [0.5 + d0, 1.5 + d1, math.pi])
    share = lock_share(p, (0, 1))
    s0 = MIXTURE * 1.5 / (1.5 + 2 * d0) + (1 - MIXTURE) * 1.5 / (2 * math.pi)
    s1 = MIXTURE * 2.0 / (2.0 + 2 * d1) + (1 - MIXTURE) * 2.0 / 4.0
    assert share == pytest.approx(s0 * s1, rel=1e-14)
    N = 200_000
    Q = failure_columns(p, np.random.default_rng(3), N)
    assert np.all(Q >= PHYS.lo) and np.all(Q <= PHYS.hi)
    hit = np.all((Q[:, :2] >= ART.lo[:2]) & (Q[:, :2] <= ART.hi[:2]), axis=1)
    assert abs(hit.mean() - share) < 4 * math.sqrt(share * (1 - share) / N)
    outside = (Q[:, 0] < lo[0]) | (Q[:, 0] > hi[0])  # only the Φ draws land outside R_0
    expect = (1 - MIXTURE) * (1 - (hi[0] - lo[0]) / (2 * math.pi))
    assert abs(outside.mean() - expect) < 4 * math.sqrt(expect / N)


def _bits(part, size: int) -> np.ndarray:
    """(size,) booleans of a table part (dense words or (word, bits) pairs), bit by bit."""
    if isinstance(part, tuple):
        return pairs_bits(part[0], part[1], -(-size // 64))[:size]
    return table_bits(part)[:size]


def test_pack_bits_is_the_keys_in_the_smaller_form():
    rng = np.random.default_rng(4)
    for size, n in ((200, 50), (64 * 1000, 30), (64 * 1000, 0)):
        keys = rng.integers(0, size, n)
        part = pack_bits(keys, size)
        assert isinstance(part, tuple) == (size > 32 * n)  # pairs when the table is large
        want = np.zeros(size, dtype=bool)
        want[keys] = True
        np.testing.assert_array_equal(_bits(part, size), want)


def test_marks_or_pairs_and_dense_parts_bit_by_bit():
    rng = np.random.default_rng(11)
    sizes, chunks = [13, 64 * 300, 5], 6
    keys = [[rng.integers(0, s, rng.integers(1, 20)) for s in sizes] for _ in range(chunks)]
    acc = Marks(sizes)
    for i, ks in enumerate(keys):
        parts = [pack_bits(k, s) for k, s in zip(ks, sizes, strict=True)]
        if i % 2:  # every other part as a group's result: OR-ed there and compacted
            group = Marks(sizes)
            group((parts, 0.0, 0.0))
            parts = group.compact()
            assert isinstance(parts[1], tuple) and isinstance(parts[2], np.ndarray)
        acc((parts, 0.5, 0.25))
    for t, s in enumerate(sizes):
        want = np.zeros(s, dtype=bool)
        for ks in keys:
            want[ks[t]] = True
        np.testing.assert_array_equal(_bits(acc.tables[t], s), want)
    assert acc.fk == pytest.approx(chunks * 0.5)
    assert acc.other >= chunks * 0.25
