"""``ftpin map``: an index over a grid of two joints, as a contour/mesh plot and a raw grid."""

from __future__ import annotations

import argparse
import os

import numpy as np

from ftpin import Arm, FtpinError, configuration_map, physics
from ftpin.analysis import MAP_INDICES, labelled, parse_map_index
from ftpin.cli import options
from ftpin.cli.common import (
    add_robot_args,
    add_seed_arg,
    add_weighted_arg,
    check_outputs,
    configuration_from_args,
    joint_values,
    load_arm,
    wrote,
)
from ftpin.cli.execution_args import add_execution_args, execution_from_args
from ftpin.cli.failure_physics import add_gravity_arg, gravity_from_args
from ftpin.io import configuration_from_degrees

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin map``."""
    p = sub.add_parser(
        "map",
        help="an index over a grid of two joints (contour/mesh plot, raw .npz grid)",
        description="Evaluate a fault-tolerance index on a grid over two joints, the other "
        "joints fixed (at --q/--q-deg, default the reference configuration), and save a "
        "contour plot (--png/--svg), a 3-D mesh (--surface) and the raw grid (--npz). "
        f"Indices: {', '.join(MAP_INDICES)}.",
    )
    add_robot_args(p)
    p.add_argument(
        "--joints",
        type=options.nonempty("a joint name"),
        nargs=2,
        metavar=("X", "Y"),
        help="the two grid joints (arm joint names); required unless --over-workspace",
    )
    p.add_argument(
        "--index",
        type=options.nonempty("an index name such as worst_relative"),
        required=True,
        help="index to map, e.g. worst_relative, "
        "condition_number, dynamic_free:joint3 (see the description)",
    )
    p.add_argument(
        "--grid",
        nargs="+",
        type=options.integer(),
        default=[181],
        metavar="G",
        help="grid points per joint (one number, or two for X and Y; default 181)",
    )
    for axis in ("x", "y"):
        p.add_argument(
            f"--{axis}-range",
            nargs=2,
            type=options.finite_float(),
            metavar=("LO", "HI"),
            help=f"range of {axis.upper()} in degrees (metres for prismatic); default its limits",
        )
    p.add_argument(
        "--png", type=options.nonempty("a file name"), metavar="FILE", help="write the plot as PNG"
    )
    p.add_argument(
        "--svg",
        nargs="?",
        const="",
        metavar="FILE",
        help="write the plot as SVG (without FILE: next to --png, same stem)",
    )
    p.add_argument(
        "--npz",
        type=options.nonempty("a file name"),
        metavar="FILE",
        help="write the raw grid (x, y, values) as .npz",
    )
    add_weighted_arg(p)
    add_gravity_arg(p, "the physics indices (holding_margin, holding_torque, arrest_margin)")
    p.add_argument(
        "--over-workspace",
        action="store_true",
        help="--index holding_margin over the post-failure workspace of the --lock joints: "
        "the best margin per cell (docs/theory.md §9.5); --png, --npz",
    )
    p.add_argument(
        "--lock",
        action="append",
        metavar="J[=VALUE]",
        help="with --over-workspace: lock joint J at VALUE [rad | m; or e.g. 30deg] (default "
        "its reference value); repeatable",
    )
    p.add_argument(
        "--resolution",
        type=options.finite_float(),
        metavar="H",
        help="with --over-workspace: cell edge [m] (default reach / 60, or / 30 in 3-D)",
    )
    p.add_argument(
        "--samples",
        type=options.integer(),
        default=100_000,
        help="with --over-workspace: configurations sampled (default 100000)",
    )
    add_seed_arg(p, help="with --over-workspace: random seed of the samples (default 0)")
    p.add_argument("--surface", action="store_true", help="3-D mesh plot instead of contours")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    add_execution_args(p)
    p.set_defaults(func=run)


def _range(arm: Arm, col: int, given: list[float] | None) -> tuple[float, float] | None:
    """``--x-range``/``--y-range`` of joint ``col`` [deg | m] in [rad | m]."""
    if given is None:
        return None
    lo, hi = configuration_from_degrees(given, [arm.joint_types[col]] * 2).tolist()
    return (lo, hi)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin map``."""
    svg = args.svg
    if svg == "":
        if not args.png:
            raise FtpinError("--svg without a file name needs --png to name it after")
        svg = os.path.splitext(args.png)[0] + ".svg"
    where = execution_from_args(args, progress=True)
    if not (args.png or svg or args.npz):
        raise FtpinError("nothing to write: give --png FILE, --svg FILE and/or --npz FILE")
    if len(args.grid) > 2:
        raise FtpinError(f"--grid takes one or two numbers; got {len(args.grid)}")
    files = {"--png": (args.png, ".png"), "--svg": (svg, ".svg"), "--npz": (args.npz, ".npz")}
    check_outputs(args, endings=files)  # before any computation
    if args.over_workspace:
        return _over_workspace(args, svg)
    if not args.joints:
        raise FtpinError("give the two grid joints: --joints X Y (or --over-workspace)")
    arm = load_arm(args)
    q = configuration_from_args(arm, args)
    gravity = gravity_from_args(args)
    parse_map_index(args.index, arm)  # bad names fail before the joints are looked at
    cols = arm.joint_indices(args.joints)
    cmap = configuration_map(
        arm,
        args.index,
        args.joints,
        grid=args.grid,
        q=q,
        x_range=_range(arm, cols[0], args.x_range),
        y_range=_range(arm, cols[1], args.y_range),
        task=args.task or arm.default_task,
        weighted=args.weighted,
        gravity=gravity,
        **where,
    )
    if args.npz:
        cmap.save_npz(args.npz, force=args.force)
    if args.png:
        cmap.plot(args.png, surface=args.surface, force=args.force)
    if svg:
        cmap.plot(svg, surface=args.surface, force=args.force)
    v = cmap.values
    finite = np.isfinite(v)
    gy, gx = v.shape
    lines = [
        f"{cmap.robot}: {labelled(cmap.label, cmap.unit)} over {cmap.joints[0]} x "
        f"{cmap.joints[1]} ({gx} x {gy} grid, task {cmap.task})"
    ]
    if finite.any():

        def at(a: int, b: int) -> str:
            xs = [cmap.x[b], cmap.y[a]]
            return ", ".join(
                f"{n}={np.degrees(x):.4g} deg" if ang else f"{n}={x:.4g} m"
                for n, x, ang in zip(cmap.joints, xs, cmap.angular, strict=True)
            )

        for word, pick in (("min", np.nanargmin), ("max", np.nanargmax)):
            i, j = np.unravel_index(pick(np.where(finite, v, np.nan)), v.shape)
            lines.append(f"{word} {v[i, j]:.6g} at {at(int(i), int(j))}")
    undefined = int((~finite).sum())
    if undefined:
        lines.append(f"{undefined} grid point(s) undefined or infinite (singular configurations)")
    if cmap.degenerate:
        lines.append(f"note: {cmap.degenerate}")
    if cmap.clip_note and (args.png or svg):
        lines.append(f"plot: {cmap.clip_note} (the values above it are drawn at it)")
    print("\n".join(lines) + wrote(args.png, svg, args.npz))
    return 0


def _over_workspace(args: argparse.Namespace, svg: str | None) -> int:
    """``ftpin map --index holding_margin --over-workspace --lock J[=VALUE] ...``."""
    if args.index != "holding_margin" or svg or args.joints or not args.lock:
        raise FtpinError(
            "--over-workspace maps --index holding_margin over the cells the --lock joints "
            "leave; give --lock J[=VALUE], and --png and/or --npz (not --joints, --svg)"
        )
    arm = load_arm(args)
    result = physics.holding_workspace(
        arm,
        joint_values(args.lock, "--lock"),
        gravity=gravity_from_args(args),
        task=args.task,
        resolution=args.resolution,
        samples=args.samples,
        seed=args.seed,
    )
    if args.npz:
        result.save_npz(args.npz, force=args.force)
    if args.png:
        result.plot(args.png, force=args.force)
    print(result.summary() + wrote(args.npz, args.png))
    return 0
