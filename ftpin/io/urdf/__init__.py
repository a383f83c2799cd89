"""URDF intake (strict checks, safe mesh paths) and emission (DH tables to URDF + SRDF).

Also reachable as ``ftpin.urdf``: ``ftpin.urdf.from_dh(table)``, ``ftpin.urdf.write(table, path)``.
"""

from ftpin.io.urdf.check import check_urdf, read_urdf
from ftpin.io.urdf.dynamics import check_dynamics
from ftpin.io.urdf.emit import (
    DEFAULT_DENSITY,
    from_dh,
    output_paths,
    srdf_from_dh,
    write,
    write_documents,
)
from ftpin.io.urdf.inertia import PlaceholderBody, placeholder_inertia
from ftpin.io.urdf.links import LinkTubes
from ftpin.io.urdf.meshes import MeshResolution, check_mesh, resolve_mesh
from ftpin.io.urdf.model import UrdfInfo, UrdfJoint, UrdfLink

__all__ = [
    "DEFAULT_DENSITY",
    "LinkTubes",
    "MeshResolution",
    "PlaceholderBody",
    "UrdfInfo",
    "UrdfJoint",
    "UrdfLink",
    "check_dynamics",
    "check_mesh",
    "check_urdf",
    "from_dh",
    "output_paths",
    "placeholder_inertia",
    "read_urdf",
    "resolve_mesh",
    "srdf_from_dh",
    "write",
    "write_documents",
]
