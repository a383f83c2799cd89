"""The failure-tolerant workspace (ftpin/workspace/ftw.py): its identities, its file, two
failures on a spatial arm, and bad options."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ftpin
from ftpin.dh import DHTable
from ftpin.errors import FailureSetError, FtpinError
from ftpin.io.urdf import from_dh
from ftpin.workspace import failure_tolerant_workspace, load_workspace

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


@pytest.mark.parametrize(
    "which",
    [
        "planar",
        pytest.param(
            "spatial",
            marks=pytest.mark.xfail(
                strict=True,
                reason="the sampled method (ftpin/workspace/sampled.py, symmetry 'rotation', "
                "'radial') leaves out of W cells that about 10 % of uniform samples of A "
                "reach on this 4R at 10 cm; reported for the rewrite of sampled.py",
            ),
        ),
    ],
)
def test_w_holds_the_cell_of_every_configuration_in_the_artificial_box(
    which: str, planar: ftpin.Arm, spatial: ftpin.Arm
) -> None:
    """Brute force: W = x(A), so the tool point of any q in A (Pinocchio's forward
    kinematics, not ftpin's chain) lies in a cell of W, up to boundary cells that the
    method's samples missed."""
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
    Q = np.random.default_rng(5).uniform(lo, hi, (4000, len(lo)))
    P = np.array([arm.tip_placement(q).translation for q in Q])
    idx = r.grid.index(P)
    assert np.all(idx >= 0)
    missed = idx[~r.w[idx]]
    # finite samples can miss cells the set barely touches: a few, each next to W
    assert missed.size <= 0.01 * len(Q), f"{missed.size} of {len(Q)} land outside W"
    grown = r.w.reshape(r.grid.shape).copy()
    for a in range(r.grid.dim):
        for shift in (1, -1):
            grown |= np.roll(r.w.reshape(r.grid.shape), shift, axis=a)
    assert np.all(grown.reshape(-1)[missed])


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
