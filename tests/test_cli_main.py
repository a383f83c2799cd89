"""The ``ftpin`` entry point (ftpin/cli/main.py): exit codes, errors, warnings, help."""

from __future__ import annotations

import subprocess
import sys


def test_console_script_no_traceback():
    proc = subprocess.run(
        [sys.executable, "-m", "ftpin", "analyze", "nosuch"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "unknown robot" in proc.stderr
