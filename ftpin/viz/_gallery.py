"""Regenerate the README screenshots: ``python -m ftpin.viz._gallery docs/img``.

Three views, exported as HTML and photographed in headless Chromium (needs ``chromium``):

* ``panda_locked_j4.png`` -- Franka Panda (example-robot-data), joint 4 locked, position task;
* ``equal_ft_6dof.png`` -- the designed 6-joint positional arm that is equally fault tolerant
  to two failures (SPEC §4, ``ftpin design equal-ft 3``): the worst two-joint failure;
* ``wrist_4dof.png`` -- the 4-joint fault-tolerant wrist with alpha = beta = 120 deg
  (SPEC §6), joint 2 free-swinging, rotational ellipsoid.

PNGs are quantised to a 256-colour palette to keep them small.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

__all__ = ["main", "render"]


def render(out_dir: Path, *, width: int = 720, height: int = 480) -> list[Path]:
    """Write the three screenshots into ``out_dir``; returns their paths."""
    from PIL import Image

    from ftpin.arm import Arm
    from ftpin.design.realize import equal_ft_design
    from ftpin.design.wrist import wrist_dh
    from ftpin.io.urdf.emit import write
    from ftpin.viz.html import screenshot_html
    from ftpin.viz.scene import FailureScene

    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    with tempfile.TemporaryDirectory(prefix="ftpin-gallery-") as tmp:
        t = Path(tmp)
        design = equal_ft_design(3)
        assert design.table is not None
        write(design.table, t / "equal_ft.urdf")
        write(wrist_dh(120.0, 120.0, degrees=True), t / "wrist.urdf")
        scenes = {
            "panda_locked_j4": FailureScene(
                Arm.from_example("panda"), locked=["panda_joint4"], task="position", autoplay=False
            ),
            "equal_ft_6dof": FailureScene.worst_failure(
                Arm.from_urdf(t / "equal_ft.urdf"), None, 2, task="position", autoplay=False
            ),
            "wrist_4dof": FailureScene(
                Arm.from_urdf(t / "wrist.urdf"),
                free=["joint2"],
                task="orientation",
                rotational=True,
                autoplay=False,
            ),
        }
        for name, scene in scenes.items():
            html = scene.save_html(t / f"{name}.html", panel="open")
            png = screenshot_html(html, t / f"{name}.png", width=width, height=height)
            img = (
                Image.open(png)
                .convert("RGB")
                .quantize(colors=256, method=Image.Quantize.FASTOCTREE)
            )
            target = out_dir / f"{name}.png"
            img.save(target, optimize=True)
            written.append(target)
    return written


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python -m ftpin.viz._gallery OUT_DIR``."""
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0]) if args else Path("docs/img")
    for path in render(out):
        print(f"{path} ({path.stat().st_size / 1024:.0f} KiB)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
