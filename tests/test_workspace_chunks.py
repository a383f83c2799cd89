"""Chunks and groups of chunks of the general workspace method (ftpin.workspace.chunks).

A group of chunks OR-ed where it runs must give the union of its chunks' marks, whatever the
grouping (checked against the chunks' marks read bit by bit) (docs/theory.md §7.3).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from word_bits import pairs_bits, table_bits

import ftpin
from ftpin.errors import FtpinError
from ftpin.progress import Progress, ProgressMeter
from ftpin.workspace import failure_tolerant_workspace, sampled
from ftpin.workspace.chunks import (
    KINDS,
    chunk_marks,
    group_marks,
    group_tasks,
    uniform_columns,
)
from ftpin.workspace.marks import Marks


@pytest.fixture(scope="module")
def recorded(panda: ftpin.Arm) -> dict:
    """The problem and the chunks of a real Panda run at 25 cm, per kind (first round)."""
    seen: dict = {}
    real = sampled._groups_job

    def spy(shared, rounds, *a, **kw):  # type: ignore[no-untyped-def]
        def tap():  # type: ignore[no-untyped-def]
            for tasks in rounds:
                seen.setdefault(tasks[0][0], (shared, list(tasks)))
                yield tasks

        return real(shared, tap(), *a, **kw)

    mp = pytest.MonkeyPatch()
    mp.setattr(sampled, "_groups_job", spy)
    try:
        failure_tolerant_workspace(panda, resolution=0.25, method="sampled", progress=False)
    finally:
        mp.undo()
    return seen


def test_a_panda_run_has_the_w_frame_and_cylinder_kinds(recorded: dict) -> None:
    assert {"w", "frame", "cylinder"} <= set(recorded) <= set(KINDS)


def _bits(part, size: int) -> np.ndarray:
    """(size,) booleans of a table part (dense words or (word, bits) pairs), bit by bit."""
    if isinstance(part, tuple):
        assert np.unique(part[0]).size == part[0].size  # one pair per word
        return pairs_bits(part[0], part[1], -(-size // 64))[:size]
    return table_bits(part)[:size]


@pytest.mark.parametrize("kind", ["w", "frame", "cylinder"])
def test_a_group_is_the_union_of_its_chunks_in_any_grouping(recorded: dict, kind: str) -> None:
    problem, tasks = recorded[kind]
    tasks = [(kind, s, 3000) for s in np.random.SeedSequence(7).spawn(5)]
    sizes = problem.sizes(kind)
    union = [np.zeros(s, dtype=bool) for s in sizes]
    for t in tasks:
        for k, part in enumerate(chunk_marks(problem, t)[0]):
            union[k] |= _bits(part, sizes[k])
    assert all(u.any() for u in union)
    for n_groups in (1, 2, 5):
        got = [np.zeros(s, dtype=bool) for s in sizes]
        for g in group_tasks(tasks, n_groups):
            marks, fk, other = group_marks(problem, g)
            assert fk > 0 and other > 0
            for k, part in enumerate(marks):
                got[k] |= _bits(part, sizes[k])
        for k in range(len(sizes)):
            np.testing.assert_array_equal(got[k], union[k])


def test_uniform_columns_is_numpys_uniform_bit_for_bit() -> None:
    lo = np.array([-2.9, -1.76, 0.0, -0.07])
    hi = np.array([2.9, 1.76, 0.0, 3.75])  # a zero-width column too
    a, b = np.random.default_rng(11), np.random.default_rng(11)
    want = a.uniform(lo, hi, size=(5000, 4))
    got = uniform_columns(b, lo, hi, 5000)
    assert got.flags.f_contiguous
    np.testing.assert_array_equal(got, want)
    assert a.random() == b.random()  # the generators advanced alike
    # into chosen columns of a wider array, the others untouched
    Q = np.full((300, 6), 7.0, order="F")
    uniform_columns(np.random.default_rng(2), lo, hi, 300, out=Q, columns=[1, 2, 4, 5])
    np.testing.assert_array_equal(
        Q[:, [1, 2, 4, 5]], np.random.default_rng(2).uniform(lo, hi, size=(300, 4))
    )
    np.testing.assert_array_equal(Q[:, [0, 3]], 7.0)


def test_group_tasks_splits_in_order_into_near_equal_runs() -> None:
    seqs = np.random.SeedSequence(0).spawn(10)
    tasks = [("frame", s, 100 + i) for i, s in enumerate(seqs)]
    for g in (1, 3, 4, 10, 25):
        groups = group_tasks(tasks, g)
        assert len(groups) == min(g, 10)
        flat = [(k, s, c) for k, chunks in groups for s, c in chunks]
        assert flat == tasks
        lens = [len(c) for _, c in groups]
        assert max(lens) - min(lens) <= 1
    assert group_tasks([], 4) == []


def test_bad_groups_and_kinds_are_refused(recorded: dict) -> None:
    problem, _ = recorded["w"]
    s = np.random.SeedSequence(1)
    with pytest.raises(FtpinError, match="mixes chunk kinds"):
        group_tasks([("w", s, 10), ("frame", s, 10)], 1)
    with pytest.raises(FtpinError, match="unknown chunk kind 'x'; valid: w, frame, cylinder"):
        chunk_marks(problem, ("x", s, 10))
    with pytest.raises(FtpinError, match="no chunks"):
        group_marks(problem, ("w", ()))
    # the W pass's problem has no cylinder
    with pytest.raises(FtpinError, match="without cylinder tables"):
        chunk_marks(problem, ("cylinder", s, 10))


def test_empty_marks_have_the_sizes_of_the_chunks_tables(recorded: dict) -> None:
    # the empty tables of each kind take a chunk of that kind unchanged (same sizes)
    for kind, (problem, tasks) in recorded.items():
        sizes = problem.sizes(kind)
        acc = Marks(sizes)
        part = chunk_marks(problem, tasks[0])
        acc(part)
        assert len(acc.tables) == len(part[0])
        for got, want, size in zip(acc.tables, part[0], sizes, strict=True):
            np.testing.assert_array_equal(_bits(got, size), _bits(want, size))  # 0 | x == x


def test_groups_of_many_chunks_on_two_workers_give_the_same_sets(panda: ftpin.Arm) -> None:
    """Small chunks, so the Dask groups hold several (OR-ed and compacted on the workers):
    W, the tolerant sets and the half-sample sets equal the in-process ones bit for bit."""
    pytest.importorskip("distributed")
    from ftpin.execution import resolve_execution
    from ftpin.workspace.chain import KinematicChain
    from ftpin.workspace.joint_limits import physical_limits

    chain = KinematicChain.from_arm(panda)
    phys = physical_limits(panda)
    grid = failure_tolerant_workspace(panda, resolution=0.25, progress=False).grid
    kw = dict(failures=1, seed=5, chunk=4000, progress=False)
    here = sampled.sample_sets(chain, grid, phys, phys, **kw)
    sizes: list[int] = []
    real = sampled.group_tasks

    def spy(tasks, groups):  # type: ignore[no-untyped-def]
        out = real(tasks, groups)
        sizes.extend(len(c) for _, c in out)
        return out

    mp = pytest.MonkeyPatch()
    mp.setattr(sampled, "group_tasks", spy)
    try:
        with resolve_execution(workers=2) as ex:
            there = sampled.sample_sets(chain, grid, phys, phys, execution=ex, **kw)
    finally:
        mp.undo()
    assert max(sizes) > 1 and "cylinder" in here.symmetry
    np.testing.assert_array_equal(here.w, there.w)
    assert here.samples == there.samples
    for k in here.tolerant:
        np.testing.assert_array_equal(here.tolerant[k], there.tolerant[k])
        np.testing.assert_array_equal(here.tolerant_half[k], there.tolerant_half[k])


@pytest.mark.parametrize("workers", [0, 2])
def test_a_stream_holds_exactly_the_rounds_settled(recorded: dict, workers: int) -> None:
    """Rounds drawn ahead on Dask (while a round settles) never reach the marks once the
    pass stops: the marks equal those of the first round's chunks, as in-process, where
    nothing is drawn ahead."""
    from ftpin.execution import resolve_execution

    if workers:
        pytest.importorskip("distributed")
    problem, _ = recorded["frame"]
    rounds = [
        [("frame", s, 2000) for s in seq.spawn(4)] for seq in np.random.SeedSequence(9).spawn(3)
    ]
    drawn: list[int] = []
    settled: list[int] = []

    def plan():  # type: ignore[no-untyped-def]
        for k, r in enumerate(rounds):
            drawn.append(k)
            yield r

    def settle() -> bool:
        settled.append(len(drawn))
        return True  # stop after the first round

    want = Marks(problem.sizes("frame"))
    for t in rounds[0]:
        want(chunk_marks(problem, t))
    seen: list[Progress] = []
    with resolve_execution(workers=workers or None) as ex:
        acc = Marks(problem.sizes("frame"))
        job = sampled._groups_job(problem, plan(), acc, ex, settle)
        ex.run(job, progress=ProgressMeter(seen.append, unit="sample"))
    for got, ref in zip(acc.tables, want.tables, strict=True):
        np.testing.assert_array_equal(got, ref)
    assert len(settled) == 1
    if workers:
        assert settled[0] >= 2  # the second round was drawn before the first settled
        assert seen[-1].total > seen[-1].done  # drawn ahead, then cancelled
    else:
        assert drawn == [0] and seen[-1].total == seen[-1].done
    assert seen[-1].done == 4 * 2000  # the samples reduced, not those drawn ahead


@pytest.mark.parametrize("workers", [0, 2])
def test_one_monotone_progress_over_every_pass(panda: ftpin.Arm, workers: int) -> None:
    """One progress per run, in-process and on Dask (where the passes run at once): its
    share done never goes back while rounds are added, its estimate of the time left is
    elapsed x left / done, and it ends at the forward-kinematics samples of every pass, as
    the result counts them."""
    if workers:
        pytest.importorskip("distributed")
    seen: list[Progress] = []
    r = failure_tolerant_workspace(
        panda, resolution=0.25, method="sampled", progress=seen.append, workers=workers or None
    )
    s, rot = r.samples, 4  # the W pass's FK samples serve 4 base angles (docs/theory.md §7.3)
    fk = -(-s["w"] // rot) + s["frame"] + s["cylinder"] + s.get("cells", 0) // rot
    assert seen[-1].done == fk and seen[-1].total == fk and seen[-1].fraction == 1.0
    assert len({p.total for p in seen}) > 2  # rounds were added as the run went on
    fractions = [p.fraction for p in seen]
    assert all(b >= a for a, b in itertools.pairwise(fractions))
    stalled = [p.done / p.total < q.fraction for q, p in itertools.pairwise(seen)]
    assert any(stalled), "the share never had to stall"
    for p in seen:
        if p.done and p.eta is not None:
            assert p.eta == pytest.approx(p.elapsed * (p.total - p.done) / p.done, rel=1e-12)
