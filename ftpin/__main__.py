"""``python -m ftpin`` runs the ``ftpin`` command."""

import sys

from ftpin.cli.main import main

if __name__ == "__main__":  # not when a spawned Dask worker re-imports the main module
    sys.exit(main())
