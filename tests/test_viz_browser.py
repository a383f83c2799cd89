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
