"""Every name a module exports in ``__all__`` resolves, and the package imports cleanly."""

from __future__ import annotations

import importlib
import pkgutil

import pytest

import ftpin

MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(ftpin.__path__, prefix="ftpin.")
    if m.name != "ftpin.__main__"
)


@pytest.mark.parametrize("module", ["ftpin", *MODULES])
def test_all_names_resolve(module):
    mod = importlib.import_module(module)
    names = getattr(mod, "__all__", None)
    assert names is not None, f"{module} has no __all__"
    assert len(names) == len(set(names)), f"{module}.__all__ repeats a name"
    missing = [n for n in names if not hasattr(mod, n)]
    assert not missing, f"{module}.__all__ names missing attributes: {missing}"


def test_top_level_api():
    for name in ("Arm", "analyze", "Report", "FtpinError", "indices", "Task"):
        assert name in ftpin.__all__
    assert issubclass(ftpin.UnknownFrameError, ftpin.FtpinError)
    assert issubclass(ftpin.UrdfError, ftpin.FtpinError)
