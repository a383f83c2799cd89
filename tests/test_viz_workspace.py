"""The workspace layer of a view (ftpin/viz/workspace.py): the cubes and points in the scene
are the cells of the .npz (centres recomputed here from the raw grid) and the wedges span the
artificial limits. Reading the file itself: tests/test_workspace_stored.py."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import ftpin
from ftpin.cli.main import main
from ftpin.limits import LimitError
from ftpin.viz import FailureScene, draw_workspace, find_chromium, screenshot_html
from ftpin.workspace import failure_tolerant_workspace, load_workspace

LIMITS = {"joint1": (-0.38, 0.38), "joint2": (-1.8, 1.35), "joint3": (-1.83, -1.16)}


@pytest.fixture(scope="module")
def planar() -> ftpin.Arm:
    return ftpin.Arm.from_example("planar3r")


@pytest.fixture(scope="module")
def npz(planar: ftpin.Arm, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("ws") / "ftw.npz"
    ftw = failure_tolerant_workspace(planar, LIMITS, resolution=0.1, progress=False)
    assert 0 < ftw.ftw_measure < ftw.w_measure
    ftw.save_npz(path)
    return path


def _positions(scene: FailureScene, suffix: str) -> np.ndarray:
    """Vertex positions (V, 3) of the object the scene sets at a path ending in ``suffix``."""
    (cmd,) = [c for c in scene.commands if c["type"] == "set_object" and c["path"].endswith(suffix)]
    arr = cmd["object"]["geometries"][0]["data"]["attributes"]["position"]
    values = np.frombuffer(arr["array"].data, dtype=np.float32).astype(float)
    return values.reshape(-1, 3) if arr["itemSize"] == 3 else values.reshape(3, -1).T


def _centres(raw: np.lib.npyio.NpzFile, key: str, plane: float = 0.0) -> np.ndarray:
    """Cell centres of ``raw[key]`` in world coordinates, from the grid alone."""
    ijk = np.argwhere(raw[key])
    h = float(raw["resolution"])
    task = raw["origin"] + (ijk + 0.5) * h
    axes = ["vx", "vy", "vz"]
    out = np.full((len(ijk), 3), plane)
    for k, a in enumerate(raw["axes"]):
        out[:, axes.index(str(a))] = task[:, k]
    return out


def _same_points(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    assert a.shape == b.shape
    key = lambda p: np.lexsort(np.round(p / tol).T)  # noqa: E731
    np.testing.assert_allclose(a[key(a)], b[key(b)], atol=tol)


def test_cubes_and_points_are_the_cells_of_the_file(planar, npz):
    raw = np.load(npz)
    plane = float(planar.tip_placement(planar.q_ref).translation[2])
    scene = FailureScene(planar, animate=False)
    counts = draw_workspace(scene, load_workspace(npz), tolerant=True)
    assert counts["ftw"] == int(raw["ftw"].sum()) and counts["w"] == int(raw["w"].sum())
    cubes = _positions(scene, "/workspace/ftw")
    assert len(cubes) == 8 * counts["ftw"]  # 8 corners per cell
    _same_points(cubes.reshape(-1, 8, 3).mean(axis=1), _centres(raw, "ftw", plane), 1e-5)
    _same_points(_positions(scene, "/workspace/w"), _centres(raw, "w", plane), 1e-5)
    worst = min(
        (k for k in raw.files if k.startswith("tolerant__") and k.count("__") == 1),
        key=lambda k: (int(raw[k].sum()), k),
    )
    _same_points(_positions(scene, "/workspace/tolerant"), _centres(raw, worst, plane), 1e-5)
    # cubes of edge 0.9 h (squares, flat along z, in the 2-D case)
    one = cubes[:8]
    assert np.ptp(one, axis=0) == pytest.approx([0.09, 0.09, 0.009], abs=1e-6)


def test_a_three_dimensional_grid_draws_cubes(planar, tmp_path):
    rng = np.random.default_rng(4)
    w = rng.random((4, 5, 6)) < 0.5
    ftw = w & (rng.random(w.shape) < 0.5)
    path = tmp_path / "w3.npz"
    np.savez(
        path,
        w=w,
        ftw=ftw,
        origin=np.array([-0.3, 0.1, 0.2]),
        resolution=np.array(0.05),
        axes=np.array(["vx", "vy", "vz"]),
        joint_names=np.array(planar.joint_names),
        artificial_lower=np.full(3, -1.0),
        artificial_upper=np.full(3, 1.0),
    )
    scene = FailureScene(planar, animate=False)
    counts = draw_workspace(scene, load_workspace(path), limits=False)
    assert counts == {"w": int(w.sum()), "ftw": int(ftw.sum()), "tolerant": 0}
    cubes = _positions(scene, "/workspace/ftw").reshape(-1, 8, 3)
    _same_points(cubes.mean(axis=1), _centres(np.load(path), "ftw"), 1e-5)
    assert np.ptp(cubes[0], axis=0) == pytest.approx([0.045] * 3, abs=1e-6)


def test_wedges_span_the_artificial_limits(planar, npz):
    """Each joint's wedge, on its parent's node, spans upper - lower about the joint axis,
    and contains the direction of the next link exactly when q is within the limits."""
    q = np.array(planar.q_ref)  # (0, 30, -60) deg: joints 1, 2 inside their limits, 3 not
    scene = FailureScene(planar, q, animate=False)
    draw_workspace(scene, load_workspace(npz))
    model, data = planar.model, planar.model.createData()
    pin.forwardKinematics(model, data, planar.to_pinocchio(q))
    names = planar.joint_names
    tool = planar.tip_placement(q).translation
    for i, name in enumerate(names):
        jid = model.getJointId(name)
        path = f"{scene.joint_path(model.parents[jid])}/limits_{name}"
        (T,) = [
            np.array(c["matrix"], dtype=float).reshape(4, 4).T
            for c in scene.commands
            if c["type"] == "set_transform" and c["path"] == f"/meshcat/{path}"
        ]
        world = data.oMi[model.parents[jid]].homogeneous @ T
        v = _positions(scene, f"/limits_{name}")
        angles = np.unwrap(np.sort(np.arctan2(v[:, 1], v[:, 0])))
        lo, hi = LIMITS[name]
        assert angles.max() - angles.min() == pytest.approx(hi - lo, abs=1e-6)
        nxt = data.oMi[model.getJointId(names[i + 1])].translation if i < 2 else tool
        d = np.linalg.solve(world, np.append(nxt, 1.0))[:3]  # the next point, wedge frame
        assert abs(d[2]) < 1e-9  # in the wedge's plane (the axis is the wedge's normal)
        ang = math.atan2(d[1], d[0])
        inside = any(
            angles.min() - 1e-9 <= ang + k * 2 * math.pi <= angles.max() + 1e-9 for k in (-1, 0, 1)
        )
        assert inside == (lo <= q[i] <= hi), name


def test_too_many_cells_to_draw_is_refused(planar, npz, monkeypatch):
    import ftpin.limits

    monkeypatch.setattr(ftpin.limits, "MAX_VIEW_CELLS", 10)
    with pytest.raises(LimitError, match="MAX_VIEW_CELLS"):
        draw_workspace(FailureScene(planar, animate=False), load_workspace(npz))


def test_cli_view_workspace_html_and_refusals(planar, npz, tmp_path, capsys):
    out = tmp_path / "view.html"
    argv = ["view", "planar3r", "--workspace", str(npz), "--no-animation"]
    assert main([*argv, "--html", str(out), "--workspace-tolerant"]) == 0
    text = capsys.readouterr().out
    assert f"({int(np.load(npz)['ftw'].sum())} cubes)" in text and out.stat().st_size > 0
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"\x00" * 100)
    for robot, path, word in (("panda", npz, "joint_names"), ("planar3r", junk, "junk.npz")):
        html = tmp_path / "refused.html"
        assert main(["view", robot, "--workspace", str(path), "--html", str(html)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and word in err and "Traceback" not in err
        assert not html.exists()
    assert main(["view", "planar3r", "--workspace-tolerant", "--html", str(html)]) == 2
    assert "--workspace" in capsys.readouterr().err


@pytest.mark.skipif(find_chromium() is None, reason="Chromium is not installed")
def test_screenshot_shows_the_ftw_green(planar, npz, tmp_path):
    from PIL import Image

    def green(scene: FailureScene, name: str) -> int:
        html = scene.save_html(tmp_path / f"{name}.html", panel="none")
        png = screenshot_html(html, tmp_path / f"{name}.png", width=480, height=360)
        img = np.asarray(Image.open(png).convert("RGB")).astype(int)
        r, g, b = img[..., 0], img[..., 1], img[..., 2]
        return int(np.sum((g - r > 60) & (g - b > 30)))  # the FTW's 0x2E8B57, shaded

    with_ftw = FailureScene(planar, animate=False)
    draw_workspace(with_ftw, load_workspace(npz), limits=False)
    assert green(with_ftw, "ftw") > 500
    assert green(FailureScene(planar, animate=False), "plain") < 50


def test_the_live_viewer_receives_the_workspace(planar, npz):
    """The live path replays all_commands into the server: the workspace layer is in it."""

    class Recorder:
        def __init__(self) -> None:
            self.sent: list[dict] = []

        def send_lowered(self, command: dict) -> None:
            self.sent.append(command)

        def send_commands(self, commands: list[dict]) -> None:
            self.sent.extend(commands)

        def set_panel(self, html: str, target: object) -> None:
            self.panel = html

    scene = FailureScene(planar, animate=False)
    draw_workspace(scene, load_workspace(npz))
    server = Recorder()
    scene.send_to(server)  # type: ignore[arg-type]
    paths = [c["path"] for c in server.sent if c["type"] == "set_object"]
    assert "/meshcat/ftpin/workspace/ftw" in paths and "/meshcat/ftpin/workspace/w" in paths
    assert sum("/limits_" in p for p in paths) == 3


def test_draw_workspace_refuses_arguments_of_the_wrong_type(planar: ftpin.Arm, npz: Path) -> None:
    # None for the scene escaped as AttributeError ('no attribute check_arm')
    scene = FailureScene(planar, [0.1, 0.5, -0.4], animate=False)
    with pytest.raises(ftpin.FtpinError, match="needs a FailureScene and a StoredWorkspace"):
        draw_workspace(None, load_workspace(npz))  # type: ignore[arg-type]
    with pytest.raises(ftpin.FtpinError, match="got FailureScene and str"):
        draw_workspace(scene, str(npz))  # type: ignore[arg-type]
