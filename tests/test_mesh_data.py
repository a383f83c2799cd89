"""Tests of ftpin.io.urdf.mesh_data: which mesh files a viewer may read and embed.

The refusals are checked against the folder layout itself (which file lies in which
package), the compaction of Collada numbers against the numbers as written.
"""

from __future__ import annotations

import re
import struct
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from viz_helpers import chain_urdf, drawn_with_warnings, visual_count, write_chain

from ftpin.arm import Arm
from ftpin.io.urdf.mesh_data import (
    compact_collada,
    drop_oversized_meshes,
    drop_unreadable_meshes,
    read_mesh_file,
)
from ftpin.io.urdf.meshes import own_package_roots, sanitize_mesh_paths

_TRI = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0)


def _stl(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"\0" * 80 + struct.pack("<I", 1) + _TRI)
    return path


def _workspace(tmp_path: Path) -> tuple[Path, Path, Path]:
    """ws/mypkg (a ROS package holding the URDF and its mesh), ws/other (another folder)."""
    ws = tmp_path / "ws"
    pkg = ws / "mypkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "package.xml").write_text("<package><name>mypkg</name></package>")
    inside = _stl(pkg / "meshes" / "part.stl")
    outside = _stl(ws / "other" / "secret.stl")
    return pkg, inside, outside


@pytest.mark.parametrize("form", ["absolute", "file"])
def test_absolute_mesh_beside_the_package_is_left_out_with_a_warning(
    tmp_path: Path, form: str
) -> None:
    pkg, inside, outside = _workspace(tmp_path)
    uri = str(outside) if form == "absolute" else outside.as_uri()
    urdf = pkg / "urdf" / "chain.urdf"
    urdf.write_text(chain_urdf(mesh=uri))
    arm = Arm.from_urdf(urdf, tip="tool")
    assert pkg.parent.resolve() in [p.resolve() for p in arm.package_dirs]  # ws is a root
    scene, messages = drawn_with_warnings(arm)
    assert any("secret.stl" in m and "own package" in m for m in messages), messages
    assert visual_count(scene) == 9  # base + 8 links

    # control: the same URDF naming a mesh inside its own package draws it
    urdf.write_text(chain_urdf(mesh=str(inside) if form == "absolute" else inside.as_uri()))
    scene, messages = drawn_with_warnings(Arm.from_urdf(urdf, tip="tool"))
    assert not messages
    assert visual_count(scene) == 10


def test_own_package_roots_are_the_urdf_folder_and_its_package(tmp_path: Path) -> None:
    pkg, _, _ = _workspace(tmp_path)
    roots = own_package_roots(pkg / "urdf", [pkg.parent, pkg / "urdf"])
    assert roots == [(pkg / "urdf").resolve(), pkg.resolve()]  # not ws, which holds others
    assert own_package_roots(None, [pkg]) == [pkg.resolve()]  # a package given as such
    assert own_package_roots(None, [pkg.parent]) == []


def test_package_meshes_are_confined_to_their_package_not_to_the_urdfs(tmp_path: Path) -> None:
    pkg, _, outside = _workspace(tmp_path)
    xml = chain_urdf(mesh="package://other/secret.stl")  # another package, named as such
    out, refused = sanitize_mesh_paths(xml, urdf_dir=pkg / "urdf", package_dirs=[pkg.parent])
    assert refused == () and str(outside.resolve()) in out
    xml = chain_urdf(mesh=str(outside))  # the same file named by its absolute path
    out, refused = sanitize_mesh_paths(xml, urdf_dir=pkg / "urdf", package_dirs=[pkg.parent])
    assert len(refused) == 1 and "own package" in (refused[0].refused_reason or "")
    out, refused = sanitize_mesh_paths(xml, urdf_dir=None, package_dirs=[])
    assert len(refused) == 1 and str(outside) in (refused[0].refused_reason or "")
    assert "secret.stl" not in out and out.count("<cylinder") == 8


def test_unreadable_and_oversized_meshes_are_dropped_with_one_message_each(
    tmp_path: Path,
) -> None:
    good = _stl(tmp_path / "good.stl")
    bad = tmp_path / "bad.stl"
    bad.write_bytes(b"not a mesh")
    for path, kept in ((good, True), (bad, False)):
        xml = chain_urdf(mesh=str(path))
        twice = xml.replace(
            "</robot>",
            f'<link name="again"><visual><geometry><mesh filename="{path}"/></geometry>'
            "</visual></link></robot>",
        )
        out, problems = drop_unreadable_meshes(twice)
        assert (str(path) in out) is kept and out.count("<cylinder") == 8
        assert problems == ([] if kept else [f"mesh left out: {bad} could not be read as a mesh"])
        out, problems = drop_oversized_meshes(twice)  # both files are small
        assert problems == [] and out.count(str(path)) == 2
    missing = chain_urdf(mesh=str(tmp_path / "missing.stl"))
    assert drop_oversized_meshes(missing)[1] == []  # left to the reader


def test_compact_collada_keeps_five_significant_digits() -> None:
    rng = np.random.default_rng(0)
    values = rng.normal(scale=0.2, size=300)
    body = " ".join(repr(float(v)) for v in values)
    text = (
        '<COLLADA><float_array id="p" count="300">' + body + "</float_array>"
        "<p>1 2 3</p><float_array id='bad'>not numbers</float_array></COLLADA>"
    )
    short = compact_collada(text)
    found = re.search(r'<float_array id="p" count="300">([^<]*)</float_array>', short)
    assert found is not None
    back = np.array([float(v) for v in found.group(1).split()])
    np.testing.assert_allclose(back, values, rtol=5e-5)  # 5 significant digits
    assert "<p>1 2 3</p>" in short and "not numbers" in short  # the rest as written
    assert len(short) < 0.75 * len(text)


def test_read_mesh_file_refuses_other_formats(tmp_path: Path) -> None:
    from ftpin.errors import FtpinError

    (tmp_path / "x.ply").write_text("ply")
    with pytest.raises(FtpinError, match=r"x\.ply.*STL, OBJ, DAE"):
        read_mesh_file(tmp_path / "x.ply", [tmp_path])
    stl = _stl(tmp_path / "y.stl")
    assert read_mesh_file(stl, [tmp_path]).data == stl.read_bytes()


def test_dae_textures_inside_the_allowed_folders_only(tmp_path: Path) -> None:
    import base64

    from ftpin.io.urdf.mesh_data import BLANK_PNG, dae_resources

    root = tmp_path / "robot"
    (root / "meshes").mkdir(parents=True)
    png = b"\x89PNG\r\n\x1a\n inside"
    (root / "meshes" / "tex.png").write_bytes(png)
    (root / "meshes" / "photo.jpg").write_bytes(b"\xff\xd8\xff\xe0 jpeg")
    (root / "notes.txt").write_text("private notes")  # inside, but not an image
    (root / "meshes" / "fake.png").write_text("private notes")  # named like one
    (tmp_path / "secret.png").write_bytes(b"\x89PNG\r\n\x1a\n secret")
    (root / "meshes" / "link.png").symlink_to(tmp_path / "secret.png")
    refs = ["tex.png", "photo.jpg", "../notes.txt", "fake.png", "../../secret.png", "link.png"]
    refs += [str(tmp_path / "secret.png"), "http://evil/x.png", "#image-id"]
    text = "".join(f"<init_from> {r} </init_from>" for r in refs)
    out = dae_resources(root / "meshes" / "part.dae", text, [root.resolve()])
    assert out == {
        "tex.png": "data:image/png;base64," + base64.b64encode(png).decode(),
        "photo.jpg": "data:image/jpeg;base64,"
        + base64.b64encode(b"\xff\xd8\xff\xe0 jpeg").decode(),
        "../notes.txt": BLANK_PNG,
        "fake.png": BLANK_PNG,
        "../../secret.png": BLANK_PNG,
        "link.png": BLANK_PNG,
        str(tmp_path / "secret.png"): BLANK_PNG,
        "http://evil/x.png": BLANK_PNG,
    }


def test_oversized_mesh_is_left_out_before_it_is_read(tmp_path: Path) -> None:
    from ftpin.limits import MAX_MESH_BYTES

    big = tmp_path / "big.stl"
    with big.open("wb") as fh:  # sparse: costs no disk
        fh.truncate(MAX_MESH_BYTES + 1)
    arm = Arm.from_urdf(write_chain(tmp_path, mesh="big.stl"), tip="tool")
    scene, messages = drawn_with_warnings(arm)
    assert any("big.stl" in m and "MAX_MESH_BYTES" in m for m in messages), messages
    assert visual_count(scene) == 9
    # control: one byte under the limit it reaches the reader (which finds no triangles)
    with big.open("r+b") as fh:
        fh.truncate(MAX_MESH_BYTES)
    _, messages = drawn_with_warnings(arm)
    assert not any("MAX_MESH_BYTES" in m for m in messages)


def test_collada_textures_come_from_its_own_package_only(tmp_path: Path) -> None:
    import base64

    from ftpin.io.urdf.mesh_data import BLANK_PNG

    share = tmp_path / "share"
    png = b"\x89PNG\r\n\x1a\n own"
    for name in ("pkg_a", "pkg_b", "pkg_c"):
        (share / name / "meshes").mkdir(parents=True)
        (share / name / "package.xml").write_text(f"<package><name>{name}</name></package>")
    (share / "pkg_a" / "meshes" / "tex.png").write_bytes(png)
    (share / "pkg_b" / "meshes" / "tex.png").write_bytes(b"\x89PNG\r\n\x1a\n other")
    dae = share / "pkg_a" / "meshes" / "part.dae"
    dae.write_text(
        "<COLLADA><init_from>tex.png</init_from>"
        "<init_from>../../pkg_b/meshes/tex.png</init_from></COLLADA>"
    )
    urdf_roots = own_package_roots(share / "pkg_c" / "urdf", [share])  # the URDF is in pkg_c
    mesh = read_mesh_file(dae, urdf_roots, [share])
    assert mesh.resources == {
        "tex.png": "data:image/png;base64," + base64.b64encode(png).decode(),
        "../../pkg_b/meshes/tex.png": BLANK_PNG,  # beside the package: not carried away
    }
    # without a trusted limit the Collada file's package is not added either
    assert read_mesh_file(dae, urdf_roots, []).resources["tex.png"] == BLANK_PNG
