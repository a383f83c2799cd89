"""``ftpin analyze``: fault-tolerance indices of an arm at a configuration."""

from __future__ import annotations

import argparse
import sys
import warnings

from ftpin import (
    AnalysisRequest,
    Arm,
    ConfigurationError,
    FtpinError,
    FtpinWarning,
    Report,
    analyze,
    sample_statistics,
)
from ftpin.analysis import image_format, plot_histogram, statistics_of
from ftpin.cli import options
from ftpin.cli.common import (
    add_robot_args,
    add_scenario_args,
    add_weighted_arg,
    check_failure_sets,
    check_outputs,
    configuration_from_args,
    load_arm,
    print_result,
)
from ftpin.cli.execution_args import add_execution_args, execution_from_args, uses_dask
from ftpin.cli.failure_physics import (
    add_gravity_arg,
    add_rates_arg,
    gravity_from_args,
    physics_section,
    rates_from_args,
)
from ftpin.io import read_configurations
from ftpin.io.urdf import placeholder_inertia

__all__ = ["register", "run"]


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
        type=options.integer(),
        default=None,
        metavar="F",
        help="largest number of simultaneous failures (default min(2, n - m))",
    )
    add_scenario_args(
        p,
        locked_help="joints of a named scenario that are locked",
        free_help="joints of a named scenario that swing free",
    )
    p.add_argument("--no-dynamics", action="store_true", help="skip the dynamic indices")
    add_weighted_arg(p)
    add_gravity_arg(p, "holding torques and margins of each failure, and the arrest of free joints")
    add_rates_arg(p)
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    b = p.add_argument_group("many configurations (sample statistics)")
    b.add_argument(
        "--samples",
        type=options.count(
            "MAX_CONFIGURATIONS",
            unit="configurations",
            hint="run several smaller runs with different --seed values",
        ),
        metavar="N",
        help="statistics over N uniform random configurations within the limits",
    )
    b.add_argument(
        "--seed", type=options.seed(), default=None, help="random seed for --samples (default 0)"
    )
    b.add_argument(
        "--q-file",
        type=options.nonempty("a file name"),
        metavar="FILE",
        help="statistics over the configurations in FILE: .npy, or text/.csv with "
        "one configuration per line (n values [rad | m]); '#' starts a comment",
    )
    b.add_argument(
        "--histogram",
        type=options.nonempty("a file name"),
        metavar="FILE",
        help="with --samples/--q-file: write a histogram (.png/.svg) of --hist-index",
    )
    b.add_argument(
        "--hist-index",
        type=options.nonempty("a summary index such as worst_relative:2"),
        default=None,
        metavar="INDEX",
        help="summary index of the histogram (default worst_relative:F)",
    )
    b.add_argument("--force", action="store_true", help="overwrite an existing --histogram")
    add_execution_args(b)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin analyze``."""
    if args.seed is not None and args.samples is None:
        raise FtpinError("--seed needs --samples N (it seeds the random configurations)")
    if args.hist_index and not args.histogram:
        raise FtpinError("--hist-index needs --histogram FILE (it picks the histogram's index)")
    if args.samples is not None or args.q_file:
        return _run_many(args)
    if args.histogram:
        raise FtpinError("--histogram needs --samples N or --q-file FILE")
    if uses_dask(args):
        raise FtpinError("--workers/--scheduler need --samples N")
    arm = load_arm(args)
    check_failure_sets(arm, args.failures)
    q = configuration_from_args(arm, args)
    gravity, rates = gravity_from_args(args), rates_from_args(arm, args)
    if gravity is not None:
        arm.require_dynamics()
    if arm.has_dynamics and not args.no_dynamics:
        _warn_placeholder_inertia(arm)
    report = analyze(arm, q, request=_request(args))
    data, lines = physics_section(arm, report, gravity, rates)
    status = print_result(args, report.to_dict() | data, "\n".join([str(report), *lines]))
    for hint in _hints(report, given_q=q is not None):
        print(f"ftpin: hint: {hint}", file=sys.stderr)
    return status


def _request(args: argparse.Namespace) -> AnalysisRequest:
    """The analysis of --task (default the arm's), --failures, --lock, --free, --no-dynamics
    and --weighted."""
    dynamics = False if args.no_dynamics else None
    return AnalysisRequest(
        args.task, args.failures, args.lock, args.free, dynamics, weighted=args.weighted
    )


def _warn_placeholder_inertia(arm: Arm) -> None:
    """Warn when the URDF's masses or inertias look like placeholders (far below what its link
    geometry implies, :func:`ftpin.io.urdf.placeholder_inertia`): its dynamic indices would be
    numbers about placeholders, not about the arm."""
    bodies = placeholder_inertia(arm.model)
    if bodies:
        more = f" (and {len(bodies) - 1} more)" if len(bodies) > 1 else ""
        warnings.warn(
            f"the inertias of {arm.name!r} look like placeholders: {bodies[0].message}{more} "
            "(--no-dynamics leaves the dynamic indices out)",
            FtpinWarning,
            stacklevel=2,
        )


def _hints(report: Report, *, given_q: bool) -> list[str]:
    """Advice on the command line for a report that is hard to read as it is."""
    hints = []
    if report.singular and not given_q:
        hints.append(
            "to analyse another configuration than the singular reference, give it with "
            "--q Q1 Q2 ... [rad; m for prismatic joints] or --q-deg Q1 Q2 ... [deg; m for "
            "prismatic joints]"
        )
    if report.m >= report.n:
        smaller = " or ".join(
            [f"--task {name} (m = {m})" for name, m in _SMALLER_TASKS if m < report.n][:2]
        )
        hints.append(
            f"with n = {report.n} joints and a task of m = {report.m} rows the redundancy is "
            f"r = n - m = {report.n - report.m}: every single failure loses a task direction, "
            f"so every joint is marked '!'"
            + (f"; a task with fewer rows leaves redundancy, e.g. {smaller}" if smaller else "")
        )
    return hints


_SMALLER_TASKS = (("position", 3), ("orientation", 3), ("vx,vy", 2), ("vx", 1))
"""Tasks the r = 0 hint suggests, with their dimension m."""


def _check_hist_index(failures: int, args: argparse.Namespace) -> None:
    """Refuse a ``--hist-index`` that is not a summary index of this run (f = ``failures``)."""
    ks = range(1, failures + 1)
    names = ["manipulability", "min_singular_value", "condition_number"]
    names += [f"worst_relative:{k}" for k in ks]
    if not args.no_dynamics:
        names += ["dynamic_manipulability"]
        names += [f"min_dynamic_{kind}:{k}" for kind in ("locked", "free") for k in ks]
    if args.hist_index not in names:
        raise FtpinError(
            f"--hist-index {args.hist_index!r} is not a summary index of this run; valid: "
            f"{', '.join(names)}"
        )


def _run_many(args: argparse.Namespace) -> int:
    if args.samples is not None and args.q_file:
        raise FtpinError("give either --samples N or --q-file FILE, not both")
    if args.q or args.q_deg or args.lock or args.free or args.gravity is not None or args.rates:
        raise FtpinError(
            "--q/--q-deg/--lock/--free/--gravity/--rates name one configuration or scenario; they "
            "cannot be combined with --samples/--q-file"
        )
    where = execution_from_args(args, progress=True)
    if args.q_file and uses_dask(args):
        raise FtpinError("--workers/--scheduler run --samples N on Dask, not --q-file")
    if args.histogram:
        image_format(args.histogram)
        check_outputs(args, args.histogram)
    arm = load_arm(args)
    request = _request(args)
    failures = request.bind(arm).failures  # checked (within its limit) before the run
    if args.hist_index:
        _check_hist_index(failures, args)
    if args.q_file:
        try:
            Q = read_configurations(args.q_file, arm.n)
        except ConfigurationError as exc:
            raise ConfigurationError(f"--q-file {exc}") from None
        stats = statistics_of(arm, Q, request=request, progress=where["progress"])
    else:
        seed = 0 if args.seed is None else args.seed
        stats = sample_statistics(arm, args.samples, seed=seed, request=request, **where)
    if args.histogram:
        index = args.hist_index or f"worst_relative:{stats.failures}"
        plot_histogram(stats, index, args.histogram, force=args.force)
    text = str(stats) + (f"\nwrote {args.histogram}" if args.histogram else "")
    return print_result(args, stats.to_dict(), text)
