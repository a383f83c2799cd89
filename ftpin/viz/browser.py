"""Where a view can be shown: a Jupyter kernel, a graphical browser, or neither."""

from __future__ import annotations

import os
import sys

__all__ = ["has_display", "in_jupyter", "open_url"]


def in_jupyter() -> bool:
    """Whether the code runs inside a Jupyter (IPython) kernel."""
    ip = sys.modules.get("IPython")
    if ip is None:
        return False
    try:
        shell = ip.get_ipython()  # type: ignore[attr-defined]
    except Exception:
        return False
    return shell is not None and "IPKernelApp" in getattr(shell, "config", {})


def has_display() -> bool:
    """Whether a graphical browser can plausibly be opened (macOS/Windows or X/Wayland)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def open_url(url: str) -> bool:
    """Try to open ``url`` in a browser; False (and a hint on stderr) when there is none."""
    import webbrowser

    if has_display():
        try:
            if webbrowser.open(url, new=2):
                return True
        except webbrowser.Error:
            pass
    print(
        f"ftpin: no display or browser found; open {url} in a browser on this machine",
        file=sys.stderr,
    )
    return False
