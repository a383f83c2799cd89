"""A failure-tolerant workspace read back from the ``.npz`` file that
:meth:`~ftpin.workspace.FailureTolerantWorkspace.save_npz` writes.

The file is untrusted input: it is read with ``allow_pickle=False`` from a regular file of at
most :data:`ftpin.limits.MAX_WORKSPACE_FILE_BYTES`, every member's ``.npy`` header is read
(and its shape and dtype checked against the bounds of :mod:`ftpin.limits`) before its data,
and a missing or malformed key is an error naming the file and the key.
"""

from __future__ import annotations

import io
import math
import os
import zipfile
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin import limits as ftpin_limits
from ftpin.arm import Arm
from ftpin.io.files import as_path, read_bytes, shown_path
from ftpin.workspace.errors import WorkspaceFileError
from ftpin.workspace.grid import POSITION_ROWS, TaskGrid

__all__ = ["StoredWorkspace", "load_workspace"]

BoolArray = NDArray[np.bool_]
FloatArray = NDArray[np.float64]

_MAX_MEMBERS = 16 + ftpin_limits.MAX_URDF_JOINTS * (ftpin_limits.MAX_URDF_JOINTS + 1) // 2
"""Arrays of one file: the fixed keys and a tolerant set per failure set of f <= 2."""


@dataclass(frozen=True)
class StoredWorkspace:
    """The grids of a saved workspace.

    Attributes:
        grid: The task-space grid.
        w: (size,) cells of W.
        ftw: (size,) cells of the FTW.
        tolerant: Cells tolerant to each failure set (joint names), (size,) each.
        joint_names: The arm's joints, root to tip.
        lower: Artificial lower limits (n,) [rad | m].
        upper: Artificial upper limits (n,) [rad | m].
        plane_point: (3,) a world point of the grid's plane (2-D grids; the arm's base) [m].
        worst_failure: The single-joint failure with the smallest tolerant set.
    """

    grid: TaskGrid
    w: BoolArray
    ftw: BoolArray
    tolerant: dict[tuple[str, ...], BoolArray]
    joint_names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    plane_point: tuple[float, float, float]
    worst_failure: tuple[str, ...]

    def world_points(self, cells: BoolArray) -> FloatArray:
        """World positions (M, 3) [m] of the centres of the given cells (a (size,) mask):
        origin + (i + 1/2) h along each task axis; a 2-D grid lies in its plane."""
        flat = np.flatnonzero(cells)
        out = np.tile(np.asarray(self.plane_point, dtype=float), (flat.size, 1))
        out[:, list(self.grid.axes)] = self.grid.centres(flat)
        return out

    def check_arm(self, arm: Arm, source: str = "the workspace file") -> None:
        """Refuse a file computed for an arm with other joints.

        Raises:
            WorkspaceFileError: The joint names differ (names both lists).
        """
        if tuple(arm.joint_names) != self.joint_names:
            raise WorkspaceFileError(
                f"{source} is for an arm with joints {', '.join(self.joint_names)} (key "
                f"'joint_names'), but {arm.name}'s joints are {', '.join(arm.joint_names)}; "
                "compute the workspace of this arm (ftpin workspace ROBOT --npz FILE)",
                source,
                "joint_names",
            )


def load_workspace(path: str | os.PathLike[str]) -> StoredWorkspace:
    """Read a workspace ``.npz`` file (see the module docstring).

    Raises:
        WorkspaceFileError: Not a regular file, not an ``.npz`` archive, a pickled or
            malformed array, a missing key, or arrays that do not fit each other (names the
            file and the key).
        LimitError: The file or an array over the bounds of :mod:`ftpin.limits`.
    """
    shown = shown_path(
        as_path(path, "workspace", error=lambda m: WorkspaceFileError(m, repr(path), ""))
    )

    def fail(message: str, key: str = "") -> WorkspaceFileError:
        where = f"{shown} (key {key!r})" if key else shown
        return WorkspaceFileError(f"workspace file {where}: {message}", shown, key)

    data = read_bytes(path, "workspace", "MAX_WORKSPACE_FILE_BYTES", error=lambda m: fail(m))
    arrays = _read_arrays(data, fail)
    for key in ("w", "ftw", "origin", "resolution", "axes", "joint_names"):
        if key not in arrays:
            raise fail("missing (a file written by ftpin workspace --npz has it)", key)
    w = _mask(arrays, "w", None, fail)
    ftw = _mask(arrays, "ftw", w.shape, fail)
    dim = w.ndim
    axes = _strings(arrays, "axes", fail)
    if len(axes) != dim or len(set(axes)) != dim or not set(axes) <= set(POSITION_ROWS):
        raise fail(f"must name {dim} distinct task rows of {', '.join(POSITION_ROWS)}", "axes")
    origin = _floats(arrays, "origin", (dim,), fail)
    h = float(_floats(arrays, "resolution", (), fail))
    if not h > 0:
        raise fail(f"must be a positive cell edge [m]; got {h}", "resolution")
    names = _strings(arrays, "joint_names", fail)
    n = len(names)
    lo = _floats(arrays, "artificial_lower", (n,), fail) if n else np.zeros(0)
    hi = _floats(arrays, "artificial_upper", (n,), fail) if n else np.zeros(0)
    if np.any(hi < lo):
        raise fail("artificial_upper is below artificial_lower", "artificial_upper")
    plane = _floats(arrays, "plane_point", (3,), fail) if "plane_point" in arrays else np.zeros(3)
    grid = TaskGrid(
        tuple(POSITION_ROWS.index(a) for a in axes), tuple(map(float, origin)), h, w.shape
    )
    tolerant: dict[tuple[str, ...], BoolArray] = {}
    for key in sorted(k for k in arrays if k.startswith("tolerant__")):
        joints = tuple(key[len("tolerant__") :].split("__"))
        if not set(joints) <= set(names) or not 1 <= len(joints) <= 2:
            raise fail(f"names joints that are not the file's ({', '.join(names)})", key)
        tolerant[joints] = _mask(arrays, key, w.shape, fail).reshape(-1)
    singles = [k for k in tolerant if len(k) == 1]
    worst = min(singles, key=lambda k: (int(np.count_nonzero(tolerant[k])), k)) if singles else ()
    return StoredWorkspace(
        grid,
        w.reshape(-1),
        ftw.reshape(-1),
        tolerant,
        names,
        tuple(map(float, lo)),
        tuple(map(float, hi)),
        (float(plane[0]), float(plane[1]), float(plane[2])),
        worst,
    )


def _read_arrays(data: bytes, fail: Any) -> dict[str, np.ndarray]:
    """Every member of the archive, each header checked before its data is read."""
    try:
        archive = zipfile.ZipFile(io.BytesIO(data))
        members = archive.infolist()
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise fail(f"not an .npz archive ({exc})") from None
    if len(members) > _MAX_MEMBERS:
        raise fail(f"{len(members)} arrays; a workspace file has at most {_MAX_MEMBERS}")
    out: dict[str, np.ndarray] = {}
    total = 0
    for info in members:
        key = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
        try:
            with archive.open(info) as fh:
                version = np.lib.format.read_magic(fh)
                reader = (
                    np.lib.format.read_array_header_1_0
                    if version == (1, 0)
                    else np.lib.format.read_array_header_2_0
                )
                shape, _fortran, dtype = reader(fh, max_header_size=10_000)
            if dtype.hasobject:
                raise fail("holds Python objects (pickles are never loaded)", key)
            cells = math.prod(shape)
            total += cells * dtype.itemsize
            if cells > ftpin_limits.MAX_WORKSPACE_CELLS:
                raise ftpin_limits.limit_error(
                    f"array {key!r} of the workspace file",
                    cells,
                    "MAX_WORKSPACE_CELLS",
                    unit="cells",
                )
            if total > ftpin_limits.MAX_WORKSPACE_BYTES:
                raise ftpin_limits.limit_error(
                    "the arrays of the workspace file, unpacked,",
                    total,
                    "MAX_WORKSPACE_BYTES",
                    unit="B",
                )
            with archive.open(info) as fh:
                out[key] = np.lib.format.read_array(fh, allow_pickle=False)
        except (WorkspaceFileError, ftpin_limits.LimitError):
            raise  # already says what is wrong (both are ValueErrors: not re-wrapped below)
        except (ValueError, OSError, EOFError, zipfile.BadZipFile, RuntimeError) as exc:
            raise fail(f"not a readable .npy array ({str(exc)[:200]})", key) from None
    return out


def _mask(arrays: dict[str, np.ndarray], key: str, shape: Any, fail: Any) -> BoolArray:
    a = arrays[key]
    if a.dtype != np.bool_:
        raise fail(f"must be a boolean grid; got dtype {a.dtype}", key)
    if shape is None and (a.ndim not in (2, 3) or 0 in a.shape):
        raise fail(f"must be a 2-D or 3-D grid of cells; got shape {a.shape}", key)
    if shape is not None and a.shape != shape:
        raise fail(f"has shape {a.shape}, but the grid 'w' has {shape}", key)
    return np.asarray(a)


def _floats(arrays: dict[str, np.ndarray], key: str, shape: Any, fail: Any) -> FloatArray:
    if key not in arrays:
        raise fail("missing (a file written by ftpin workspace --npz has it)", key)
    a = arrays[key]
    if a.dtype.kind not in "iuf" or a.shape != shape:
        raise fail(f"must be real numbers of shape {shape}; got {a.dtype} {a.shape}", key)
    out = np.asarray(a, dtype=float)
    if not np.all(np.isfinite(out)):
        raise fail("must be finite", key)
    return out


def _strings(arrays: dict[str, np.ndarray], key: str, fail: Any) -> tuple[str, ...]:
    a = arrays[key]
    if a.dtype.kind != "U" or a.ndim != 1:
        raise fail(f"must be a 1-D array of names; got {a.dtype} {a.shape}", key)
    return tuple(str(x) for x in a)
