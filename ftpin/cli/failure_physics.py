"""The physics of a failure on the command line (docs/theory.md §9): ``--gravity`` and
``--rates`` of ``ftpin analyze`` (the holding torques and margins and the arrest of free
joints under gravity, the tool velocity jump of each locked set at the instant of locking,
for the failures of a report) and ``--jump`` of ``ftpin trajectory check`` (that jump at
each instant of a motion)."""

from __future__ import annotations

import argparse
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin import Arm, ConfigurationError, Report, physics
from ftpin.motion import Trajectory, TrajectoryCheck

__all__ = [
    "add_gravity_arg",
    "add_rates_arg",
    "gravity_from_args",
    "physics_section",
    "rates_from_args",
    "trajectory_jumps",
]

FloatArray = NDArray[np.float64]


def add_gravity_arg(p: argparse.ArgumentParser, what: str) -> None:
    """Add ``--gravity [X,Y,Z]`` (default the URDF world's -z at 9.81 m/s²)."""
    p.add_argument(
        "--gravity",
        nargs="?",
        const="",
        default=None,
        metavar="X,Y,Z",
        help=f"{what} under gravity [m/s^2] in the URDF world frame (default 0,0,-9.81); "
        "docs/theory.md §9",
    )


def add_rates_arg(p: argparse.ArgumentParser) -> None:
    """Add ``--rates QD1 QD2 ...`` (the joint rates at the instant of locking)."""
    p.add_argument(
        "--rates",
        nargs="+",
        metavar="QD",
        help="joint rates at the instant of locking, one per arm joint [rad/s | m/s]: print "
        "the tool velocity jump J_L qdot_L of each locked set and the worst (docs/theory.md "
        "§9.4)",
    )


def gravity_from_args(args: argparse.Namespace) -> FloatArray | None:
    """The checked gravity vector of ``--gravity`` [m/s²], or ``None`` without the flag.

    Raises:
        PhysicsError: Not three finite numbers X,Y,Z.
    """
    text = args.gravity
    if text is None:
        return None
    try:  # no value: the default
        return physics.check_gravity(text.replace(",", " ").split() or None)
    except physics.PhysicsError:
        raise physics.PhysicsError(
            f"--gravity takes 3 finite numbers X,Y,Z [m/s^2] in the URDF world frame (or "
            f"nothing: 0,0,-9.81); got {text!r:.80}"
        ) from None


def rates_from_args(arm: Arm, args: argparse.Namespace) -> FloatArray | None:
    """The joint rates of ``--rates`` [rad/s | m/s], or ``None`` without the flag.

    Raises:
        ConfigurationError: Not one finite number per arm joint (names the joints).
    """
    values = getattr(args, "rates", None)
    if values is None:
        return None
    try:
        v = np.array([float(x) for x in values])
    except ValueError:
        raise ConfigurationError(f"--rates: {values!r:.80} are not all numbers") from None
    if v.shape != (arm.n,) or not np.all(np.isfinite(v)):
        raise ConfigurationError(
            f"--rates takes one finite rate per arm joint [rad/s | m/s], {arm.n}: "
            f"{', '.join(arm.joint_names)}; got {len(values)} value(s) {values!r:.80}"
        )
    return v


def _name(locked: tuple[str, ...], free: tuple[str, ...]) -> str:
    parts = [f"locked {'+'.join(locked)}"] * bool(locked) + [f"free {'+'.join(free)}"] * bool(free)
    return ", ".join(parts) or "intact"


def physics_section(
    arm: Arm, report: Report[float], gravity: FloatArray | None, rates: FloatArray | None
) -> tuple[dict[str, Any], list[str]]:
    """The JSON entries and the text lines of ``--gravity`` and ``--rates`` for the
    failures of a one-configuration report."""
    data: dict[str, Any] = {}
    lines: list[str] = []
    q = np.asarray(report.q, dtype=float)
    failures = [(fr.locked, fr.free) for fr in report.failures]
    if report.scenario is not None:
        failures.append((report.scenario.locked, report.scenario.free))
    if gravity is not None:
        data["gravity"], text = _gravity(arm, q, failures, gravity)
        lines += text
    if rates is not None:
        data["velocity_jump"], text = _jumps(arm, q, failures, rates)
        lines += text
    return data, lines


def _gravity(
    arm: Arm, q: FloatArray, failures: list[tuple[tuple[str, ...], tuple[str, ...]]], g: FloatArray
) -> tuple[dict[str, Any], list[str]]:
    """Holding torques per joint, the holding margin of each locked failure and the arrest
    interval of each failure with free joints."""
    h = physics.holding_torques(arm, q, gravity=g)
    units = ["N" if t == "prismatic" else "N m" for t in arm.joint_types]
    lines = [
        "",
        f"under gravity ({', '.join(f'{v:g}' for v in g)}) m/s^2, at rest (docs/theory.md §9)",
        f"  {'joint':<24}{'holding torque':>15}{'effort limit':>14}{'margin':>12}",
    ]
    for k, name in enumerate(arm.joint_names):
        lines.append(
            f"  {name:<24}{h.torque[k]:>15.4g}{h.effort[k]:>14.4g}{h.margin[k]:>12.4g}"
            f"  [{units[k]}]" + ("" if h.within[k] else "  over the limit")
        )
    lines += [
        "per failure: the holding margin mu = min over the healthy joints of 1 - |tau_j| / "
        "tau_max_j [1] (< 0: they cannot hold the arm);",
        "free joints: the accelerations [rad/s^2 | m/s^2] the healthy joints can give them "
        "within their limits (arrestable: lower < 0 < upper)",
    ]
    rows: list[dict[str, Any]] = []
    for locked, free in [((), ()), *failures]:
        row: dict[str, Any] = {"locked": list(locked), "free": list(free)}
        if not free:
            held = replace(h, locked=tuple(arm.joint_indices(list(locked))))
            mu, ok = float(held.holding_margin), bool(held.holds)
            row |= {"holding_margin": mu, "holds": ok}
            lines.append(f"  {_name(locked, free):<40}mu {mu:>10.4g}  {'holds' if ok else 'falls'}")
        else:
            a = physics.arrest(arm, q, list(free), list(locked), g)
            row |= {"lower": a.lower.tolist(), "upper": a.upper.tolist()}
            row["arrestable"] = a.arrestable.tolist()
            bad = [name for name, ok in zip(free, a.arrestable, strict=True) if not ok]
            span = f"[{a.lower[0]:.4g}, {a.upper[0]:.4g}]  " if len(free) == 1 else ""
            verdict = f"not arrestable: {'+'.join(bad)}" if bad else "arrestable"
            lines.append(f"  {_name(locked, free):<40}{span}{verdict}")
        rows.append(row)
    data = {"vector": g.tolist(), "torque": h.torque.tolist(), "effort": h.effort.tolist()}
    return data | {"margin": h.margin.tolist(), "failures": rows}, lines


def _jumps(
    arm: Arm, q: FloatArray, failures: list[tuple[tuple[str, ...], tuple[str, ...]]], v: FloatArray
) -> tuple[dict[str, Any], list[str]]:
    """The tool velocity jump of each locked set of the failures (a free joint keeps its
    rate: only the locked joints' share jumps)."""
    sets = sorted({L for L, _ in failures if L}, key=lambda s: (len(s), arm.joint_indices(list(s))))
    lines = ["", "tool velocity jump J_L qdot_L at the instant of locking (docs/theory.md §9.4)"]
    if not sets:
        return {"rates": v.tolist(), "sets": []}, [*lines, "  (no locked set)"]
    jump = physics.velocity_jump(arm, q, v, [list(s) for s in sets])
    lin, ang = jump.size("linear"), jump.size("angular")
    lines.append(f"  {'locked':<40}{'|dv| [m/s]':>12}{'|dw| [rad/s]':>14}")
    for i, s in enumerate(sets):
        lines.append(f"  {'+'.join(s):<40}{lin[i]:>12.4g}{ang[i]:>14.4g}")
    wl, wa = int(jump.worst("linear")), int(jump.worst("angular"))
    lines.append(f"  worst: {'+'.join(sets[wl])} (linear), {'+'.join(sets[wa])} (angular)")
    rows = [
        {"locked": list(s), "jump": jump.jump[i].tolist()}
        | {"linear": float(lin[i]), "angular": float(ang[i])}
        for i, s in enumerate(sets)
    ]
    data = {"rates": v.tolist(), "sets": rows}
    return data | {"worst_linear": list(sets[wl]), "worst_angular": list(sets[wa])}, lines


def trajectory_jumps(
    arm: Arm, traj: Trajectory, check: TrajectoryCheck
) -> tuple[dict[str, Any], list[str]]:
    """The tool velocity jump of each failure set of a trajectory check at each of its
    instants, with the joint rates of :attr:`~ftpin.motion.Trajectory.rates` (finite
    differences), and the instant of the largest jump of each set."""
    k = check.instants
    sets = [list(s) for s in check.failure_sets]
    jump = physics.velocity_jump(arm, traj.q[k], traj.rates[k], sets)
    lin, ang = jump.size("linear"), jump.size("angular")  # (I, F)
    lines = [
        "",
        "tool velocity jump J_L qdot_L at the instant of locking, rates by central differences "
        "of the samples (docs/theory.md §9.4)",
        f"  {'locked':<32}{'max |dv| [m/s]':>15}{'at t [s]':>10}{'max |dw| [rad/s]':>18}"
        f"{'at t [s]':>10}",
    ]
    rows = []
    for i, s in enumerate(check.failure_sets):
        a, b = int(np.argmax(lin[:, i])), int(np.argmax(ang[:, i]))
        lines.append(
            f"  {check.key(s):<32}{lin[a, i]:>15.4g}{check.times[a]:>10.4g}{ang[b, i]:>18.4g}"
            f"{check.times[b]:>10.4g}"
        )
        rows.append(
            {"locked": list(s), "linear": lin[:, i].tolist(), "angular": ang[:, i].tolist()}
            | {"worst_linear_instant": int(k[a]), "worst_angular_instant": int(k[b])}
        )
    w = np.unravel_index(int(np.argmax(lin)), lin.shape)
    worst = {"locked": list(check.failure_sets[w[1]]), "instant": int(k[w[0]])}
    lines.append(
        f"  worst: {check.key(check.failure_sets[w[1]])} at t = {check.times[w[0]]:.4g} s "
        f"(sample {int(k[w[0]])}): |dv| = {lin[w]:.4g} m/s"
    )
    return {"velocity_jump": {"sets": rows, "worst": worst | {"linear": float(lin[w])}}}, lines
