"""The general (sampled) method against the exact planar method and closed-form areas."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ftpin
from ftpin.workspace import artificial_limits, failure_tolerant_workspace
from ftpin.workspace.ftw import workspace_tables
from tests._planar_exact import ftw_pixels

# artificial limits of the unit planar 3R with a large FTW (a multi-start search's best)
LIMITS = {
    "joint1": (-0.3816, 0.3816),
    "joint2": (-1.7977, 1.3504),
    "joint3": (-1.8329, -1.1588),
}


def _prr_urdf(travel: float) -> str:
    """Planar PRR: a slide along x of ``travel`` m, then two unit links about z."""
    return f"""<?xml version="1.0"?>
<robot name="prr"><link name="base"/>
<joint name="slide" type="prismatic"><parent link="base"/><child link="l1"/>
<axis xyz="1 0 0"/><limit lower="0" upper="{travel}" effort="1" velocity="1"/></joint>
<link name="l1"/>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/>
<limit lower="-3.14159265" upper="3.14159265" effort="1" velocity="1"/></joint><link name="l2"/>
<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="1 0 0"/>
<axis xyz="0 0 1"/><limit lower="-3.14159265" upper="3.14159265" effort="1" velocity="1"/></joint>
<link name="l3"/><joint name="t" type="fixed"><parent link="l3"/><child link="tool"/>
<origin xyz="1 0 0"/></joint><link name="tool"/></robot>"""


@pytest.fixture(scope="module")
def planar() -> ftpin.Arm:
    return ftpin.Arm.from_example("planar3r")


@pytest.fixture(scope="module")
def runs(planar: ftpin.Arm) -> dict[str, object]:
    out = {}
    for h in (0.04, 0.02):
        out[f"sampled{h}"] = failure_tolerant_workspace(
            planar, LIMITS, resolution=h, method="sampled", progress=False
        )
        out[f"exact{h}"] = failure_tolerant_workspace(planar, LIMITS, resolution=h, progress=False)
    out["exact"] = out["exact0.02"]
    return out


def test_sampled_agrees_with_exact_to_one_percent(runs: dict) -> None:
    ex, sa = runs["exact"], runs["sampled0.02"]
    assert sa.method == "sampled" and ex.method == "exact"
    assert sa.ftw_measure == pytest.approx(ex.ftw_measure, rel=0.01)
    assert sa.w_measure == pytest.approx(ex.w_measure, rel=0.01)
    for k in ex.tolerant:
        assert sa.tolerant_measure(k) == pytest.approx(ex.tolerant_measure(k), rel=0.025)


def test_sampled_error_shrinks_with_the_cell_and_stays_in_the_band(runs: dict) -> None:
    # each against the exact cells of its own grid
    err = {h: runs[f"sampled{h}"].ftw_measure - runs[f"exact{h}"].ftw_measure for h in (0.04, 0.02)}
    assert abs(err[0.02]) < abs(err[0.04])
    for h in (0.04, 0.02):
        assert abs(err[h]) <= runs[f"sampled{h}"].band


def test_sampling_has_converged_in_the_number_of_samples(runs: dict) -> None:
    sa = runs["sampled0.02"]
    half = float(np.count_nonzero(sa.ftw_half)) * sa.grid.cell_measure
    assert half <= sa.ftw_measure  # marks only accumulate
    assert half >= 0.99 * sa.ftw_measure
    assert "rotation" in sa.symmetry and "radial" in sa.symmetry


def test_prismatic_arm_against_closed_form_areas() -> None:
    # PRR with the slide kept in [0.2, 0.2 + d]: W is a stadium of area 4 d + 4 pi; locking
    # the slide at s leaves the disk of radius 2 about (s, 0): the tolerant set is the lens
    # of the disks about (0.2, 0) and (0.2 + d, 0)
    d = 1.0
    arm = ftpin.Arm.from_urdf(_prr_urdf(1.4), tip="tool")
    res = failure_tolerant_workspace(
        arm, {"slide": (0.2, 0.2 + d)}, task="vx,vy", resolution=0.06, progress=False
    )
    assert res.method == "sampled"
    stadium = 4 * d + 4 * math.pi
    lens = 2 * 4 * math.acos(d / 4) - 0.5 * d * math.sqrt(16 - d * d)
    assert res.w_measure == pytest.approx(stadium, rel=0.01)
    got = res.tolerant_measure(("slide",))
    tol = res.tolerant[("slide",)]
    band = res.grid.cell_measure * res.grid.boundary(tol).sum()
    assert abs(got - lens) <= band  # the cells whose centre is in the lens (the corner rule)


def test_f2_sampled_matches_dimension_rule(planar: ftpin.Arm) -> None:
    res = failure_tolerant_workspace(
        planar, LIMITS, failures=2, method="sampled", resolution=0.08, progress=False
    )
    assert res.ftw_measure == 0.0 and "zero area" in res.note


@pytest.mark.parametrize(
    ("limits", "missed"),
    [
        ({"joint1": (-21.9, 21.9), "joint2": (-103.0, 77.4), "joint3": (-105.0, -66.4)}, 0.001),
        ({"joint1": (-90.0, 90.0), "joint2": (20.0, 100.0), "joint3": (20.0, 100.0)}, 0.001),
        # asymmetric: the base-locked look-ups rotated the wrong way gave an FTW 7 % high
        # here; the sampled W misses 130 of the exact W's 30114 cells (0.43 %)
        ({"joint1": (-40.0, 10.0), "joint2": (-60.0, 130.0), "joint3": (-150.0, 90.0)}, 0.005),
    ],
)
def test_sampled_w_is_within_one_percent_of_the_exact_w(
    planar: ftpin.Arm, limits: dict, missed: float
) -> None:
    """Uniform samples missed cells reached only near every limit (W 1.3 % low whatever the
    seed); the cells next to W are now tested by inverse kinematics, so at 2 cm the sampled W
    is within 1 % of the exact one (whose cells an independent evaluation reproduces,
    tests/test_workspace_planar.py) and misses few of its cells (``missed``: the docs' two sets
    0.1 %). The FTW stays within
    the exact FTW's boundary band."""
    lim = {k: (math.radians(a), math.radians(b)) for k, (a, b) in limits.items()}
    exact = failure_tolerant_workspace(planar, lim, resolution=0.02, progress=False)
    sampled = failure_tolerant_workspace(
        planar, lim, resolution=0.02, method="sampled", progress=False
    )
    assert exact.method == "exact" and sampled.method == "sampled"
    assert sampled.w_measure == pytest.approx(exact.w_measure, rel=0.01)
    assert np.count_nonzero(exact.w & ~sampled.w) <= missed * np.count_nonzero(exact.w)
    assert abs(sampled.ftw_measure - exact.ftw_measure) <= exact.band
    assert sampled.ftw_measure == pytest.approx(exact.ftw_measure, rel=0.01)
    for k, tol in exact.tolerant.items():  # each set differs only by some of its boundary
        assert np.count_nonzero(tol ^ sampled.tolerant[k]) <= exact.grid.boundary(tol).sum()


def test_the_optimisers_tables_give_the_tolerant_sets_of_an_asymmetric_range(planar) -> None:
    """The failure tables of every A (sampled once over Φ, docs/theory.md §7.6) give the set
    tolerant to each joint of an asymmetric A within half the boundary cells of the exact sets
    (the base-locked look-ups rotated the wrong way gave 1331 cells off for joint 1, of 255
    boundary cells; now 13)."""
    lim = {"joint1": (-40.0, 10.0), "joint2": (-60.0, 130.0), "joint3": (-150.0, 90.0)}
    lim = {k: (math.radians(a), math.radians(b)) for k, (a, b) in lim.items()}
    tables = workspace_tables(planar, None, 1, 0.05)
    exact = failure_tolerant_workspace(planar, lim, resolution=0.05, progress=False)
    got = tables.tolerant(artificial_limits(planar, lim), exact.w)
    for k, name in enumerate(planar.joint_names):
        tol = exact.tolerant[(name,)]
        off = np.count_nonzero(tol ^ (got[(k,)] & exact.w))
        assert off <= 0.5 * exact.grid.boundary(tol).sum()


def random_limit_sets(n: int = 24, seed: int = 2026) -> list[tuple[str, list[tuple[float, float]]]]:
    """``n`` limit sets [deg] of the planar 3R from a fixed generator, cycling through four
    kinds: asymmetric, narrow, an end at ±180° (joints 1 and 3), across ±180° (joint 1)."""
    rng = np.random.default_rng(seed)
    kinds = ("asymmetric", "narrow", "end at 180", "across 180")
    out = []
    for i in range(n):
        kind = kinds[i % 4]
        narrow = kind == "narrow"
        s1 = rng.uniform(5, 30) if narrow else rng.uniform(10, 100)
        lo1 = rng.uniform(180 - s1, 180) if kind == "across 180" else rng.uniform(-180, 180 - s1)
        if kind == "end at 180":
            lo1 = -180.0 if rng.random() < 0.5 else 180 - s1
        ranges = [(round(lo1, 1), round(lo1 + s1, 1))]
        for k in (1, 2):
            s = rng.uniform(20, 90) if narrow else rng.uniform(60, 240)
            lo = rng.uniform(-180, 180 - s)
            if kind == "end at 180" and k == 2:
                lo = -180.0 if rng.random() < 0.5 else 180 - s
            ranges.append((round(lo, 1), round(lo + s, 1)))
        out.append((kind, ranges))
    return out


def _sweep_one(planar: ftpin.Arm, ranges: list[tuple[float, float]]) -> dict[str, float]:
    """The sampled method at 2 cm against tests/_planar_exact.py (W on every pixel, θ1
    scanned every 0.002 rad: at its default 0.01 rad it misses 1.4 % of the W of the narrow
    set 21, which ftpin's exact method and a 0.001 rad scan agree on)."""
    lim = [(math.radians(a), math.radians(b)) for a, b in ranges]
    w, ftw, _ = ftw_pixels((1.0, 1.0, 1.0), lim, 0.02, step=0.002, whole_w=True)
    r = failure_tolerant_workspace(
        planar, dict(zip(planar.joint_names, lim, strict=True)), resolution=0.02,
        method="sampled", progress=False,
    )  # fmt: skip
    return {
        "w": w,
        "ftw": ftw,
        "sampled_w": r.w_measure,
        "sampled_ftw": r.ftw_measure,
        "band": r.band,
        "empty_within_band": float(r.empty_within_band),
    }


TINY = 0.1
"""An FTW under this [m^2] (250 cells at 2 cm) is tiny: 1 % of it is under 3 cells, fewer
than the corner rule and the lock bins move either way on its boundary."""


def _ftw_within(r: dict[str, float]) -> bool:
    """The FTW rule of the sweep: within 1 % of exact; a tiny one (:data:`TINY`) within 10 %
    of its boundary band; an empty one reported empty within the band (every cell it keeps
    is a boundary cell: a ring of about a lock bin's width is kept where the set shrinks to a
    curve, θ3 = ±180° or θ2 = ±180° with l1 = l2, docs/theory.md §7.3)."""
    exact, got = r["ftw"], r["sampled_ftw"]
    if exact >= TINY:
        return abs(got - exact) <= 0.01 * exact
    if exact > 0:
        return abs(got - exact) <= max(0.01 * exact, 0.1 * r["band"])
    return got == 0 or bool(r["empty_within_band"])


SWEEP_SAMPLE = (
    3,
    # narrow: the ring tables' first round, sized by the rings W's cells test (289) rather
    # than the rings the samples land on (1232), left pairs of joint 2's tolerant set at a
    # few hits each, and a doubling added < 1 %: FTW 0.0124 against 0.0292 m^2
    17,
    pytest.param(
        22,
        marks=pytest.mark.xfail(
            strict=True,
            reason="known defect: the exact FTW is empty (joint 3 may lock at -180 deg, where "
            "W_3 is a circle), the sampled one a ring of about a lock bin's width, 0.0692 m^2, "
            "7 of its cells not boundary cells, so it is not reported empty within the band",
        ),
    ),
)
"""The sets of :func:`random_limit_sets` the suite runs (a range across ±180°, a narrow set
once 58 % low, a known defect; 12-20 s of CPU each); the whole sweep runs with ``python -m
tests.test_workspace_sampled`` (on 25 Dec 2026 it fails sets 16 and 22 of 24)."""


@pytest.mark.parametrize("index", SWEEP_SAMPLE)
def test_sampled_agrees_with_an_independent_evaluation_on_random_limits(
    planar: ftpin.Arm, index: int
) -> None:
    kind, ranges = random_limit_sets()[index]
    r = _sweep_one(planar, ranges)
    assert r["sampled_w"] == pytest.approx(r["w"], rel=0.01)
    assert _ftw_within(r), (kind, ranges, r)


if __name__ == "__main__":  # the whole sweep (several minutes)
    arm = ftpin.Arm.from_example("planar3r")
    for i, (kind, ranges) in enumerate(random_limit_sets()):
        r = _sweep_one(arm, ranges)
        ok = abs(r["sampled_w"] / r["w"] - 1) <= 0.01 and _ftw_within(r)
        print(i, kind, ranges, {k: round(v, 4) for k, v in r.items()}, "ok" if ok else "FAIL")
