"""The failure-tolerant workspace (ftpin/workspace/ftw.py): its identities, its file, two
failures on a spatial arm, and bad options."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

import ftpin
from ftpin.dh import DHTable
from ftpin.errors import FailureSetError, FtpinError
from ftpin.execution import ExecutionError
from ftpin.io.urdf import from_dh
from ftpin.workspace import (
    FailureTolerantWorkspace,
    JointLimits,
    ResolutionError,
    TaskGrid,
    failure_tolerant_workspace,
    load_workspace,
)
from ftpin.workspace.ftw import percent
from ftpin.workspace.sampled import SUBCELLS

PLANAR_LIMITS = {"joint1": (-0.38, 0.38), "joint2": (-1.8, 1.35), "joint3": (-1.83, -1.16)}
SPATIAL_LIMITS = {f"joint{k}": (-1.0, 1.0) for k in (1, 2, 3, 4)}


@pytest.fixture(scope="module")
def planar() -> ftpin.Arm:
    return ftpin.Arm.from_example("planar3r")


@pytest.fixture(scope="module")
def spatial() -> ftpin.Arm:
    """A spatial 4R from a DH table (an elbow with an offset wrist), reach about 0.8 m."""
    table = DHTable.standard(
        alpha=[math.pi / 2, -math.pi / 2, math.pi / 2, 0.0],
        a=[0.0, 0.3, 0.0, 0.3],
        d=[0.2, 0.0, 0.3, 0.0],
        theta=[0.0] * 4,
        name="spatial4r",
    )
    return ftpin.Arm.from_urdf(from_dh(table))


def test_ftw_is_w_intersected_with_every_tolerant_set(planar: ftpin.Arm) -> None:
    r = failure_tolerant_workspace(planar, PLANAR_LIMITS, resolution=0.05, progress=False)
    expect = r.w.copy()
    for k, v in r.tolerant.items():
        assert not np.any(v & ~r.w), k  # a tolerant set lies in W
        expect &= v
    np.testing.assert_array_equal(r.ftw, expect)
    d = r.to_dict()
    assert d["ftw"] == pytest.approx(np.count_nonzero(r.ftw) * 0.05**2)
    assert d["share_of_w"] == pytest.approx(d["ftw"] / d["w"]) and 0 < d["share_of_w"] < 1
    assert d["worst_failure"] == ["joint2"]  # the smallest single-failure set
    assert min(d["tolerant"].values()) == d["tolerant"]["joint2"]
    text = r.summary()  # the sets printed are intersected with W, and the text says so
    assert "each intersected with W" in text
    for k in r.tolerant:
        shown = f"tolerant to {k[0]} locked: {r.tolerant_measure(k):.4g} m^2"
        assert shown in text and r.tolerant_measure(k) <= r.w_measure


def test_two_failures_on_a_spatial_arm(spatial: ftpin.Arm) -> None:
    """f = 2 on a 3-D 4R: two locked joints leave two, whose image is a surface, so every
    pair's post-failure workspace has zero volume and the FTW is empty (the dimension rule);
    the single failures keep the sets of an f = 1 run."""
    one = failure_tolerant_workspace(
        spatial, SPATIAL_LIMITS, task="position", resolution=0.1, progress=False
    )
    two = failure_tolerant_workspace(
        spatial, SPATIAL_LIMITS, task="position", failures=2, resolution=0.1, progress=False
    )
    assert two.method == "sampled" and two.grid.dim == 3 and two.measure_name == "volume"
    assert "zero volume" in two.note and two.ftw_measure == 0.0
    pairs = [k for k in two.tolerant if len(k) == 2]
    assert len(pairs) == 6 and all(two.tolerant_measure(k) == 0.0 for k in pairs)
    np.testing.assert_array_equal(two.w, one.w)
    for k in one.tolerant:
        np.testing.assert_array_equal(two.tolerant[k], one.tolerant[k])
    assert one.tolerant_measure(("joint3",)) > 0.1  # W is not empty of tolerant cells


@pytest.mark.parametrize("which", ["planar", "spatial"])
def test_w_is_the_cells_whose_centre_the_artificial_box_reaches(
    which: str, planar: ftpin.Arm, spatial: ftpin.Arm
) -> None:
    """Brute force with Pinocchio's forward kinematics (not ftpin's chain): a cell belongs to
    W when each of the 2^d fine cells (edge h / SUBCELLS) that meet at its centre is reached
    (the corner rule, docs/theory.md §7.3: its centre is in W). So a cell whose fine cells at
    the centre a dense brute-force sample all reaches is in W, up to a few under-sampled
    ones next to W; and every cell of W has them reached by the brute force, up to the few
    it misses."""
    arm, limits, task = (
        (planar, PLANAR_LIMITS, "vx,vy")
        if which == "planar"
        else (spatial, SPATIAL_LIMITS, "position")
    )
    r = failure_tolerant_workspace(
        arm, limits, task=task, resolution=0.1, method="sampled", progress=False
    )
    lo = np.array([limits[j][0] for j in arm.joint_names])
    hi = np.array([limits[j][1] for j in arm.joint_names])
    Q = np.random.default_rng(5).uniform(lo, hi, (400_000, len(lo)))
    P = np.array([arm.tip_placement(q).translation for q in Q])
    g = r.grid
    idx = g.index(P)
    assert np.all(idx >= 0)
    # the 2^d fine cells (edge h / sub) meeting at each cell centre, hit by the brute force
    sub = SUBCELLS[g.dim]
    offset = (P[:, list(g.axes)] - np.array(g.origin)) / g.resolution
    d = offset - np.floor(offset) - 0.5  # from the centre of the point's cell, in cells
    central = np.all(np.abs(d) < 1.0 / sub, axis=1)
    quadrant = (d[central] > 0).astype(np.int64) @ (1 << np.arange(g.dim))
    hit = np.zeros((g.size, 2**g.dim), dtype=bool)
    hit[idx[central], quadrant] = True
    centre_hit = hit.all(axis=1)
    missed = np.unique(idx[~r.w[idx] & centre_hit[idx]])
    grown = np.zeros(g.shape, dtype=bool)  # W and the cells that touch it (faces, corners)
    for shift in itertools.product((-1, 0, 1), repeat=g.dim):
        grown |= np.roll(r.w.reshape(g.shape), shift, axis=tuple(range(g.dim)))
    assert np.all(grown.reshape(-1)[missed]), "a missed cell does not touch W"
    # left out of W, yet its centre is reached: an under-sampled cell (a few at most)
    assert missed.size <= 0.02 * np.count_nonzero(r.w)
    # in W, yet the brute force never reached all its centre's fine cells: finite-sample
    # misses of fine cells that meet W in a sliver (the method draws many more samples and
    # seeks them by inverse kinematics), so only on W's boundary
    unseen = r.w & ~centre_hit
    assert not np.any(unseen & ~r.grid.boundary(r.w))
    assert np.count_nonzero(unseen) <= 0.1 * np.count_nonzero(r.w)


def test_save_npz_keeps_the_grids_and_reads_back(planar: ftpin.Arm, tmp_path) -> None:
    r = failure_tolerant_workspace(planar, PLANAR_LIMITS, resolution=0.1, progress=False)
    path = tmp_path / "ftw.npz"
    r.save_npz(path)
    raw = np.load(path)
    for key in ("w", "ftw", "origin", "resolution", "axes", "joint_names"):
        assert key in raw.files
    np.testing.assert_array_equal(raw["ftw"].reshape(-1), r.ftw)
    np.testing.assert_allclose(raw["artificial_lower"], [v[0] for v in PLANAR_LIMITS.values()])
    np.testing.assert_allclose(raw["physical_upper"], [math.pi] * 3)
    back = load_workspace(path)
    assert back.grid == r.grid and back.joint_names == planar.joint_names
    np.testing.assert_array_equal(back.w, r.w)
    np.testing.assert_array_equal(back.ftw, r.ftw)
    assert set(back.tolerant) == set(r.tolerant) and back.worst_failure == r.worst_failure
    for k, v in r.tolerant.items():
        np.testing.assert_array_equal(back.tolerant[k], v)


def test_bad_failures_and_method(planar: ftpin.Arm) -> None:
    with pytest.raises(FailureSetError):
        failure_tolerant_workspace(planar, failures=3)
    with pytest.raises(FtpinError, match="auto, exact, sampled"):
        failure_tolerant_workspace(planar, method="magic")


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"seed": -1}, ExecutionError, "non-negative integer"),  # was numpy's ValueError
        ({"seed": 1.5}, ExecutionError, "non-negative integer"),  # was numpy's TypeError
        ({"seed": "x"}, ExecutionError, "non-negative integer"),
        ({"hits": math.nan}, FtpinError, "hits"),  # was a ValueError converting NaN
        ({"hits": 0}, FtpinError, "hits"),  # was accepted: no samples at all
        ({"hits": -1}, FtpinError, "hits"),
        ({"resolution": 1e308}, ResolutionError, "coarser than the diameter"),  # OverflowError
        ({"resolution": 7.0}, ResolutionError, r"2 x 3 m"),  # one cell would hold all of W
        ({"resolution": True}, ResolutionError, "number of metres"),  # was a 1 m grid
    ],
)
def test_bad_seed_hits_and_resolution(
    planar: ftpin.Arm, kwargs: dict, error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        failure_tolerant_workspace(planar, **{"resolution": 0.3, "method": "sampled", **kwargs})


def test_the_coarsest_resolution_accepted_is_the_reach_diameter(planar: ftpin.Arm) -> None:
    # the planar 3R reaches 3 m: a 6 m cell is accepted, and W is the cells around the base
    ftw = failure_tolerant_workspace(planar, resolution=6.0, progress=False)
    assert ftw.grid.resolution == 6.0 and ftw.w.any()


@pytest.mark.parametrize("arm", ["planar3r", None, 5])
def test_the_arm_must_be_an_arm(arm: object) -> None:
    # a robot name or None used to escape as AttributeError ('str' has no 'default_task')
    with pytest.raises(FtpinError, match=r"the arm must be an ftpin\.Arm"):
        failure_tolerant_workspace(arm, resolution=0.3)  # type: ignore[arg-type]


def test_an_arm_whose_reach_overflows_is_refused() -> None:
    # a link of 1e200 m: the reach bound is inf, which reached TaskGrid.around
    from ftpin.robots import planar_3r_urdf

    urdf = planar_3r_urdf().replace('<origin xyz="1.0 0 0"/>', '<origin xyz="1e200 0 0"/>', 1)
    arm = ftpin.Arm.from_urdf(urdf, tip="tool")
    with pytest.raises(FtpinError, match="reach of 'planar3r' overflows float64"):
        failure_tolerant_workspace(arm, resolution=0.5, task="vx,vy")


def _one_cell_ftw() -> FailureTolerantWorkspace:
    """A 3-D result whose FTW is one cell high in W, where three fixed z-slices miss it."""
    g = TaskGrid((0, 1, 2), (0.0, 0.0, 0.0), 0.1, (12, 12, 12))
    w = np.zeros(g.shape, dtype=bool)
    w[2:10, 2:10, 1:11] = True
    ftw = np.zeros(g.shape, dtype=bool)
    ftw[5, 6, 9] = True  # the old slices were the lowest, the middle and 3/4 up: 1, 6, 8
    lim = JointLimits(("j1",), (-1.0,), (1.0,), (True,))
    flat = {("j1",): (w & ~ftw).reshape(-1) | ftw.reshape(-1)}
    return FailureTolerantWorkspace(
        "toy", ("vx", "vy", "vz"), g, "sampled", 1, lim, lim, w.reshape(-1), flat,
        ftw.reshape(-1),
    )  # fmt: skip


def test_a_3d_plot_shows_every_ftw_cell(tmp_path: Path) -> None:
    """The 3-D PNG draws projections, so the FTW's one cell shows in the FTW colour (the
    slices of before showed none of it)."""
    import matplotlib.image

    r = _one_cell_ftw()
    r.plot(tmp_path / "ftw.png")
    img = matplotlib.image.imread(tmp_path / "ftw.png")[..., :3]
    green = np.all(np.abs(img - np.array([0x2E, 0x8B, 0x57]) / 255) < 0.02, axis=-1)
    assert green.sum() > 3 * 100  # about 25 x 25 pixels in each of the three projections


def test_a_small_share_is_not_rounded_to_zero() -> None:
    assert percent(0.0016) == "0.16 %" and percent(0.327) == "33 %" and percent(0.0) == "0 %"
    assert percent(1e-6) == "< 0.01 %" and percent(1.0) == "100 %"
    r = _one_cell_ftw()
    assert r.share == pytest.approx(1 / 640)
    assert "(0.16 % of W;" in r.summary()


def test_a_sampled_ftw_made_of_band_cells_is_said_to_be_maybe_empty(planar: ftpin.Arm) -> None:
    """Full-circle limits leave the equal-link 3R no FTW (docs/theory.md §7.2: joint 2 locked
    at 0 and at π leaves disjoint sets): the sampled method finds none either. A sampled FTW
    made only of boundary cells (one cell) is said, in the text and the JSON, to be possibly
    empty."""
    exact = failure_tolerant_workspace(planar, resolution=0.1, progress=False)
    assert exact.ftw_measure == 0.0 and not exact.empty_within_band
    none = failure_tolerant_workspace(planar, resolution=0.1, method="sampled", progress=False)
    assert none.ftw_measure == 0.0 and not none.empty_within_band
    r = _one_cell_ftw()
    assert r.ftw.any() and not np.any(r.ftw & ~r.grid.boundary(r.ftw))  # all band cells
    assert r.empty_within_band and r.to_dict()["empty_within_band"] is True
    assert "empty within the boundary band" in r.summary()
    inside = failure_tolerant_workspace(planar, PLANAR_LIMITS, resolution=0.05, method="sampled",
                                        progress=False)  # fmt: skip
    assert inside.ftw_measure > 0 and not inside.empty_within_band


def test_progress_never_goes_back_when_rounds_are_added(planar: ftpin.Arm) -> None:
    """The sampled method adds rounds of samples while it runs (its total grows): the share
    reported never decreases (it went 45 % -> 37 % on the bar), and the run ends at 100 %."""
    seen: list = []
    failure_tolerant_workspace(
        planar, PLANAR_LIMITS, resolution=0.1, method="sampled", progress=seen.append
    )
    totals = [p.total for p in seen]
    assert len(set(totals)) > 2  # rounds were added as the run went
    fractions = [p.fraction for p in seen if p.fraction is not None]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    assert seen[-1].unit == "sample" and seen[-1].done == seen[-1].total
