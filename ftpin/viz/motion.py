"""Motion that is still possible after a failure: self-motion and free-swinging joints.

* :func:`self_motion` -- the null-space motion of the working joints with the tool held still
  (docs/theory.md §1: columns of N span null(J_A)). Each step moves along the unit
  null-space direction that continues the previous one, then Newton-projects back onto the
  task so the tool does not drift: the task error stays at the Newton tolerance (1e-12), not
  at the accumulated integration error.
* :func:`free_swing` -- the passive (free-swinging, zero-torque) joints falling under gravity,
  every other joint held, from Pinocchio's forward dynamics (``aba``) on the model with the
  held joints locked (``buildReducedModel``), integrated with classical RK4.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ftpin.analysis.request import check_arm
from ftpin.errors import ConfigurationError, FailureSetError
from ftpin.indices import SINGULAR_RTOL
from ftpin.limits import (
    MAX_ANIMATION_FRAMES,
    MAX_FRAME_RATE,
    MAX_SELF_MOTION_STEPS,
    MAX_SWING_STEPS,
    MAX_SWING_TIME,
    limit_error,
)
from ftpin.physics import GravityModel
from ftpin.tasks import Task

if TYPE_CHECKING:  # pragma: no cover
    from ftpin.arm import Arm

__all__ = [
    "NEWTON_TOL",
    "FreeSwing",
    "SelfMotion",
    "check_frames",
    "free_swing",
    "joint_set",
    "self_motion",
    "task_error",
]

FloatArray = NDArray[np.float64]

NEWTON_TOL: float = 1e-12
"""Task error [m | rad] the self-motion projection drives each frame below."""


def check_frames(duration: float | None, fps: float, *, what: str = "swing time") -> int:
    """Check an animation's length against :mod:`ftpin.limits` before any work.

    Args:
        duration: Animation time [s] (``None``: only the frame rate is checked).
        fps: Frame rate [1/s].
        what: The option's name in the message (e.g. ``"swing time"``).

    Returns:
        The number of frames, floor(duration x fps) (0 without a duration).

    Raises:
        LimitError: ``duration`` over :data:`ftpin.limits.MAX_SWING_TIME`, ``fps`` over
            :data:`ftpin.limits.MAX_FRAME_RATE`, or more frames than
            :data:`ftpin.limits.MAX_ANIMATION_FRAMES`.
    """
    if fps > MAX_FRAME_RATE:
        raise limit_error("the animation frame rate", f"{fps:g}", "MAX_FRAME_RATE", unit="1/s")
    if duration is None:
        return 0
    if duration > MAX_SWING_TIME:
        raise limit_error(
            f"the {what}", f"{duration:g}", "MAX_SWING_TIME", unit="s", hint="give a shorter one"
        )
    frames = math.floor(duration * fps + 1e-9)
    if frames > MAX_ANIMATION_FRAMES:
        raise limit_error(
            f"the animation ({what} x frame rate)",
            frames,
            "MAX_ANIMATION_FRAMES",
            unit="frames",
            hint="lower the frame rate or the time",
        )
    return frames


def joint_set(arm: Arm, joints: Iterable[str | int] | str | int | None) -> tuple[int, ...]:
    """Column indices of named arm joints, sorted, no repeats (:meth:`Arm.joint_indices`).

    Raises:
        UnknownJointError: A name that is not an arm joint (lists the arm's joints).
        FailureSetError: A joint named twice.
    """
    return () if joints is None else tuple(sorted(arm.joint_indices(joints)))


def task_error(placement: pin.SE3, target: pin.SE3, rows: Sequence[int]) -> FloatArray:
    """Task-space error of ``placement`` from ``target``: rows of [p - p0; log3(R R0^T)].

    Position error in world axes [m], orientation error as the world-frame rotation vector
    [rad], matching the ``LOCAL_WORLD_ALIGNED`` Jacobian rows (docs/theory.md §1).
    """
    e = np.empty(6)
    e[:3] = placement.translation - target.translation
    e[3:] = pin.log3(placement.rotation @ target.rotation.T)
    return e[list(rows)]


@dataclass(frozen=True)
class SelfMotion:
    """A self-motion of the working joints with the tool held on the task.

    Attributes:
        q: ``(N, n)`` configurations, one per animation frame [rad | m]; starts and ends at
            the start configuration (there, along +direction, back, along -direction, back).
        times: ``(N,)`` frame times [s].
        active: Column indices of the joints that move.
        fixed: Column indices held still (locked and free-swinging joints).
        task: The task held fixed.
        redundancy: Dimension of null(J_A) at the start (0: no self-motion).
        reach: Joint-space path length reached along +direction and -direction [rad | m].
        note: Why the motion stopped short of the requested length, or why there is none.
    """

    q: FloatArray
    times: FloatArray
    active: tuple[int, ...]
    fixed: tuple[int, ...]
    task: Task
    redundancy: int
    reach: tuple[float, float]
    note: str

    @property
    def possible(self) -> bool:
        """Whether there is any self-motion (redundancy > 0 and a non-zero path)."""
        return self.redundancy > 0 and max(self.reach) > 0

    @property
    def duration(self) -> float:
        """Length of the animation [s]."""
        return float(self.times[-1]) if len(self.times) else 0.0


def _null_basis(J: FloatArray, rtol: float) -> tuple[FloatArray, int]:
    """Orthonormal null-space basis of J (n x r) and the rank of J (tolerance rtol * s_max)."""
    _, s, Vt = np.linalg.svd(J, full_matrices=True)
    if len(s) == 0 or s[0] == 0.0:
        return Vt.T, 0
    rank = int(np.sum(s > rtol * s[0]))
    return Vt[rank:].T, rank


def _leg(
    arm: Arm,
    q0: FloatArray,
    active: list[int],
    rows: list[int],
    target: pin.SE3,
    direction: FloatArray,
    steps: int,
    length: float,
    rtol: float,
    rank: int,
) -> tuple[list[FloatArray], float, str]:
    h = length / steps
    q = q0.copy()
    d = direction.copy()
    out: list[FloatArray] = []
    travelled = 0.0
    for _ in range(steps):
        J = arm.jacobian(q, "spatial")[rows][:, active]
        N, rank_now = _null_basis(J, rtol)
        if rank_now != rank:
            return out, travelled, "stopped at a singularity of the working joints"
        if N.shape[1] == 0:
            return out, travelled, "no null space left"
        v = N @ (N.T @ d)
        nv = float(np.linalg.norm(v))
        if nv < 1e-9:
            v = N[:, 0] * np.sign(N[:, 0] @ d or 1.0)
            nv = 1.0
        d = v / nv
        trial = q.copy()
        trial[active] += h * d
        # Newton projection back onto the task: J_A dq = -e, minimum norm
        ok = False
        for _it in range(30):
            e = task_error(arm.tip_placement(trial), target, rows)
            if float(np.max(np.abs(e))) <= NEWTON_TOL:
                ok = True
                break
            Jt = arm.jacobian(trial, "spatial")[rows][:, active]
            trial[active] -= np.linalg.lstsq(Jt, e, rcond=None)[0]
        if not ok:
            return out, travelled, "the projection onto the task did not converge"
        if np.any(trial < arm.lower) or np.any(trial > arm.upper):
            return out, travelled, "stopped at a joint limit"
        travelled += float(np.linalg.norm(trial - q))
        q = trial
        out.append(q.copy())
    return out, travelled, ""


def self_motion(
    arm: Arm,
    q: ArrayLike,
    fixed: Iterable[str | int] = (),
    *,
    task: str | Sequence[str] | Task = "spatial",
    length: float = 0.8,
    steps: int = 30,
    fps: float = 30.0,
    rtol: float = SINGULAR_RTOL,
) -> SelfMotion:
    """Self-motion of the working joints, tool held on the task (null-space motion).

    Integrates q_A' = n(q) along a unit vector n of null(J_A) (continued smoothly from step to
    step), in ``steps`` steps of joint-space length ``length / steps`` each way, projecting
    every step back onto the task by Newton's method (task error <= :data:`NEWTON_TOL`).
    Stops early at a joint limit or a singularity of J_A.

    Args:
        arm: The arm.
        q: Start configuration ``(n,)``.
        fixed: Joints that do not move (names or indices): the failed ones.
        task: Task rows held fixed (docs/theory.md §1); default the full tool pose.
        length: Joint-space path length per direction [rad | m].
        steps: Integration steps (= animation frames) per direction.
        fps: Animation frame rate [1/s].
        rtol: Rank tolerance relative to the largest singular value.

    Returns:
        The motion; ``SelfMotion.possible`` is false when null(J_A) = {0}.

    Raises:
        UnknownJointError: A fixed joint that is not an arm joint.
        FtpinError: ``arm`` is not an :class:`~ftpin.arm.Arm`.
        ConfigurationError: Bad ``q``, ``length``, ``steps`` or ``rtol``.
    """
    check_arm(arm)
    if not (isinstance(rtol, (int, float, np.floating)) and 0 <= rtol < 1):
        raise ConfigurationError(f"rtol must be a real number in [0, 1); got {rtol!r}")
    q0 = np.array(arm.check_configuration(q), dtype=float)
    if q0.ndim != 1:
        raise ConfigurationError("self_motion takes one configuration of shape (n,)")
    fixed_idx = joint_set(arm, fixed)
    active = [i for i in range(arm.n) if i not in fixed_idx]
    spec = Task.parse(task)
    rows = list(spec.indices)
    if not (np.isfinite(length) and length > 0):
        raise ConfigurationError(f"self-motion length must be positive; got {length}")
    if isinstance(steps, bool) or int(steps) != steps or steps < 1:
        raise ConfigurationError(f"self-motion steps must be a positive integer; got {steps}")
    if steps > MAX_SELF_MOTION_STEPS:
        raise limit_error("self-motion steps", steps, "MAX_SELF_MOTION_STEPS")
    if not (np.isfinite(fps) and fps > 0):
        raise ConfigurationError(f"frame rate must be positive; got {fps}")
    check_frames(None, fps)

    def empty(note: str, r: int) -> SelfMotion:
        return SelfMotion(
            q=q0[None].copy(),
            times=np.zeros(1),
            active=tuple(active),
            fixed=fixed_idx,
            task=spec,
            redundancy=r,
            reach=(0.0, 0.0),
            note=note,
        )

    if not active:
        return empty("every joint is fixed", 0)
    J = arm.jacobian(q0, "spatial")[rows][:, active]
    N, rank = _null_basis(J, rtol)
    r = N.shape[1]
    if r == 0:
        return empty(
            f"no self-motion: the {len(active)} working joints have no null space "
            f"for the {len(rows)} task rows",
            0,
        )
    d0 = N[:, 0]
    target = arm.tip_placement(q0)
    plus, reach_p, why_p = _leg(arm, q0, active, rows, target, d0, int(steps), length, rtol, rank)
    minus, reach_m, why_m = _leg(arm, q0, active, rows, target, -d0, int(steps), length, rtol, rank)
    path = (
        [q0, *plus, *reversed(plus[:-1]), q0, *minus, *reversed(minus[:-1]), q0]
        if (plus or minus)
        else [q0]
    )
    Q = np.array(path)
    notes = [w for w in (why_p and f"+: {why_p}", why_m and f"-: {why_m}") if w]
    return SelfMotion(
        q=Q,
        times=np.arange(len(Q)) / fps,
        active=tuple(active),
        fixed=fixed_idx,
        task=spec,
        redundancy=r,
        reach=(reach_p, reach_m),
        note="; ".join(notes),
    )


@dataclass(frozen=True)
class FreeSwing:
    """Free-swinging joints falling under gravity, the other joints held.

    Attributes:
        q: ``(N, n)`` configurations at the animation frames [rad | m].
        v: ``(N, len(free))`` velocities of the free joints [rad/s | m/s].
        times: ``(N,)`` frame times [s], from 0.
        free: Column indices of the free-swinging joints.
        energy: ``(N,)`` kinetic plus potential energy [J] (constant without limit
            stops: a check of the integration).
        dt: Integration step [s].
        stops: Names of joints that reached a joint limit (stopped there, inelastic).
    """

    q: FloatArray
    v: FloatArray
    times: FloatArray
    free: tuple[int, ...]
    energy: FloatArray
    dt: float
    stops: tuple[str, ...]

    @property
    def duration(self) -> float:
        """Length of the simulation [s]."""
        return float(self.times[-1]) if len(self.times) else 0.0


def _energy(held: Arm, data: Any, th: FloatArray, v: FloatArray) -> float:
    """Kinetic plus potential energy [J] of ``held`` at (th, v) (for a coupled arm, which
    Pinocchio 4.1's energy functions refuse, 1/2 vᵀ H v - m g · c)."""
    qp = held.to_pinocchio(th)
    model = held.model
    if held.mimics:
        com = pin.centerOfMass(model, data, qp)
        kinetic = 0.5 * v @ held.inertia(th, warn_limits=False) @ v
        return float(kinetic - data.mass[0] * model.gravity.linear @ com)
    return float(
        pin.computeKineticEnergy(model, data, qp, v) + pin.computePotentialEnergy(model, data, qp)
    )


def free_swing(
    arm: Arm,
    q: ArrayLike,
    free: Iterable[str | int],
    *,
    duration: float = 2.0,
    fps: float = 30.0,
    substeps: int = 40,
) -> FreeSwing:
    """Simulate the free-swinging joints under gravity with all other joints held.

    Equation of motion of the passive joints (others locked, zero torque at the passive
    ones): H_FF(q) qdd_F + b_F(q, qd_F) = 0, solved by ``pin.aba`` on the model with the
    held joints locked (docs/theory.md §3: the reduced model's inertia is H_FF) and integrated
    with RK4.
    A joint that reaches a limit stops there (inelastic stop).

    Args:
        arm: The arm (must have physical inertia).
        q: Start configuration ``(n,)``; the held joints keep these values.
        free: The free-swinging joints (names or indices).
        duration: Simulated time [s].
        fps: Frame rate of the returned samples [1/s].
        substeps: RK4 steps per frame.

    Raises:
        DynamicsUnavailableError: The arm has no physical mass/inertia.
        UnknownJointError, FailureSetError: Bad joint names.
        ConfigurationError: Bad numbers.
        FtpinError: ``arm`` is not an :class:`~ftpin.arm.Arm`.
    """
    check_arm(arm).require_dynamics()
    q0 = np.array(arm.check_configuration(q), dtype=float)
    if q0.ndim != 1:
        raise ConfigurationError("free_swing takes one configuration of shape (n,)")
    F = joint_set(arm, free)
    if not F:
        raise FailureSetError("free_swing needs at least one free-swinging joint")
    for name, val in (("duration", duration), ("fps", fps)):
        if not (np.isfinite(val) and val > 0):
            raise ConfigurationError(f"{name} must be positive; got {val}")
    frames = check_frames(duration, fps, what="swing time")
    if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
        raise ConfigurationError(f"substeps must be a positive integer; got {substeps}")
    steps = frames * int(substeps)
    if steps > MAX_SWING_STEPS:
        raise limit_error(
            "the free swing's integration steps (frames x substeps)",
            steps,
            "MAX_SWING_STEPS",
            hint="give fewer substeps or a shorter swing time",
        )
    others = [i for i in range(arm.n) if i not in F]
    held = arm.locked(others, q0) if others else arm  # its joints are F, in order
    fall = GravityModel(held, held.model.gravity.linear)  # ABA, or H qdd = tau - b if coupled
    lo, hi = arm.lower[list(F)], arm.upper[list(F)]
    theta = q0[list(F)].copy()
    vel = np.zeros(len(F))
    dt = 1.0 / (fps * int(substeps))

    def acc(th: FloatArray, v: FloatArray) -> FloatArray:
        return fall.acceleration(held.to_pinocchio(th), v, np.zeros(len(F)))

    def energy(th: FloatArray, v: FloatArray) -> float:
        return _energy(held, fall.data, th, v)

    Qs = [q0.copy()]
    Vs = [vel.copy()]
    Es = [energy(theta, vel)]
    stopped: set[int] = set()
    for _ in range(frames):
        for _s in range(int(substeps)):
            k1v = acc(theta, vel)
            k1x = vel
            k2v = acc(theta + 0.5 * dt * k1x, vel + 0.5 * dt * k1v)
            k2x = vel + 0.5 * dt * k1v
            k3v = acc(theta + 0.5 * dt * k2x, vel + 0.5 * dt * k2v)
            k3x = vel + 0.5 * dt * k2v
            k4v = acc(theta + dt * k3x, vel + dt * k3v)
            k4x = vel + dt * k3v
            theta = theta + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
            vel = vel + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
            below, above = theta < lo, theta > hi
            if np.any(below | above):
                theta = np.clip(theta, lo, hi)
                vel = np.where(below | above, 0.0, vel)
                stopped |= {int(F[i]) for i in np.nonzero(below | above)[0]}
        qf = q0.copy()
        qf[list(F)] = theta
        Qs.append(qf)
        Vs.append(vel.copy())
        Es.append(energy(theta, vel))
    return FreeSwing(
        q=np.array(Qs),
        v=np.array(Vs),
        times=np.arange(frames + 1) / fps,
        free=F,
        energy=np.array(Es),
        dt=dt,
        stops=tuple(arm.joint_names[i] for i in sorted(stopped)),
    )
