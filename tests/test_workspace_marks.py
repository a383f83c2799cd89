"""The mark tables of the sampled workspace method (ftpin/workspace/marks.py, docs/theory.md
§7.3): lock keys against a per-sample search over the bin edges, the required bins and the
sampling share in closed form (and the share by Monte Carlo), and the two OR-reductions
against ``np.logical_or`` of their unpacked parts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from word_bits import pairs_bits, table_bits

import ftpin
from ftpin.workspace.chain import KinematicChain
from ftpin.workspace.chunks import MIXTURE, SamplingProblem, failure_columns, lock_share
from ftpin.workspace.grid import TaskGrid
from ftpin.workspace.joint_limits import JointLimits
from ftpin.workspace.marks import PackedMarks, WordMarks, lock_keys, required_bins, worst_bins

NAMES = ("joint1", "joint2", "joint3")
PHYS = JointLimits(NAMES, (-math.pi, -2.0, -math.pi), (math.pi, 2.0, math.pi), (True,) * 3)
ART = JointLimits(NAMES, (-1.0, -0.5, -math.pi), (0.5, 1.5, 2.0), (True,) * 3)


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
    key, ok = lock_keys(ART, joints, bins, base, Q)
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
    key, ok = lock_keys(ART, (0,), (b,), np.full(q.size, 2, dtype=np.int64), Q)
    np.testing.assert_array_equal(ok, [True] * 5 + [False] * 2)
    np.testing.assert_array_equal(key[:5], 2 * (b + 2) + np.array([1, b, 0, b + 1, 2]))


def test_required_bins_drop_only_outer_bins_beyond_the_physical_limits():
    # joint 2's artificial lower limit is its physical one: its bin 0 lies beyond Φ
    joints, bins = (0, 2), (3, 2)
    req = required_bins(ART, PHYS, joints, bins)
    assert req.shape == ((3 + 2) * (2 + 2),)
    grid = req.reshape(5, 4)
    for i in range(5):
        for j in range(4):
            assert grid[i, j] == (j != 0), (i, j)
    inside = JointLimits(NAMES, (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0), (True,) * 3)
    assert required_bins(inside, PHYS, (0, 1), (2, 3)).all()
    flush = JointLimits(NAMES, PHYS.lower, PHYS.upper, (True,) * 3)
    grid = required_bins(flush, PHYS, (0,), (5,))
    np.testing.assert_array_equal(grid, [False, True, True, True, True, True, False])


def test_lock_share_closed_form_and_monte_carlo():
    """The failure passes draw joint k from its lock range R_k (A_k and its widest outer bin)
    with probability MIXTURE, else from Φ_k: the share of draws with q_F ∈ A_F in closed
    form against the draws themselves."""
    arm = ftpin.Arm.from_example("planar3r")
    chain = KinematicChain.from_arm(arm)
    grid = TaskGrid.around((0, 1), chain.base_point, 3.1, 0.1)
    p = SamplingProblem(chain, grid, ART, PHYS, sets=((0,), (0, 1)), bins=((5,), (4, 6)))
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


def test_worst_bins_is_the_largest_bin_count_per_share():
    sets, bins = [(0,), (0, 2)], [(4,), (3, 5)]
    share = {(0,): 0.25, (0, 2): 0.1}
    expected = max((4 + 2) / 0.25, (3 + 2) * (5 + 2) / 0.1)
    assert worst_bins(sets, bins, share.__getitem__) == pytest.approx(expected, rel=1e-14)


def test_packed_marks_or_the_chunks():
    rng = np.random.default_rng(11)
    sizes, chunks = [13, 64, 5], 5
    parts = [[rng.random(s) < 0.2 for s in sizes] for _ in range(chunks)]
    acc = PackedMarks(sizes)
    assert acc.nbytes == sum((s + 7) // 8 for s in sizes)
    for tables in parts:
        acc(([np.packbits(t) for t in tables], 0.5, 0.25))
    for t, (got, s) in enumerate(zip(acc.unpacked(), sizes, strict=True)):
        want = np.logical_or.reduce([p[t] for p in parts])
        assert got.shape == (s,) and got.dtype == bool
        np.testing.assert_array_equal(got, want)
    assert acc.fk == pytest.approx(chunks * 0.5)
    assert acc.other >= chunks * 0.25


def test_word_marks_or_pairs_and_dense_tables_bit_by_bit():
    rng = np.random.default_rng(5)
    sizes = [6, 3]
    acc = WordMarks(sizes)
    assert acc.nbytes == 8 * sum(sizes)
    dense: list[list[np.ndarray]] = [[], []]
    for i in range(4):
        marks: list = []
        for t, s in enumerate(sizes):
            words = rng.choice(s, size=rng.integers(1, s + 1), replace=False)
            bits = rng.integers(0, 2**63, size=words.size, dtype=np.uint64) | np.uint64(1 << 63)
            dense[t].append(pairs_bits(words, bits, s))
            if i % 2:  # every other chunk as a dense table (a group's compacted result)
                table = np.zeros(s, dtype=np.uint64)
                table[words] = bits
                marks.append(table)
            else:
                marks.append((words, bits))
        acc((marks, 0.0, 0.0))
    for t, (table, s) in enumerate(zip(acc.unpacked(), sizes, strict=True)):
        assert table.dtype == np.uint64 and table.shape == (s,)
        np.testing.assert_array_equal(table_bits(table), np.logical_or.reduce(dense[t]))
