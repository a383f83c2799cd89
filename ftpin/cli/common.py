"""Argument and output helpers shared by the ftpin subcommands.

Input: :func:`add_robot_args` / :func:`add_arm_source_args` / :func:`load_arm` /
:func:`configuration_from_args` (the arm and its configuration). Output:
:func:`add_output_args` (``-o/--output``, ``--force``, ``--json``, the one set of output
options of every command that writes an arm),
:func:`check_outputs` (refuse existing files before any work), :func:`emit_design` and
:func:`emit_table` (write and print), :func:`print_result` and :func:`wrote`.

Every command that writes an arm prints, with ``--json``, the paths it wrote under
``urdf_path`` and ``srdf_path`` (``null`` when nothing was written).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ftpin import (
    BUILTIN_ROBOTS,
    EXAMPLE_ROBOTS,
    Arm,
    ConfigurationError,
    DHTable,
    FtpinError,
    indices,
)
from ftpin.cli import options
from ftpin.design import Design
from ftpin.io import check_writable, configuration_from_degrees, write_text_atomic
from ftpin.io.urdf import DEFAULT_DENSITY, from_dh, output_paths, srdf_from_dh, write_documents

__all__ = [
    "DESIGN_JSON_KEYS",
    "NOTES",
    "TABLE_JSON_KEYS",
    "TASK_CHOICES",
    "add_arm_source_args",
    "add_design_args",
    "add_output_args",
    "add_restarts_arg",
    "add_robot_args",
    "add_scenario_args",
    "add_seed_arg",
    "add_table_args",
    "add_weighted_arg",
    "check_failure_sets",
    "check_outputs",
    "configuration_from_args",
    "emit_design",
    "emit_table",
    "joint_values",
    "load_arm",
    "print_result",
    "wrote",
]

TASK_CHOICES = "spatial, position, orientation, planar, or task rows such as vx,vy,wz"
"""What ``--task`` accepts."""

DESIGN_JSON_KEYS = "exists, reason, m, n, f, task, jacobian, value, bound, q_nominal, urdf, srdf"
"""The ``--json`` keys of the design commands (``urdf``/``srdf``: the paths written)."""

TABLE_JSON_KEYS = "convention, angle_unit, rows (rad, m), q_nominal, urdf, srdf, task"
"""The ``--json`` keys of the commands that emit a DH table (``urdf``/``srdf``: the text)."""


def add_robot_args(p: argparse.ArgumentParser) -> None:
    """ROBOT positional plus --tip, --srdf, --reference, --q / --q-deg, --task."""
    p.add_argument(
        "robot",
        metavar="ROBOT",
        type=options.nonempty("a URDF file or a robot name (see `ftpin robots`)"),
        help="a URDF file, or an example-robot-data arm (see `ftpin robots`)",
    )
    p.add_argument(
        "--tip",
        type=options.nonempty("a frame name"),
        help="tool frame (default: the SRDF end effector, else the end of the longest chain "
        "without finger or gripper joints)",
    )
    p.add_argument(
        "--srdf",
        type=options.nonempty("an SRDF file"),
        help="SRDF with reference postures (default: next to the URDF)",
    )
    p.add_argument(
        "--reference",
        type=options.nonempty("an SRDF group_state name"),
        metavar="STATE",
        help="SRDF group_state to use as the reference configuration",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--q",
        nargs="+",
        metavar="Q",
        help="configuration, one value per arm joint "
        "[rad | m] (default: the reference configuration)",
    )
    g.add_argument(
        "--q-deg",
        nargs="+",
        metavar="Q",
        help="configuration in degrees for revolute joints; prismatic joints stay in metres",
    )
    p.add_argument(
        "--task",
        default=None,
        type=options.nonempty(TASK_CHOICES),
        help="spatial, position, orientation, planar, or "
        "a comma list of vx,vy,vz,wx,wy,wz (default: the design's task, else spatial)",
    )
    add_arm_source_args(p)


def add_arm_source_args(p: argparse.ArgumentParser) -> None:
    """``--hold``, ``--package-dir`` and ``--xacro-arg``: how the arm is read from its files."""
    p.add_argument(
        "--hold",
        action="append",
        default=[],
        type=options.nonempty("JOINT or JOINT=VALUE"),
        metavar="JOINT[=VALUE]",
        help="take JOINT out of the arm and hold it at VALUE [rad | m; or e.g. 30deg] "
        "(default: its value in the reference posture); repeatable",
    )
    p.add_argument(
        "--package-dir",
        action="append",
        default=[],
        type=options.nonempty("a folder"),
        metavar="DIR",
        help="folder holding ROS packages, for package:// meshes and xacro's $(find PKG) "
        "(default: the parent of the package holding the file, and its folder); repeatable",
    )
    p.add_argument(
        "--xacro-arg",
        action="append",
        default=[],
        type=options.nonempty("NAME=VALUE"),
        metavar="NAME=VALUE",
        help="value of a .xacro file's $(arg NAME); repeatable",
    )


def joint_values(items: list[str], flag: str = "--hold") -> dict[str, float | None]:
    """``JOINT[=VALUE]`` items of ``flag`` (``--hold``, ``--lock``): joint -> value [rad | m]
    or None (no value given); ``30deg`` is in degrees."""
    out: dict[str, float | None] = {}
    for item in items:
        name, eq, text = (part.strip() for part in item.partition("="))
        value: float | None = None
        if eq:
            number = text[:-3] if text.endswith("deg") else text
            try:
                value = float(number)
            except ValueError:
                raise options.CommandLineError(
                    f"{flag} {item}: {text!r} is not a number (JOINT=VALUE in rad or m, or "
                    "JOINT=30deg)",
                    prog="ftpin",
                ) from None
            value = float(np.radians(value)) if text.endswith("deg") else value
        out[name] = value
    return out


def load_arm(args: argparse.Namespace, robot: str | None = None) -> Arm:
    """The arm named by ``robot`` (default ``args.robot``) with the --tip, --srdf,
    --reference, --hold, --package-dir and --xacro-arg options; says on stderr which tool
    frame and joints ftpin chose when --tip did not say (a line of :data:`NOTES`).

    Raises:
        CommandLineError: A --xacro-arg that is not NAME=VALUE.
        FtpinError: What :meth:`ftpin.Arm.load` refuses: --srdf, --package-dir or
            --xacro-arg with a named arm (it has its own files), --reference with an arm built
            into ftpin (it has no SRDF).
    """
    robot = str(args.robot if robot is None else robot)
    name = robot.strip().lower()
    named = not Path(robot).exists() and name in (*BUILTIN_ROBOTS, *EXAMPLE_ROBOTS)
    flags = {"srdf": "srdf", "reference": "reference", "package_dirs": "package_dir"}
    kwargs: dict[str, Any] = {
        k: getattr(args, f) for k, f in flags.items() if getattr(args, f, None)
    }
    if getattr(args, "hold", None):
        kwargs["hold"] = joint_values(args.hold)
    if getattr(args, "xacro_arg", None):
        pairs = [a.partition("=") for a in args.xacro_arg]
        if bad := [a for a, (_, eq, _) in zip(args.xacro_arg, pairs, strict=True) if not eq]:
            raise options.CommandLineError(f"--xacro-arg {bad[0]}: give NAME=VALUE", prog="ftpin")
        kwargs["xacro_args"] = {k.strip(): v for k, _, v in pairs}
    arm = Arm.load(robot, getattr(args, "tip", None), **kwargs)
    if not getattr(args, "tip", None) and not named:
        held = "".join(f"; held: {k}={v:.6g}" for k, v in arm.held.items())
        NOTES.append(
            f"ftpin: note: tool frame {arm.tip} ({arm.tip_source}; --tip FRAME chooses "
            f"another); arm joints "
            f"{', '.join(arm.joint_names)} (--hold JOINT[=VALUE] takes one out){held}"
        )
    return arm


NOTES: list[str] = []
"""Lines :func:`ftpin.cli.main.main` prints on stderr after a command that succeeded (what
ftpin chose for the user); a refused command prints its one error line only."""


def _floats(values: list[str], flag: str) -> np.ndarray:
    out = []
    for v in values:
        try:
            out.append(float(v))
        except ValueError:
            raise ConfigurationError(f"{flag}: {v!r} is not a number") from None
    return np.array(out)


def configuration_from_args(arm: Arm, args: argparse.Namespace) -> np.ndarray | None:
    """The configuration [rad | m] from --q, or from --q-deg (degrees for angular joints only)."""
    if getattr(args, "q", None):
        return _floats(args.q, "--q")
    if getattr(args, "q_deg", None):
        q = _floats(args.q_deg, "--q-deg")
        if q.shape[0] != arm.n:
            return q  # the arm reports the length mismatch with its joint names
        return configuration_from_degrees(q, arm.joint_types)
    return None


def add_scenario_args(p: argparse.ArgumentParser, *, locked_help: str, free_help: str) -> None:
    """Add ``--lock JOINT...`` and ``--free JOINT...``: the joints of a failure scenario that are
    locked by a brake and that swing free (joint names; checked by the analysis)."""
    for flag, text in (("--lock", locked_help), ("--free", free_help)):
        p.add_argument(
            flag,
            type=options.nonempty("a joint name"),
            nargs="+",
            default=[],
            metavar="JOINT",
            help=text,
        )


def add_weighted_arg(p: argparse.ArgumentParser) -> None:
    """Add ``--weighted effort|velocity|none`` (the limit-weighted indices; default none)."""
    p.add_argument(
        "--weighted",
        choices=("effort", "velocity", "none"),
        default="none",
        help="limit-weighted indices: effort scales the joint torques of the dynamic indices "
        "by the URDF's effort limits (J H^-1 T), velocity the joint rates of the kinematic "
        "ones by its velocity limits (J diag(qdot_max)); docs/theory.md §3 (default none)",
    )


def check_failure_sets(arm: Arm, failures: int | None) -> None:
    """Refuse, before any work, an f whose failure sets sum_{k=1..f} C(n, k) exceed the limit
    (:func:`ftpin.indices.count_failure_sets`, the one check of that bound).

    ``failures`` outside ``1..n`` and ``None`` (the default, at most 2) are left to the
    analysis, which names the valid range.

    Raises:
        LimitError: Over :data:`ftpin.limits.MAX_FAILURE_SETS`.
    """
    if failures is None or not 1 <= failures <= arm.n:
        return
    indices.count_failure_sets(arm.n, failures)


def print_result(args: argparse.Namespace, data: Any, text: str, *, save: str | None = None) -> int:
    """Print ``data`` as JSON with ``--json``, else ``text``; returns exit status 0.

    Args:
        args: The parsed options (``--json``, ``--force``).
        data: The result as JSON (a dict or a list).
        text: The result as text.
        save: Also write the JSON to this file (atomic; ``--force`` to overwrite).
    """
    as_json = getattr(args, "json", False)
    dump = json.dumps(data, indent=2, allow_nan=False) + "\n" if save or as_json else ""
    if save:
        write_text_atomic(save, dump, force=args.force)
    if as_json:
        sys.stdout.write(dump)
    else:
        print(text)
    return 0


def wrote(*paths: str | os.PathLike[str] | None) -> str:
    """``"\\nwrote PATH"`` for each path given (``None`` and ``""`` left out)."""
    return "".join(f"\nwrote {p}" for p in paths if p)


def add_design_args(
    p: argparse.ArgumentParser, *, n_required: bool, n_help: str, kind_help: str, task_help: str
) -> None:
    """``--m``, ``--n``, ``--failures/-f``, ``--kind`` and ``--task`` of a design request.

    Args:
        p: The design command's parser.
        n_required: Whether ``--n`` must be given (else it defaults to ``None``).
        n_help, kind_help, task_help: The command's help for ``--n``, ``--kind`` and ``--task``.
    """
    p.add_argument("--m", type=options.integer(), required=True, help="task dimension (1..6)")
    p.add_argument(
        "--n",
        type=options.count("MAX_DESIGN_JOINTS", unit="joints"),
        **({"required": True} if n_required else {"default": None}),
        help=n_help,
    )
    p.add_argument(
        "--failures", "-f", type=options.integer(), default=2, help="number of failures (default 2)"
    )
    p.add_argument(
        "--kind",
        default=None,
        type=options.nonempty("position, orientation, spatial or planar"),
        help=kind_help,
    )
    p.add_argument(
        "--task",
        default=None,
        type=options.nonempty("task rows such as vx,vy,wz"),
        help=task_help,
    )


def add_seed_arg(p: argparse.ArgumentParser, *, help: str) -> None:
    """``--seed``: a random seed (default 0), with the command's ``help``."""
    p.add_argument("--seed", type=options.seed(), default=0, help=help)


def add_restarts_arg(p: argparse.ArgumentParser, *, default: int, help: str) -> None:
    """``--restarts``: starts of a search, at most :data:`ftpin.limits.MAX_RESTARTS`."""
    p.add_argument(
        "--restarts",
        type=options.count("MAX_RESTARTS", unit="starts"),
        default=default,
        help=help,
    )


def add_output_args(p: argparse.ArgumentParser, *, json_keys: str) -> None:
    """``-o/--output``, ``--force`` and ``--json`` (whose help lists ``json_keys``)."""
    p.add_argument(
        "-o",
        "--output",
        type=options.nonempty("a file name"),
        default=None,
        metavar="ARM.urdf",
        help="write the arm as URDF here and the SRDF (group_state 'nominal', the task) next "
        "to it as <stem>.srdf; without it nothing is written",
    )
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.add_argument(
        "--json",
        action="store_true",
        help=f"print the result as JSON: {{{json_keys}, urdf_path, srdf_path, ...}}",
    )


def add_table_args(p: argparse.ArgumentParser) -> None:
    """Options of the commands that emit a DH table as URDF: --name, --density, --link-radius."""
    p.add_argument(
        "--name",
        type=options.nonempty("a robot name"),
        default=None,
        help="robot name (default: the table's)",
    )
    p.add_argument(
        "--density",
        type=options.positive_float(),
        default=DEFAULT_DENSITY,
        metavar="KG_M3",
        help=f"density of the link primitives when the table has no masses "
        f"(default {DEFAULT_DENSITY:g} kg/m^3)",
    )
    p.add_argument(
        "--link-radius",
        type=options.positive_float(),
        default=None,
        metavar="M",
        help="radius of the link rods [m] (default 4%% of the largest length)",
    )


def check_outputs(
    args: argparse.Namespace,
    *more: str | None,
    inputs: Iterable[str | None] = (),
    endings: Mapping[str, tuple[str | None, str]] | None = None,
) -> None:
    """Refuse bad output files before any work: ``-o`` and its ``.srdf`` (the arm of
    :func:`add_output_args`, unless ``endings`` names ``-o``), ``more``, and the files of
    ``endings`` (flag -> (path or None, the suffix it must end in)).

    Refused: a wrong suffix, an existing file (without ``--force``), a ``-o`` ending in
    ``.srdf`` (:func:`ftpin.io.urdf.output_paths`), two outputs naming one file, and an output
    naming one of the command's ``inputs`` (even with ``--force``: the run would destroy what
    it reads). Files are compared by their real path (symbolic links and ``..`` resolved).

    Raises:
        OutputExistsError: An output exists and ``--force`` is not given.
        FtpinError: Any other refused output (names the file and what it is named as).
    """
    ends = dict(endings or {})
    for flag, (name, suffix) in ends.items():
        if name and Path(name).suffix.lower() != suffix:
            raise FtpinError(f"{flag} {name!r} must end in {suffix}")
    urdf: list[Path] = []
    if getattr(args, "output", None) is not None and "-o" not in ends:
        urdf = [p for p in output_paths(args.output, srdf=True, force=args.force) if p]
    paths = [Path(p) for p in (*more, *(p for p, _ in ends.values())) if p]
    seen: dict[str, Path] = {}
    for path in [*urdf, *paths]:
        real = os.path.realpath(path)
        if real in seen:
            same = f"{path} is named twice" if seen[real] == path else f"{seen[real]} and {path}"
            raise FtpinError(f"output files must differ: {same} (one file)")
        seen[real] = path
    for source in (Path(p) for p in inputs if p):
        if os.path.realpath(source) in seen and source.is_file():
            raise FtpinError(
                f"output file {seen[os.path.realpath(source)]} is the input file {source}; write "
                f"to another file (even --force does not overwrite the file a command reads)"
            )
    for path in paths:
        check_writable(path, force=args.force)


def _write_arm(
    args: argparse.Namespace, write: Callable[[str], tuple[Path, Path | None]]
) -> tuple[dict[str, str | None], str]:
    """``write(-o)`` when ``-o`` asks: the paths written as ``urdf_path``/``srdf_path`` (or
    ``null``) and the line saying so (empty when nothing was written)."""
    if args.output is None:
        return {"urdf_path": None, "srdf_path": None}, ""
    urdf, srdf = write(args.output)
    return {"urdf_path": str(urdf), "srdf_path": str(srdf)}, f"wrote {urdf} and {srdf}"


def emit_design(
    design: Design, args: argparse.Namespace, extra: Mapping[str, Any] | None = None
) -> int:
    """Write the design's URDF/SRDF when ``-o`` asks and print it (text or JSON).

    JSON: ``Design.to_dict()`` with ``urdf``/``srdf`` (the paths written, or ``null``), the
    same paths as ``urdf_path``/``srdf_path``, and ``extra``.
    """
    paths, done = _write_arm(args, lambda out: design.write(out, force=args.force))
    data = design.to_dict() | {"urdf": paths["urdf_path"], "srdf": paths["srdf_path"]}
    data |= paths | dict(extra or {})
    return print_result(args, data, str(design) + (f"\n{done}" if done else ""))


def emit_table(
    table: DHTable,
    args: argparse.Namespace,
    *,
    task: str = "spatial",
    extra: Mapping[str, Any] | None = None,
) -> int:
    """Emit ``table`` as URDF + SRDF, write them when ``-o`` asks, and print (text or JSON).

    JSON: the table (``convention``, ``angle_unit``, ``name``, ``rows`` [rad, m],
    ``q_nominal``, ``base``, ``tool``), ``task``, ``jacobian``, the documents' text as
    ``urdf``/``srdf``, the paths written as ``urdf_path``/``srdf_path``, and ``extra``.
    """
    name = args.name or None  # None: the table's
    urdf_xml = from_dh(table, name=name, density=args.density, link_radius=args.link_radius)
    srdf_xml = srdf_from_dh(table, name=name, task=task)
    paths, done = _write_arm(
        args, lambda out: write_documents(out, urdf_xml, srdf_xml, force=args.force)
    )
    data: dict[str, Any] = {
        "convention": table.convention,
        "angle_unit": "rad",
        "name": args.name or table.name,
        "rows": table.rows(),
        "q_nominal": [float(x) for x in table.q_nominal],
        "base": [list(r) for r in table.base],
        "tool": [list(r) for r in table.tool],
        "task": task,
        "jacobian": table.jacobian().tolist(),
        "urdf": urdf_xml,
        "srdf": srdf_xml,
        **paths,
        **dict(extra or {}),
    }
    tail = done or "(nothing written; pass -o ARM.urdf to write the URDF and SRDF)"
    return print_result(args, data, f"{table}\n{tail}")
