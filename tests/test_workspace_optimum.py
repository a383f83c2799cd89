"""Optimal artificial limits (ftpin/workspace/optimum.py): the parametrisation in closed
form, a short search whose result is re-evaluated on its own, per-start random streams, the
tie rule, and the same result on a 2-worker local Dask cluster."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ftpin
from ftpin.errors import FtpinError
from ftpin.execution import best_starts
from ftpin.limits import MAX_TASKS
from ftpin.progress import Progress
from ftpin.robots import planar_3r_urdf
from ftpin.workspace import Planar3R, failure_tolerant_workspace, optimal_limits, physical_limits
from ftpin.workspace.optimum import (
    START_TIE_RTOL,
    limits_from_parameters,
    polish_budget,
    quadrature,
)
from tests._planar_exact import ftw_pixels

LITERATURE = [math.radians(v) for v in (18.2074, 111.3415, 111.3415)]
"""Bader & Maciejewski's equal-link optimum, ±18.2074°, ±111.3415°, ±111.3415° (the values of
public code that computes the same FTW)."""


@pytest.fixture(scope="module")
def planar() -> ftpin.Arm:
    return ftpin.Arm.from_example("planar3r")


def test_parameters_map_to_width_and_centre_shares() -> None:
    """Joint k: width = share_k x span(Phi_k), lower = lower(Phi_k) + centre_k (span - width);
    a fixed-centre joint is centred on 0."""
    arm = ftpin.Arm.from_urdf(planar_3r_urdf(limit=2.0), tip="tool")  # Phi = [-2, 2]
    phys = physical_limits(arm)
    x = np.array([0.5, 0.25, 1.0, 0.0, 0.1, 1.0])  # (width, centre) per joint
    lim = limits_from_parameters(phys, x, [True, True, True])
    np.testing.assert_allclose(lim.lo, [-2 + 0.25 * 2.0, -2.0, -2 + 1.0 * 3.6])
    np.testing.assert_allclose(lim.hi, [-2 + 0.25 * 2.0 + 2.0, 2.0, 2.0])
    fixed = limits_from_parameters(phys, np.array([0.5, 0.3, 0.5, 0.3, 0.5]), [False, True, True])
    assert fixed.lower[0] == pytest.approx(-1.0) and fixed.upper[0] == pytest.approx(1.0)
    tiny = limits_from_parameters(phys, np.array([0.0, 0.5] * 3), [True] * 3)
    assert np.all(tiny.span > 0)  # the narrowest width is kept, never an empty range


def test_a_short_search_beats_full_circle_limits_and_reevaluates(planar: ftpin.Arm) -> None:
    """The equal-link 3R: full-circle limits give an empty FTW (docs/theory.md §7.2); the
    search finds limits with a positive FTW, and the FTW of those limits computed again on
    their own is the reported measure."""
    calls: list[Progress] = []
    res = optimal_limits(
        planar,
        resolution=0.2,
        coarse=0.3,
        starts=6,
        polish=1,
        seed=1,
        progress=calls.append,
    )
    assert res.full_circle_measure == 0.0
    assert res.measure > 0.3 and res.method == "exact" and res.starts == 6
    again = failure_tolerant_workspace(planar, res.limits, resolution=0.2, progress=False)
    assert again.w_measure == res.w_measure
    arm_ = Planar3R.from_arm(planar, (0, 1), physical_limits(planar))
    assert res.measure == arm_.ftw_area(res.limits, *quadrature(3.0, 0.2 / 4))
    assert len(res.start_measures) == 6
    # the progress callback sees every evaluation in order, with a running best
    # one count of evaluations over the whole search: never backwards, an estimate of the time
    # left, the best FTW so far as its note, and 100 % at the end
    fractions = [p.fraction for p in calls]
    assert fractions == sorted(fractions) and calls[-1].fraction == 1.0
    assert calls[-1].done == calls[-1].total and calls[-1].unit == "evaluation"
    assert any(p.eta is not None and p.eta > 0 for p in calls[:-1])
    best = [float(p.note.split()[-1]) for p in calls if p.note.startswith("best FTW")]
    assert best == sorted(best) and best[-1] >= max(res.start_measures) * (1 - 1e-3)
    # the starts, the polish (what it did not need is counted when it ends), the finals
    assert calls[-1].done == 6 + polish_budget(5) + 2
    assert res.evaluations <= calls[-1].done
    phys = physical_limits(planar)
    assert np.all(res.limits.lo >= phys.lo - 1e-12) and np.all(res.limits.hi <= phys.hi + 1e-12)
    # the base joint on the full circle only rotates the sets: its range stays centred on 0
    assert res.limits.lower[0] == pytest.approx(-res.limits.upper[0])
    assert math.isfinite(res.seconds)


def test_bad_search_options(planar: ftpin.Arm) -> None:
    with pytest.raises(FtpinError, match="starts and polish"):
        optimal_limits(planar, starts=0)
    with pytest.raises(FtpinError, match="starts and polish"):
        optimal_limits(planar, polish=0)


def test_each_start_draws_from_its_own_seed_sequence_child(planar: ftpin.Arm) -> None:
    """Start i's limits come from default_rng(SeedSequence(seed).spawn(starts)[i]): its
    coarse FTW, recomputed here on its own, is the reported start measure, and a search with
    fewer starts has the same first starts (spawn's children do not depend on their count)."""
    res = optimal_limits(planar, resolution=0.2, coarse=0.3, starts=5, polish=1, seed=3)
    phys = physical_limits(planar)
    free = [False, True, True]  # the full-circle base joint's centre is fixed
    children = np.random.SeedSequence(3).spawn(5)
    for i, child in enumerate(children):
        x = np.random.default_rng(child).uniform(0.0, 1.0, 3 + 2)
        lim = limits_from_parameters(phys, x, free)
        alone = Planar3R.from_arm(planar, (0, 1), phys).ftw_area(lim, *quadrature(3.0, 0.3))
        assert res.start_measures[i] == alone
    fewer = optimal_limits(planar, resolution=0.2, coarse=0.3, starts=2, polish=1, seed=3)
    assert fewer.start_measures == res.start_measures[:2]


def test_best_starts_take_the_first_start_within_the_tie_tolerance() -> None:
    """The one tie rule (ftpin.execution.best_starts) with the workspace search's tolerance:
    picks in order of value; among values within rtol of the best, the first position."""
    assert best_starts([1.0, 3.0, 2.0, 3.0], 3, rtol=START_TIE_RTOL) == [1, 3, 2]
    near = [1.0, 3.0 * (1 - START_TIE_RTOL / 2), 3.0, 0.5]  # a tie by rounding
    assert best_starts(near, 1, rtol=START_TIE_RTOL) == [1]
    apart = [1.0, 3.0 * (1 - 10 * START_TIE_RTOL), 3.0]
    assert best_starts(apart, 2, rtol=START_TIE_RTOL) == [2, 1]
    assert best_starts([0.0, 0.0, 0.0], 5, rtol=START_TIE_RTOL) == [
        0,
        1,
        2,
    ]  # at most as many as there are


def test_same_limits_and_ftw_on_a_two_worker_local_cluster(planar: ftpin.Arm) -> None:
    """The starts, the polishes and the final evaluations on 2 Dask worker processes on
    127.0.0.1 give the same starts, limits and FTW as in this process, and the progress
    callback sees the same evaluations."""
    pytest.importorskip("distributed")
    kw = {"resolution": 0.2, "coarse": 0.3, "starts": 6, "polish": 2, "seed": 1}
    calls: dict[str, list[Progress]] = {"here": [], "there": []}
    here = optimal_limits(planar, progress=calls["here"].append, **kw)
    there = optimal_limits(planar, progress=calls["there"].append, workers=2, **kw)
    assert there.limits == here.limits and there.measure == here.measure > 0
    assert there.start_measures == here.start_measures
    assert (there.w_measure, there.full_circle_measure) == (here.w_measure, 0.0)
    assert there.evaluations == here.evaluations
    for got in calls.values():  # the same total of work, counted per task on Dask
        assert [p.fraction for p in got] == sorted(p.fraction for p in got)
        assert got[-1].done == got[-1].total == 6 + 2 * polish_budget(5) + 3


def test_bad_input_fails_before_any_work(planar: ftpin.Arm) -> None:
    """Bad options are refused before a start runs or a cluster starts (a closed port on
    127.0.0.1: within a few seconds)."""
    import socket
    import time

    from ftpin.execution import CONNECT_TIMEOUT, ExecutionError

    for kwargs, match in (
        ({"task": "vx,wz"}, "not positional"),
        ({"failures": 3}, "1 or 2"),
        ({"failures": 1.0}, "1 or 2"),
        ({"resolution": 0.0}, "positive"),
        ({"coarse": -1.0}, "positive"),
        ({"method": "grid"}, "unknown workspace method 'grid'; use one of auto, exact, sampled"),
        ({"starts": 2.5}, "integer"),
        ({"starts": MAX_TASKS + 1}, "MAX_TASKS"),
        ({"seed": -1}, "seed"),
        ({"workers": 0}, "at least 1"),
        ({"workers": 2, "scheduler": "tcp://127.0.0.1:1"}, "at most one"),
    ):
        with pytest.raises(FtpinError, match=match):
            optimal_limits(planar, progress=lambda p: pytest.fail("work started"), **kwargs)
    pytest.importorskip("distributed")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    t0 = time.monotonic()
    with pytest.raises(ExecutionError, match="cannot reach"):
        optimal_limits(planar, scheduler=f"tcp://127.0.0.1:{port}")
    assert time.monotonic() - t0 < CONNECT_TIMEOUT + 5


def test_the_search_reaches_the_literature_optimum(planar: ftpin.Arm) -> None:
    """The equal-link 3R's optimum by a short search is within 0.2 % of the literature's
    limits, both evaluated by the independent pixel computation of the tests (5 mm pixels);
    the reported area agrees with that evaluation within its stated error (the grid's 3.58
    of before flattered the search's winner: its limits are worth 3.550)."""
    res = optimal_limits(planar, resolution=0.04, starts=10, polish=1, seed=0)
    found = list(zip(res.limits.lower, res.limits.upper, strict=True))
    lit = [(-v, v) for v in LITERATURE]
    h = 0.005
    ours, best = (ftw_pixels((1.0, 1.0, 1.0), lim, h)[1] for lim in (found, lit))
    assert 3.556 < best < 3.566  # 3.5615 at 5 mm (3.561 in the literature's figures)
    assert ours >= (1 - 0.002) * best
    assert abs(res.measure - ours) <= res.error + 2 * h * 0.05  # + the pixels' own error
    assert 0 < res.error < 2e-3 and "polar quadrature" in res.evaluation


def test_a_sampled_search_reads_the_tables_and_reports_the_full_method(planar) -> None:
    """A sampled arm's search evaluates its limits on failure tables sampled once
    (docs/theory.md §7.6); the winner is evaluated again by the full sampled method, whose
    FTW and band are reported, and the exact planar method agrees within that band."""
    res = optimal_limits(planar, method="sampled", resolution=0.2, starts=4, polish=1)
    assert res.method == "sampled" and "boundary band" in res.evaluation
    full = failure_tolerant_workspace(
        planar, res.limits, resolution=0.2, method="sampled", progress=False
    )
    assert res.measure == full.ftw_measure > 0 and res.error == full.band
    exact = failure_tolerant_workspace(planar, res.limits, resolution=0.2, progress=False)
    assert exact.method == "exact" and abs(exact.ftw_measure - res.measure) <= res.error
    assert res.evaluations <= 4 + polish_budget(5, sampled=True) + 2
