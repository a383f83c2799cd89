"""Tests of ftpin.viz.browser: where a view can be shown."""

from __future__ import annotations

import sys

import pytest

from ftpin.viz.browser import has_display, in_jupyter, open_url


def test_no_display_means_no_browser_and_a_hint(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import webbrowser

    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    opened: list[str] = []
    monkeypatch.setattr(webbrowser, "open", lambda url, new=0: opened.append(url) or True)
    assert not has_display()
    assert open_url("http://127.0.0.1:1/x") is False
    assert opened == []  # never tried without a display
    assert "open http://127.0.0.1:1/x in a browser" in capsys.readouterr().err
    monkeypatch.setenv("WAYLAND_DISPLAY", "wayland-0")
    assert has_display()
    assert open_url("http://127.0.0.1:1/y") is True and opened == ["http://127.0.0.1:1/y"]


def test_outside_jupyter(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "IPython", None)
    assert in_jupyter() is False
