"""A saved workspace read back (ftpin/workspace/stored.py): the grids, limits and tolerant
sets are the arrays the file holds (files written here with ``np.savez``, not by ftpin), the
cell centres are origin + (i + 1/2) h, and a bad file is refused naming the file and key."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import ftpin
import ftpin.limits as limits
from ftpin.errors import FtpinError
from ftpin.limits import LimitError
from ftpin.workspace import WorkspaceFileError, failure_tolerant_workspace, load_workspace
from ftpin.workspace.grid import TaskGrid

JOINTS = np.array(["joint1", "joint2", "joint3"])


def _arrays() -> dict[str, np.ndarray]:
    """A valid 4 x 5 planar workspace of the planar 3R (joint names joint1..joint3)."""
    rng = np.random.default_rng(2)
    w = rng.random((4, 5)) < 0.7
    ftw = w & (rng.random((4, 5)) < 0.5)
    tolerant = {j: w & (rng.random((4, 5)) < 0.6) for j in ("joint1", "joint2", "joint3")}
    tolerant["joint3"] = tolerant["joint2"].copy()  # a tie: the worst is the first name
    return {
        "w": w,
        "ftw": ftw,
        "origin": np.array([-0.5, -0.25]),
        "resolution": np.array(0.1),
        "axes": np.array(["vx", "vy"]),
        "joint_names": JOINTS,
        "artificial_lower": np.array([-0.38, -1.8, -1.83]),
        "artificial_upper": np.array([0.38, 1.35, -1.16]),
        "plane_point": np.array([0.0, 0.0, 0.3]),
        **{f"tolerant__{j}": t for j, t in tolerant.items()},
        "tolerant__joint1__joint3": tolerant["joint1"] & tolerant["joint3"],
    }


def _write(path: Path, **arrays: object) -> Path:
    np.savez(path, **arrays)
    return path


@pytest.fixture
def npz(tmp_path: Path) -> Path:
    return _write(tmp_path / "ws.npz", **_arrays())


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A file ftpin wrote: the planar 3R's FTW at 10 cm within artificial limits."""
    limits = {"joint1": (-0.38, 0.38), "joint2": (-1.8, 1.35), "joint3": (-1.83, -1.16)}
    arm = ftpin.Arm.from_example("planar3r")
    path = tmp_path_factory.mktemp("ws") / "ftw.npz"
    failure_tolerant_workspace(arm, limits, resolution=0.1, progress=False).save_npz(path)
    return path


def test_the_arrays_of_the_file_come_back(npz):
    raw = _arrays()
    ws = load_workspace(npz)
    assert ws.grid == TaskGrid((0, 1), (-0.5, -0.25), 0.1, (4, 5))
    np.testing.assert_array_equal(ws.w, raw["w"].reshape(-1))
    np.testing.assert_array_equal(ws.ftw, raw["ftw"].reshape(-1))
    assert ws.joint_names == tuple(JOINTS)
    assert ws.lower == (-0.38, -1.8, -1.83) and ws.upper == (0.38, 1.35, -1.16)
    assert ws.plane_point == (0.0, 0.0, 0.3)
    assert set(ws.tolerant) == {("joint1",), ("joint2",), ("joint3",), ("joint1", "joint3")}
    for joints, cells in ws.tolerant.items():
        np.testing.assert_array_equal(cells, raw["tolerant__" + "__".join(joints)].reshape(-1))
    counts = {j: int(raw[f"tolerant__{j}"].sum()) for j in JOINTS}
    fewest = min(counts.values())
    assert ws.worst_failure == (sorted(j for j, c in counts.items() if c == fewest)[0],)


def test_world_points_are_the_cell_centres_in_the_plane(npz):
    ws = load_workspace(npz)
    cells = ws.ftw
    got = ws.world_points(cells)
    rows, cols = np.nonzero(_arrays()["ftw"])  # C order: the flat index is row * 5 + col
    expected = [
        [-0.5 + (i + 0.5) * 0.1, -0.25 + (j + 0.5) * 0.1, 0.3]
        for i, j in zip(rows, cols, strict=True)
    ]
    assert got.shape == (int(cells.sum()), 3)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15)


def test_plane_point_defaults_to_the_world_origin(tmp_path):
    arrays = {k: v for k, v in _arrays().items() if k != "plane_point"}
    assert load_workspace(_write(tmp_path / "no_plane.npz", **arrays)).plane_point == (0, 0, 0)


def test_check_arm_takes_the_same_joints_and_refuses_others(npz):
    ws = load_workspace(npz)
    ws.check_arm(ftpin.Arm.from_example("planar3r"))
    with pytest.raises(WorkspaceFileError) as err:
        ws.check_arm(ftpin.Arm.from_example("panda"), "ws.npz")
    assert err.value.key == "joint_names" and err.value.path == "ws.npz"
    assert "joint1, joint2, joint3" in str(err.value) and "panda_joint1" in str(err.value)


@pytest.mark.parametrize("source", ["npz", "saved"])
def test_bad_files_are_refused_naming_the_file_and_key(source, request, tmp_path):
    npz = request.getfixturevalue(source)
    good = dict(np.load(npz))
    cases = {
        "w": {**good, "w": good["w"].astype(float)},
        "ftw": {**good, "ftw": good["ftw"][:-1]},
        "resolution": {**good, "resolution": np.array(-0.1)},
        "axes": {**good, "axes": np.array(["vx", "wz"])},
        "origin": {k: v for k, v in good.items() if k != "origin"},
    }
    for key, arrays in cases.items():
        path = _write(tmp_path / f"bad_{key}.npz", **arrays)
        with pytest.raises(WorkspaceFileError, match=f"key '{key}'") as err:
            load_workspace(path)
        assert err.value.key == key and "bad_" in str(err.value)
    pickled = _write(tmp_path / "pickled.npz", **{**good, "joint_names": np.array([{}], object)})
    with pytest.raises(WorkspaceFileError, match="pickles are never loaded"):
        load_workspace(pickled)
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"PK\x03\x04" + bytes(range(256)) * 4)
    with pytest.raises(WorkspaceFileError, match=r"junk\.npz"):
        load_workspace(junk)
    with pytest.raises(WorkspaceFileError, match="joint_names"):
        load_workspace(npz).check_arm(ftpin.Arm.from_example("panda"))


@pytest.mark.parametrize(
    ("change", "key", "fragment"),
    [
        ({"origin": np.array([0.0, math.nan])}, "origin", "must be finite"),
        ({"origin": np.array([0.0, 0.0, 0.0])}, "origin", "shape (2,)"),
        ({"w": np.zeros((4,), bool)}, "w", "2-D or 3-D grid"),
        ({"axes": np.array(["vx", "vx"])}, "axes", "2 distinct task rows of vx, vy, vz"),
        ({"joint_names": np.array([1, 2, 3])}, "joint_names", "1-D array of names"),
        ({"artificial_upper": np.array([0.38, -2.0, -1.16])}, "artificial_upper", "below"),
        ({"tolerant__joint9": np.ones((4, 5), bool)}, "tolerant__joint9", "not the file's"),
        ({"tolerant__joint1": np.ones((5, 4), bool)}, "tolerant__joint1", "but the grid 'w'"),
    ],
)
def test_inconsistent_arrays_name_the_key(tmp_path, change, key, fragment):
    path = _write(tmp_path / "bad.npz", **{**_arrays(), **change})
    with pytest.raises(WorkspaceFileError) as err:
        load_workspace(path)
    assert err.value.key == key
    assert str(err.value).startswith(f"workspace file {path} (key {key!r}): ")
    assert fragment in str(err.value)


def test_missing_and_non_regular_files_are_refused(tmp_path):
    for path in (tmp_path / "absent.npz", tmp_path):
        with pytest.raises(WorkspaceFileError) as err:
            load_workspace(path)
        assert err.value.key == "" and str(path) in str(err.value)
        assert isinstance(err.value, FtpinError)


def test_files_and_arrays_over_their_bounds_are_refused(npz, monkeypatch):
    monkeypatch.setattr(limits, "MAX_WORKSPACE_FILE_BYTES", npz.stat().st_size - 1)
    with pytest.raises(LimitError, match="MAX_WORKSPACE_FILE_BYTES"):
        load_workspace(npz)
    monkeypatch.undo()
    monkeypatch.setattr(limits, "MAX_WORKSPACE_CELLS", 19)  # the 4 x 5 grids have 20 cells
    with pytest.raises(LimitError, match="MAX_WORKSPACE_CELLS"):
        load_workspace(npz)
    monkeypatch.undo()
    monkeypatch.setattr(limits, "MAX_WORKSPACE_BYTES", 60)  # w (20 B) + ftw (20 B) + origin
    with pytest.raises(LimitError, match="MAX_WORKSPACE_BYTES"):
        load_workspace(npz)


def test_a_pickled_member_is_refused_once_not_rewrapped(npz, tmp_path):
    path = _write(tmp_path / "p.npz", **{**_arrays(), "joint_names": np.array([{}], object)})
    with pytest.raises(WorkspaceFileError) as err:
        load_workspace(path)
    assert str(err.value) == (
        f"workspace file {path} (key 'joint_names'): holds Python objects "
        "(pickles are never loaded)"
    )


@pytest.mark.parametrize("path", [None, 5, b"ftw.npz"])
def test_load_workspace_refuses_a_path_that_is_not_one(path: object) -> None:
    # None and 5 escaped as os.fspath's TypeError
    with pytest.raises(WorkspaceFileError, match=r"workspace path must be a str or os\.PathLike"):
        load_workspace(path)  # type: ignore[arg-type]
