"""Tracking a tool path with some joints locked: the continuation of a motion after a failure.

docs/theory.md §10.2. From a configuration on the path at sample i, the free joints follow the
path sample by sample: Newton's method on the task error e (:mod:`ftpin.motion.path`) with the
minimum-norm step dq_A = J_A^+ e (J_A: the task Jacobian's free columns; Gauss-Newton
(J_A^T J_A)^-1 J_A^T e when fewer free joints than task rows remain). A step that does not
converge, moves a joint by more than :data:`MAX_JOINT_STEP` (a jump to another branch) or
leaves the limits is retried towards a nearer target on the segment to the next sample, down
to :data:`MIN_SUBSTEP` of a sample interval. A redundant arm keeps a joint at the limit it
would pass and goes on with the others. The same tracker is the planner's corrector, with a
null-space step before each sample (:mod:`ftpin.motion.planner`).

When the free joints have no redundancy (no more of them than task rows, of full column rank)
the continuation is unique, so the tracker's failure to follow it -- a joint limit it must
pass, a singularity it reaches, a path it leaves -- proves that no continuation exists (up to
the resolution of the smallest substep). A sample is first tried from the predictor
q_k + (q_k - q_{k-1}); when Newton's method does not converge from it the steps above follow.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ftpin.arm import Arm
from ftpin.motion.path import ToolPath

__all__ = [
    "MAX_JOINT_STEP",
    "MIN_SUBSTEP",
    "NEWTON_ITERATIONS",
    "SINGULAR_STOP",
    "TRACKING_TOL",
    "Continuation",
    "Tracker",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

TRACKING_TOL = 1e-6
"""Default largest task error at a tracked sample [m | rad]."""

NEWTON_ITERATIONS = 12
"""Newton steps per target at most."""

MAX_JOINT_STEP = 0.2
"""Largest change of one joint in one Newton step [rad | m]; a larger one is refused (it would
jump to another solution branch) and the target is brought nearer."""

MIN_SUBSTEP = 2.0**-12
"""Smallest fraction of a sample interval the tracker steps by before it gives up."""

SINGULAR_STOP = 1e-6
"""The free joints' Jacobian counts as singular where sigma_min <= SINGULAR_STOP sigma_max."""

NullStep = Callable[[FloatArray, FloatArray, BoolArray, int], FloatArray]
"""``(q, J_task, free, k) -> dq``: a joint step taken at sample k before going on to k + 1
(the planner's null-space step)."""


@dataclass(frozen=True)
class Continuation:
    """The joint motion that tracks a tool path from sample ``start`` on.

    Attributes:
        start: The sample it starts at.
        q: Configurations at samples ``start .. start + len(q) - 1``, shape ``(K, n)``
            [rad | m]; the last one is where it stopped when not :attr:`tracked`.
        tracked: Whether it reached the path's last sample.
        max_error: Largest task error at the samples it reached [m | rad].
        reason: Why it stopped: ``""`` (tracked), ``"joint limit"``, ``"singular"``, ``"off the
            path"`` (fewer free joints than task rows) or ``"no convergence"``.
        detail: One line on where and why it stopped.
    """

    start: int
    q: FloatArray
    tracked: bool
    max_error: float
    reason: str
    detail: str


class Tracker:
    """The kinematics of one arm for tracking a tool path: its Pinocchio model and data, the
    tool frame, the task rows and the joint limits (a state object; not thread-safe).

    Args:
        arm: The arm; configurations are ftpin configurations of its joints.
        path: The tool path; its task's rows are the ones tracked.
        tol: Largest task error at a sample [m | rad].
    """

    def __init__(self, arm: Arm, path: ToolPath, tol: float = TRACKING_TOL) -> None:
        self.arm = arm
        self.path = path
        self.tol = float(tol)
        self.model = arm.model
        self.data = arm.model.createData()
        self.rows = np.array(path.task.indices, dtype=np.intp)
        self.turns = bool(np.any(self.rows >= 3))
        self.cols = arm.velocity_columns
        joints = [arm.model.joints[arm.model.getJointId(j)] for j in arm.joint_names]
        self.idx_q = np.array([j.idx_q for j in joints], dtype=np.intp)
        self.circle = np.array([j.nq == 2 for j in joints], dtype=bool)
        self.lower, self.upper = arm.lower, arm.upper

    # ------------------------------------------------------------------ kinematics
    def jacobian6(self, q: FloatArray) -> FloatArray:
        """The spatial (6, n) world-aligned tool Jacobian at ``q``; also updates the tool's
        placement in :attr:`data`."""
        qp = np.zeros(self.model.nq)
        plain = ~self.circle
        qp[self.idx_q[plain]] = q[plain]
        qp[self.idx_q[self.circle]] = np.cos(q[self.circle])
        qp[self.idx_q[self.circle] + 1] = np.sin(q[self.circle])
        J = pin.computeFrameJacobian(
            self.model, self.data, qp, self.arm.tip_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return np.reshape(J, (6, -1))[:, self.cols]

    def residual(self, q: FloatArray, k: int, s: float) -> tuple[FloatArray, FloatArray]:
        """Task error e (m,) against the target ``s`` of the way from sample ``k`` to ``k + 1``,
        and the task Jacobian (m, n), at ``q``."""
        J = self.jacobian6(q)
        M = self.data.oMf[self.arm.tip_id]
        p, R = self.path.target(k, s)
        e6 = np.empty(6)
        e6[:3] = p - M.translation
        e6[3:] = pin.log3(R @ M.rotation.T) if self.turns else 0.0
        return e6[self.rows], J[self.rows]

    # ------------------------------------------------------------------ Newton
    def _step(
        self, q: FloatArray, e: FloatArray, J: FloatArray, free: BoolArray, unique: bool
    ) -> tuple[FloatArray | None, str]:
        """The minimum-norm Newton step of the free joints, the joints that would leave their
        limits held at them (a redundant arm); ``None`` and the reason when there is none."""
        active = free.copy()
        dq = np.zeros_like(q)
        r = e.copy()
        while True:
            A = J[:, active]
            try:
                if A.shape[1] >= A.shape[0]:
                    d = A.T @ np.linalg.solve(A @ A.T, r)
                else:
                    d = np.linalg.solve(A.T @ A, A.T @ r)
            except np.linalg.LinAlgError:
                return None, "singular"
            step = dq.copy()
            step[active] = d
            new = q + step
            over = active & ((new < self.lower) | (new > self.upper))
            if not np.any(over):
                return step, ""
            if unique:
                return None, "joint limit"
            held = np.clip(new, self.lower, self.upper) - q
            dq[over] = held[over]
            r = r - J[:, over] @ held[over]
            active &= ~over
            if np.count_nonzero(active) < J.shape[0]:
                return None, "joint limit"

    def newton(
        self, q: FloatArray, k: int, s: float, free: BoolArray, unique: bool
    ) -> tuple[FloatArray, float, str]:
        """Newton's method from ``q`` to the target ``s`` past sample ``k``: the configuration,
        its task error and ``""``, or the last iterate, its error and why it failed."""
        err = np.inf
        for _ in range(NEWTON_ITERATIONS):
            e, J = self.residual(q, k, s)
            err = float(np.max(np.abs(e)))
            if err <= 0.01 * self.tol:
                return q, err, ""
            step, why = self._step(q, e, J, free, unique)
            if step is None:
                return q, err, why
            if float(np.max(np.abs(step))) > MAX_JOINT_STEP:
                return q, err, "no convergence"
            q = q + step
        e, _ = self.residual(q, k, s)
        err = float(np.max(np.abs(e)))
        return q, err, "" if err <= self.tol else "no convergence"

    # ------------------------------------------------------------------ tracking
    def track(
        self,
        q0: FloatArray,
        start: int,
        free: BoolArray,
        *,
        stop: int | None = None,
        null_step: NullStep | None = None,
    ) -> Continuation:
        """Follow the path from ``q0`` (on the path at sample ``start``) to sample ``stop``
        (default the last), moving only the ``free`` joints.

        Args:
            q0: Configuration at sample ``start`` (n,) [rad | m].
            start: The sample ``q0`` is at.
            free: Which joints move (n,); the others keep their values in ``q0``.
            stop: The last sample to reach.
            null_step: A joint step added before each sample (the planner's null-space step).
        """
        end = self.path.samples - 1 if stop is None else stop
        free = np.asarray(free, dtype=bool)
        unique = self.non_redundant(q0, free)
        out = [np.asarray(q0, dtype=float)]
        q = out[0]
        worst = 0.0
        for k in range(start, end):
            if null_step is not None:
                _, J = self.residual(q, k, 0.0)
                q = q + null_step(q, J, free, k)
            elif len(out) > 1:  # predictor: the last step again, if Newton converges from it
                guess = 2.0 * q - out[-2]
                if np.all((guess >= self.lower) & (guess <= self.upper)):
                    new, err, why = self.newton(guess, k, 1.0, free, unique)
                    if not why and float(np.max(np.abs(new - q))) <= MAX_JOINT_STEP:
                        worst = max(worst, err)
                        out.append(new)
                        q = new
                        continue
            q, err, why = self._interval(q, k, free, unique)
            if why:
                reason, detail = self._diagnose(why, q, k, free)
                return Continuation(start, np.array(out), False, worst, reason, detail)
            worst = max(worst, err)
            out.append(q)
        return Continuation(start, np.array(out), True, worst, "", "")

    def _interval(
        self, q: FloatArray, k: int, free: BoolArray, unique: bool
    ) -> tuple[FloatArray, float, str]:
        """From ``q`` (near sample ``k``) to sample ``k + 1``, bringing the target nearer on a
        failure and stepping out again on a success."""
        s, h = 0.0, 1.0
        why = ""
        err = 0.0
        while s < 1.0:
            h = min(h, 1.0 - s)
            new, err, why = self.newton(q, k, s + h, free, unique)
            if not why:
                q, s, h = new, s + h, 2.0 * h
                continue
            h *= 0.5
            if h < MIN_SUBSTEP:
                return q, err, why
        return q, err, ""

    def non_redundant(self, q: FloatArray, free: BoolArray) -> bool:
        """Whether the free joints' task Jacobian at ``q`` has no redundancy: no more columns
        than rows, of full column rank (the continuation is then unique)."""
        J = self.jacobian6(q)[self.rows][:, free]
        if J.shape[1] > J.shape[0]:
            return False
        sv = np.linalg.svd(J, compute_uv=False)
        return bool(sv.size and sv[-1] > SINGULAR_STOP * sv[0])

    def _diagnose(self, why: str, q: FloatArray, k: int, free: BoolArray) -> tuple[str, str]:
        """The reason (see :class:`Continuation`) and one line on where the tracker stopped."""
        where = f"between samples {k} and {k + 1}"
        if why == "joint limit":
            near = free & ((np.abs(q - self.lower) < 1e-3) | (np.abs(q - self.upper) < 1e-3))
            names = ", ".join(self.arm.joint_names[j] for j in np.flatnonzero(near))
            return why, f"a joint limit ({names or 'the next step passes one'}) {where}"
        J = self.jacobian6(q)[self.rows][:, free]
        sv = np.linalg.svd(J, compute_uv=False)
        ratio = float(sv[-1] / sv[0]) if sv.size and sv[0] > 0 else 0.0
        if ratio <= SINGULAR_STOP or why == "singular":
            return "singular", f"a singularity {where} (sigma_min/sigma_max = {ratio:.2g})"
        if J.shape[1] < J.shape[0]:
            why = "off the path"
        return why, f"{why} {where} (sigma_min/sigma_max = {ratio:.2g})"
