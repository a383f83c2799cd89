"""``python -m ftpin`` runs the ``ftpin`` command."""

import sys

from ftpin.cli.main import main

sys.exit(main())
