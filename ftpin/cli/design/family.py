"""``ftpin design family``: distinct structures among a design's column permutations/flips."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ftpin import Arm, DesignError, FtpinError
from ftpin.cli import options
from ftpin.cli.common import add_seed_arg, print_json
from ftpin.cli.execution_args import add_execution_args, execution_from_args
from ftpin.design import FamilyResult, complete_jacobian, structure_family
from ftpin.io import read_jacobian
from ftpin.workspace import (
    FamilyArm,
    RankedArm,
    family_arms,
    parse_limits,
    position_axes,
    rank_by_workspace,
)

__all__ = ["register", "run"]


def register(dsub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``ftpin design family``."""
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
        default=None,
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
        default=None,
        help="permutations to sample when sampling (default: the API's default)",
    )
    add_seed_arg(
        p, help="random seed of the sample (default 0; the same seed gives the same structures)"
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    _register_rank(p)
    p.set_defaults(func=run)


def _register_rank(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group(
        "ranking by global fault tolerance (--rank workspace; docs/theory.md §7.7)",
        "Each structure listed (at most --limit) becomes an arm (its representative "
        "permutation -> DH table -> URDF, joints joint1..jointn from the base) and is ranked "
        "by the area/volume of its failure-tolerant workspace (FTW), largest first.",
    )
    g.add_argument(
        "--rank",
        choices=("workspace",),
        default=None,
        help="rank the structures by FTW area (2-D task) or volume (3-D task)",
    )
    g.add_argument(
        "--limits",
        default="physical",
        metavar="optimal|physical|LIMITS",
        help="artificial limits of every structure: 'physical' (default: the URDF's, the "
        "full circle), 'optimal' (each structure's own optimum; slow: --starts searches "
        'each), or degrees as in ftpin workspace --limits, "joint1=-90:90,joint2=-60:60"',
    )
    g.add_argument(
        "--resolution",
        type=options.positive_float(),
        default=0.05,
        metavar="M",
        help="cell edge of the workspace grid [m] (default 0.05)",
    )
    g.add_argument(
        "--failures", type=int, choices=(1, 2), default=1, help="f locked joints (default 1)"
    )
    g.add_argument(
        "--task",
        type=options.nonempty("positional task rows such as vx,vy or position"),
        default="position",
        help="positional rows: position (volume; default) or e.g. vx,vy (area, planar designs)",
    )
    g.add_argument(
        "--starts",
        type=options.count("MAX_RESTARTS", unit="starts"),
        default=20,
        help="random starts of each structure's limits search (--limits optimal; default 20)",
    )
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_execution_args(g)


def run(args: argparse.Namespace) -> int:
    """Run ``ftpin design family``."""
    path = Path(args.jacobian)
    if path.suffix.lower() == ".urdf":
        arm = Arm.from_urdf(path)
        J = arm.jacobian(arm.q_ref)  # the arm's joint lines at its nominal configuration
    else:
        J = read_jacobian(path)
    if args.kind in ("position", "orientation"):
        if J.shape[0] != 3:
            raise DesignError(f"--kind {args.kind} needs a 3 x n design; got {J.shape}")
        J = complete_jacobian(J, args.kind, complement="unit")
    elif J.shape[0] == 3:
        raise DesignError("a 3 x n design needs --kind position or --kind orientation")
    if args.decimals < 0 or args.decimals > 12:
        raise DesignError(f"--decimals must be 0..12; got {args.decimals}")
    rank_options = _rank_options(args)  # bad ranking options fail before any work
    result = structure_family(
        J,
        decimals=args.decimals,
        limit=args.limit,
        method=args.method,
        samples=args.samples,
        seed=args.seed,
    )
    if rank_options is not None:
        return _rank(J, result, args, rank_options)
    if args.json:
        print_json(result.to_dict())
    else:
        print(result.text(limit=args.limit))
    return 0


_RANK_ONLY = ("limits", "resolution", "failures", "task", "starts", "workers", "scheduler")


def _rank_options(args: argparse.Namespace) -> dict[str, Any] | None:
    """The checked keyword arguments of the ranking, or None without ``--rank``."""
    if args.rank is None:
        given = [
            f"--{k}"
            for k in _RANK_ONLY
            if getattr(args, k) is not None and getattr(args, k) != _DEFAULTS.get(k)
        ]
        if given:
            raise FtpinError(f"{', '.join(given)}: these options need --rank workspace")
        return None
    position_axes(args.task)  # a task that is not positional fails here
    return {
        "task": args.task,
        "failures": args.failures,
        "resolution": args.resolution,
        "starts": args.starts,
        "seed": args.seed,
        "progress": False if args.no_progress else None,
        **execution_from_args(args),
    }


_DEFAULTS: dict[str, Any] = {
    "limits": "physical",
    "resolution": 0.05,
    "failures": 1,
    "task": "position",
    "starts": 20,
}


def _rank(J: Any, family: FamilyResult, args: argparse.Namespace, kw: dict[str, Any]) -> int:
    """Rank the listed structures by FTW and print them (text or JSON)."""
    arms = family_arms(J, family)
    text = args.limits.strip()
    limits: Any = text.lower() if text.lower() in ("optimal", "physical") else None
    if limits is None:
        limits = parse_limits(text, Arm.from_urdf(arms[0].urdf))
    ranking = rank_by_workspace([a.urdf for a in arms], limits, **kw)
    if args.json:
        out = family.to_dict()
        out["ranking"] = [_ranked_dict(r, arms[r.index], family) for r in ranking]
        out["ranked"] = {
            "structures": len(ranking),
            "task": args.task,
            "failures": args.failures,
            "resolution": args.resolution,
            "limits": limits if isinstance(limits, str) else "given",
        }
        print_json(out)
        return 0
    print(family.text(limit=0).splitlines()[0])
    unit = "m^2" if len(position_axes(args.task)) == 2 else "m^3"
    print(
        f"ranked {len(ranking)} of the {family.structures} structures by FTW "
        f"(task {args.task}, f = {args.failures}, {args.resolution:g} m cells, "
        f"{args.limits} limits):"
    )
    for r in ranking:
        g = family.groups[arms[r.index].group]
        al = " ".join(f"{x:.4g}" for x in g.links[:-1, 0])
        aa = " ".join(f"{x:.4g}" for x in g.links[:, 1])
        print(
            f"  {r.rank:3d}. FTW {r.measure:.4g} {unit} ({100 * r.share:.1f} % of W)  "
            f"perm {list(g.representative)}  |alpha| [deg] {al}  a [m] {aa}"
        )
        if limits == "optimal":
            print(f"       limits {r.limits.describe()}")
    return 0


def _ranked_dict(r: RankedArm, arm: FamilyArm, family: FamilyResult) -> dict[str, Any]:
    """One ranked structure for JSON (rad, m, m^2 or m^3)."""
    g = family.groups[arm.group]
    return {
        "rank": r.rank,
        "group": arm.group,
        "representative": list(arm.permutation),
        "alpha_deg": g.links[:, 0].tolist(),
        "a": g.links[:, 1].tolist(),
        "dh": arm.table.rows(),
        "base": [list(r) for r in arm.table.base],
        "tool": [list(r) for r in arm.table.tool],
        "ftw": r.measure,
        "w": r.w_measure,
        "share_of_w": r.share,
        "artificial_limits": r.limits.to_dict(),
    }
