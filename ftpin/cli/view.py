"""``ftpin view``: a MeshCat view of a failure scenario, live on 127.0.0.1 or as one HTML file."""

from __future__ import annotations

import argparse
import signal
from types import FrameType
from typing import Any

from ftpin import FailureSetError, FtpinError
from ftpin.cli import options
from ftpin.cli.common import (
    add_robot_args,
    add_scenario_args,
    check_outputs,
    configuration_from_args,
    load_arm,
)
from ftpin.cli.failure_physics import add_gravity_arg, gravity_from_args
from ftpin.workspace import load_workspace

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin view``."""
    p = sub.add_parser(
        "view",
        help="show a failure scenario in MeshCat (live on 127.0.0.1, or --html FILE)",
        description="Draw the arm at a configuration with its locked joints (red, padlock) "
        "and free-swinging joints (amber, arrow) marked, the manipulability ellipsoid at the "
        "tool before (blue) and after (purple) the failure, an animation of the self-motion "
        "that remains and of the free-swinging joints falling under gravity, and a panel "
        "with the indices. Without --html a live viewer is served on 127.0.0.1 until Ctrl-C; "
        "with --html one self-contained file is written that opens in any browser, with no "
        "server and no network.",
    )
    add_robot_args(p)
    add_scenario_args(
        p,
        locked_help="joints locked by a brake",
        free_help="joints swinging freely",
    )
    p.add_argument(
        "--worst",
        type=options.integer(),
        default=None,
        metavar="F",
        help="show the worst F-joint locked failure at the configuration (minimum relative "
        "manipulability); not with --lock",
    )
    p.add_argument(
        "--html",
        type=options.nonempty("a file name"),
        metavar="FILE",
        help="write a self-contained HTML file instead",
    )
    p.add_argument("--force", action="store_true", help="overwrite an existing --html file")
    p.add_argument(
        "--rotational",
        action="store_true",
        help="draw the rotational (angular velocity) ellipsoid instead of the translational",
    )
    p.add_argument(
        "--dynamic",
        action="store_true",
        help="also draw the acceleration ellipsoid J H^-1 (needs inertia in the URDF)",
    )
    p.add_argument(
        "--no-animation", action="store_true", help="no self-motion / free-swinging animation"
    )
    p.add_argument(
        "--swing-time",
        type=options.positive_float("MAX_SWING_TIME", unit="s"),
        default=None,
        metavar="S",
        help="simulated time of the free-swinging joints [s] (default 2)",
    )
    add_gravity_arg(
        p,
        "animate the free fall of the free-swinging joints (the healthy joints keeping their "
        "holding torques, the locked ones braked) and show each joint's holding torque and "
        "margin in the panel,",
    )
    p.add_argument(
        "--panel",
        choices=("open", "collapsed", "none"),
        default="open",
        help="scenario panel of the HTML page (default open)",
    )
    p.add_argument(
        "--open", action="store_true", help="open the page in a web browser when there is one"
    )
    p.add_argument(
        "--workspace",
        type=options.nonempty("a .npz file"),
        default=None,
        metavar="FTW.npz",
        help="draw a failure-tolerant workspace written by `ftpin workspace ROBOT --npz "
        "FILE` for this arm: W as faint points, the FTW as solid cubes, and the artificial "
        "limits as wedges on the joints (docs/theory.md §7)",
    )
    p.add_argument(
        "--workspace-tolerant",
        action="store_true",
        help="with --workspace, also the cells tolerant to the worst single failure (red)",
    )
    p.set_defaults(func=run)


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin view``."""
    # imported here, not at the top: MeshCat and its server add about a second to the start
    # of every other ftpin command (the same reason ``ftpin.viz`` loads lazily in ``ftpin``)
    from ftpin.viz import (
        FailureScene,
        LocalMeshcatServer,
        ServerError,
        draw_workspace,
        has_display,
        open_url,
    )

    if args.swing_time is not None and args.no_animation:
        raise FtpinError("--swing-time sets the animation; not with --no-animation")
    if args.worst is not None and (args.lock or args.free):
        raise FailureSetError(
            "--worst picks the locked joints itself; do not combine it with --lock or --free"
        )
    check_outputs(args, args.html, inputs=(args.robot, args.srdf, args.workspace))
    if args.workspace_tolerant and not args.workspace:
        raise FtpinError("--workspace-tolerant needs --workspace FTW.npz")
    arm = load_arm(args)
    stored = None
    if args.workspace:  # a bad file or another arm's fails before the scene is built
        stored = load_workspace(args.workspace)
        stored.check_arm(arm, args.workspace)
    q = configuration_from_args(arm, args)
    options: dict[str, Any] = {
        "task": args.task or arm.default_task,
        "rotational": args.rotational,
        "dynamic": args.dynamic,
        "animate": not args.no_animation,
        "swing_duration": 2.0 if args.swing_time is None else args.swing_time,
        "gravity": gravity_from_args(args),
    }
    if args.worst is not None:
        scene = FailureScene.worst_failure(arm, q, args.worst, **options)
    else:
        scene = FailureScene(arm, q, locked=args.lock, free=args.free, **options)
    print(scene.summary)
    if stored is not None:
        cells = draw_workspace(scene, stored, tolerant=args.workspace_tolerant)
        unit = f"m^{stored.grid.dim}"
        cell = stored.grid.cell_measure
        print(
            f"workspace {args.workspace}: W {cells['w'] * cell:.4g} {unit} ({cells['w']} cells, "
            f"points), FTW {cells['ftw'] * cell:.4g} {unit} ({cells['ftw']} cubes), "
            f"{stored.grid.resolution:g} m cells; artificial limits as wedges on the joints"
        )
    if args.html:
        path = scene.save_html(args.html, force=args.force, panel=args.panel)
        size = path.stat().st_size / 1e6
        print(f"ftpin: wrote {path} ({size:.1f} MB, self-contained: no server or network needed)")
        if args.open and has_display():
            open_url(path.resolve().as_uri())
        else:
            print(
                f"ftpin: open it in any web browser (e.g. `xdg-open {path}`, or copy it to a "
                f"machine with a browser)"
            )
        return 0

    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    server: LocalMeshcatServer | None = None
    try:
        try:
            server = scene.show(mode="live", open_browser=args.open)
        except ServerError as exc:
            raise ServerError(f"{exc}; use --html FILE for a view that needs no server") from None
        if not args.open and not has_display():
            port = server.web_url.rsplit(":", 1)[1].split("/")[0]
            print(
                f"ftpin: no display here: open {server.web_url} in a browser on this "
                f"machine, forward the port (ssh -L {port}:127.0.0.1:{port} HOST), or use "
                f"--html FILE for a file that needs no server"
            )
        print("ftpin: serving until Ctrl-C", flush=True)
        server.wait_until_stopped()
    except KeyboardInterrupt:
        pass
    finally:
        if server is not None:
            server.stop()
        signal.signal(signal.SIGTERM, previous)
    print("ftpin: viewer stopped")
    return 0
