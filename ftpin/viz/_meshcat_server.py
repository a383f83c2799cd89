"""MeshCat server process bound to 127.0.0.1 only (run as ``python -m ftpin.viz._meshcat_server``).

MeshCat's own ``meshcat.servers.zmqserver`` binds its ZMQ socket to 127.0.0.1 but its web
server to every interface (``app.listen(port)`` with no address). This module runs the same
bridge with the web server's ``listen`` pinned to ``127.0.0.1``, and adds a page ``/ftpin/``
that shows the viewer together with a text panel (set over ZMQ with the ``ftpin_panel``
command) describing the failure scenario. The page frames the arm as the exported page does
(:data:`ftpin.viz.html.FRAME_FUNCTION_JS`, the same ``ftpinFrame``): in the part of the window
the panel leaves free, from the box corners and direction the scene's camera commands carry
(:data:`ftpin.viz.framing.FRAME_PROPERTY`), again whenever the panel or the window changes.

Every HTTP request and WebSocket upgrade must carry a ``Host`` header naming this server:
``127.0.0.1:PORT``, ``localhost:PORT`` or ``[::1]:PORT`` with the server's own port
(:func:`host_allowed`); any other is answered ``403 Forbidden``. A page on another site that
points its own name at 127.0.0.1 (DNS rebinding) sends its own name as ``Host`` and so cannot
read the scene.

The ``/ftpin/`` page carries a Content-Security-Policy header (:data:`LIVE_PAGE_POLICY`)
that allows requests to this server only, so a mesh or texture that names an outside address
is not fetched. Prints ``zmq_url=...`` and ``web_url=...`` on stdout, then serves until
terminated, or until the process that started it (``--parent-pid``) is gone (checked every
second), so that a parent killed without a chance to stop it leaves no orphaned server behind.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from typing import Any

from ftpin.viz.html import FRAME_FUNCTION_JS, LIVE_FRAMING_JS, viewer_page

__all__ = ["ALLOWED_HOST_NAMES", "HOST", "LIVE_PAGE_POLICY", "host_allowed", "main"]

HOST = "127.0.0.1"
"""The only address this server listens on."""

ALLOWED_HOST_NAMES = ("127.0.0.1", "localhost", "[::1]")
"""The names a request's ``Host`` header may give this server (each with its port)."""


def host_allowed(host: str, port: int) -> bool:
    """Whether a ``Host`` header value names this server: an allowed name and ``port``.

    Args:
        host: The header's value, e.g. ``"127.0.0.1:7000"``.
        port: The port the web server listens on.
    """
    name, sep, tail = host.strip().lower().rpartition(":")
    return bool(sep) and tail == str(port) and name in ALLOWED_HOST_NAMES


LIVE_PAGE_POLICY = (
    "default-src 'none'; script-src 'self' 'unsafe-inline' 'unsafe-eval' blob:; "
    "style-src 'unsafe-inline'; img-src 'self' data: blob:; worker-src blob:; "
    f"connect-src 'self' ws://{HOST}:* data: blob:; font-src data:"
)
"""Content-Security-Policy of the live page: this server, inline code and data/blob URLs."""

_PAGE = viewer_page(
    "ftpin view",
    '<div id="ftpin-panel"></div>\n<script src="/static/main.min.js"></script>',
    "<script>\n"
    + FRAME_FUNCTION_JS
    + """
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
"""
    + LIVE_FRAMING_JS
    + """
try { viewer.connect(); } catch (e) { console.info("not connected", e); }
var ftpinPanel = null, ftpinTarget = null;
function ftpinPoll() {
  fetch("/ftpin/panel").then(r => r.json()).then(p => {
    if (p.html !== ftpinPanel) {
      ftpinPanel = p.html; document.getElementById("ftpin-panel").innerHTML = p.html;
      window.ftpinReframe();
    }
    var t = JSON.stringify(p.target);
    if (p.target && t !== ftpinTarget) {
      ftpinTarget = t;
      viewer.controls.target.set(p.target[0], p.target[2], -p.target[1]);
      viewer.controls.update(); viewer.set_dirty(); window.ftpinReframe();
    }
  }).catch(() => {});
}
ftpinPoll(); setInterval(ftpinPoll, 1000);
</script>""",
)


def _bridge_class() -> Any:
    import tornado.web
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class PageHandler(tornado.web.RequestHandler):
        def get(self) -> None:
            self.set_header("Cache-Control", "no-store")
            self.set_header("Content-Security-Policy", LIVE_PAGE_POLICY)
            self.write(_PAGE)

    class PanelHandler(tornado.web.RequestHandler):
        def initialize(self, bridge: Any) -> None:
            self.bridge = bridge

        def get(self) -> None:
            self.set_header("Cache-Control", "no-store")
            self.set_header("Content-Type", "application/json")
            self.write(
                json.dumps({"html": self.bridge.ftpin_panel, "target": self.bridge.ftpin_target})
            )

    class RefusedHost(tornado.web.RequestHandler):
        def prepare(self) -> None:
            self.set_status(403)
            self.set_header("Content-Type", "text/plain; charset=utf-8")
            self.finish(
                "403 Forbidden: this server answers only to 127.0.0.1, localhost or [::1]\n"
            )

    class LocalBridge(ZMQWebSocketBridge):  # type: ignore[misc]
        ftpin_panel = ""
        ftpin_target: list[float] | None = None

        def make_app(self) -> Any:
            app = super().make_app()
            app.add_handlers(
                r".*",
                [
                    (r"/ftpin/?", PageHandler),
                    (r"/ftpin/panel", PanelHandler, {"bridge": self}),
                ],
            )
            listen = app.listen
            find_handler = app.find_handler
            bridge = self

            def listen_local(port: int, **kwargs: Any) -> Any:
                kwargs["address"] = HOST
                return listen(port, **kwargs)

            def find_handler_checked(request: Any, **kwargs: Any) -> Any:
                port = getattr(bridge, "fileserver_port", None)
                if port is None or not host_allowed(request.headers.get("Host", ""), port):
                    return app.get_handler_delegate(request, RefusedHost)
                return find_handler(request, **kwargs)

            app.listen = listen_local
            app.find_handler = find_handler_checked
            return app

        def handle_zmq(self, frames: list[bytes]) -> None:
            if frames and frames[0] == b"ftpin_panel":
                self.ftpin_panel = frames[1].decode("utf-8") if len(frames) > 1 else ""
                if len(frames) > 2 and frames[2]:
                    target = json.loads(frames[2].decode("utf-8"))
                    self.ftpin_target = [float(v) for v in target][:3]
                self.zmq_socket.send(b"ok")
                return
            super().handle_zmq(frames)

    return LocalBridge


def main(argv: list[str] | None = None) -> int:
    """Start the bridge on 127.0.0.1, print its URLs, serve until SIGTERM/SIGINT.

    ``--parent-pid PID`` names the process that started this one: the server stops when it
    is no longer this process's parent, and does not start when it is not its parent to
    begin with (it died first). Without it, the parent at start-up is taken.
    """
    import argparse

    import tornado.ioloop

    parser = argparse.ArgumentParser(prog="ftpin.viz._meshcat_server")
    parser.add_argument("--parent-pid", type=int, default=None)
    args = parser.parse_args(argv)
    # the parent is known before anything else runs: read later, a parent killed while this
    # process started would already have been replaced by whoever adopted us
    parent = os.getppid() if args.parent_pid is None else args.parent_pid
    if os.getppid() != parent:  # whoever started us is gone already
        return 0
    bridge_cls = _bridge_class()
    bridge = bridge_cls(zmq_url=None, host=HOST, port=None)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url=http://{HOST}:{bridge.fileserver_port}/ftpin/", flush=True)

    def stop(*_: Any) -> None:
        bridge.ioloop.add_callback_from_signal(bridge.ioloop.stop)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)

    def stop_if_orphaned() -> None:
        if os.getppid() != parent:  # re-parented: whoever started us is gone
            bridge.ioloop.stop()

    tornado.ioloop.PeriodicCallback(stop_if_orphaned, 1000).start()
    bridge.run()
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
