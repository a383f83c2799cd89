"""The exported HTML rendered in a real browser (headless Chromium, software WebGL).

The screenshot must not be blank and must show the colours of the marked joints: the locked
joint's red and the free-swinging joint's amber, found by hue (shading changes brightness,
not hue).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from viz_helpers import chain_urdf, generic_q

from ftpin.arm import Arm
from ftpin.viz import FailureScene, find_chromium, screenshot_html

pytestmark = pytest.mark.skipif(
    find_chromium() is None,
    reason="Chromium is not installed (Debian: apt-get install chromium); CI installs it",
)


def _hsv(img: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rgb = img[..., :3].astype(float) / 255.0
    mx, mn = rgb.max(-1), rgb.min(-1)
    delta = mx - mn
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    hue = np.zeros_like(mx)
    nz = delta > 1e-9
    rm = nz & (mx == r)
    gm = nz & (mx == g) & ~rm
    bm = nz & ~rm & ~gm
    hue[rm] = (60 * (g - b)[rm] / delta[rm]) % 360
    hue[gm] = 60 * (b - r)[gm] / delta[gm] + 120
    hue[bm] = 60 * (r - g)[bm] / delta[bm] + 240
    sat = np.where(mx > 0, delta / np.where(mx > 0, mx, 1), 0)
    return hue, sat, mx


def _count_hue(img: np.ndarray, lo: float, hi: float) -> int:
    hue, sat, val = _hsv(img)
    if lo < 0:
        in_range = (hue >= 360 + lo) | (hue <= hi)
    else:
        in_range = (hue >= lo) & (hue <= hi)
    return int(np.sum(in_range & (sat > 0.6) & (val > 0.3)))


def _shoot(
    scene: FailureScene, tmp_path: Path, size: tuple[int, int], name: str = "scene"
) -> np.ndarray:
    from PIL import Image

    html = scene.save_html(tmp_path / f"{name}.html", panel="none")
    png = screenshot_html(html, tmp_path / f"{name}.png", width=size[0], height=size[1])
    return np.asarray(Image.open(png).convert("RGB"))


def test_chain_screenshot_shows_locked_and_free_colours(tmp_path: Path) -> None:
    arm = Arm.from_urdf(chain_urdf(), tip="tool")
    scene = FailureScene(arm, generic_q(8), locked=["joint2"], free=["joint5"], autoplay=False)
    img = _shoot(scene, tmp_path, (640, 480))
    assert img.shape == (480, 640, 3)
    # not blank: many distinct colours and real contrast
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 500
    assert img.std() > 10
    red = _count_hue(img, -12, 12)  # locked: 0xD62020, hue 0
    amber = _count_hue(img, 30, 45)  # free: 0xFFA000, hue 38
    assert red > 150, f"locked-joint red not found ({red} px)"
    assert amber > 150, f"free-joint amber not found ({amber} px)"

    # control: the same arm with no failure shows neither colour
    plain = FailureScene(arm, generic_q(8), animate=False)
    img0 = _shoot(plain, tmp_path, (640, 480), "plain")
    assert _count_hue(img0, -12, 12) < red / 10
    assert _count_hue(img0, 30, 45) < amber / 10


def test_panda_screenshot_marks_locked_joint_on_dae_meshes(tmp_path: Path) -> None:
    arm = Arm.from_example("panda")
    scene = FailureScene(arm, locked=["panda_joint4"], animate=False)
    img = _shoot(scene, tmp_path, (640, 480))
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 500
    # the DAE meshes are white/grey; only the overlay ring and padlock are red
    assert _count_hue(img, -12, 12) > 100


def test_page_policy_blocks_external_loads(tmp_path: Path) -> None:
    """Control: the exported page's policy refuses a network load and says so."""
    arm = Arm.from_urdf(chain_urdf(), tip="tool")
    html = FailureScene(arm, generic_q(8), animate=False).to_html()
    html = html.replace("<body>", '<body><img src="https://example.invalid/x.png">', 1)
    page = tmp_path / "bad.html"
    page.write_text(html)
    console: list[str] = []
    screenshot_html(page, tmp_path / "bad.png", width=320, height=240, console=console)
    assert any("Content Security Policy" in c for c in console), console


def test_screenshot_never_overwrites_unasked(tmp_path: Path) -> None:
    from ftpin.errors import OutputExistsError

    arm = Arm.from_urdf(chain_urdf(), tip="tool")
    html = FailureScene(arm, generic_q(8), animate=False).save_html(tmp_path / "s.html")
    png = tmp_path / "s.png"
    png.write_bytes(b"mine")
    with pytest.raises(OutputExistsError, match=r"s\.png"):
        screenshot_html(html, png, width=160, height=120)
    assert png.read_bytes() == b"mine"
    screenshot_html(html, png, width=160, height=120, force=True)
    assert png.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")


# ------------------------------------------------------------------------ issue 15: the look
def _layers(scene: FailureScene, tmp_path: Path, size: tuple[int, int], name: str) -> dict:
    """The same view rendered with parts hidden, to find each part's pixels by difference:
    ``bg`` (nothing), ``floor`` (floor only), ``arm`` (floor, arm and tool), ``full``."""
    from PIL import Image

    from ftpin.viz.scene import PARTS

    hide = {
        "bg": PARTS,
        "floor": ("arm", "tool", "ellipsoids"),
        "arm": ("ellipsoids",),
        "full": (),
    }
    out = {}
    for key, hidden in hide.items():
        html = scene.save_html(tmp_path / f"{name}_{key}.html", panel="none", hidden=hidden)
        png = screenshot_html(
            html, tmp_path / f"{name}_{key}.png", width=size[0], height=size[1], timeout=240
        )
        out[key] = np.asarray(Image.open(png).convert("RGB")).astype(int)
    return out


def _differs(a: np.ndarray, b: np.ndarray, threshold: int = 24) -> np.ndarray:
    return np.abs(a - b).max(axis=-1) > threshold


def _check_look(img: dict, name: str) -> None:
    H = img["full"].shape[0]
    grid = _differs(img["floor"], img["bg"])
    arm = _differs(img["arm"], img["floor"])
    rows_arm = np.nonzero(arm.any(axis=1))[0]
    rows_grid = np.nonzero(grid)[0]
    assert rows_arm.size and rows_grid.size > 500, f"{name}: arm or floor not drawn"
    top, low = int(rows_arm.min()), int(rows_arm.max())
    # the floor lies under the arm: grid below the arm's lowest row, none above its top row
    below = int(np.sum(rows_grid > low))
    assert below > 200, f"{name}: only {below} floor pixels below the arm's lowest row {low}"
    assert int(rows_grid.max()) > low
    above = int(np.sum(rows_grid < top))
    assert above == 0, f"{name}: {above} floor pixels above the arm's top row {top}"
    # framing: the arm fills 25-70 % of the picture height
    fill = (low - top + 1) / H
    assert 0.25 <= fill <= 0.70, f"{name}: the arm fills {fill:.0%} of the height"
    # translucent ellipsoids: where they overlap the arm, the arm's colours show through
    ellipsoid = _differs(img["full"], img["arm"], 8)
    overlap = arm & ellipsoid
    assert overlap.sum() > 50, f"{name}: the ellipsoids do not overlap the arm (nothing tested)"
    change = np.abs(img["full"] - img["arm"]).max(axis=-1)[overlap]
    assert np.median(change) < 90, f"{name}: the ellipsoid covers the arm ({np.median(change)})"
    # and they do not dwarf it: their pixels are fewer than the arm's
    assert (ellipsoid & ~arm).sum() < arm.sum()


def test_panda_view_has_floor_under_framed_arm_and_see_through_ellipsoids(
    tmp_path: Path,
) -> None:
    arm = Arm.from_example("panda")
    scene = FailureScene(arm, locked=["panda_joint4"], free=["panda_joint6"], autoplay=False)
    _check_look(_layers(scene, tmp_path, (900, 600), "panda"), "panda")


def test_panda_seen_from_above_shows_the_floor(tmp_path: Path) -> None:
    from PIL import Image

    arm = Arm.from_example("panda")
    scene = FailureScene(
        arm, locked=["panda_joint4"], animate=False, camera_direction=[0.4, 0.3, 1.0]
    )
    shots = {}
    for key, hidden in (("bg", ("arm", "tool", "ellipsoids", "floor")), ("floor", ())):
        html = scene.save_html(tmp_path / f"{key}.html", panel="none", hidden=hidden)
        png = screenshot_html(html, tmp_path / f"{key}.png", width=600, height=400, timeout=240)
        shots[key] = np.asarray(Image.open(png).convert("RGB")).astype(int)
    # the floor grid and the arm both show; the grid fills the picture around the arm
    changed = _differs(shots["floor"], shots["bg"])
    assert changed.sum() > 5000


def test_designed_arm_stands_on_the_floor_at_its_lowest_point(tmp_path: Path) -> None:
    from ftpin.design import equal_ft_design
    from ftpin.io.urdf.emit import write

    design = equal_ft_design(5)  # ftpin design equal-ft --m 5: 10 joints
    assert design.table is not None and design.table.n == 10
    write(design.table, tmp_path / "arm10.urdf")
    arm = Arm.from_urdf(tmp_path / "arm10.urdf")
    scene = FailureScene.worst_failure(arm, None, 2, autoplay=False)
    # the floor is at the lowest point of the arm over its animation, the design not moved:
    # the link boxes placed by Pinocchio's own geometry placement, frame by frame
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(tmp_path / "arm10.urdf"))
    geom = pin.buildGeomFromUrdf(model, str(tmp_path / "arm10.urdf"), pin.GeometryType.VISUAL)
    data, gdata = model.createData(), pin.GeometryData(geom)
    lowest = np.inf
    for qk in scene.animation_q:
        pin.updateGeometryPlacements(model, data, geom, gdata, arm.to_pinocchio(qk))
        for k, obj in enumerate(geom.geometryObjects):
            obj.geometry.computeLocalAABB()
            lo, hi = obj.geometry.aabb_local.min_, obj.geometry.aabb_local.max_
            box = np.array([[(lo, hi)[(c >> i) & 1][i] for i in range(3)] for c in range(8)])
            M = gdata.oMg[k]
            lowest = min(lowest, float((box @ M.rotation.T + M.translation)[:, 2].min()))
        lowest = min(lowest, float(arm.tip_placement(qk).translation[2]))
    assert scene.summary.floor == pytest.approx(lowest, abs=1e-9)
    assert lowest < -0.1
    assert any("floor drawn at the arm's lowest point" in line for line in scene.summary.lines())
    _check_look(_layers(scene, tmp_path, (900, 600), "arm10"), "arm10")


def test_arm_is_framed_in_the_part_the_panel_leaves_free(tmp_path: Path) -> None:
    from PIL import Image

    from ftpin.viz.scene import PARTS

    arm = Arm.from_urdf(chain_urdf(), tip="tool")
    scene = FailureScene(arm, generic_q(8), locked=["joint2"], free=["joint5"], autoplay=False)
    shots = {}
    for key, panel, hidden in (
        ("bare", "none", PARTS),
        ("panel", "open", PARTS),
        ("full", "open", ("floor",)),
    ):
        html = scene.save_html(tmp_path / f"{key}.html", panel=panel, hidden=hidden)
        png = screenshot_html(html, tmp_path / f"{key}.png", width=800, height=600)
        shots[key] = np.asarray(Image.open(png).convert("RGB")).astype(int)
    panel = _differs(shots["panel"], shots["bare"])
    rows, cols = np.nonzero(panel)
    assert rows.size > 1000, "the panel is not drawn"
    box = np.zeros_like(panel)
    box[rows.min() : rows.max() + 1, cols.min() : cols.max() + 1] = True
    drawn = _differs(shots["full"], shots["panel"]) & ~box  # arm, tool, ellipsoids
    arm_rows = np.nonzero(drawn.any(axis=1))[0]
    assert arm_rows.size
    # (almost) nothing of the scene lies behind the (translucent) panel: the picture above
    # it holds the scene
    behind = _differs(shots["full"], shots["panel"]) & box
    assert behind.sum() < 0.01 * drawn.sum(), (int(behind.sum()), int(drawn.sum()))
    free_height = rows.min()
    fill = (arm_rows.max() - arm_rows.min() + 1) / free_height
    assert 0.5 <= fill <= 1.0, f"the arm fills {fill:.0%} of the free part's height"
