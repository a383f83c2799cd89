"""Optimal artificial limits (ftpin/workspace/optimize.py): the parametrisation in closed
form, and a short search whose result is re-evaluated on its own."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ftpin
from ftpin.errors import FtpinError
from ftpin.robots import planar_3r_urdf
from ftpin.workspace import failure_tolerant_workspace, optimal_limits, physical_limits
from ftpin.workspace.optimize import limits_from_parameters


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
    calls: list[tuple[int, float]] = []
    res = optimal_limits(
        planar,
        resolution=0.2,
        coarse=0.3,
        starts=6,
        polish=1,
        seed=1,
        progress=lambda n, best: calls.append((n, best)),
    )
    assert res.full_circle_measure == 0.0
    assert res.measure > 0.3 and res.method == "exact" and res.starts == 6
    again = failure_tolerant_workspace(planar, res.limits, resolution=0.2, progress=False)
    assert again.ftw_measure == res.measure and again.w_measure == res.w_measure
    assert len(res.start_measures) == 6
    # the progress callback sees every evaluation in order, with a running best
    assert [n for n, _ in calls] == list(range(1, len(calls) + 1))
    assert res.evaluations == len(calls) + 2
    best = [b for _, b in calls]
    assert best == sorted(best) and best[-1] >= max(res.start_measures)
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
