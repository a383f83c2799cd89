"""``ftpin design ...``: the design commands (equal-ft, wrist, optimize, from-jacobian, family).

Each subcommand is a ``_<name>_parser`` that adds its parser and a ``_<name>`` that runs
it; :func:`register` adds the group. Checks and numbers are the API's (:mod:`ftpin.design`);
this module parses, refuses bad outputs before any work, and prints.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ftpin import Arm, DesignError, FtpinError
from ftpin.cli import options
from ftpin.cli.common import (
    DESIGN_JSON_KEYS,
    TABLE_JSON_KEYS,
    add_design_args,
    add_output_args,
    add_restarts_arg,
    add_seed_arg,
    add_table_args,
    check_outputs,
    emit_design,
    emit_table,
    print_result,
)
from ftpin.cli.execution_args import add_execution_args, execution_from_args
from ftpin.design import (
    KINDS,
    LINE_TOL,
    FamilyResult,
    NoEqualDesignError,
    complete_jacobian,
    equal_ft_design,
    optimize_design,
    structure_family,
    synthesize,
    wrist_design,
)
from ftpin.io import TABLE_SUFFIXES, read_jacobian, write_table
from ftpin.workspace import (
    FamilyArm,
    RankedArm,
    family_arms,
    parse_limits,
    position_axes,
    rank_by_workspace,
)

__all__ = ["register"]

Subparsers = argparse._SubParsersAction  # type: ignore[type-arg]


def register(sub: Subparsers) -> None:
    """Add ``ftpin design`` and its subcommands."""
    p = sub.add_parser(
        "design",
        help="design optimally fault-tolerant arms",
        description="Design optimally fault-tolerant arms and emit them as URDF.",
    )
    dsub = p.add_subparsers(dest="design_command", metavar="DESIGN_COMMAND", required=True)
    parsers = (_from_jacobian_parser, _equal_ft_parser, _wrist_parser, _optimize_parser)
    for add in (*parsers, _family_parser):
        add(dsub)


# --------------------------------------------------------------------------- from-jacobian
def _from_jacobian_parser(dsub: Subparsers) -> None:
    p = dsub.add_parser(
        "from-jacobian",
        help="synthesise a DH table and URDF from a design Jacobian",
        description='Read a design Jacobian (.json nested list or {"jacobian": ...}, .npy, '
        ".csv): 6 x n spatial (rows vx vy vz wx wy wz, tool point as origin), or 3 x n with "
        "--kind position|orientation. Columns are read as joint lines (Plücker coordinates); "
        "rounded input within --tol is projected onto the nearest lines. Emits a URDF whose "
        "tool Jacobian (LOCAL_WORLD_ALIGNED) at the nominal configuration is the design.",
    )
    p.add_argument(
        "jacobian",
        type=options.nonempty("a Jacobian file"),
        help="design Jacobian file (.json, .npy, .csv)",
    )
    p.add_argument(
        "--kind",
        choices=tuple(KINDS),
        default="spatial",
        help="what the rows are (default spatial: 6 rows)",
    )
    p.add_argument(
        "--complement",
        type=options.nonempty("wrist, unit or a Jacobian file"),
        metavar="MODE|FILE",
        help="completion of a 3 x n design: 'wrist' (orientation default: axes "
        "through the tool point), 'unit' (unit moments / default unit axes), or a "
        "Jacobian-format file with the 3 x n other block",
    )
    p.add_argument(
        "--joint-types",
        type=options.nonempty("joint types, one letter R/P per joint"),
        metavar="RP..",
        help="joint types, one letter per column (default: detected)",
    )
    p.add_argument(
        "--tol",
        type=options.positive_float(),
        default=LINE_TOL,
        help=f"largest accepted distance of a column from a joint line (default {LINE_TOL:g})",
    )
    p.add_argument(
        "--allow-singular",
        action="store_true",
        help="emit a rank-deficient design anyway (with a warning)",
    )
    p.add_argument(
        "--origin",
        choices=("tool", "base"),
        default="tool",
        help="world origin: the tool point at the nominal configuration (the design "
        "frame, default) or frame 0; the orientation, hence the Jacobian, is the same",
    )
    p.add_argument(
        "--save-table",
        type=options.nonempty("a file name"),
        metavar="FILE",
        help="also write the DH table (.csv, .json, .yaml)",
    )
    add_output_args(p, json_keys=TABLE_JSON_KEYS)
    add_table_args(p)
    p.set_defaults(func=_from_jacobian)


def _from_jacobian(args: argparse.Namespace) -> int:
    J = read_jacobian(args.jacobian)
    complement: Any = args.complement
    named = complement is not None and complement.strip().lower() not in ("wrist", "unit")
    # refuse bad outputs before any work, so a refused run writes nothing
    if args.save_table and Path(args.save_table).suffix.lower() not in TABLE_SUFFIXES:
        raise FtpinError(
            f"--save-table {args.save_table}: unknown DH table format "
            f"{Path(args.save_table).suffix or '(no suffix)'!r}; use {', '.join(TABLE_SUFFIXES)}"
        )
    check_outputs(args, args.save_table, inputs=(args.jacobian, complement if named else None))
    s = synthesize(
        J,
        kind=args.kind,
        complement=read_jacobian(complement) if named else complement,
        joint_types=args.joint_types,
        tol=args.tol,
        allow_singular=args.allow_singular,
        origin=args.origin,
        name=args.name or "ftpin_arm",
    )
    extra: dict[str, Any] = {"projection": s.max_projection, "rank": s.rank, "singular": s.singular}
    extra |= {"jacobian": s.jacobian.tolist(), "task_rows": list(s.task_rows)}
    status = emit_table(s.table, args, task=s.kind, extra=extra)
    if args.save_table:
        write_table(s.table, args.save_table, force=args.force)
    return status


# --------------------------------------------------------------------------- equal-ft
def _equal_ft_parser(dsub: Subparsers) -> None:
    p = dsub.add_parser(
        "equal-ft",
        help="equally fault-tolerant arm for a task dimension, or why none exists",
        description="Design an m-dimensional task arm whose every relative manipulability "
        "for f failures equals the bound sqrt(C(r,f)/C(n,f)) (the dissertation, ch. 5; "
        "docs/theory.md §4), or explain why no such Jacobian exists. Known designs: m=3 n=6 "
        "(the dissertation's pentagon), m=5 n=10 "
        "(Paley conference matrix, task vx,vy,vz,wx,wy), m=6 n=16 (Clebsch graph: no "
        "all-revolute arm found; realised with 4 prismatic + 12 revolute joints).",
    )
    add_design_args(
        p,
        n_required=False,
        n_help="number of joints (default: the smallest n that works)",
        kind_help="position, orientation, spatial or planar (sets the task)",
        task_help="task rows, e.g. vx,vy,vz,wx,wy",
    )
    p.add_argument(
        "--moments",
        choices=("unit", "zero"),
        default="unit",
        help="orientation designs: axes 1 m from the tool point (unit) or through "
        "it (zero, a spherical wrist)",
    )
    p.add_argument(
        "--joint-types",
        type=options.nonempty("auto, revolute, or one letter R/P per joint"),
        default="auto",
        metavar="auto|revolute|RP..",
        help="auto (default: revolute, else revolute + prismatic), revolute, or one letter "
        "R/P per joint",
    )
    add_seed_arg(p, help="random seed of the realisation search (default 0)")
    add_restarts_arg(
        p, default=10, help="starts of the realisation search per joint-type pattern (default 10)"
    )
    add_output_args(p, json_keys=DESIGN_JSON_KEYS)
    p.set_defaults(func=_equal_ft)


def _equal_ft(args: argparse.Namespace) -> int:
    check_outputs(args)
    keywords = {"task": args.task, "kind": args.kind, "moments": args.moments}
    keywords |= {"joint_types": args.joint_types, "seed": args.seed, "restarts": args.restarts}
    try:
        design = equal_ft_design(args.m, args.n, args.failures, **keywords)
    except NoEqualDesignError as none:
        if args.output is not None:
            raise
        answer = none.answer.to_dict() | ({"n": None} if args.n is None else {})
        data = {"exists": answer["exists"], "reason": answer["reason"], "m": args.m}
        data |= {"n": answer["n"], "f": args.failures}
        data |= dict.fromkeys(("task", "jacobian", "value", "bound", "q_nominal", "urdf", "srdf"))
        data |= {"bound": answer.get("bound"), "existence": answer}
        return print_result(args, data, str(none.answer))
    return emit_design(design, args)


# --------------------------------------------------------------------------- wrist
def _wrist_parser(dsub: Subparsers) -> None:
    p = dsub.add_parser(
        "wrist",
        help="optimally fault-tolerant 4-joint (or 6-joint) spherical wrist",
        description="The 3 x 4 orientational wrist Jacobian (7.11) with twist alpha and "
        "rotation beta: every single-failure relative manipulability 1/2. alpha or beta a "
        "multiple of 180 deg is singular and refused. --joints 6 gives (7.19).",
    )
    for angle, what in (("alpha", "twist alpha"), ("beta", "rotation beta")):
        p.add_argument(
            f"--{angle}",
            type=options.finite_float(),
            help=f"{what} [deg] (default 120)",
        )
    p.add_argument(
        "--isotropic",
        action="store_true",
        help="use the isotropic wrist (alpha = 109.47, beta = 90 deg; max w)",
    )
    p.add_argument(
        "--joints",
        type=int,
        choices=(4, 6),
        default=4,
        help="4 (7.11) or 6 ((7.19), equally fault tolerant to two failures)",
    )
    add_output_args(p, json_keys=DESIGN_JSON_KEYS)
    p.set_defaults(func=_wrist)


def _wrist(args: argparse.Namespace) -> int:
    angles = {k: v for k, v in (("alpha", args.alpha), ("beta", args.beta)) if v is not None}
    if angles and (args.isotropic or args.joints == 6):
        fixed = "--isotropic" if args.isotropic else "--joints 6"
        given = " and ".join(f"--{k}" for k in angles)
        raise FtpinError(f"{given} cannot be combined with {fixed}, which fixes them")
    if args.isotropic and args.joints == 6:
        raise FtpinError("--isotropic picks the angles of the 4-joint wrist; not with --joints 6")
    check_outputs(args)  # the angles: wrist_design's defaults (120 deg) unless given
    design, extra = wrist_design(**angles, joints=args.joints, isotropic=args.isotropic)
    return emit_design(design, args, extra)


# --------------------------------------------------------------------------- optimize
def _optimize_parser(dsub: Subparsers) -> None:
    p = dsub.add_parser(
        "optimize",
        help="maximise the worst-case relative manipulability (Grassmannian search)",
        description="Maximise min over all f-joint failure sets of the relative "
        "manipulability, over the null spaces of m x n Jacobians (seeded restarts, smooth "
        "soft-min then a minimax polish), report it next to the bound sqrt(C(r,f)/C(n,f)) and "
        "realise the result as an arm.",
    )
    add_design_args(
        p,
        n_required=True,
        n_help="number of joints",
        kind_help="position, orientation, spatial or planar",
        task_help="task rows, e.g. vx,vy,wz",
    )
    add_seed_arg(p, help="random seed (default 0)")
    add_restarts_arg(p, default=8, help="optimisation starts (default 8)")
    add_output_args(p, json_keys=DESIGN_JSON_KEYS)
    p.set_defaults(func=_optimize)


def _optimize(args: argparse.Namespace) -> int:
    check_outputs(args)
    keywords = {"task": args.task, "kind": args.kind, "seed": args.seed}
    design = optimize_design(args.m, args.n, args.failures, restarts=args.restarts, **keywords)
    return emit_design(design, args)


# --------------------------------------------------------------------------- family
_RANK_DEFAULTS: dict[str, Any] = {
    "limits": "physical",
    "resolution": 0.05,
    "failures": 1,
    "task": "position",
    "starts": 20,
}
"""The ranking options of ``ftpin design family`` and their defaults (given only with
``--rank``)."""


def _family_parser(dsub: Subparsers) -> None:
    p = dsub.add_parser(
        "family",
        help="group column permutations and sign flips of a design into manipulator structures",
        description='Read a design Jacobian (.json nested list or {"jacobian": ...} such as '
        "the --json output of the design commands, .npy, .csv) or a URDF (its spatial Jacobian "
        "at the nominal configuration): 6 x n joint lines, or 3 x n with --kind. Every column "
        "permutation and sign flip is grouped by its DH link parameters (|alpha|, a) up to "
        "the sign-flip rule (the dissertation, sec. 5.4; docs/theory.md §5).",
    )
    p.add_argument(
        "jacobian",
        type=options.nonempty("a Jacobian file or a URDF"),
        help="design Jacobian file (.json, .npy, .csv) or a .urdf",
    )
    p.add_argument(
        "--kind",
        choices=("spatial", "position", "orientation"),
        help="what the rows of a 3 x n design are (completed with the default "
        "complement of 'ftpin design from-jacobian')",
    )
    p.add_argument(
        "--decimals",
        type=options.integer(),
        default=6,
        help="compare parameters rounded to this many decimals (default 6)",
    )
    p.add_argument(
        "--limit",
        type=options.count("MAX_FAMILY_GROUPS", unit="structures"),
        default=10,
        help="return (and print) at most this many structures, the most frequent (default 10)",
    )
    p.add_argument(
        "--method",
        choices=("auto", "enumerate", "sample"),
        default="auto",
        help="enumerate every permutation (up to 9! of them) or sample them; auto (default): "
        "enumerate when n! <= 9!, else sample",
    )
    p.add_argument(
        "--samples",
        type=options.count("MAX_FAMILY_SAMPLES", unit="permutations"),
        help="permutations to sample when sampling (default: the API's default)",
    )
    add_seed_arg(
        p, help="random seed of the sample (default 0; the same seed gives the same structures)"
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    g = p.add_argument_group(
        "ranking by global fault tolerance (--rank workspace; docs/theory.md §7.7)",
        "Each structure listed (at most --limit) becomes an arm (its representative "
        "permutation -> DH table -> URDF, joints joint1..jointn from the base) and is ranked "
        "by the area/volume of its failure-tolerant workspace (FTW), largest first.",
    )
    g.add_argument(
        "--rank",
        choices=("workspace",),
        help="rank the structures by FTW area (2-D task) or volume (3-D task)",
    )
    g.add_argument(
        "--limits",
        metavar="optimal|physical|LIMITS",
        help="artificial limits of every structure: 'physical' (default: the URDF's, the "
        "full circle), 'optimal' (each structure's own optimum; slow: --starts searches "
        'each), or degrees as in ftpin workspace --limits, "joint1=-90:90,joint2=-60:60"',
    )
    g.add_argument(
        "--resolution",
        type=options.positive_float(),
        metavar="M",
        help="cell edge of the workspace grid [m] (default 0.05)",
    )
    g.add_argument("--failures", type=int, choices=(1, 2), help="f locked joints (default 1)")
    g.add_argument(
        "--task",
        type=options.nonempty("positional task rows such as vx,vy or position"),
        help="positional rows: position (volume; default) or e.g. vx,vy (area, planar designs)",
    )
    g.add_argument(
        "--starts",
        type=options.count("MAX_RESTARTS", unit="starts"),
        help="random starts of each structure's limits search (--limits optimal; default 20)",
    )
    add_execution_args(g)
    p.set_defaults(func=_family)


def _family(args: argparse.Namespace) -> int:
    path = Path(args.jacobian)
    if path.suffix.lower() == ".urdf":
        arm = Arm.from_urdf(path)
        J = arm.jacobian(arm.q_ref)  # the arm's joint lines at its nominal configuration
    else:
        J = read_jacobian(path)
    if args.kind in ("position", "orientation"):
        J = complete_jacobian(J, args.kind, complement="unit")
    elif J.shape[0] == 3:
        raise DesignError("a 3 x n design needs --kind position or --kind orientation")
    rank_options = _rank_options(args)  # bad ranking options fail before any work
    family = structure_family(
        J,
        decimals=args.decimals,
        limit=args.limit,
        method=args.method,
        samples=args.samples,
        seed=args.seed,
    )
    if rank_options is not None:
        return _rank(J, family, args, rank_options)
    return print_result(args, family.to_dict(), str(family))


def _rank_options(args: argparse.Namespace) -> dict[str, Any] | None:
    """The checked keyword arguments of the ranking, or None without ``--rank``; the ranking
    options get their defaults here."""
    given = [k for k in (*_RANK_DEFAULTS, "workers", "scheduler") if getattr(args, k) is not None]
    if args.rank is None:
        if given:
            flags = ", ".join(f"--{k}" for k in given)
            raise FtpinError(f"{flags}: these options need --rank workspace")
        return None
    for key, default in _RANK_DEFAULTS.items():
        setattr(args, key, default if getattr(args, key) is None else getattr(args, key))
    position_axes(args.task)  # a task that is not positional fails here
    return {
        "task": args.task,
        "failures": args.failures,
        "resolution": args.resolution,
        "starts": args.starts,
        "seed": args.seed,
        **execution_from_args(args, progress=True),
    }


def _rank(J: Any, family: FamilyResult, args: argparse.Namespace, kw: dict[str, Any]) -> int:
    """Rank the listed structures by FTW and print them (text or JSON)."""
    arms = family_arms(J, family)
    text = args.limits.strip()
    limits: Any = text.lower() if text.lower() in ("optimal", "physical") else None
    if limits is None:
        limits = parse_limits(text, Arm.from_urdf(arms[0].urdf))
    ranking = rank_by_workspace([a.urdf for a in arms], limits, **kw)
    out = family.to_dict()
    out["ranking"] = [_ranked_dict(r, arms[r.index], family) for r in ranking]
    out["ranked"] = {
        "structures": len(ranking),
        "task": args.task,
        "failures": args.failures,
        "resolution": args.resolution,
        "limits": limits if isinstance(limits, str) else "given",
    }
    unit = "m^2" if len(position_axes(args.task)) == 2 else "m^3"
    lines = [
        family.summary(),
        f"ranked {len(ranking)} of the {family.structures} structures by FTW "
        f"(task {args.task}, f = {args.failures}, {args.resolution:g} m cells, "
        f"{args.limits} limits):",
    ]
    for r in ranking:
        g = family.groups[arms[r.index].group]
        al = " ".join(f"{x:.4g}" for x in g.links[:-1, 0])
        aa = " ".join(f"{x:.4g}" for x in g.links[:, 1])
        lines.append(
            f"  {r.rank:3d}. FTW {r.measure:.4g} {unit} ({100 * r.share:.1f} % of W)  "
            f"perm {list(g.representative)}  |alpha| [deg] {al}  a [m] {aa}"
        )
        if limits == "optimal":
            lines.append(f"       limits {r.limits.describe()}")
    return print_result(args, out, "\n".join(lines))


def _ranked_dict(r: RankedArm, arm: FamilyArm, family: FamilyResult) -> dict[str, Any]:
    """One ranked structure for JSON (rad, m, m^2 or m^3)."""
    g, ranked = family.groups[arm.group], r.to_dict()
    return {
        "rank": r.rank,
        "group": arm.group,
        "representative": list(arm.permutation),
        "alpha_deg": g.links[:, 0].tolist(),
        "a": g.links[:, 1].tolist(),
        "dh": arm.table.rows(),
        "base": [list(r) for r in arm.table.base],
        "tool": [list(r) for r in arm.table.tool],
        **{k: ranked[k] for k in ("ftw", "w", "share_of_w", "artificial_limits")},
    }
