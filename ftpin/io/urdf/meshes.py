"""Safe resolution of URDF mesh URIs to files.

URDFs are untrusted: a mesh ``filename`` can point anywhere (``../../../etc/shadow``,
``file:///home/me/.ssh/id_rsa``, ``http://attacker/x.stl``). ftpin resolves a mesh only when
the file it names lies inside an allowed root, after following symlinks:

* ``package://pkg/rel`` -> ``D/pkg/rel`` for each package dir ``D`` (or ``D/rel`` when ``D`` is
  itself the folder named ``pkg``); the file must stay inside that package root ``D/pkg``;
* ``file:///abs`` and ``/abs`` -> must lie inside the URDF's own folders
  (:func:`own_package_roots`: its folder, the package holding it, a package dir that is itself
  a package), not merely somewhere below a package dir holding other packages;
* a relative path -> ``urdf_dir/rel``, which must stay inside the URDF's folder tree;
* any other scheme (``http``, ``https``, ``ftp``, ``data``, ...) is refused.

:func:`check_mesh` returns a :class:`MeshResolution` (the path, or why it was refused) and never
raises for a bad URI; :func:`resolve_mesh` raises :class:`ftpin.errors.UrdfError` instead.
:func:`sanitize_mesh_paths` rewrites a URDF so that every mesh is an absolute path that passed
these checks and every refused mesh's ``<visual>``/``<collision>`` is removed: hand *that* text
to ``pinocchio.buildGeomFromUrdfString`` (Pinocchio's own ``package_dirs`` lookup does not
check where a path leads) and warn with the refused list.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar
from urllib.parse import unquote, urlsplit

from ftpin.errors import FtpinError, UrdfError
from ftpin.io.files import one_line
from ftpin.io.xml import Element, parse_xml_safely, xml_children

__all__ = [
    "MeshResolution",
    "allowed_roots",
    "check_mesh",
    "check_meshes",
    "drop_meshes",
    "is_inside",
    "own_package_roots",
    "package_dir_list",
    "package_folders",
    "real_path",
    "resolve_inside",
    "resolve_mesh",
    "safe_package_dirs_for",
    "sanitize_mesh_paths",
]


@dataclass(frozen=True)
class MeshResolution:
    """Where a mesh URI leads.

    Attributes:
        uri: The ``filename`` as written in the URDF.
        path: The resolved file (symlinks followed) when ``status == "ok"``, else ``None``.
        status: ``"ok"``; ``"missing"`` (would be allowed, but no such file);
            ``"unsafe"`` (escapes the allowed roots); ``"unsupported"`` (a scheme other than
            ``package://`` and ``file://``, or an unparsable URI).
        refused_reason: Why it was refused (``None`` when ``status == "ok"``).
    """

    uri: str
    path: Path | None
    status: str
    refused_reason: str | None = None

    @property
    def ok(self) -> bool:
        """True when the mesh resolved to an allowed, existing file."""
        return self.status == "ok"


_MAX_URI_CHARS = 4096
_OWN = "the URDF's own package and folder"
T = TypeVar("T")


def _refuse(uri: str, status: str, reason: str) -> MeshResolution:
    return MeshResolution(uri=uri, path=None, status=status, refused_reason=reason)


def real_path(path: Path) -> Path:
    """``path`` with every symbolic link followed."""
    return Path(os.path.realpath(path))


def package_folders(package: str, package_dirs: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """The folders of ROS package ``package`` in ``package_dirs``: ``D/package`` for each
    package dir ``D``, or ``D`` itself when it is the folder named ``package`` (ROS
    ``share/pkg``); those that exist, in order."""
    candidates = [c for d in map(Path, package_dirs) for c in (d / package, d)]
    return [c for c in candidates if c.name == package and c.is_dir()]


def is_inside(path: Path, root: Path) -> bool:
    """Whether ``path`` is ``root`` or lies below it (both resolved)."""
    return path == root or root in path.parents


def allowed_roots(urdf_dir: Path | None, package_dirs: Sequence[Path]) -> list[Path]:
    """The folders a mesh may lie in: the URDF's folder (first) and the package folders,
    symlinks resolved."""
    roots = [real_path(Path(p)) for p in package_dirs]
    if urdf_dir is not None:
        roots.insert(0, real_path(Path(urdf_dir)))
    return roots


def own_package_roots(urdf_dir: Path | None, package_dirs: Sequence[Path]) -> list[Path]:
    """The folders an absolute or ``file://`` mesh path may lie in, symlinks resolved.

    These are: the URDF's folder; the URDF's own package, the nearest folder at or above
    the URDF's folder holding a ``package.xml``; and every package dir that is itself a
    package (holds a ``package.xml``). A package dir that merely holds packages (a ROS
    ``share`` folder) is not one: its other packages are not the URDF's.
    """
    roots: list[Path] = []
    if urdf_dir is not None:
        here = real_path(Path(urdf_dir))
        roots.append(here)
        package = next((p for p in (here, *here.parents) if (p / "package.xml").is_file()), None)
        if package is not None:
            roots.append(package)
    for d in package_dirs:
        real = real_path(Path(d))
        if (real / "package.xml").is_file() and real not in roots:
            roots.append(real)
    return roots


def resolve_inside(uri: str, candidate: Path, roots: Iterable[Path], what: str) -> MeshResolution:
    """Follow symlinks in ``candidate``; accept if inside one of ``roots`` and a file."""
    roots = list(roots)
    real = real_path(candidate)
    if not any(is_inside(real, root) for root in roots):
        shown = ", ".join(str(r) for r in roots) or "(none)"
        return _refuse(
            uri,
            "unsafe",
            f"mesh {uri!r} resolves to {real}, outside {what} ({shown}); meshes must stay "
            "inside their package or the URDF's folder",
        )
    if not real.is_file():
        kind = "not a regular file" if real.exists() else "no such file"  # a folder, a FIFO
        return _refuse(uri, "missing", f"mesh {uri!r}: {kind} {real}")
    return MeshResolution(uri=uri, path=real, status="ok")


def check_mesh(
    uri: str, *, urdf_dir: Path | None, package_dirs: Sequence[Path] = ()
) -> MeshResolution:
    """Resolve a mesh URI safely without raising.

    Args:
        uri: The ``<mesh filename>`` value.
        urdf_dir: Folder of the URDF file (its tree is an allowed root; relative paths are
            relative to it); ``None`` for a URDF given as a string.
        package_dirs: Folders holding packages (``package://pkg/...`` is looked up as
            ``D/pkg/...``); each is also an allowed root for absolute paths.

    Returns:
        The :class:`MeshResolution`.
    """
    if not isinstance(uri, str) or not uri.strip():
        return _refuse(str(uri), "unsupported", "empty mesh filename")
    if len(uri) > _MAX_URI_CHARS:
        return _refuse(
            uri,
            "unsupported",
            f"mesh {one_line(uri, 60)!r} is {len(uri)} characters long; a mesh filename is a "
            f"path or URI of at most {_MAX_URI_CHARS} characters (the system's PATH_MAX)",
        )
    if "\x00" in uri:
        return _refuse(uri, "unsupported", f"mesh {uri!r} contains a NUL character")
    text = uri.strip()
    try:
        parts = urlsplit(text)
    except ValueError as exc:
        return _refuse(uri, "unsupported", f"mesh {uri!r} is not a valid URI: {exc}")
    scheme = parts.scheme.lower()
    package_dirs = [Path(p) for p in package_dirs]

    if scheme == "package":
        package = unquote(parts.netloc)
        rel = unquote(parts.path).lstrip("/")
        if not package or package in (".", "..") or "/" in package or "\\" in package:
            return _refuse(uri, "unsupported", f"mesh {uri!r} has no valid package name")
        if not rel:
            return _refuse(uri, "unsupported", f"mesh {uri!r} names no file in the package")
        if not package_dirs:
            return _refuse(
                uri,
                "missing",
                f"mesh {uri!r}: no package dirs given to look up package {package!r}",
            )
        first: MeshResolution | None = None
        for package_root in package_folders(package, package_dirs):
            result = resolve_inside(
                uri, package_root / rel, [real_path(package_root)], f"package {package!r}"
            )
            if result.ok:
                return result
            if first is None or (first.status == "missing" and result.status == "unsafe"):
                first = result
        if first is not None:
            return first
        shown = ", ".join(str(p) for p in package_dirs)
        return _refuse(uri, "missing", f"mesh {uri!r}: package {package!r} not found in {shown}")

    if scheme not in ("", "file"):
        return _refuse(
            uri,
            "unsupported",
            f"mesh {uri!r} uses the {scheme}:// scheme; only package://, file:// and local "
            "paths are allowed",
        )
    if scheme and parts.netloc not in ("", "localhost"):
        return _refuse(
            uri, "unsupported", f"mesh {uri!r} is on host {parts.netloc!r}; only local files"
        )
    path = Path(unquote(parts.path)) if scheme else Path(text)
    if scheme and not path.is_absolute():
        return _refuse(uri, "unsupported", f"mesh {uri!r}: a file:// URI needs an absolute path")
    if path.is_absolute():
        return resolve_inside(uri, path, own_package_roots(urdf_dir, package_dirs), _OWN)
    if urdf_dir is None:
        return _refuse(
            uri,
            "missing",
            f"mesh {uri!r} is a relative path but the URDF has no folder (it was given as a "
            "string); use package:// or pass the URDF as a file",
        )
    return resolve_inside(
        uri, Path(urdf_dir) / path, [real_path(Path(urdf_dir))], "the URDF's folder"
    )


def resolve_mesh(uri: str, *, urdf_dir: Path | None, package_dirs: Sequence[Path] = ()) -> Path:
    """Resolve a mesh URI to an existing file inside the allowed roots.

    Args:
        uri: The ``<mesh filename>`` value.
        urdf_dir: Folder of the URDF file, or ``None`` for a URDF given as a string.
        package_dirs: Folders holding packages.

    Returns:
        The resolved file path (symlinks followed).

    Raises:
        UrdfError: The mesh is missing, escapes the allowed roots, or uses another scheme;
            ``element`` is ``"mesh '<uri>'"``.
    """
    result = check_mesh(uri, urdf_dir=urdf_dir, package_dirs=package_dirs)
    if result.path is None:
        raise UrdfError(
            result.refused_reason or "mesh refused",
            source=str(urdf_dir) if urdf_dir is not None else "<string>",
            element=f"mesh {uri!r}",
        )
    return result.path


def check_meshes(
    uris: Iterable[str], *, urdf_dir: Path | None, package_dirs: Sequence[Path] = ()
) -> dict[str, MeshResolution]:
    """:func:`check_mesh` for each distinct URI (e.g. every ``UrdfLink.meshes``), in order."""
    out: dict[str, MeshResolution] = {}
    for uri in uris:
        if uri not in out:
            out[uri] = check_mesh(uri, urdf_dir=urdf_dir, package_dirs=package_dirs)
    return out


def package_dir_list(value: object) -> list[Path]:
    """``package_dirs`` as given to :meth:`ftpin.Arm.from_urdf`, checked: a list of folders.

    Raises:
        FtpinError: A single string or path (it would be iterated character by character), not
            a sequence, or an item that is not a ``str`` or ``os.PathLike``.
    """
    if value is None:
        return []
    if isinstance(value, (str, bytes, os.PathLike)) or not isinstance(value, (list, tuple)):
        raise FtpinError(
            f"package_dirs must be a list of folders, e.g. [{value!r:.60}]; got "
            f"{type(value).__name__}"
        )
    bad = [p for p in value if isinstance(p, bytes) or not isinstance(p, (str, os.PathLike))]
    if bad:
        raise FtpinError(f"package_dirs items must be folder paths (str); got {bad[0]!r:.60}")
    return [Path(p) for p in value]


def safe_package_dirs_for(
    urdf_path: str | os.PathLike[str], max_levels: int = 8
) -> tuple[Path, ...]:
    """Package dirs implied by where a URDF file lives (ROS layout).

    Walking up from the URDF's folder, every folder ``P`` holding a ``package.xml`` is a
    package; its parent is returned so that ``package://<P.name>/...`` resolves inside ``P``
    (example-robot-data: ``share/example-robot-data/package.xml`` gives ``share``).

    Args:
        urdf_path: Path of the URDF file.
        max_levels: How many folders up to look.

    Returns:
        The package dirs, nearest first, without duplicates (possibly empty).
    """
    folder = real_path(Path(urdf_path)).parent
    up = (folder, *folder.parents)[:max_levels]
    return tuple(dict.fromkeys(p.parent for p in up if (p / "package.xml").is_file()))


def sanitize_mesh_paths(
    xml: str,
    *,
    urdf_dir: Path | None,
    package_dirs: Sequence[Path] = (),
    source: str = "<string>",
    kinds: Sequence[str] = ("visual", "collision"),
) -> tuple[str, tuple[MeshResolution, ...]]:
    """Rewrite a URDF's mesh filenames to checked absolute paths; drop refused meshes.

    Every ``<link>/<visual|collision>/<geometry>/<mesh filename>`` is resolved with
    :func:`check_mesh`. A resolved mesh's ``filename`` becomes its absolute path (so Pinocchio
    needs no package dirs); a refused mesh's whole ``<visual>``/``<collision>`` element is
    removed. Nothing else changes (kinematics and inertias are untouched).

    Args:
        xml: The URDF document (already checked with :func:`ftpin.io.urdf.check.check_urdf`).
        urdf_dir: Folder of the URDF file, or ``None`` for a URDF given as a string.
        package_dirs: Folders holding packages.
        source: Name used in error messages.
        kinds: The elements to keep, ``"visual"`` and/or ``"collision"``; the others are
            removed unchecked (a viewer passes ``("visual",)``: it loads no collision mesh
            and has no refusal of one to report).

    Returns:
        ``(new_xml, refused)``: the rewritten document and the refused meshes, in document
        order (warn about them).

    Raises:
        UrdfError: ``xml`` is not well-formed (see :func:`parse_xml_safely`).
        FtpinError: ``kinds`` names something other than ``"visual"`` and ``"collision"``.
    """
    from lxml import etree

    unknown = [k for k in kinds if k not in ("visual", "collision")]
    if unknown or isinstance(kinds, str):
        raise FtpinError(f"kinds must be a sequence of 'visual' and/or 'collision'; got {kinds!r}")
    root = parse_xml_safely(xml, source, "URDF")
    other = [k for k in ("visual", "collision") if k not in kinds]
    for link in xml_children(root, "link"):
        for holder in [h for k in other for h in xml_children(link, k)]:
            link.remove(holder)
    resolve = functools.cache(
        lambda uri: check_mesh(uri, urdf_dir=urdf_dir, package_dirs=package_dirs)
    )  # once per URI

    def refused(mesh: Element) -> MeshResolution | None:
        result: MeshResolution = resolve(mesh.get("filename") or "")
        if result.path is None:
            return result
        mesh.set("filename", str(result.path))
        return None

    found = drop_meshes(root, kinds, refused)
    return etree.tostring(root, encoding="unicode"), tuple(found)


def drop_meshes(
    root: Element, kinds: Sequence[str], problem: Callable[[Element], T | None]
) -> list[T]:
    """Remove each ``<visual>``/``<collision>`` (of ``kinds``) of ``root``'s links that has a
    ``<mesh>`` element for which ``problem`` says something; return what it said, in order."""
    found: list[T] = []
    for link in xml_children(root, "link"):
        for holder in [h for k in kinds for h in xml_children(link, k)]:
            for mesh in [
                m for g in xml_children(holder, "geometry") for m in xml_children(g, "mesh")
            ]:
                if (said := problem(mesh)) is not None:
                    found.append(said)
                    link.remove(holder)
                    break
    return found
