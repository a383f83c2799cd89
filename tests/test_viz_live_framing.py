"""The live viewer's page frames the arm as the HTML export does (issue 15), in Chromium.

The scene is sent to a running :class:`~ftpin.viz.server.LocalMeshcatServer` with parts
hidden, and the live page is screenshot in headless Chromium for each: the pixels of the
floor, the arm and the panel are found by difference, as the export's tests do.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from viz_helpers import chain_urdf, generic_q

from ftpin.arm import Arm
from ftpin.errors import FtpinError
from ftpin.viz import FailureScene, LocalMeshcatServer, find_chromium, screenshot_html
from ftpin.viz.scene import PARTS, ROOT

pytestmark = pytest.mark.skipif(
    find_chromium() is None,
    reason="Chromium is not installed (Debian: apt-get install chromium); CI installs it",
)


def _live_shot(
    server: LocalMeshcatServer,
    scene: FailureScene,
    tmp_path: Path,
    name: str,
    *,
    hidden: tuple[str, ...],
    panel: bool,
    size: tuple[int, int],
) -> np.ndarray:
    """Replay ``scene`` with ``hidden`` parts into the server, screenshot the live page."""
    from PIL import Image

    server.send_lowered({"type": "delete", "path": f"/meshcat/{ROOT}"})
    server.send_commands(scene.all_commands(hidden=hidden))
    server.set_panel(scene.summary.to_html(scene.palette) if panel else "", scene.camera_target())
    page = tmp_path / f"{name}.html"  # a redirect to the live page, for screenshot_html
    page.write_text(f'<meta http-equiv="refresh" content="0; url={server.web_url}">')
    png = tmp_path / f"{name}.png"
    # headless Chromium now and then stalls on the live page on a loaded machine (see the
    # live page's policy test), or exits without a screenshot: one retry of the browser
    for attempt in (1, 2):
        try:
            screenshot_html(
                page, png, width=size[0], height=size[1], budget_ms=6000, timeout=120, force=True
            )
            break
        except FtpinError as exc:
            if attempt == 2 or not ("did not finish" in str(exc) or "no screenshot" in str(exc)):
                raise
    return np.asarray(Image.open(png).convert("RGB")).astype(int)


def _differs(a: np.ndarray, b: np.ndarray, threshold: int = 24) -> np.ndarray:
    return np.abs(a - b).max(axis=-1) > threshold


def test_live_page_frames_the_arm_above_the_floor_beside_the_panel(tmp_path: Path) -> None:
    arm = Arm.from_urdf(chain_urdf(), tip="tool")
    scene = FailureScene(arm, generic_q(8), locked=["joint2"], free=["joint5"], autoplay=False)
    size = (800, 450)  # wide: the panel covers a third of the height
    layers = {  # name: (hidden parts, panel shown)
        "bare": (PARTS, False),
        "bg": (PARTS, True),
        "floor": (("arm", "tool", "ellipsoids"), True),
        "arm": (("ellipsoids",), True),
    }
    with LocalMeshcatServer() as server:
        img = {
            key: _live_shot(server, scene, tmp_path, key, hidden=hidden, panel=panel, size=size)
            for key, (hidden, panel) in layers.items()
        }
    H = size[1]
    # the panel: where the page with the panel differs from the bare page
    panel_px = _differs(img["bg"], img["bare"])
    prow, pcol = np.nonzero(panel_px)
    assert prow.size > 1000, "the live page shows no panel"
    box = np.zeros_like(panel_px)
    box[prow.min() : prow.max() + 1, pcol.min() : pcol.max() + 1] = True
    grid = _differs(img["floor"], img["bg"])
    # the arm's pixels; behind the panel (85 % opaque, the same text in every layer) a
    # scene part shows as a faint difference
    arm_px = _differs(img["arm"], img["floor"]) | (_differs(img["arm"], img["floor"], 4) & box)
    rows_arm = np.nonzero(arm_px.any(axis=1))[0]
    rows_grid = np.nonzero(grid)[0]
    assert rows_arm.size and rows_grid.size > 500, "arm or floor not drawn on the live page"
    top, low = int(rows_arm.min()), int(rows_arm.max())
    # the floor lies under the arm: grid below the arm's lowest row, none above its top row
    below = int(np.sum(rows_grid > low))
    assert below > 200, f"only {below} floor pixels below the arm's lowest row {low}"
    assert int(np.sum(rows_grid < top)) == 0, "floor pixels above the arm's top row"
    # the arm fills 25-70 % of the picture's height
    fill = (low - top + 1) / H
    assert 0.25 <= fill <= 0.70, f"the arm fills {fill:.0%} of the live page's height"
    # framed in the part the panel leaves free (the panel sits bottom left, the free part
    # is above it): (almost) nothing of the arm behind the panel (framed in the whole
    # window, the arm's base is), and the arm fills most of the free part's height (the
    # export's test asks the same)
    behind = int((arm_px & box).sum())
    assert behind < 0.01 * arm_px.sum(), (behind, int(arm_px.sum()))
    free_height = int(prow.min())
    assert low < free_height, f"the arm reaches row {low}, the panel starts at {free_height}"
    free_fill = (low - top + 1) / free_height
    assert 0.5 <= free_fill <= 1.0, f"the arm fills {free_fill:.0%} of the free part's height"
    # and it is centred there: its middle column near the free part's middle
    cols_arm = np.nonzero(arm_px.any(axis=0))[0]
    mid_col = 0.5 * (cols_arm.min() + cols_arm.max())
    assert abs(mid_col - 0.5 * size[0]) < 0.15 * size[0], mid_col
    mid_row = 0.5 * (top + low)
    assert abs(mid_row - 0.5 * free_height) < 0.15 * free_height, (mid_row, free_height)
