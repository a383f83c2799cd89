"""The arm's link geometry as MeshCat objects: primitives, STL/OBJ meshes and Collada files.

The URDF's ``<visual>`` elements are read through :mod:`ftpin.io.urdf.mesh_data` (only
mesh files inside the robot's own package or the URDF's folder; the rest are left out with
a :class:`VizWarning` naming them) and turned into :class:`Visual` records attached to the
joints of ``arm.model``. :func:`visual_object` makes the MeshCat geometry of one record.
Collada (DAE) meshes keep their own materials (MeshCat cannot recolour them, a MeshCat
limitation), so the joint rings are what marks their failures.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from io import BytesIO
from pathlib import Path
from typing import TYPE_CHECKING, Any

import meshcat.geometry as mg
import numpy as np
from numpy.typing import NDArray

from ftpin.dh import trans_z
from ftpin.io.urdf.mesh_data import (
    MESH_KINDS,
    compact_collada,
    load_visual_geometry,
    read_mesh_file,
)
from ftpin.viz import geometry as geo

if TYPE_CHECKING:  # pragma: no cover
    from ftpin.arm import Arm

__all__ = ["ArmVisuals", "Visual", "load_visuals", "rgb_int", "visual_object"]

FloatArray = NDArray[np.float64]


def _floats(values: Iterable[Any]) -> list[float]:
    return [float(v) for v in values]


@dataclass(frozen=True)
class Visual:
    """One visual element of a link.

    Attributes:
        name: Pinocchio's geometry object name.
        joint: Parent joint id in ``arm.model``.
        placement: 4 x 4 placement relative to the joint frame [m].
        kind: ``box``, ``sphere``, ``cylinder``, ``capsule``, ``cone``, ``stl``, ``obj``, ``dae``.
        params: Box sizes, or (radius,), or (radius, length) [m].
        path: The mesh file (checked), or ``None`` for primitives.
        scale: Mesh scale per axis.
        rgba: The URDF colour, 0..1.
        aabb: Corners ``(min, max)`` of its bounding box in its own frame [m].
    """

    name: str
    joint: int
    placement: FloatArray
    kind: str
    params: tuple[float, ...]
    path: Path | None
    scale: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    aabb: tuple[tuple[float, float, float], tuple[float, float, float]] = (
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0),
    )

    def corners(self) -> FloatArray:
        """The 8 corners of :attr:`aabb`, ``(8, 3)``, in the visual's own frame [m]."""
        return geo.box_corners(*self.aabb)

    @property
    def recolourable(self) -> bool:
        """Whether the viewer can give it another colour (all but Collada files)."""
        return self.kind != "dae"


@dataclass(frozen=True)
class ArmVisuals:
    """An arm's visuals with what reading them met.

    Attributes:
        visuals: The records.
        problems: One message per visual left out.
        roots: Folders texture files may be embedded from (the URDF's own package/folder).
        limit: Every folder a mesh may be resolved in.
    """

    visuals: tuple[Visual, ...]
    problems: tuple[str, ...]
    roots: tuple[Path, ...] = ()
    limit: tuple[Path, ...] = ()


def _record(obj: Any, problems: list[str]) -> Visual | None:
    g = obj.geometry
    kind = type(g).__name__
    params: tuple[float, ...] = ()
    path: Path | None = None
    if kind == "Box":
        params, kind = tuple(_floats(2.0 * np.asarray(g.halfSide))), "box"
    elif kind == "Sphere":
        params, kind = (float(g.radius),), "sphere"
    elif kind in ("Cylinder", "Capsule", "Cone"):
        params, kind = (float(g.radius), 2.0 * float(g.halfLength)), kind.lower()
    elif obj.meshPath:
        path = Path(obj.meshPath)
        kind = path.suffix.lower().lstrip(".")
        if kind not in MESH_KINDS:
            problems.append(
                f"{obj.name}: mesh format {path.suffix!r} is not supported (STL, OBJ, DAE)"
            )
            return None
    else:
        problems.append(f"{obj.name}: geometry type {kind} is not supported")
        return None
    return Visual(
        name=obj.name,
        joint=int(obj.parentJoint),
        placement=obj.placement.homogeneous,
        kind=kind,
        params=params,
        path=path,
        scale=tuple(_floats(obj.meshScale)),  # type: ignore[arg-type]
        rgba=tuple(_floats(obj.meshColor)),  # type: ignore[arg-type]
        aabb=_local_box(g),
    )


def _local_box(g: Any) -> tuple[Any, Any]:
    """The geometry's bounding box in its own frame (hpp-fcl's local AABB) [m]."""
    try:
        g.computeLocalAABB()
        box = np.array([g.aabb_local.min_, g.aabb_local.max_], dtype=float)
    except Exception:  # a geometry without a box: a point at its origin
        box = np.zeros((2, 3))
    if not np.all(np.isfinite(box)):
        box = np.zeros((2, 3))
    return tuple(_floats(box[0])), tuple(_floats(box[1]))


def load_visuals(arm: Arm) -> ArmVisuals:
    """The arm's visual geometry, attached to the joints of ``arm.model``.

    Mesh files are read safely (:func:`ftpin.io.urdf.mesh_data.load_visual_geometry`): a
    visual whose mesh is missing, refused (outside its package or the URDF's folder) or
    unreadable is left out and reported.
    """
    urdf_dir = Path(arm.urdf_path).parent if arm.urdf_path is not None else None
    loaded = load_visual_geometry(
        arm.model,
        arm.urdf_xml,
        urdf_dir=urdf_dir,
        package_dirs=arm.package_dirs,
        source=str(arm.urdf_path or "<string>"),
    )
    problems = list(loaded.problems)
    records: list[Visual] = []
    if loaded.model is not None:
        for obj in loaded.model.geometryObjects:
            rec = _record(obj, problems)
            if rec is not None:
                records.append(rec)
    return ArmVisuals(tuple(records), tuple(problems), loaded.roots, loaded.limit)


class _Scaled(mg.Geometry):  # type: ignore[misc]
    """A mesh-file geometry with a (diagonal) scale as intrinsic transform."""

    def __init__(self, inner: Any, scale: Sequence[float]) -> None:
        super().__init__()
        self.inner = inner
        self.uuid = inner.uuid
        self.scale = _floats(scale)

    def intrinsic_transform(self) -> FloatArray:
        return np.diag([*self.scale, 1.0])

    def lower(self, object_data: Any) -> Any:
        return self.inner.lower(object_data)


def rgb_int(rgba: Sequence[float]) -> int:
    """An RGBA colour in 0..1 as ``0xRRGGBB``."""
    r, g, b = (int(np.clip(round(c * 255), 0, 255)) for c in rgba[:3])
    return r << 16 | g << 8 | b


def dae_object(vis: Visual, roots: Sequence[Path], limit: Sequence[Path]) -> dict[str, Any]:
    """The lowered MeshCat object of a Collada visual (its own materials kept)."""
    if vis.path is None:  # pragma: no cover - a DAE record always has its file
        raise ValueError(f"visual {vis.name} has no mesh file")
    mesh = read_mesh_file(vis.path, roots, limit)
    return {
        "metadata": {"version": 4.5, "type": "Object"},
        "geometries": [],
        "materials": [],
        "object": {
            "uuid": str(uuid.uuid1()),
            "type": "_meshfile_object",
            "format": "dae",
            "data": compact_collada(mesh.text),
            "resources": dict(mesh.resources),
            "matrix": _floats(np.diag([*vis.scale, 1.0]).flatten()),
        },
    }


def visual_object(vis: Visual) -> Any:
    """The MeshCat geometry of a primitive, STL or OBJ visual (not Collada: :func:`dae_object`)."""
    if vis.kind == "box":
        return mg.Box(list(vis.params))
    if vis.kind == "sphere":
        return mg.Sphere(vis.params[0])
    if vis.kind in ("cylinder", "capsule", "cone"):
        r, length = vis.params
        if vis.kind == "cylinder":
            mesh = geo.cylinder(r, length)
        elif vis.kind == "capsule":
            mesh = geo.capsule(r, length)
        else:
            mesh = geo.transform(geo.cone(r, length), trans_z(-length / 2))
        return mg.TriangularMeshGeometry(mesh.vertices, mesh.faces)
    if vis.path is None or vis.kind not in ("stl", "obj"):  # pragma: no cover - see _record
        raise ValueError(f"visual {vis.name} of kind {vis.kind} has no drawable geometry")
    data = read_mesh_file(vis.path, ())
    if vis.kind == "stl":
        inner = mg.StlMeshGeometry.from_stream(BytesIO(data.data))
    else:
        inner = mg.MeshGeometry(data.text, "obj")
    return _Scaled(inner, vis.scale)
