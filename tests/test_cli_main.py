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


def test_no_command_prints_help_and_exits_2():
    proc = subprocess.run(
        [sys.executable, "-m", "ftpin"], capture_output=True, text=True, check=False
    )
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.startswith("usage: ftpin") and "analyze" in proc.stderr
    assert "Traceback" not in proc.stderr and "error" not in proc.stderr


def test_each_warning_is_printed_once_by_main(capsys, tmp_path):
    from cli_helpers import run, write_planar_3r

    urdf = write_planar_3r(tmp_path)
    # joint2 at 200 deg is outside its limits (+-180 deg): one warning, however often the
    # analysis meets the configuration
    code, _, err = run(
        capsys, "analyze", urdf, "--tip", "tool", "--task", "vx,vy", "--q-deg", "0", "200", "0"
    )
    lines = [ln for ln in err.splitlines() if ln.startswith("ftpin: warning:")]
    assert code == 0 and len(lines) == 1 and "joint2" in lines[0]
    assert len(err.splitlines()) == 1


def test_a_repeated_warning_is_printed_once(capsys, tmp_path, monkeypatch):
    import warnings

    from cli_helpers import run, write_planar_3r

    import ftpin.cli.analyze as cli_analyze
    from ftpin import FtpinWarning

    real = cli_analyze.analyze

    def warns_twice(*args, **kwargs):
        for _ in range(2):
            warnings.warn("the same thing\n  twice", FtpinWarning, stacklevel=2)
        warnings.warn("another thing", FtpinWarning, stacklevel=2)
        return real(*args, **kwargs)

    monkeypatch.setattr(cli_analyze, "analyze", warns_twice)
    urdf = write_planar_3r(tmp_path)
    code, _, err = run(
        capsys, "analyze", urdf, "--tip", "tool", "--task", "vx,vy", "--q-deg", "0", "30", "-60"
    )
    assert code == 0
    assert err.splitlines() == [
        "ftpin: warning: the same thing twice",
        "ftpin: warning: another thing",
    ]


def test_a_multi_line_error_is_printed_on_one_shortened_line(capsys, monkeypatch):
    from cli_helpers import run

    import ftpin.cli.robots as cli_robots
    from ftpin import FtpinError

    def fails(args):
        raise FtpinError("first line\n  second line\n" + "x" * 5000)

    monkeypatch.setattr(cli_robots, "run", fails)
    monkeypatch.setattr(cli_robots, "register", _register_with(fails, cli_robots.register))
    code, out, err = run(capsys, "robots")
    assert code == 2 and out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("ftpin: error: first line second line x")
    assert len(lines[0]) <= 1100 and lines[0].endswith("...")


def _register_with(func, register):
    def reg(sub):
        register(sub)
        sub.choices["robots"].set_defaults(func=func)

    return reg
