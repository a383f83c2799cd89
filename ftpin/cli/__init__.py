"""The ``ftpin`` command line (see :mod:`ftpin.cli.main`)."""

from ftpin.cli.main import main

__all__ = ["main"]
