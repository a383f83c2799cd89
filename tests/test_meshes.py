"""Safe mesh resolution: package://, file://, relative and absolute paths; traversal, symlink
escapes and foreign schemes refused."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from ftpin.errors import FtpinError, UrdfError
from ftpin.io.urdf.check import read_urdf
from ftpin.io.urdf.meshes import (
    MeshResolution,
    check_mesh,
    check_meshes,
    resolve_mesh,
    safe_package_dirs_for,
    sanitize_mesh_paths,
)
from ftpin.robots import example_robots_dir


def robots_dir() -> Path:
    return example_robots_dir()


TRIANGLE_STL = """solid a
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 1 0
 endloop
endfacet
endsolid a
"""


@pytest.fixture
def layout(tmp_path: Path) -> dict[str, Path]:
    """share/pkg/{package.xml, urdf/arm.urdf, meshes/a.stl}, and a secret outside share."""
    share = tmp_path / "share"
    pkg = share / "pkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "package.xml").write_text("<package/>")
    (pkg / "meshes" / "a.stl").write_text(TRIANGLE_STL)
    (pkg / "urdf" / "arm.urdf").write_text("<robot/>")
    (pkg / "urdf" / "local.stl").write_text("solid local")
    (share / "other").mkdir()
    (share / "other" / "b.stl").write_text("solid b")
    secret = tmp_path / "secret.stl"
    secret.write_text("SECRET")
    return {"share": share, "pkg": pkg, "urdf_dir": pkg / "urdf", "secret": secret}


def check(uri: str, layout: dict[str, Path], *, urdf_dir: bool = True) -> MeshResolution:
    return check_mesh(
        uri, urdf_dir=layout["urdf_dir"] if urdf_dir else None, package_dirs=[layout["share"]]
    )


def test_good_package_uri(layout: dict[str, Path]) -> None:
    result = check("package://pkg/meshes/a.stl", layout)
    assert result.ok and result.status == "ok" and result.refused_reason is None
    assert result.path == (layout["pkg"] / "meshes" / "a.stl").resolve()
    assert result.path.read_text() == TRIANGLE_STL


def test_package_dir_may_be_the_package_itself(layout: dict[str, Path]) -> None:
    result = check_mesh("package://pkg/meshes/a.stl", urdf_dir=None, package_dirs=[layout["pkg"]])
    assert result.ok and result.path == (layout["pkg"] / "meshes" / "a.stl").resolve()


@pytest.mark.parametrize(
    "uri",
    [
        "package://pkg/../other/b.stl",  # into a sibling package
        "package://pkg/../../secret.stl",  # out of share
        "package://pkg/meshes/../../../secret.stl",
        "package://pkg/%2e%2e/%2e%2e/secret.stl",  # percent-encoded traversal
    ],
)
def test_package_traversal_is_refused(uri: str, layout: dict[str, Path]) -> None:
    result = check(uri, layout)
    assert not result.ok and result.path is None and result.status == "unsafe"
    assert "outside package 'pkg'" in (result.refused_reason or "")
    with pytest.raises(UrdfError, match="outside package 'pkg'") as err:
        resolve_mesh(uri, urdf_dir=layout["urdf_dir"], package_dirs=[layout["share"]])
    assert err.value.element == f"mesh {uri!r}"


def test_symlink_escaping_the_package_is_refused(layout: dict[str, Path]) -> None:
    link = layout["pkg"] / "meshes" / "evil.stl"
    link.symlink_to(layout["secret"])
    result = check("package://pkg/meshes/evil.stl", layout)
    assert result.status == "unsafe"
    assert str(layout["secret"].resolve()) in (result.refused_reason or "")
    # a symlinked folder is followed as well
    (layout["pkg"] / "meshes" / "outside").symlink_to(layout["secret"].parent)
    assert check("package://pkg/meshes/outside/secret.stl", layout).status == "unsafe"
    # relative path from the URDF folder through a symlink
    (layout["urdf_dir"] / "x.stl").symlink_to(layout["secret"])
    assert check("x.stl", layout).status == "unsafe"


def test_symlink_inside_the_package_is_fine(layout: dict[str, Path]) -> None:
    (layout["pkg"] / "meshes" / "alias.stl").symlink_to(layout["pkg"] / "meshes" / "a.stl")
    result = check("package://pkg/meshes/alias.stl", layout)
    assert result.ok and result.path == (layout["pkg"] / "meshes" / "a.stl").resolve()


@pytest.mark.parametrize(
    "uri",
    [
        "http://example.com/a.stl",
        "https://example.com/a.stl",
        "ftp://h/a.stl",
        "data:model/stl;base64,AAAA",
        "model://pkg/a.stl",
    ],
)
def test_other_schemes_are_refused(uri: str, layout: dict[str, Path]) -> None:
    result = check(uri, layout)
    assert result.status == "unsupported" and result.path is None
    assert "only package://, file:// and local paths" in (result.refused_reason or "")
    with pytest.raises(UrdfError, match="scheme"):
        resolve_mesh(uri, urdf_dir=layout["urdf_dir"], package_dirs=[])


def test_missing_files(layout: dict[str, Path]) -> None:
    assert check("package://pkg/meshes/none.stl", layout).status == "missing"
    result = check("package://nopkg/a.stl", layout)
    assert result.status == "missing" and "package 'nopkg' not found" in (
        result.refused_reason or ""
    )
    assert check("none.stl", layout).status == "missing"
    no_dirs = check_mesh("package://pkg/meshes/a.stl", urdf_dir=None, package_dirs=[])
    assert no_dirs.status == "missing" and "no package dirs" in (no_dirs.refused_reason or "")
    with pytest.raises(UrdfError, match="no such file"):
        resolve_mesh("package://pkg/meshes/none.stl", urdf_dir=None, package_dirs=[layout["share"]])
    # a folder is not a mesh
    assert check("package://pkg/meshes", layout).status == "missing"


def test_file_uris_and_absolute_paths(layout: dict[str, Path]) -> None:
    inside = (layout["pkg"] / "meshes" / "a.stl").resolve()
    assert check(f"file://{inside}", layout).path == inside
    assert check(str(inside), layout).path == inside
    assert check(f"file://localhost{inside}", layout).ok
    secret = layout["secret"]
    assert check(f"file://{secret}", layout).status == "unsafe"
    assert check(str(secret), layout).status == "unsafe"
    assert check("/etc/passwd", layout).status == "unsafe"
    assert check(f"file://otherhost{inside}", layout).status == "unsupported"


def test_relative_paths(layout: dict[str, Path]) -> None:
    assert check("local.stl", layout).path == (layout["urdf_dir"] / "local.stl").resolve()
    assert check("./local.stl", layout).ok
    escaped = check("../meshes/a.stl", layout)  # leaves the URDF's folder tree
    assert escaped.status == "unsafe" and "outside the URDF's folder" in (
        escaped.refused_reason or ""
    )
    string_urdf = check("local.stl", layout, urdf_dir=False)
    assert string_urdf.status == "missing" and "given as a string" in (
        string_urdf.refused_reason or ""
    )


def test_malformed_uris(layout: dict[str, Path]) -> None:
    for uri in (
        "",
        "   ",
        "package:///meshes/a.stl",
        "package://pkg",
        "package://../x",
        "a\x00b.stl",
    ):
        result = check(uri, layout)
        assert result.status == "unsupported" and result.path is None, uri
    with pytest.raises(UrdfError, match="empty mesh filename"):
        resolve_mesh("", urdf_dir=None)


@pytest.mark.parametrize(
    "uri", ["package://pkg/" + "m" * 9_000_000 + ".stl", "/" + "a/" * 3_000 + "x.stl"]
)
def test_overlong_mesh_filename_gives_a_short_reason(uri: str, layout: dict[str, Path]) -> None:
    result = check(uri, layout)
    assert result.status == "unsupported" and result.path is None
    reason = result.refused_reason or ""
    assert f"is {len(uri)} characters long" in reason and len(reason) < 300
    with pytest.raises(UrdfError, match="at most 4096 characters"):
        resolve_mesh(uri, urdf_dir=None)


def test_safe_package_dirs_for(layout: dict[str, Path], tmp_path: Path) -> None:
    urdf = layout["urdf_dir"] / "arm.urdf"
    assert safe_package_dirs_for(urdf) == (layout["share"].resolve(),)
    lone = tmp_path / "lone"
    lone.mkdir()
    assert safe_package_dirs_for(lone / "x.urdf") == ()


def test_example_robot_data_panda_meshes() -> None:
    urdf = robots_dir() / "panda_description/urdf/panda.urdf"
    dirs = safe_package_dirs_for(urdf)
    assert dirs == (robots_dir().parent.parent.resolve(),)
    _, info = read_urdf(urdf)
    uris = [m for link in info.links.values() for m in link.meshes]
    results = check_meshes(uris, urdf_dir=urdf.parent, package_dirs=dirs)
    assert list(results) == list(dict.fromkeys(uris)) and len(results) >= 15
    for uri, result in results.items():
        assert result.ok, result
        rel = uri.removeprefix("package://example-robot-data/")
        assert result.path == (robots_dir().parent / rel).resolve()
        assert os.path.getsize(result.path) > 0
    one = resolve_mesh(uris[0], urdf_dir=urdf.parent, package_dirs=dirs)
    assert one.suffix in (".dae", ".stl")


def test_sanitized_panda_builds_the_same_geometry_without_package_dirs() -> None:
    import pinocchio as pin

    urdf = robots_dir() / "panda_description/urdf/panda.urdf"
    xml, _ = read_urdf(urdf)
    dirs = safe_package_dirs_for(urdf)
    clean, refused = sanitize_mesh_paths(xml, urdf_dir=urdf.parent, package_dirs=dirs)
    assert refused == ()
    model = pin.buildModelFromXML(xml)
    for kind in (pin.GeometryType.VISUAL, pin.GeometryType.COLLISION):
        original = pin.buildGeomFromUrdfString(
            model, xml, kind, package_dirs=[str(d) for d in dirs]
        )
        rewritten = pin.buildGeomFromUrdfString(model, clean, kind)
        assert rewritten.ngeoms == original.ngeoms > 0
        for a, b in zip(original.geometryObjects, rewritten.geometryObjects, strict=True):
            if a.meshPath.startswith("/"):
                assert Path(a.meshPath).resolve() == Path(b.meshPath)
            else:  # primitives (e.g. "BOX")
                assert a.meshPath == b.meshPath
            assert a.parentJoint == b.parentJoint


def test_sanitize_drops_refused_meshes(layout: dict[str, Path]) -> None:
    import pinocchio as pin

    xml = "\n".join(
        [
            '<robot name="r">',
            '<link name="a"><visual><geometry><mesh filename="package://pkg/meshes/a.stl"/>',
            "</geometry></visual>",
            '<visual><geometry><mesh filename="package://pkg/../../secret.stl"/></geometry></visual>',
            '<collision><geometry><mesh filename="http://evil/x.stl"/></geometry></collision>',
            '<visual><geometry><box size="1 1 1"/></geometry></visual></link>',
            "</robot>",
        ]
    )
    clean, refused = sanitize_mesh_paths(
        xml, urdf_dir=layout["urdf_dir"], package_dirs=[layout["share"]]
    )
    assert [r.status for r in refused] == ["unsafe", "unsupported"]
    assert "secret" not in clean and "http" not in clean
    assert str((layout["pkg"] / "meshes" / "a.stl").resolve()) in clean
    model = pin.buildModelFromXML(clean)
    visuals = pin.buildGeomFromUrdfString(model, clean, pin.GeometryType.VISUAL)
    collisions = pin.buildGeomFromUrdfString(model, clean, pin.GeometryType.COLLISION)
    assert (visuals.ngeoms, collisions.ngeoms) == (2, 0)


def test_sanitize_keeps_only_the_kinds_asked_for(layout: dict[str, Path]) -> None:
    import pinocchio as pin

    xml = "\n".join(
        [
            '<robot name="r">',
            '<link name="a"><visual><geometry><mesh filename="package://pkg/../../secret.stl"/>',
            "</geometry></visual>",
            '<collision><geometry><mesh filename="http://evil/x.stl"/></geometry></collision>',
            '<collision><geometry><box size="1 1 1"/></geometry></collision>',
            '<visual><geometry><box size="1 1 1"/></geometry></visual></link>',
            "</robot>",
        ]
    )
    clean, refused = sanitize_mesh_paths(
        xml, urdf_dir=layout["urdf_dir"], package_dirs=[layout["share"]], kinds=("visual",)
    )
    assert [r.status for r in refused] == ["unsafe"]  # the collision is dropped unreported
    assert "secret" not in clean and "http" not in clean and "<collision" not in clean
    model = pin.buildModelFromXML(clean)
    visuals = pin.buildGeomFromUrdfString(model, clean, pin.GeometryType.VISUAL)
    collisions = pin.buildGeomFromUrdfString(model, clean, pin.GeometryType.COLLISION)
    assert (visuals.ngeoms, collisions.ngeoms) == (1, 0)
    for bad in ("visual", ("visual", "inertial")):
        with pytest.raises(FtpinError, match="kinds"):
            sanitize_mesh_paths(xml, urdf_dir=None, kinds=bad)


def test_a_mesh_that_is_a_folder_or_a_fifo_is_not_called_missing(layout: dict[str, Path]) -> None:
    # both were reported as "no such file"
    (layout["pkg"] / "meshes" / "folder.stl").mkdir()
    os.mkfifo(layout["pkg"] / "meshes" / "pipe.stl")
    for name in ("folder.stl", "pipe.stl"):
        result = check(f"package://pkg/meshes/{name}", layout)
        assert result.status == "missing" and "not a regular file" in (result.refused_reason or "")
    result = check("package://pkg/meshes/none.stl", layout)
    assert "no such file" in (result.refused_reason or "")
