"""Mesh intake for a viewer: which URDF visuals may be read, and their files' contents.

A viewer that exports a self-contained page carries every mesh file it draws away with it,
so it reads only files that stay where the URDF says its robot lives:

* meshes are first resolved with :func:`ftpin.io.urdf.meshes.sanitize_mesh_paths`
  (``package://`` inside the named package, relative paths inside the URDF's folder, an
  absolute path or ``file://`` URI inside the URDF's own package or folder -- not merely
  somewhere below a package's parent folder (:func:`ftpin.io.urdf.meshes.own_package_roots`)
  -- other schemes refused);
* a mesh file over :data:`ftpin.limits.MAX_MESH_BYTES` is left out before any reader sees it
  (:func:`drop_oversized_meshes`), and one Pinocchio (assimp) cannot read is left out too
  (:func:`drop_unreadable_meshes`);
* a Collada file's texture references are embedded only when they are image files inside
  the allowed folders (:func:`dae_resources`); every other reference becomes a blank image.

Every visual left out is reported in one message naming the mesh; nothing here raises for a
bad mesh.
"""

from __future__ import annotations

import base64
import functools
import mimetypes
import os
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pinocchio as pin

from ftpin.io.urdf.meshes import (
    allowed_roots,
    drop_meshes,
    is_inside,
    own_package_roots,
    real_path,
    resolve_inside,
    sanitize_mesh_paths,
)
from ftpin.io.xml import parse_xml_safely
from ftpin.limits import MAX_MESH_BYTES, limit_error

__all__ = [
    "BLANK_PNG",
    "COLLADA_DIGITS",
    "MESH_KINDS",
    "MeshFile",
    "VisualGeometry",
    "compact_collada",
    "dae_resources",
    "drop_oversized_meshes",
    "drop_unreadable_meshes",
    "is_image",
    "load_visual_geometry",
    "loads_as_mesh",
    "own_package_roots",
    "read_mesh_file",
]

BLANK_PNG = (
    "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42"
    "mP8/5+hHgAHggJ/PchI7wAAAABJRU5ErkJggg=="
)
"""A 1 x 1 PNG as a data URI: what a refused texture reference is replaced by."""

_IMAGE_SIGNATURES = (
    b"\x89PNG\r\n\x1a\n",
    b"\xff\xd8\xff",  # JPEG
    b"GIF87a",
    b"GIF89a",
    b"BM",
    b"II*\x00",  # TIFF
    b"MM\x00*",
)


def is_image(path: Path) -> bool:
    """Whether the file starts like a PNG, JPEG, GIF, BMP, TIFF or WebP image."""
    try:
        with path.open("rb") as fh:
            head = fh.read(12)
    except OSError:
        return False
    return head.startswith(_IMAGE_SIGNATURES) or (head[:4] == b"RIFF" and head[8:12] == b"WEBP")


def dae_resources(path: Path, text: str, roots: Sequence[Path]) -> dict[str, str]:
    """Texture images of a Collada file as data URIs.

    Only image files (by name and by content) inside ``roots`` are embedded, symlinks
    followed; every other ``<init_from>`` reference maps to :data:`BLANK_PNG`, so the page
    cannot carry any other file away.

    Args:
        path: The ``.dae`` file (relative references are relative to its folder).
        text: Its contents.
        roots: The allowed folders (e.g. :func:`ftpin.io.urdf.meshes.allowed_roots`).

    Returns:
        ``{reference as written: data URI}``; fragment references (``#id``) are skipped.
    """
    out: dict[str, str] = {}
    for ref in re.findall(r"<init_from>\s*([^<\s]+)\s*</init_from>", text):
        if ref.startswith("#"):
            continue
        image = Path(ref) if Path(ref).is_absolute() else path.parent / ref
        found = resolve_inside(ref, image, roots, "the allowed folders").path
        mime = (mimetypes.guess_type(str(found))[0] or "") if found is not None else ""
        if found is not None and mime.startswith("image/") and is_image(found):
            out[ref] = f"data:{mime};base64,{base64.b64encode(found.read_bytes()).decode()}"
        else:
            out[ref] = BLANK_PNG
    return out


COLLADA_DIGITS = 5
"""Significant digits :func:`compact_collada` keeps (3 um on a 0.3 m link)."""

_FLOAT_LIST = re.compile(r"(<float_array\b[^>]*>)([^<]*)(</float_array>)")


def compact_collada(text: str, digits: int = COLLADA_DIGITS) -> str:
    """A Collada document with the numbers of its ``<float_array>`` elements written with
    ``digits`` significant digits (positions, normals, texture coordinates): the same
    shape to the eye, about a fifth smaller after compression. Nothing else changes."""

    def short(match: re.Match[str]) -> str:
        try:
            values = " ".join(f"{float(v):.{digits}g}" for v in match.group(2).split())
        except ValueError:  # not a list of numbers: keep it as written
            return match.group(0)
        return match.group(1) + values + match.group(3)

    return _FLOAT_LIST.sub(short, text)


def loads_as_mesh(path: str) -> bool:
    """Whether Pinocchio (assimp) can load the mesh file ``path`` on its own."""
    from lxml import etree

    robot = etree.Element("robot", name="probe")
    link = etree.SubElement(robot, "link", name="probe")
    geometry = etree.SubElement(etree.SubElement(link, "visual"), "geometry")
    etree.SubElement(geometry, "mesh", filename=path)
    xml = etree.tostring(robot, encoding="unicode")
    try:
        pin.buildGeomFromUrdfString(pin.buildModelFromXML(xml), xml, pin.GeometryType.VISUAL)
    except Exception:  # assimp's failures come as generic errors
        return False
    return True


def drop_unreadable_meshes(xml: str) -> tuple[str, list[str]]:
    """Remove the ``<visual>`` elements whose (checked, absolute) mesh file does not load.

    Returns:
        ``(new_xml, problems)``: one message per unreadable mesh file.
    """
    loads = functools.cache(loads_as_mesh)  # once per file

    def unreadable(path: str) -> str | None:
        return None if loads(path) else f"mesh left out: {path} could not be read as a mesh"

    return _drop_visuals(xml, unreadable)


def drop_oversized_meshes(xml: str) -> tuple[str, list[str]]:
    """Remove the ``<visual>`` elements whose (checked, absolute) mesh file is larger than
    :data:`ftpin.limits.MAX_MESH_BYTES`, before any mesh reader sees it.

    Returns:
        ``(new_xml, problems)``: one message per oversized mesh file, naming the limit.
    """

    def oversized(path: str) -> str | None:
        try:
            size = os.stat(path).st_size
        except OSError:
            return None  # missing files are reported by the reader
        if size <= MAX_MESH_BYTES:
            return None
        err = limit_error(f"mesh file {path}", size, "MAX_MESH_BYTES", unit="bytes")
        return f"mesh left out: {err}"

    return _drop_visuals(xml, oversized)


def _drop_visuals(xml: str, problem: Callable[[str], str | None]) -> tuple[str, list[str]]:
    """Remove each ``<visual>`` with a mesh whose ``filename`` has a problem.

    Args:
        xml: URDF text.
        problem: The message for a mesh ``filename`` that must be left out, else ``None``.

    Returns:
        ``(new_xml, problems)``: the messages, each once, in the order met.
    """
    from lxml import etree

    root = parse_xml_safely(xml)
    problems = drop_meshes(root, ("visual",), lambda mesh: problem(mesh.get("filename") or ""))
    return etree.tostring(root, encoding="unicode"), list(dict.fromkeys(problems))


@dataclass(frozen=True)
class VisualGeometry:
    """The visual geometry of a URDF, with the problems met while reading it.

    Attributes:
        model: Pinocchio's visual geometry model, or ``None`` when nothing could be loaded.
        problems: One message per visual left out (refused, missing or unreadable mesh).
        roots: The URDF's own folders (:func:`own_package_roots`): texture files may be
            embedded from these and from the package a Collada file lies in.
        limit: Every folder a mesh may be resolved in
            (:func:`ftpin.io.urdf.meshes.allowed_roots`).
    """

    model: pin.GeometryModel | None
    problems: tuple[str, ...]
    roots: tuple[Path, ...]
    limit: tuple[Path, ...]


def load_visual_geometry(
    model: pin.Model,
    xml: str,
    *,
    urdf_dir: Path | None,
    package_dirs: Sequence[Path] = (),
    source: str = "<string>",
) -> VisualGeometry:
    """Load a URDF's ``<visual>`` geometry for ``model`` from checked mesh files only.

    Args:
        model: The kinematic model the geometry attaches to (built from ``xml``).
        xml: The URDF document (already checked).
        urdf_dir: Folder of the URDF file, or ``None`` for a URDF given as a string.
        package_dirs: Folders holding packages.
        source: Name of the URDF in messages.

    Returns:
        The :class:`VisualGeometry`; a mesh that is refused, missing or unreadable is left
        out and named in ``problems``.
    """
    xml, refused = sanitize_mesh_paths(
        xml, urdf_dir=urdf_dir, package_dirs=package_dirs, source=source, kinds=("visual",)
    )
    problems = list(dict.fromkeys(f"mesh left out: {r.refused_reason}" for r in refused))
    xml, oversized = drop_oversized_meshes(xml)
    problems += oversized
    roots = tuple(own_package_roots(urdf_dir, package_dirs))
    limit = tuple(allowed_roots(urdf_dir, package_dirs))
    try:
        gm = pin.buildGeomFromUrdfString(model, xml, pin.GeometryType.VISUAL)
    except Exception:  # pinocchio reports mesh trouble as a generic error: find the culprits
        xml, unreadable = drop_unreadable_meshes(xml)
        problems.extend(unreadable)
        try:
            gm = pin.buildGeomFromUrdfString(model, xml, pin.GeometryType.VISUAL)
        except Exception as exc:
            return VisualGeometry(
                None, (*problems, f"visual geometry could not be loaded: {exc}"), roots, limit
            )
    return VisualGeometry(gm, tuple(problems), roots, limit)


MESH_KINDS: tuple[str, ...] = ("stl", "obj", "dae")


@dataclass(frozen=True)
class MeshFile:
    """The contents of one mesh file, ready to embed.

    Attributes:
        path: The file (checked, symlinks followed).
        kind: ``"stl"``, ``"obj"`` or ``"dae"`` (by suffix).
        data: The file's bytes.
        resources: For Collada: its texture references as data URIs (:func:`dae_resources`).
    """

    path: Path
    kind: str
    data: bytes
    resources: Mapping[str, str] = field(default_factory=dict)

    @property
    def text(self) -> str:
        """The contents as text (OBJ and DAE are text formats)."""
        return self.data.decode("utf-8", errors="replace")


def read_mesh_file(path: Path, roots: Sequence[Path], limit: Sequence[Path] = ()) -> MeshFile:
    """Read a mesh file that :func:`load_visual_geometry` accepted.

    A Collada file's textures are embedded from ``roots`` and from the package the file
    itself lies in (the nearest folder above it holding a ``package.xml``, when that lies
    inside one of ``limit``).

    Raises:
        FtpinError: The file's suffix is not ``.stl``, ``.obj`` or ``.dae``.
    """
    from ftpin.errors import FtpinError

    kind = path.suffix.lower().lstrip(".")
    if kind not in MESH_KINDS:
        raise FtpinError(f"mesh {path}: format {path.suffix!r} is not supported (STL, OBJ, DAE)")
    data = path.read_bytes()
    if kind != "dae":
        return MeshFile(path, kind, data)
    real = real_path(path)
    own = next((p for p in real.parents if (p / "package.xml").is_file()), None)
    trusted = own is not None and any(is_inside(own, r) for r in limit)
    tex_roots = [*roots, *([own] if trusted and own is not None else [])]
    text = data.decode("utf-8", errors="replace")
    return MeshFile(path, kind, data, dae_resources(path, text, tex_roots))
