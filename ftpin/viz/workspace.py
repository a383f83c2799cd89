"""The failure-tolerant workspace drawn around the arm of a :class:`FailureScene`.

:func:`draw_workspace` adds, from a workspace file read by
:func:`ftpin.workspace.load_workspace` (docs/theory.md §7):

* W, the pre-failure workspace, as a faint point cloud (one point per cell centre);
* the FTW as solid cubes, one per cell (squares in the plane for a 2-D task);
* optionally the cells tolerant to the worst single failure, as a red point cloud;
* the artificial limits on the joints: for a revolute joint a flat wedge about its axis
  spanning [lower, upper], fixed to the parent link (the link points into the wedge as long
  as the joint keeps its limits); for a prismatic joint a bar along the axis spanning the
  travel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import meshcat.geometry as mg
import numpy as np
from numpy.typing import NDArray

from ftpin import limits as ftpin_limits
from ftpin.dh import trans_z
from ftpin.errors import FtpinError
from ftpin.viz import geometry as geo
from ftpin.viz.scene import ROOT, FailureScene, node_name
from ftpin.workspace import StoredWorkspace

__all__ = ["WorkspaceColours", "cell_cubes", "draw_workspace", "limit_wedge"]

FloatArray = NDArray[np.float64]

WORKSPACE_NODE = f"{ROOT}/workspace"
"""MeshCat path of the workspace's point clouds and cubes."""


@dataclass(frozen=True)
class WorkspaceColours:
    """Colours (``0xRRGGBB``) of the workspace layer.

    Attributes:
        w: W's points: pale blue.
        ftw: The FTW's cubes: green.
        tolerant: Cells tolerant to the worst single failure: red.
        limits: The artificial-limit wedges: cyan.
    """

    w: int = 0x9ECAE1
    ftw: int = 0x2E8B57
    tolerant: int = 0xD62020
    limits: int = 0x17BECF


def cell_cubes(centres: FloatArray, edge: float, flat_axis: int | None = None) -> geo.TriMesh:
    """One axis-aligned cube of edge ``edge`` [m] about each centre (M, 3); with
    ``flat_axis``, squares (boxes 1/10 as thick along that world axis) for a 2-D grid."""
    size = np.full(3, float(edge))
    if flat_axis is not None:
        size[flat_axis] = 0.1 * edge
    unit = geo.box(size)
    m = len(centres)
    verts = (centres[:, None, :] + unit.vertices[None, :, :]).reshape(-1, 3)
    faces = (unit.faces[None, :, :] + 8 * np.arange(m)[:, None, None]).reshape(-1, 3)
    return geo.TriMesh(verts, faces.astype(np.intp))


def limit_wedge(
    lower: float, upper: float, inner: float, outer: float, *, segments_per_turn: int = 96
) -> geo.TriMesh:
    """A flat annular sector in the xy-plane from angle ``lower`` to ``upper`` [rad] about
    +z, radii ``inner`` to ``outer`` [m]; both sides face out (drawn from above and below)."""
    span = float(min(upper - lower, 2 * math.pi))
    k = max(2, math.ceil(segments_per_turn * span / (2 * math.pi)))
    a = lower + np.linspace(0.0, span, k + 1)
    ring = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1)
    verts = np.vstack([inner * ring, outer * ring])
    i = np.arange(k)
    top = np.concatenate(
        [np.stack([i, i + 1, k + 1 + i], 1), np.stack([i + 1, k + 2 + i, k + 1 + i], 1)]
    )
    faces = np.vstack([top, top[:, ::-1]])
    return geo.TriMesh(verts, faces.astype(np.intp))


def _points_object(points: FloatArray, colour: int, size: float) -> Any:
    rgb = np.array(geo.Palette.rgb(colour), dtype=np.float32) / 255.0
    colours = np.tile(rgb[:, None], (1, len(points)))
    return mg.PointCloud(points.T.astype(np.float32), colours, size=size)


def draw_workspace(
    scene: FailureScene,
    workspace: StoredWorkspace,
    *,
    tolerant: bool = False,
    limits: bool = True,
    colours: WorkspaceColours | None = None,
) -> dict[str, int]:
    """Add the workspace layer (see the module docstring) to ``scene``.

    Args:
        scene: The scene of the arm the workspace was computed for.
        workspace: A file read by :func:`ftpin.workspace.load_workspace`.
        tolerant: Also draw the cells tolerant to the worst single failure.
        limits: Draw the artificial limits on the joints.
        colours: The layer's colours.

    Returns:
        Cells drawn: ``{"w": ..., "ftw": ..., "tolerant": ...}``.

    Raises:
        ftpin.WorkspaceFileError: The workspace is for an arm with other joints.
        LimitError: More cells than :data:`ftpin.limits.MAX_VIEW_CELLS` to draw.
        FtpinError: ``scene`` or ``workspace`` of the wrong type.
    """
    if not isinstance(scene, FailureScene) or not isinstance(workspace, StoredWorkspace):
        raise FtpinError(
            f"draw_workspace needs a FailureScene and a StoredWorkspace (from "
            f"ftpin.workspace.load_workspace); got {type(scene).__name__} and "
            f"{type(workspace).__name__}"
        )
    workspace.check_arm(scene.arm)
    c = colours or WorkspaceColours()
    worst = workspace.worst_failure
    shown = {
        "w": int(np.count_nonzero(workspace.w)),
        "ftw": int(np.count_nonzero(workspace.ftw)),
        "tolerant": int(np.count_nonzero(workspace.tolerant[worst])) if tolerant and worst else 0,
    }
    total = sum(shown.values())
    if total > ftpin_limits.MAX_VIEW_CELLS:
        raise ftpin_limits.limit_error(
            "the workspace cells to draw",
            total,
            "MAX_VIEW_CELLS",
            unit="cells",
            hint="compute the workspace at a coarser --resolution",
        )
    g = workspace.grid
    h = g.resolution
    vis = scene.visualizer
    if shown["w"]:
        pts = workspace.world_points(workspace.w)
        vis[f"{WORKSPACE_NODE}/w"].set_object(_points_object(pts, c.w, 0.2 * h))
    if shown["ftw"]:
        flat = None if g.dim == 3 else next(a for a in range(3) if a not in g.axes)
        cubes = cell_cubes(workspace.world_points(workspace.ftw), 0.9 * h, flat)
        material = mg.MeshPhongMaterial(color=c.ftw)
        geometry = mg.TriangularMeshGeometry(cubes.vertices, cubes.faces)
        vis[f"{WORKSPACE_NODE}/ftw"].set_object(geometry, material)
    if shown["tolerant"]:
        pts = workspace.world_points(workspace.tolerant[worst])
        vis[f"{WORKSPACE_NODE}/tolerant"].set_object(_points_object(pts, c.tolerant, 0.3 * h))
    if limits:
        _draw_limits(scene, workspace, c.limits)
    return shown


def _draw_limits(scene: FailureScene, workspace: StoredWorkspace, colour: int) -> None:
    """A wedge (revolute) or bar (prismatic) per joint, on its parent link's node."""
    arm, model = scene.arm, scene.arm.model
    oMi = scene.joint_placements(scene.q)
    ids = [int(model.getJointId(name)) for name in arm.joint_names]
    points = [oMi[j][:3, 3] for j in ids] + [scene.tool_placement(scene.q)[:3, 3]]
    r = scene.marker_radius
    material = mg.MeshPhongMaterial(color=colour, transparent=True, opacity=0.55)
    for i, (name, jid) in enumerate(zip(arm.joint_names, ids, strict=True)):
        F = scene.joint_frame(jid)
        lo, hi = workspace.lower[i], workspace.upper[i]
        if arm.joint_types[i] != "prismatic":
            # the child's direction in the joint frame: to the next point off the axis
            R, p = oMi[jid][:3, :3], oMi[jid][:3, 3]
            phi = 0.0
            for nxt in points[i + 1 :]:
                d = F[:3, :3].T @ (R.T @ (nxt - p))
                if math.hypot(d[0], d[1]) > 1e-6:
                    phi = math.atan2(d[1], d[0])
                    break
            mesh = limit_wedge(phi + lo, phi + hi, 1.3 * r, 2.2 * r)
        else:
            mesh = geo.transform(geo.box((0.25 * r, 0.25 * r, hi - lo)), trans_z(0.5 * (lo + hi)))
        T = model.jointPlacements[jid].homogeneous @ F
        parent = int(model.parents[jid])
        node = scene.visualizer[f"{scene.joint_path(parent)}/limits_{node_name(name)}"]
        node.set_object(mg.TriangularMeshGeometry(mesh.vertices, mesh.faces), material)
        node.set_transform(T)
