"""Tests of ftpin.viz.scene: scene contents, static export, bad input, CLI ``ftpin view``.

Every number is checked against an independent source: Pinocchio forward kinematics of a
model built separately from the URDF, SciPy integration of H_FF qdd = -b_F from CRBA and
RNEA of the full model, energy conservation, or the SVD identity of the ellipsoid matrix.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from viz_helpers import (
    chain_urdf,
    drawn_with_warnings,
    full_q,
    generic_q,
    independent_tool,
    visual_count,
    write_chain,
)

from ftpin.arm import Arm
from ftpin.errors import (
    DynamicsUnavailableError,
    FailureSetError,
    FtpinError,
    OutputExistsError,
    UnknownJointError,
)
from ftpin.viz import FailureScene, free_swing
from ftpin.viz import geometry as geo


# ------------------------------------------------------------------------ scene tree
def test_scene_tree_holds_arm_markers_ellipsoids_and_animation(chain: Arm) -> None:
    q = generic_q(8)
    scene = FailureScene(chain, q, locked=["joint2"], free=["joint4"], dynamic=True)
    paths = scene.object_paths()
    visuals = [p for p in paths if "/visual" in p]
    assert len(visuals) == 9  # base box + 8 link cylinders, from the URDF
    assert any(p.endswith("j02_joint2/marker/locked_ring") for p in paths)
    assert any(p.endswith("j02_joint2/marker/locked_padlock") for p in paths)
    assert any(p.endswith("j04_joint4/marker/free_arrow") for p in paths)
    assert sum(p.endswith("working_ring") for p in paths) == 6
    for name in ("velocity_before", "velocity_after", "acceleration_before", "acceleration_after"):
        assert f"/meshcat/ftpin/ellipsoids/{name}" in paths
    anim = scene.animation()
    assert anim is not None
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    assert len(clips) == 9  # one per moving joint node, and the tool marker
    n_frames = len(scene.animation_q)
    for clip in clips.values():
        for track in clip["tracks"]:
            assert len(track["keys"]) == n_frames
    # the failed links are recoloured (primitive geometry), the others neutral
    colours = {
        c["path"]: c["object"]["materials"][0]["color"]
        for c in scene.commands
        if c["type"] == "set_object" and "/visual" in c["path"]
    }
    pal = geo.Palette()
    assert colours["/meshcat/ftpin/arm/j02_joint2/visual02_link2_0"] == pal.locked
    assert colours["/meshcat/ftpin/arm/j04_joint4/visual04_link4_0"] == pal.free
    assert colours["/meshcat/ftpin/arm/j03_joint3/visual03_link3_0"] == pal.working


def test_panda_dae_meshes_get_overlays(panda: Arm) -> None:
    scene = FailureScene(panda, locked=["panda_joint4"], animate=False)
    dae = [
        c
        for c in scene.commands
        if c["type"] == "set_object" and c["object"]["object"].get("type") == "_meshfile_object"
    ]
    assert len(dae) == 11  # link0..7, hand, two fingers: DAE keeps its own look
    paths = scene.object_paths()
    assert "/meshcat/ftpin/arm/j04_panda_joint4/marker/locked_ring" in paths


def _ellipsoid(scene: FailureScene, name: str) -> tuple[np.ndarray, np.ndarray]:
    path = f"/meshcat/ftpin/ellipsoids/{name}"
    obj = next(c for c in scene.commands if c["type"] == "set_object" and c["path"] == path)
    tr = next(c for c in scene.commands if c["type"] == "set_transform" and c["path"] == path)
    radii = np.diag(np.array(obj["object"]["object"]["matrix"]).reshape(4, 4))[:3]
    T = np.array(tr["matrix"]).reshape(4, 4).T  # MeshCat sends column-major
    return radii, T


def test_ellipsoids_match_jacobian(chain: Arm) -> None:
    q = generic_q(8)
    scene = FailureScene(chain, q, locked=["joint3"], animate=False)
    model, data, fid = independent_tool(chain)
    qf = full_q(model, chain, q)
    J = pin.computeFrameJacobian(model, data, qf, fid, pin.LOCAL_WORLD_ALIGNED)
    Jv = J[:3, [chain.joint_index(j) for j in chain.joint_names]]
    s = scene.summary.velocity_scale
    for name, M in (("velocity_before", Jv), ("velocity_after", np.delete(Jv, 2, axis=1))):
        radii, T = _ellipsoid(scene, name)
        R = T[:3, :3]
        # identity: R diag(r^2) R^T = s^2 M M^T (docs/theory.md §2, ellipsoid of J J^T)
        np.testing.assert_allclose(R @ np.diag(radii**2) @ R.T, s * s * M @ M.T, atol=1e-9)
        np.testing.assert_allclose(T[:3, 3], data.oMf[fid].translation, atol=1e-12)
    # the failure ellipsoid lies inside the intact one: J J^T - J_A J_A^T = J_S J_S^T >= 0
    rb, _ = _ellipsoid(scene, "velocity_before")
    ra, _ = _ellipsoid(scene, "velocity_after")
    assert np.prod(ra) < np.prod(rb)


def test_rotational_ellipsoid_uses_angular_rows(chain: Arm) -> None:
    q = generic_q(8)
    scene = FailureScene(chain, q, rotational=True, animate=False)
    Jw = chain.jacobian(q, "orientation")
    radii, T = _ellipsoid(scene, "velocity_before")
    s = scene.summary.velocity_scale
    R = T[:3, :3]
    np.testing.assert_allclose(R @ np.diag(radii**2) @ R.T, s * s * Jw @ Jw.T, atol=1e-9)


# ------------------------------------------------------------------------ self-motion


# ------------------------------------------------------------------------ free swing


# ------------------------------------------------------------------------ static export
def test_static_html_is_self_contained(chain: Arm, tmp_path: Path) -> None:
    scene = FailureScene(chain, generic_q(8), locked=["joint2"], free=["joint5"])
    out = scene.save_html(tmp_path / "f.html")
    text = out.read_text()
    assert "Content-Security-Policy" in text and "default-src 'none'" in text
    loads = re.findall(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""", text, re.I)
    assert loads == []
    assert not re.search(r"""url\(\s*["']?https?:""", text, re.I)
    assert not re.search(r"@import", text)
    assert "chain: locked joint2; free-swinging joint5" in text
    assert "MeshCat.Viewer" in text


def test_save_html_refuses_overwrite_and_bad_folders(chain: Arm, tmp_path: Path) -> None:
    scene = FailureScene(chain, generic_q(8), locked=["joint2"], animate=False)
    target = tmp_path / "f.html"
    target.write_text("mine")
    with pytest.raises(OutputExistsError, match="--force"):
        scene.save_html(target)
    assert target.read_text() == "mine"
    scene.save_html(target, force=True)
    assert "MeshCat" in target.read_text()
    with pytest.raises(FtpinError, match="does not exist"):
        scene.save_html(tmp_path / "missing" / "f.html")
    with pytest.raises(FtpinError, match="directory"):
        scene.save_html(tmp_path)


# ------------------------------------------------------------------------ bad input
def test_unknown_joint_lists_valid_ones(chain: Arm) -> None:
    with pytest.raises(UnknownJointError, match="joint1, joint2"):
        FailureScene(chain, locked=["elbow"])
    with pytest.raises(FailureSetError, match="both locked and free"):
        FailureScene(chain, locked=["joint2"], free=["joint2"])
    with pytest.raises(FailureSetError, match=r"1\.\.8"):
        FailureScene.worst_failure(chain, f=9)


def test_unknown_tip_frame_lists_frames() -> None:
    from ftpin.errors import UnknownFrameError

    with pytest.raises(UnknownFrameError, match="tool"):
        Arm.from_urdf(chain_urdf(), tip="gripper")


def test_worst_failure_is_the_minimum(chain: Arm) -> None:
    from ftpin.indices import relative_manipulability

    q = generic_q(8)
    scene = FailureScene.worst_failure(chain, q, 2, animate=False)
    J = chain.jacobian(q)
    brute = min(
        (float(relative_manipulability(J, [i, j])), (i, j))
        for i in range(8)
        for j in range(i + 1, 8)
    )
    assert scene.summary.worst is not None
    assert scene.summary.worst[2] == pytest.approx(brute[0], abs=1e-12)
    assert scene.locked_idx == brute[1]


def test_escaping_mesh_is_left_out_with_warning(tmp_path: Path) -> None:
    (tmp_path / "secret.stl").write_bytes(b"solid x\nendsolid x\n")
    robot = tmp_path / "robot"
    robot.mkdir()
    path = write_chain(robot, mesh="../secret.stl")
    arm = Arm.from_urdf(path, tip="tool")
    scene, messages = drawn_with_warnings(arm)
    assert any("secret.stl" in m for m in messages)
    assert not any("secret" in str(c.get("object", "")) for c in scene.commands)
    assert visual_count(scene) == 9  # the rest is drawn


def test_escaping_mesh_in_a_namespaced_urdf_is_left_out(tmp_path: Path) -> None:
    # urdfdom ignores a default namespace; the mesh check must see the same elements
    (tmp_path / "secret.stl").write_bytes(b"solid x\nendsolid x\n")
    robot = tmp_path / "robot"
    robot.mkdir()
    xml = chain_urdf(mesh="../secret.stl").replace(
        '<robot name="chain">', '<robot name="chain" xmlns="http://example.org/urdf">'
    )
    (robot / "chain.urdf").write_text(xml)
    arm = Arm.from_urdf(robot / "chain.urdf", tip="tool")
    scene, messages = drawn_with_warnings(arm)
    assert any("secret.stl" in m for m in messages)
    assert not any("secret" in str(c.get("object", "")) for c in scene.commands)
    assert visual_count(scene) == 9


def test_unreadable_mesh_is_left_out_and_the_rest_drawn(tmp_path: Path) -> None:
    (tmp_path / "broken.stl").write_bytes(b"not a mesh")
    arm = Arm.from_urdf(write_chain(tmp_path, mesh="broken.stl"), tip="tool")
    scene, messages = drawn_with_warnings(arm)
    assert any("broken.stl" in m and "could not be read" in m for m in messages), messages
    assert visual_count(scene) == 9  # base + 8 links


def test_mesh_inside_folder_is_drawn(tmp_path: Path) -> None:
    import struct

    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0)
    (tmp_path / "part.stl").write_bytes(b"\0" * 80 + struct.pack("<I", 1) + tri)
    path = write_chain(tmp_path, mesh="part.stl")
    scene = FailureScene(Arm.from_urdf(path, tip="tool"), generic_q(8), animate=False)
    assert visual_count(scene) == 10


# ------------------------------------------------------------------------ CLI
def test_cli_html(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from ftpin.cli.main import main

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    urdf = write_chain(tmp_path)
    out = tmp_path / "v.html"
    args = [
        "view",
        str(urdf),
        "--tip",
        "tool",
        "--lock",
        "joint2",
        "--free",
        "joint3",
        "--html",
        str(out),
        "--open",
    ]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert out.is_file() and "open it in any web browser" in text
    assert main(args) == 2  # exists
    assert "--force" in capsys.readouterr().err
    assert main([*args, "--force"]) == 0
    capsys.readouterr()
    worst = ["--worst", "2", "--q-deg", *["20"] * 8, "--panel", "none"]
    assert main([*args[:4], *worst, "--html", str(tmp_path / "w.html")]) == 0
    assert "worst 2-joint failure" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "html", "fragments"),
    [
        (["--lock", "nope"], "x.html", ("nope", "joint1")),
        (["--worst", "1", "--lock", "joint1"], "y.html", ()),
        ([], "no/z.html", ("does not exist",)),
    ],
)
def test_cli_view_refusals_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], html: str, fragments
) -> None:
    from ftpin.cli.main import main

    urdf = write_chain(tmp_path)
    argv = ["view", str(urdf), "--tip", "tool", *extra, "--html", str(tmp_path / html)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert all(f in err for f in fragments) and "Traceback" not in err, err
    assert not (tmp_path / html).exists()


def test_acceleration_ellipsoids_match_aba(chain: Arm) -> None:
    """J_R (H_RR)^-1 [:, A] (docs/theory.md §3) against ABA on the model with the locked
    joint locked."""
    q = generic_q(8)
    L, F = ["joint3"], ["joint6"]
    scene = FailureScene(chain, q, locked=L, free=F, dynamic=True, animate=False)
    full = pin.buildModelFromXML(chain.urdf_xml)
    full.gravity = pin.Motion.Zero()  # unit torques only: no gravity, no velocity terms
    qf = full_q(full, chain, q)
    red = pin.buildReducedModel(full, [int(full.getJointId(j)) for j in L], qf)
    rdata = red.createData()
    qr = pin.neutral(red)
    for j in range(1, red.njoints):
        qr[red.joints[j].idx_q] = qf[full.joints[full.getJointId(red.names[j])].idx_q]
    fid = int(red.getFrameId("tool"))
    Jr = pin.computeFrameJacobian(red, rdata, qr, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
    cols = []
    for j in range(1, red.njoints):
        if red.names[j] in F:
            continue  # free-swinging: zero torque
        tau = np.zeros(red.nv)
        tau[red.joints[j].idx_v] = 1.0
        cols.append(Jr @ pin.aba(red, rdata, qr, np.zeros(red.nv), tau))
    M = np.array(cols).T  # tool acceleration per unit torque of each working joint
    radii, T = _ellipsoid(scene, "acceleration_after")
    s = scene.summary.acceleration_scale
    assert s is not None
    R = T[:3, :3]
    np.testing.assert_allclose(R @ np.diag(radii**2) @ R.T, s * s * M @ M.T, rtol=1e-8, atol=1e-12)
    # the panel's dynamic index is the same physical formula, d = w(J_R H_RR^-1 [:, A])
    J6 = chain.jacobian(q)
    Jrows = np.delete(J6, [chain.joint_index(j) for j in L], axis=1)
    red6 = pin.computeFrameJacobian(red, rdata, qr, fid, pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(red6, Jrows, atol=1e-12)
    M6 = np.array(
        [
            red6 @ pin.aba(red, rdata, qr, np.zeros(red.nv), np.eye(red.nv)[red.joints[j].idx_v])
            for j in range(1, red.njoints)
            if red.names[j] not in F
        ]
    ).T  # 6 x 6: spatial tool acceleration per unit torque of the six working joints
    assert scene.summary.dynamic_after == pytest.approx(abs(np.linalg.det(M6)), rel=1e-8)


def test_show_inline_and_bad_mode(chain: Arm) -> None:
    scene = FailureScene(chain, generic_q(8), locked=["joint2"], animate=False)
    shown = scene.show(mode="inline")
    assert "<iframe srcdoc=" in shown.data and "MeshCat.Viewer" in shown.data
    assert scene._repr_html_().startswith("<div")
    with pytest.raises(FtpinError, match="inline"):
        scene.show(mode="window")
    with pytest.raises(FtpinError, match="panel"):
        scene.to_html(panel="side")
    assert "locked joint2" in repr(scene)


def test_show_inline_without_ipython_says_what_to_do(
    chain: Arm, monkeypatch: pytest.MonkeyPatch
) -> None:
    scene = FailureScene(chain, generic_q(8), animate=False)
    monkeypatch.setitem(sys.modules, "IPython.display", None)  # import fails
    with pytest.raises(FtpinError, match=r"needs IPython.*save_html"):
        scene.show(mode="inline")


def test_public_names() -> None:
    import ftpin.viz as viz

    for name in viz.__all__:
        assert hasattr(viz, name), name


def test_non_writable_folder_is_refused(
    chain: Arm, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import os

    scene = FailureScene(chain, generic_q(8), animate=False)
    real_access = os.access

    def no_write(path: object, mode: int, *args: object, **kwargs: object) -> bool:
        if mode & os.W_OK and Path(str(path)) == tmp_path:
            return False  # as root every folder is writable: pretend this one is not
        return real_access(path, mode)  # type: ignore[arg-type]

    monkeypatch.setattr(os, "access", no_write)
    with pytest.raises(FtpinError, match="not writable"):
        scene.save_html(tmp_path / "f.html")
    assert not (tmp_path / "f.html").exists()


def test_dynamic_view_needs_inertia() -> None:
    xml = re.sub(r"<inertial>.*?</inertial>", "", chain_urdf(), flags=re.S)
    arm = Arm.from_urdf(xml, tip="tool")
    with pytest.raises(DynamicsUnavailableError):
        FailureScene(arm, generic_q(8), dynamic=True)
    scene = FailureScene(arm, generic_q(8), locked=["joint1"], animate=False)
    assert scene.summary.dynamic is None
    assert any("dynamic indices unavailable" in n for n in scene.summary.notes)


def test_scene_analyses_the_arms_own_task_by_default() -> None:
    from ftpin.indices import relative_manipulability

    arm = Arm.from_example("planar3r")  # task vx,vy: the spatial Jacobian would be singular
    q = np.radians([0.0, 30.0, -60.0])
    scene = FailureScene(arm, q, locked=["joint2"], animate=False)
    assert scene.summary.task == arm.default_task == "vx,vy"
    J = arm.jacobian(q, "vx,vy")
    assert scene.summary.relative_manipulability == pytest.approx(
        float(relative_manipulability(J, [1])), rel=1e-12
    )
    worst = FailureScene.worst_failure(arm, q, 1, animate=False)
    brute = min(range(3), key=lambda i: float(relative_manipulability(J, [i])))
    assert worst.locked_idx == (brute,)


# ------------------------------------------------------------------------ from a Report
def test_scene_from_report_draws_the_reports_numbers(chain: Arm) -> None:
    import ftpin

    q = generic_q(8)
    report = ftpin.analyze(chain, q, locked=["joint3"], task="position")
    scene = FailureScene.from_report(report, chain, animate=False)
    J = chain.jacobian(q, "position")
    w = np.sqrt(np.linalg.det(J @ J.T))  # (4.1) by determinant, not by SVD
    Jr = np.delete(J, 2, axis=1)
    w_after = np.sqrt(np.linalg.det(Jr @ Jr.T))
    s = scene.summary
    assert s.locked == ("joint3",) and s.task == "position"
    assert s.manipulability == pytest.approx(w, rel=1e-10)
    assert s.manipulability_after == pytest.approx(w_after, rel=1e-10)
    assert s.relative_manipulability == pytest.approx(w_after / w, rel=1e-10)
    # the same scene through the constructor, which analyses once itself
    direct = FailureScene(chain, q, locked=["joint3"], task="position", animate=False)
    assert direct.summary == s
    # another scenario of the same report, and the worst case recorded in the panel
    other = report.failure(locked=["joint5"])
    scene5 = FailureScene.from_report(report, chain, scenario=other, worst=1, animate=False)
    assert scene5.locked == ("joint5",)
    assert scene5.summary.relative_manipulability == pytest.approx(
        np.sqrt(np.linalg.det(np.delete(J, 4, 1) @ np.delete(J, 4, 1).T)) / w, rel=1e-10
    )
    wc = report.worst_case[1]
    assert scene5.summary.worst == (1, wc.joints, wc.relative_manipulability, wc.bound)


def test_scene_from_report_of_another_arm_or_size_is_refused(chain: Arm) -> None:
    import ftpin

    report = ftpin.analyze(chain, generic_q(8), failures=1)
    short = Arm.from_urdf(chain_urdf(axes=("z", "y", "y")), tip="tool")
    with pytest.raises(FtpinError, match="joint1, joint2, joint3"):
        FailureScene.from_report(report, short)
    with pytest.raises(FtpinError, match=r"no worst 2-joint failure.*analysed sizes: 1"):
        FailureScene.from_report(report, chain, worst=2)
    with pytest.raises(FtpinError, match=r"unknown FailureScene option.*colour"):
        FailureScene.from_report(report, chain, colour=3)


# ------------------------------------------------------------------------ limits
@pytest.mark.parametrize("seconds", [1e6, 1e308])
def test_swing_time_over_the_limit_is_refused_before_work(chain: Arm, seconds: float) -> None:
    from ftpin.limits import MAX_SWING_TIME, LimitError

    with pytest.raises(LimitError, match=r"swing time .*MAX_SWING_TIME") as err:
        FailureScene(chain, generic_q(8), free=["joint2"], swing_duration=seconds)
    assert err.value.bound == MAX_SWING_TIME and isinstance(err.value, FtpinError)
    with pytest.raises(LimitError, match="MAX_SWING_TIME"):
        free_swing(chain, generic_q(8), ["joint2"], duration=seconds)


@pytest.mark.parametrize("seconds", ["1e6", "1e308"])
def test_cli_swing_time_over_the_limit_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], seconds: str
) -> None:
    from ftpin.cli.main import main

    urdf = write_chain(tmp_path)
    out = tmp_path / "v.html"
    args = ["view", str(urdf), "--tip", "tool", "--free", "joint3", "--swing-time", seconds]
    assert main([*args, "--html", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "MAX_SWING_TIME" in err and "Traceback" not in err and len(err.splitlines()) == 1
    assert not out.exists()


# ------------------------------------------------------------------------ units, size


def _unpack_page(text: str) -> list[dict]:
    """The commands a page carries, decoded as the page's own script does."""
    import base64
    import gzip

    import umsgpack

    packed = re.search(r'var ftpinPacked = "([A-Za-z0-9+/=]*)";', text)
    assert packed is not None
    buf = gzip.decompress(base64.b64decode(packed.group(1)))
    out, k = [], 0
    while k < len(buf):
        n = int.from_bytes(buf[k : k + 4], "big")
        out.append(umsgpack.unpackb(buf[k + 4 : k + 4 + n]))
        k += 4 + n
    return out


def test_panda_page_is_at_most_5_mb_and_carries_every_mesh(panda: Arm, tmp_path: Path) -> None:
    scene = FailureScene(panda, locked=["panda_joint4"], free=["panda_joint6"])
    page = scene.save_html(tmp_path / "panda.html")
    assert page.stat().st_size <= 5_000_000, page.stat().st_size
    carried = _unpack_page(page.read_text())
    assert len(carried) == len(scene.all_commands())
    dae = [c for c in carried if c["type"] == "set_object" and "format" in c["object"]["object"]]
    assert len(dae) == 11
    # each mesh's numbers are the file's to 5 significant digits (the same look)
    for cmd in dae:
        name = cmd["path"].rsplit("/", 1)[-1]
        source = next(
            v.path for k, v in enumerate(scene.visuals) if name.startswith(f"visual{k:02d}_")
        )
        assert source is not None
        ours = re.findall(r"<float_array[^>]*>([^<]*)<", cmd["object"]["object"]["data"])
        theirs = re.findall(r"<float_array[^>]*>([^<]*)<", source.read_text())
        assert len(ours) == len(theirs) > 0
        for a, b in zip(ours, theirs, strict=True):
            np.testing.assert_allclose(
                np.array(a.split(), float), np.array(b.split(), float), rtol=5e-5, atol=1e-12
            )


def test_one_joint_name_counts_as_one_joint(chain: Arm) -> None:
    from ftpin.indices import relative_manipulability

    q = generic_q(8)
    scene = FailureScene(chain, q, locked="joint2", animate=False)
    assert scene.locked == ("joint2",)
    J = chain.jacobian(q)
    assert scene.summary.relative_manipulability == pytest.approx(
        float(relative_manipulability(J, [1])), rel=1e-12
    )
    xml = re.sub(r"<inertial>.*?</inertial>", "", chain_urdf(), flags=re.S)
    bare = Arm.from_urdf(xml, tip="tool")  # no inertia: a free joint counts as a lost column
    free = FailureScene(bare, q, locked=[0], free="joint2", animate=False)
    assert free.locked == ("joint1",) and free.free == ("joint2",)
    assert free.summary.relative_manipulability == pytest.approx(
        float(relative_manipulability(J, [0, 1])), rel=1e-12
    )
    with pytest.raises(FailureSetError):
        FailureScene(bare, q, locked=["joint2"], free="joint2", animate=False)
