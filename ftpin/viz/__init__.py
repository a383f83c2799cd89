"""MeshCat views of failure scenarios: live on 127.0.0.1 and as self-contained HTML.

* :class:`FailureScene` -- the arm at q with its locked (red) and free-swinging (amber)
  joints marked, the manipulability ellipsoids before/after the failure, the self-motion and
  free-swinging animations and a panel with the indices; ``save_html`` / ``show``;
  :meth:`FailureScene.from_report` draws a scenario of a :func:`ftpin.analyze` report.
* :class:`LocalMeshcatServer` -- a MeshCat server that listens on 127.0.0.1 only and is
  stopped by its process handle; :func:`listening_addresses` checks a process's sockets.
* :func:`self_motion`, :func:`free_swing` -- the motions, usable without any viewer.
* :func:`draw_workspace` -- a failure-tolerant workspace file drawn around the arm (W,
  the FTW as cubes, the artificial limits as wedges on the joints).
* :func:`static_html`, :func:`screenshot_html` -- HTML export and headless-Chromium
  screenshots.
"""

from __future__ import annotations

from ftpin.viz.browser import has_display, open_url
from ftpin.viz.errors import ServerError, VizWarning
from ftpin.viz.geometry import Palette
from ftpin.viz.html import RecordingWindow, find_chromium, screenshot_html, static_html
from ftpin.viz.motion import FreeSwing, SelfMotion, free_swing, self_motion
from ftpin.viz.scene import FailureScene
from ftpin.viz.server import LocalMeshcatServer, listening_addresses
from ftpin.viz.summary import SceneSummary
from ftpin.viz.workspace import WorkspaceColours, draw_workspace

__all__ = [
    "FailureScene",
    "FreeSwing",
    "LocalMeshcatServer",
    "Palette",
    "RecordingWindow",
    "SceneSummary",
    "SelfMotion",
    "ServerError",
    "VizWarning",
    "WorkspaceColours",
    "draw_workspace",
    "find_chromium",
    "free_swing",
    "has_display",
    "listening_addresses",
    "open_url",
    "screenshot_html",
    "self_motion",
    "static_html",
]
