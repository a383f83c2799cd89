"""``ftpin analyze``: fault-tolerance indices of an arm at a configuration."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

from ftpin.analysis.analyze import analyze
from ftpin.cli.common import add_robot_args, configuration_from_args, load_arm, print_json
from ftpin.cli.execution_args import add_execution_args, execution_from_args, uses_dask
from ftpin.errors import ConfigurationError, FtpinError

__all__ = ["read_configurations", "register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin analyze``."""
    p = sub.add_parser(
        "analyze",
        help="fault-tolerance indices of an arm at a configuration",
        description="Kinematic and dynamic fault-tolerance indices of an arm: manipulability, "
        "relative manipulability of every locked-joint set up to f failures, the worst case and "
        "its bound, and dynamic indices for locked, free-swinging and mixed failures.",
    )
    add_robot_args(p)
    p.add_argument(
        "--failures",
        "-f",
        type=int,
        default=None,
        metavar="F",
        help="largest number of simultaneous failures (default min(2, n - m))",
    )
    p.add_argument(
        "--lock",
        nargs="+",
        default=[],
        metavar="JOINT",
        help="joints of a named scenario that are locked",
    )
    p.add_argument(
        "--free",
        nargs="+",
        default=[],
        metavar="JOINT",
        help="joints of a named scenario that swing free",
    )
    p.add_argument("--no-dynamics", action="store_true", help="skip the dynamic indices")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    b = p.add_argument_group("many configurations (sample statistics)")
    b.add_argument(
        "--samples",
        type=int,
        metavar="N",
        help="statistics over N uniform random configurations within the limits",
    )
    b.add_argument("--seed", type=int, default=0, help="random seed for --samples (default 0)")
    b.add_argument(
        "--q-file",
        metavar="FILE",
        help="statistics over the configurations in FILE: .npy, or text/.csv with "
        "one configuration per line (n values [rad | m]); '#' starts a comment",
    )
    b.add_argument(
        "--histogram",
        metavar="FILE",
        help="with --samples/--q-file: write a histogram (.png/.svg) of --hist-index",
    )
    b.add_argument(
        "--hist-index",
        default=None,
        metavar="INDEX",
        help="summary index of the histogram (default worst_relative:F)",
    )
    b.add_argument("--force", action="store_true", help="overwrite an existing --histogram")
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_execution_args(b)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin analyze``."""
    if getattr(args, "samples", None) is not None or getattr(args, "q_file", None):
        return _run_many(args)
    if getattr(args, "histogram", None):
        raise FtpinError("--histogram needs --samples N or --q-file FILE")
    if uses_dask(args):
        raise FtpinError("--workers/--scheduler need --samples N")
    arm = load_arm(args)
    q = configuration_from_args(arm, args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        report = analyze(
            arm,
            q,
            task=args.task or arm.default_task,
            failures=args.failures,
            locked=args.lock,
            free=args.free,
            dynamics=False if args.no_dynamics else None,
        )
    for w in caught:
        print(f"ftpin: warning: {w.message}", file=sys.stderr)
    if args.json:
        print_json(report.to_dict())
    else:
        print(report.to_text())
    return 0


def read_configurations(path: str, n: int) -> np.ndarray:
    """Configurations ``(N, n)`` from a .npy file or a text/CSV file (one per line).

    Raises:
        ConfigurationError: Missing or unreadable file, wrong number of columns, no rows, or
            a row with NaN/inf (named by its row and line).
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigurationError(f"--q-file {path}: no such file")
    lines: list[int] = []
    try:
        if p.suffix.lower() == ".npy":
            Q = np.load(p, allow_pickle=False)
            lines = list(range(1, len(Q) + 1)) if np.ndim(Q) == 2 else []
        else:
            rows: list[list[float]] = []
            with open(p, encoding="utf-8") as fh:
                for lineno, raw in enumerate(fh, start=1):
                    text = raw.split("#", 1)[0].strip()
                    if not text:
                        continue
                    cells = [c for c in text.replace(",", " ").replace(";", " ").split() if c]
                    try:
                        rows.append([float(c) for c in cells])
                    except ValueError:
                        raise ConfigurationError(
                            f"--q-file {path}, line {lineno}: not a list of numbers: {text[:60]!r}"
                        ) from None
                    if len(rows[-1]) != n:
                        raise ConfigurationError(
                            f"--q-file {path}, line {lineno}: {len(rows[-1])} values, but the "
                            f"arm has {n} joints"
                        )
                    lines.append(lineno)
            Q = np.array(rows, dtype=float).reshape(-1, n)
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise ConfigurationError(f"--q-file {path}: cannot read it: {exc}") from None
    Q = np.asarray(Q, dtype=float)
    if Q.ndim != 2 or Q.shape[1] != n:
        raise ConfigurationError(f"--q-file {path}: array of shape {Q.shape}; need (N, {n})")
    if Q.shape[0] == 0:
        raise ConfigurationError(f"--q-file {path}: no configurations (N = 0)")
    bad = np.nonzero(~np.all(np.isfinite(Q), axis=1))[0]
    if bad.size:
        k = int(bad[0])
        where = f", line {lines[k]}" if k < len(lines) else ""
        raise ConfigurationError(
            f"--q-file {path}: configuration row {k} (0-based){where} contains NaN or "
            f"infinite values; every row must be {n} finite joint values"
        )
    return Q


def _run_many(args: argparse.Namespace) -> int:
    from ftpin.analysis.stats import plot_histogram, sample_statistics, statistics_of
    from ftpin.io.files import check_writable

    if args.samples is not None and args.q_file:
        raise FtpinError("give either --samples N or --q-file FILE, not both")
    if args.q or args.q_deg or args.lock or args.free:
        raise FtpinError(
            "--q/--q-deg/--lock/--free name one configuration or scenario; they "
            "cannot be combined with --samples/--q-file"
        )
    if args.samples is not None and args.samples <= 0:
        raise ConfigurationError(
            f"--samples must be a positive number of configurations; got {args.samples}"
        )
    where = execution_from_args(args)
    if args.q_file and uses_dask(args):
        raise FtpinError("--workers/--scheduler run --samples N on Dask, not --q-file")
    if args.histogram:
        from ftpin.analysis.stats import _image_format

        _image_format(args.histogram)
        check_writable(args.histogram, force=args.force)
    arm = load_arm(args)
    progress = False if args.no_progress else None
    kw = dict(
        task=args.task or arm.default_task,
        failures=args.failures,
        dynamics=False if args.no_dynamics else None,
        progress=progress,
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if args.q_file:
            stats = statistics_of(arm, read_configurations(args.q_file, arm.n), **kw)  # type: ignore[arg-type]
        else:
            stats = sample_statistics(arm, args.samples, seed=args.seed, **kw, **where)  # type: ignore[arg-type]
    for w in {str(w.message): w for w in caught}.values():
        print(f"ftpin: warning: {w.message}", file=sys.stderr)
    if args.histogram:
        index = args.hist_index or f"worst_relative:{stats.failures}"
        plot_histogram(stats, index, args.histogram, force=args.force)
    if args.json:
        print_json(stats.to_dict())
    else:
        print(stats.to_text())
        if args.histogram:
            print(f"wrote {args.histogram}")
    return 0
