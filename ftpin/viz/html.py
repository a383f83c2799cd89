"""Self-contained static HTML export of a MeshCat scene, with no server.

:class:`RecordingWindow` stands in for MeshCat's ``ViewerWindow``: a
``meshcat.Visualizer(window=RecordingWindow())`` records every command it is sent instead of
talking to a server. :func:`static_html` packs the recorded commands (msgpack, gzip, base64)
and MeshCat's viewer JavaScript (read from the installed ``meshcat`` package, also
compressed) into one HTML file; the browser unpacks them itself. The page carries a
Content-Security-Policy that forbids every network request, so it cannot load anything from
outside even if a mesh referred to an external resource.
"""

from __future__ import annotations

import base64
import gzip
import html as _html
import re
import struct
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import umsgpack
from numpy.typing import ArrayLike, NDArray

from ftpin import limits
from ftpin.checks import float_array, is_real
from ftpin.errors import FtpinError
from ftpin.io.files import as_path, check_writable, write_bytes_atomic
from ftpin.viz.framing import FRAME_PROPERTY

__all__ = [
    "CONTENT_SECURITY_POLICY",
    "FRAME_FUNCTION_JS",
    "LIVE_FRAMING_JS",
    "PAGE_CSS",
    "RecordingWindow",
    "camera_target_js",
    "find_chromium",
    "framing_js",
    "pack_commands",
    "packed_viewer_javascript",
    "screenshot_html",
    "static_html",
    "viewer_page",
]

CONTENT_SECURITY_POLICY = (
    "default-src 'none'; script-src 'unsafe-inline' 'unsafe-eval' blob:; "
    "style-src 'unsafe-inline'; img-src data: blob:; worker-src blob:; "
    "connect-src data: blob:; font-src data:"
)
"""The exported page's policy: inline code and ``data:``/``blob:`` URLs only, no network."""


PAGE_CSS = """body { margin: 0; font-family: sans-serif; }
#ftpin-panel { position: absolute; left: 6px; bottom: 6px; max-width: min(44em, 70vw);
  max-height: 45vh; overflow: auto; z-index: 10; background: rgba(255, 255, 255, 0.85);
  color: #111; padding: 4px 8px; border-radius: 4px; font-size: 11px; line-height: 1.3; }
#ftpin-panel:empty { display: none; }
#ftpin-panel summary { font-weight: bold; font-size: 12px; cursor: pointer; }
#ftpin-panel .sw { display: inline-block; width: 0.9em; height: 0.9em;
  vertical-align: -0.1em; border: 1px solid #333; margin-right: 3px; }"""
"""Style of the viewer page and its scenario panel (the static export and the live page)."""


class RecordingWindow:
    """A MeshCat window that records lowered commands instead of sending them.

    Attributes:
        commands: The commands in the order they were sent, as the dictionaries MeshCat
            would send over ZMQ (``type``, ``path``, ...).
    """

    def __init__(self) -> None:
        self.commands: list[dict[str, Any]] = []
        self.web_url = ""

    def send(self, command: Any) -> None:
        """Record a MeshCat command object (anything with ``lower()``)."""
        self.commands.append(command.lower())

    def send_lowered(self, data: dict[str, Any]) -> None:
        """Record an already-lowered command dictionary."""
        self.commands.append(data)

    def get_scene(self) -> str:
        """The static HTML of everything recorded (what MeshCat's server would return)."""
        return static_html(self.commands)

    def close(self) -> None:
        """Nothing to close."""


def _packed(data: bytes) -> str:
    """``data`` gzip-compressed (reproducibly: no time stamp) and base64-encoded."""
    return base64.b64encode(gzip.compress(data, compresslevel=9, mtime=0)).decode("ascii")


@lru_cache(maxsize=1)
def packed_viewer_javascript() -> str:
    """MeshCat's bundled viewer (``meshcat/viewer/dist/main.min.js``), gzip-compressed and
    base64-encoded (about a third of its size).

    Raises:
        FtpinError: The installed meshcat package has no viewer bundle.
    """
    import meshcat

    path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    if not path.is_file():
        raise FtpinError(f"meshcat's viewer bundle is missing ({path}); reinstall meshcat")
    return _packed(path.read_bytes())


def _finite(value: object, message: str, *, rows: bool = False) -> NDArray[np.float64]:
    """``value`` as 3 finite numbers, or with ``rows`` as ``(k, 3)`` with k >= 1, by
    :func:`ftpin.checks.float_array`'s rule (a NaN would be the undefined name ``nan`` in the
    page's script).

    Raises:
        FtpinError: ``message``, when it is not.
    """
    A = np.zeros(0)
    if not isinstance(value, (str, bytes)):
        try:
            A = float_array(value, "value", error=FtpinError)
        except FtpinError:
            pass
    if rows:
        A = A.reshape(-1, 3) if A.size % 3 == 0 else np.zeros((0, 3))
    if not ((A.shape[0] > 0) if rows else A.shape == (3,)) or not np.all(np.isfinite(A)):
        raise FtpinError(message)
    return A


def camera_target_js(target: Sequence[float] | None) -> str:
    """JavaScript pointing the viewer's orbit controls at a world point [m] (Z up)."""
    if target is None:
        return ""
    x, y, z = (float(v) for v in target)
    # the camera lives under MeshCat's Y-up "rotated" node: world (x, y, z) -> (x, z, -y)
    return (
        f"viewer.controls.target.set({x!r}, {z!r}, {-y!r}); viewer.controls.update(); "
        "viewer.set_dirty();"
    )


FRAME_FUNCTION_JS = """
function ftpinFrame(box, dir) {
  var cam = viewer.camera, pane = document.getElementById("meshcat-pane");
  var W = pane.clientWidth, H = pane.clientHeight;
  if (!(W > 0 && H > 0)) return;
  if (cam.ftpinFov === undefined) cam.ftpinFov = cam.fov;
  var free = [0, 0, W, H], panel = document.getElementById("ftpin-panel");
  if (panel && panel.offsetHeight > 0 && panel.offsetWidth > 0) {
    var r = panel.getBoundingClientRect();
    free = (W * r.top >= (W - r.right) * H) ? [0, 0, W, r.top] : [r.right, 0, W, H];
    if (free[2] - free[0] < 0.3 * W || free[3] - free[1] < 0.3 * H) free = [0, 0, W, H];
  }
  var fw = free[2] - free[0], fh = free[3] - free[1];
  var cx = 0.5 * (free[0] + free[2]), cy = 0.5 * (free[1] + free[3]);
  var t0 = Math.tan(cam.ftpinFov * Math.PI / 360), f = 0.5 * H / t0;
  var c = [0, 0, 0];
  for (var k = 0; k < box.length; k++) for (var i = 0; i < 3; i++) c[i] += box[k][i] / box.length;
  var fwd = [-dir[0], -dir[1], -dir[2]];
  var rt = [fwd[1], -fwd[0], 0], n = Math.hypot(rt[0], rt[1]);
  rt = n > 1e-9 ? [rt[0] / n, rt[1] / n, 0] : [1, 0, 0];
  var up = [rt[1] * fwd[2], -rt[0] * fwd[2], rt[0] * fwd[1] - rt[1] * fwd[0]];
  var rad = 0;
  for (var k = 0; k < box.length; k++)
    rad = Math.max(rad, Math.hypot(box[k][0] - c[0], box[k][1] - c[1], box[k][2] - c[2]));
  function fits(D) {
    for (var k = 0; k < box.length; k++) {
      var p = [box[k][0] - c[0] - D * dir[0], box[k][1] - c[1] - D * dir[1],
               box[k][2] - c[2] - D * dir[2]];
      var z = p[0] * fwd[0] + p[1] * fwd[1] + p[2] * fwd[2];
      if (z <= 0.05 * rad) return false;
      var x = f * (p[0] * rt[0] + p[1] * rt[1] + p[2] * rt[2]) / z;
      var y = f * (p[0] * up[0] + p[1] * up[1] + p[2] * up[2]) / z;
      if (Math.abs(x) > 0.44 * fw || Math.abs(y) > 0.44 * fh) return false;
    }
    return true;
  }
  var lo = 0, hi = 50 * (rad || 1);
  for (var it = 0; it < 50; it++) {
    var mid = 0.5 * (lo + hi);
    if (fits(mid)) hi = mid; else lo = mid;
  }
  var e = [c[0] + hi * dir[0], c[1] + hi * dir[1], c[2] + hi * dir[2]];
  cam.position.set(e[0], e[2], -e[1]);
  viewer.controls.target.set(c[0], c[2], -c[1]);
  var dx = cx - 0.5 * W, dy = cy - 0.5 * H;
  var fullW = W + 2 * Math.abs(dx), fullH = H + 2 * Math.abs(dy);
  cam.fov = 2 * Math.atan(t0 * fullH / H) * 180 / Math.PI;
  cam.aspect = fullW / fullH;
  cam.setViewOffset(fullW, fullH, 0.5 * fullW - cx, 0.5 * fullH - cy, W, H);
  cam.updateProjectionMatrix();
  viewer.controls.update();
  viewer.set_dirty();
}
"""
FRAME_FUNCTION_JS += """
function ftpinFollowFraming() {
  var handle = viewer.handle_command.bind(viewer), frame = null;
  viewer.handle_command = function (cmd) {
    handle(cmd);
    if (cmd.type !== "set_property" || String(cmd.path).indexOf("/Cameras") !== 0) return;
    if (cmd.property === "FRAME_PROPERTY") frame = cmd.value;
    if (frame) ftpinFrame(frame.box, frame.dir);
  };
  window.ftpinReframe = function () { if (frame) ftpinFrame(frame.box, frame.dir); };
  window.addEventListener("resize", window.ftpinReframe);
}
""".replace("FRAME_PROPERTY", FRAME_PROPERTY)
"""JavaScript defining ``ftpinFrame(box, dir)``, which frames the world points ``box`` [m] in
the part of the page the panel ``#ftpin-panel`` leaves free, looking along ``-dir``
(:func:`framing_js` calls it), and ``ftpinFollowFraming()``, which makes the page's
``viewer`` frame the arm whenever a camera command arrives once the framing data has
(:data:`LIVE_FRAMING_JS`)."""

LIVE_FRAMING_JS = "ftpinFollowFraming();"
"""JavaScript run once after the live page creates its ``viewer``: the camera property
:data:`ftpin.viz.framing.FRAME_PROPERTY` sent by :func:`ftpin.viz.framing.camera_commands`
(box corners and direction) frames the arm with the same ``ftpinFrame`` as the export, and
``window.ftpinReframe()`` frames it again (the page calls it when its panel changes)."""


def framing_js(corners: ArrayLike, direction: ArrayLike) -> str:
    """JavaScript framing the box ``corners`` [m] in the part of the page the panel leaves free.

    The camera looks along ``-direction`` (world axes) at the box centre, from the smallest
    distance at which every corner lies inside 88 % of the free part (the page above the
    panel, or right of it, whichever is larger); the projection centre is moved to the
    middle of that part (``setViewOffset``), so orbiting keeps the arm there. Runs again
    when the window is resized.

    Raises:
        FtpinError: ``corners`` not (k, 3) finite numbers with k >= 1, or ``direction`` not 3
            finite numbers (a NaN would be the undefined name ``nan`` in the page's script).
    """
    C = _finite(
        corners, f"frame corners must be (k, 3) finite numbers [m]; got {corners!r:.80}", rows=True
    )
    D = _finite(direction, f"frame direction must be 3 finite numbers; got {direction!r:.80}")
    box = [[float(v) for v in c] for c in C]
    d = [float(v) for v in D]
    return (
        f"var ftpinBox = {box!r}, ftpinDir = {d!r};\n"
        "ftpinFrame(ftpinBox, ftpinDir);\n"
        'window.addEventListener("resize", function () { ftpinFrame(ftpinBox, ftpinDir); });'
    )


def pack_commands(commands: Sequence[dict[str, Any]]) -> str:
    """The commands as one base64 string of gzip-compressed, length-prefixed msgpack records.

    Each record is a 4-byte big-endian length and one msgpack-encoded command. Mesh files
    (Collada is verbose XML) compress about five-fold, which keeps a Panda page under 5 MB.
    """
    blobs = [umsgpack.packb(c) for c in commands]
    return _packed(b"".join(struct.pack(">I", len(b)) + b for b in blobs))


def static_html(
    commands: list[dict[str, Any]],
    *,
    title: str = "ftpin view",
    panel_html: str = "",
    height: str = "100vh",
    camera_target: Sequence[float] | None = None,
    frame_box: tuple[ArrayLike, ArrayLike] | None = None,
) -> str:
    """One self-contained HTML page replaying ``commands`` in MeshCat's viewer.

    The commands travel gzip-compressed (:func:`pack_commands`) and are unpacked by the
    browser's own ``DecompressionStream`` (Chrome/Edge 80, Firefox 113, Safari 16.4 and
    later); nothing is fetched.

    Args:
        commands: Lowered MeshCat commands (see :class:`RecordingWindow`).
        title: Page title (escaped).
        panel_html: Trusted HTML of an overlay panel (bottom left); empty for none.
        height: CSS height of the viewer pane.
        camera_target: World point [m] the camera orbits around; default the origin.
        frame_box: ``(corners, direction)``: frame these world points [m] in the part of the
            page the panel leaves free, looking along ``-direction`` (:func:`framing_js`).

    Returns:
        The page; it makes no network request (enforced by :data:`CONTENT_SECURITY_POLICY`).

    Raises:
        FtpinError: ``commands`` not a list of dicts, ``height`` not a CSS length (it is
            written into the page's style), or a ``camera_target`` that is not 3 finite
            numbers.
    """
    if not isinstance(commands, list) or not all(isinstance(c, dict) for c in commands):
        raise FtpinError(f"commands must be a list of MeshCat command dicts; got {commands!r:.80}")
    if not isinstance(height, str) or not re.fullmatch(r"\d+(\.\d+)?(px|vh|%|em|rem)", height):
        raise FtpinError(f"height must be a CSS length such as '100vh' or '520px'; got {height!r}")
    if camera_target is not None:
        _finite(camera_target, f"camera_target must be 3 finite numbers [m]; got {camera_target!r}")
    panel = f'<div id="ftpin-panel">{panel_html}</div>' if panel_html else ""
    framing = "" if frame_box is None else framing_js(*frame_box)
    meta = (
        f'<meta http-equiv="Content-Security-Policy" content="{CONTENT_SECURITY_POLICY}">\n'
        '<meta name="generator" content="ftpin">\n'
    )
    script = f"""<script>
var viewer = null;
var ftpinViewer = "{packed_viewer_javascript()}";
var ftpinPacked = "{pack_commands(commands)}";
{FRAME_FUNCTION_JS}
(async function () {{
  if (typeof DecompressionStream === "undefined") {{
    document.getElementById("meshcat-pane").textContent = "This browser cannot unpack the " +
      "view (it needs DecompressionStream: Chrome or Edge 80, Firefox 113, Safari 16.4 or later).";
    return;
  }}
  async function unpack(s) {{
    var b = atob(s), a = new Uint8Array(b.length);
    for (var i = 0; i < b.length; i++) a[i] = b.charCodeAt(i);
    var stream = new Response(a).body.pipeThrough(new DecompressionStream("gzip"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }}
  (0, eval)(new TextDecoder().decode(await unpack(ftpinViewer)));
  viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  var buf = await unpack(ftpinPacked);
  for (var k = 0; k + 4 <= buf.length;) {{
    var n = ((buf[k] << 24) | (buf[k + 1] << 16) | (buf[k + 2] << 8) | buf[k + 3]) >>> 0;
    viewer.handle_command_bytearray(buf.slice(k + 4, k + 4 + n));
    k += 4 + n;
  }}
  {camera_target_js(camera_target)}
  {framing}
  window.ftpinReady = true;
}})();
</script>"""
    return viewer_page(title, panel, script, meta=meta, height=height)


def viewer_page(
    title: str, body: str, script: str, *, meta: str = "", height: str = "100vh"
) -> str:
    """The page skeleton of a view (the static export and the live page): MeshCat's pane of
    CSS ``height`` and :data:`PAGE_CSS`, then ``body`` and ``script`` (trusted HTML), with
    ``meta`` (trusted HTML lines) in the head before the title (escaped)."""
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
{meta}<title>{_html.escape(title)}</title>
<style>
#meshcat-pane {{ width: 100vw; height: {height}; overflow: hidden; }}
{PAGE_CSS}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
{body}
{script}
</body>
</html>
"""


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome executable on ``PATH``, or ``None``."""
    import shutil

    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    return None


def screenshot_html(
    html_path: str | Path,
    png_path: str | Path,
    *,
    width: int = 800,
    height: int = 600,
    budget_ms: int = 4000,
    chromium: str | None = None,
    timeout: float = 120.0,
    console: list[str] | None = None,
    force: bool = False,
) -> Path:
    """Render an HTML file in headless Chromium (software WebGL) and save a PNG screenshot.

    Chromium runs sandboxed from the network (QUIC, background networking, component
    updates and sync disabled) with a throw-away profile.

    Args:
        html_path: The page (e.g. from :meth:`ftpin.viz.FailureScene.save_html`).
        png_path: Where to write the screenshot (atomically, once Chromium has taken it).
        width, height: Window size [px].
        budget_ms: Virtual time the page may run before the screenshot [ms].
        chromium: Browser executable; default :func:`find_chromium`.
        timeout: Wall-clock limit [s].
        console: If given, the page's console messages (errors, CSP refusals) are appended.
        force: Replace an existing ``png_path``.

    Raises:
        OutputExistsError: ``png_path`` exists and ``force`` is false.
        FtpinError: ``html_path`` is not a file; a size that is not an integer in
            1..:data:`ftpin.limits.MAX_SCREENSHOT_PIXELS`, a negative budget or a timeout that
            is not a positive number; no Chromium found, or it failed to write the screenshot.
    """
    import subprocess
    import tempfile

    for what, px in (("width", width), ("height", height)):
        if isinstance(px, bool) or not isinstance(px, (int, np.integer)) or px < 1:
            raise FtpinError(f"screenshot {what} must be a positive integer [px]; got {px!r}")
        if px > limits.MAX_SCREENSHOT_PIXELS:
            raise limits.limit_error(f"the screenshot {what}", px, "MAX_SCREENSHOT_PIXELS")
    if isinstance(budget_ms, bool) or not isinstance(budget_ms, (int, np.integer)) or budget_ms < 0:
        raise FtpinError(f"budget_ms must be an integer >= 0 [ms]; got {budget_ms!r}")
    if not (is_real(timeout) and 0 < float(timeout) < float("inf")):
        raise FtpinError(f"timeout must be a positive number of seconds; got {timeout!r}")
    if not as_path(html_path, "HTML page").is_file():
        raise FtpinError(f"cannot screenshot {html_path}: not a file (give an HTML file)")
    exe = chromium or find_chromium()
    if exe is None:
        raise FtpinError(
            "no Chromium found on PATH (Debian: apt-get install chromium); "
            "open the HTML file in any web browser instead"
        )
    src = Path(html_path).resolve()
    out = check_writable(Path(png_path).resolve(), force=force)  # before Chromium runs
    with tempfile.TemporaryDirectory(prefix="ftpin-chromium-") as profile:
        shot = Path(profile) / "screenshot.png"
        cmd = [
            exe,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={profile}",
            f"--window-size={int(width)},{int(height)}",
            f"--virtual-time-budget={int(budget_ms)}",
            f"--screenshot={shot}",
            src.as_uri(),
        ]
        log = Path(profile) / "chromium.log"
        with log.open("wb") as err:
            proc = subprocess.Popen(
                cmd, stdout=subprocess.DEVNULL, stderr=err, start_new_session=True
            )
            try:
                finished = _wait_for_screenshot(proc, shot, timeout)
            finally:
                _kill_group(proc)
        stderr = log.read_bytes().decode("utf-8", "replace")
        if not finished:
            tail = stderr.strip().splitlines()[-8:]
            raise FtpinError(
                f"Chromium did not finish within {timeout:g} s"
                + ("; its last output:\n" + "\n".join(tail) if tail else "")
            )
        if console is not None:
            for line in stderr.splitlines():
                if ":CONSOLE" in line or "Content Security Policy" in line:
                    console.append(line)
        if not shot.is_file():  # an old file at png_path is not mistaken for a new screenshot
            raise FtpinError(
                f"Chromium wrote no screenshot (exit {proc.returncode}): {stderr[-800:]}"
            )
        return write_bytes_atomic(out, shot.read_bytes(), force=force)


CHROMIUM_FLAGS = tuple(
    (
        "--headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
        "--disable-background-networking --disable-component-update --disable-sync "
        "--disable-extensions --use-gl=angle --use-angle=swiftshader "
        "--enable-unsafe-swiftshader --hide-scrollbars --enable-logging=stderr --v=0"
    ).split()
)
"""Headless Chromium's switches for a screenshot: software WebGL, no network of its own."""

_PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"
"""The last 12 bytes of every PNG file (the empty IEND chunk and its CRC)."""

CHROMIUM_EXIT_GRACE = 5.0
"""Seconds Chromium may take to exit after it has written a whole screenshot [s]."""


def _wait_for_screenshot(proc: Any, shot: Path, timeout: float) -> bool:
    """Wait until Chromium exits or its screenshot is a whole PNG, at most ``timeout`` [s].

    Headless Chromium sometimes hangs after it has written the screenshot; a whole PNG
    (ending in its IEND chunk) is then taken and the browser stopped.
    """
    import subprocess
    import time

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return True
        if shot.is_file() and shot.read_bytes()[-len(_PNG_END) :] == _PNG_END:
            try:
                proc.wait(timeout=CHROMIUM_EXIT_GRACE)
            except subprocess.TimeoutExpired:
                pass  # it hung after writing: the screenshot is whole
            return True
        time.sleep(0.05)
    return False


def _kill_group(proc: Any) -> None:
    """Stop Chromium and the processes it started (its own session), if still running."""
    import os
    import signal

    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (AttributeError, ProcessLookupError, PermissionError):
            proc.kill()
    proc.wait()
