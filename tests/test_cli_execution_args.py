"""``--workers`` / ``--scheduler`` (ftpin/cli/execution_args.py): what they parse to, the
keyword arguments they become, and their refusals. Nothing here contacts an address other
than 127.0.0.1 (and only a port nobody listens on)."""

from __future__ import annotations

import argparse
import socket

import pytest

from ftpin.cli.execution_args import add_execution_args, execution_from_args, uses_dask
from ftpin.cli.main import main
from ftpin.errors import FtpinError
from ftpin.execution import ExecutionError


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sweep")
    add_execution_args(p)
    return p


@pytest.mark.parametrize(
    ("argv", "workers", "scheduler"),
    [
        ([], None, None),
        (["--workers", "3"], 3, None),
        (["--workers", "1e3"], 1000, None),  # the integer type takes 1e3 = 1000
        (["--workers", "0"], 0, None),  # its range is checked where the sweep starts
        (["--scheduler", "tcp://127.0.0.1:8786"], None, "tcp://127.0.0.1:8786"),
    ],
)
def test_parsed_values_and_the_keyword_arguments(argv, workers, scheduler):
    args = _parser().parse_args(argv)
    assert (args.workers, args.scheduler) == (workers, scheduler)
    assert execution_from_args(args) == {"workers": workers, "scheduler": scheduler}
    assert uses_dask(args) is (workers is not None or scheduler is not None)


def test_an_argument_group_takes_the_options_too():
    p = argparse.ArgumentParser(prog="sweep")
    add_execution_args(p.add_argument_group("where it runs"))
    args = p.parse_args(["--workers", "2"])
    assert execution_from_args(args) == {"workers": 2, "scheduler": None}


def test_a_namespace_without_the_options_runs_in_process():
    args = argparse.Namespace()
    assert not uses_dask(args)
    assert execution_from_args(args) == {"workers": None, "scheduler": None}


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--workers", "two"], "--workers"),
        (["--workers", "2.5"], "--workers"),
        (["--scheduler", "  "], "empty; give a scheduler address such as tcp://HOST:8786"),
    ],
)
def test_bad_values_are_refused_by_the_parser(argv, fragment, capsys):
    with pytest.raises(SystemExit) as e:
        _parser().parse_args(argv)
    assert e.value.code == 2
    assert fragment in capsys.readouterr().err


def test_both_options_are_refused():
    args = _parser().parse_args(["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"])
    assert uses_dask(args)
    with pytest.raises(ExecutionError, match="either --workers N or --scheduler ADDRESS, not both"):
        execution_from_args(args)
    assert issubclass(ExecutionError, FtpinError)


def _closed_port() -> int:
    """A port on 127.0.0.1 that nobody listens on (bound, then closed)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "not both"),
        (["--workers", "0"], "at least 1"),
        (["--scheduler", "nowhere"], "tcp://HOST:PORT"),
        (["--scheduler", "CLOSED"], "cannot reach the Dask scheduler"),
    ],
)
def test_the_cli_refuses_on_one_line_with_exit_2(extra, fragment, tmp_path, capsys):
    extra = [f"tcp://127.0.0.1:{_closed_port()}" if a == "CLOSED" else a for a in extra]
    npz = tmp_path / "grid.npz"
    argv = ["map", "planar3r", "--joints", "joint1", "joint2", "--index", "manipulability"]
    assert main([*argv, "--grid", "3", "--npz", str(npz), "--no-progress", *extra]) == 2
    assert not npz.exists()
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0] and "Traceback" not in captured.err
