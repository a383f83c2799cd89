"""Regenerate the README screenshots: ``python docs/img/make_images.py [OUT_DIR]``.

Three views, exported as HTML with :meth:`ftpin.viz.FailureScene.save_html` (the same scene
code the live viewer replays) and photographed in headless Chromium (needs ``chromium``):

* ``panda_locked_j4.png`` -- Franka Panda (example-robot-data), joint 4 locked, position task;
* ``equal_ft_6dof.png`` -- the designed 6-joint positional arm that is equally fault tolerant
  to two failures (docs/theory.md §4, ``ftpin design equal-ft --m 3``): the worst two-joint
  failure, standing on the floor at its lowest point;
* ``wrist_4dof.png`` -- the 4-joint fault-tolerant wrist with alpha = beta = 120 deg
  (docs/theory.md §6), joint 2 free-swinging, rotational ellipsoid.

PNGs are written in full colour (a 256-colour palette bands the sky and shifts the failure
colours), about 100-150 KiB each.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

__all__ = ["main", "render"]


def render(out_dir: Path, *, width: int = 960, height: int = 640) -> list[Path]:
    """Write the three screenshots into ``out_dir``; returns their paths."""
    from PIL import Image

    from ftpin import Arm
    from ftpin.design import equal_ft_design, wrist_dh
    from ftpin.io.urdf import write
    from ftpin.viz import FailureScene, screenshot_html

    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    with tempfile.TemporaryDirectory(prefix="ftpin-gallery-") as tmp:
        t = Path(tmp)
        design = equal_ft_design(3)
        if design.table is None:
            raise SystemExit("the 6-joint design has no DH table")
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
            png = screenshot_html(html, t / f"{name}.png", width=width, height=height, timeout=300)
            img = Image.open(png).convert("RGB")  # full colour: a palette bands the sky
            target = out_dir / f"{name}.png"
            img.save(target, optimize=True)
            written.append(target)
    return written


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python docs/img/make_images.py [OUT_DIR]`` (default: this folder)."""
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0]) if args else Path(__file__).resolve().parent
    for path in render(out):
        print(f"{path} ({path.stat().st_size / 1024:.0f} KiB)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
