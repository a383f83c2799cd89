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

:meth:`Tracker.track_many` tracks many continuations at once (the check's failure sets and
instants): each pass advances every row by one sample, Pinocchio evaluates the tool's placement
and Jacobian row by row, and numpy solves all the rows' Newton steps as one stack. No row's
arithmetic involves another's, so a continuation is the same whichever rows share its batch.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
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

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_NO_CONVERGENCE, _SINGULAR, _LIMIT = 1, 2, 3
_WHY = ("", "no convergence", "singular", "joint limit")
"""Why a Newton step or solve failed, by code (0: it did not)."""

NullStep = Callable[[FloatArray, FloatArray, BoolArray, int], FloatArray]
"""``(q, J_task, free, k) -> dq``: a joint step taken at sample k before going on to k + 1
(the planner's null-space step)."""


@dataclass(frozen=True)
class Continuation:
    """The joint motion that tracks a tool path from sample ``start`` on.

    Attributes:
        start: The sample it starts at.
        q: Configurations at samples ``start .. start + len(q) - 1``, shape ``(K, n)``
            [rad | m]; the last one is where it stopped when not :attr:`tracked` (only that
            one, ``(1, n)``, when tracked without keeping the motion).
        tracked: Whether it reached the path's last sample.
        max_error: Largest task error at the samples it reached [m | rad].
        deviation: Largest change of a joint from a reference motion at the samples it
            reached [rad | m] (NaN without a reference).
        reason: Why it stopped: ``""`` (tracked), ``"joint limit"``, ``"singular"``, ``"off the
            path"`` (fewer free joints than task rows) or ``"no convergence"``.
        detail: One line on where and why it stopped.
    """

    start: int
    q: FloatArray
    tracked: bool
    max_error: float
    deviation: float
    reason: str
    detail: str


def _solve(A: FloatArray, b: FloatArray) -> tuple[FloatArray, BoolArray]:
    """x with A[c] x[c] = b[c] for a stack ``A`` (C, k, k), ``b`` (C, k), and which A[c] are
    singular (their x[c] = 0); LAPACK solves each matrix alone, so x[c] depends on A[c] only."""
    bad = np.zeros(b.shape[0], dtype=bool)
    try:
        return np.linalg.solve(A, b[:, :, None])[:, :, 0].astype(float, copy=False), bad
    except np.linalg.LinAlgError:
        x = np.zeros_like(b)
        for c in range(b.shape[0]):
            try:
                x[c] = np.linalg.solve(A[c], b[c])
            except np.linalg.LinAlgError:
                bad[c] = True
        return x, bad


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
    def _pinocchio(self, Q: FloatArray) -> FloatArray:
        """Pinocchio configurations ``(C, nq)`` of ftpin configurations ``(C, n)``."""
        out = np.zeros((Q.shape[0], self.model.nq))
        plain = ~self.circle
        out[:, self.idx_q[plain]] = Q[:, plain]
        out[:, self.idx_q[self.circle]] = np.cos(Q[:, self.circle])
        out[:, self.idx_q[self.circle] + 1] = np.sin(Q[:, self.circle])
        return out

    def jacobian6(self, q: FloatArray) -> FloatArray:
        """The spatial (6, n) world-aligned tool Jacobian at ``q``; also updates the tool's
        placement in :attr:`data`."""
        qp = self._pinocchio(np.asarray(q, dtype=float)[None])[0]
        J = pin.computeFrameJacobian(self.model, self.data, qp, self.arm.tip_id, _WORLD)
        return np.reshape(J, (6, -1))[:, self.cols]

    def residuals(
        self, X: FloatArray, K: NDArray[np.intp], S: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Task errors e ``(C, m)`` against the targets ``S[c]`` of the way from samples
        ``K[c]`` to ``K[c] + 1`` (:meth:`ToolPath.target`), and task Jacobians ``(C, m, n)``,
        at configurations ``X`` ``(C, n)`` (Pinocchio row by row)."""
        E6 = np.zeros((X.shape[0], 6))
        J6 = np.empty((X.shape[0], 6, self.model.nv))
        tip, frames = self.arm.tip_id, self.data.oMf
        for c, qp in enumerate(self._pinocchio(X)):
            J6[c] = pin.computeFrameJacobian(self.model, self.data, qp, tip, _WORLD)
            M = frames[tip]
            E6[c, :3] = M.translation
            if self.turns:
                E6[c, 3:] = pin.log3(self.path.target(int(K[c]), float(S[c]))[1] @ M.rotation.T)
        P, s = self.path.positions, S[:, None]
        E6[:, :3] = (1.0 - s) * P[K] + s * P[np.minimum(K + 1, len(P) - 1)] - E6[:, :3]
        return E6[:, self.rows], J6[:, self.rows[:, None], self.cols]

    # ------------------------------------------------------------------ Newton, batched
    def _steps(
        self, X: FloatArray, E: FloatArray, J: FloatArray, free: BoolArray, unique: BoolArray
    ) -> tuple[FloatArray, NDArray[np.int8]]:
        """Minimum-norm Newton steps ``(C, n)`` of the free joints, the joints that would
        leave their limits held at them (a redundant arm), and why a row has none (code)."""
        m, n = J.shape[1:]
        out, why = np.zeros_like(X), np.zeros(X.shape[0], dtype=np.int8)
        rows, a, held, r = np.arange(X.shape[0]), free, np.zeros_like(X), E
        while rows.size:  # X, J, unique, a (the active joints), held, r of these rows
            A = J * a[:, None, :]  # the held and locked columns zero
            At = np.swapaxes(A, 1, 2)
            wide = a.sum(1) >= m
            if wide.all():  # J_A^T (J_A J_A^T)^-1 r
                y, bad = _solve(A @ At, r)
                d = (At @ y[:, :, None])[:, :, 0]
            else:
                d, bad = np.zeros_like(X), np.zeros(rows.size, dtype=bool)
                if wide.any():
                    y, bad[wide] = _solve(A[wide] @ At[wide], r[wide])
                    d[wide] = (At[wide] @ y[:, :, None])[:, :, 0]
                # (J_A^T J_A)^-1 J_A^T r, the block of the zero columns I
                G = At[~wide] @ A[~wide] + np.eye(n) * ~a[~wide, None, :]
                d[~wide], bad[~wide] = _solve(G, (At[~wide] @ r[~wide, :, None])[:, :, 0])
            step = np.where(a, d, held)
            new = X + step
            over = a & ((new < self.lower) | (new > self.upper))
            hit = over.any(1)
            fine = ~bad & ~hit
            out[rows[fine]] = step[fine]
            if fine.all():
                break
            why[rows[bad]] = _SINGULAR
            why[rows[~bad & hit & unique]] = _LIMIT
            go = ~bad & hit & ~unique
            lift = (np.clip(new[go], self.lower, self.upper) - X[go]) * over[go]
            a, held = a[go] & ~over[go], held[go] + lift
            r = r[go] - (J[go] @ lift[:, :, None])[:, :, 0]
            rows, X, J, unique = rows[go], X[go], J[go], unique[go]
            few = a.sum(1) < m
            why[rows[few]] = _LIMIT
            keep = ~few
            rows, X, J, unique, a, held, r = (v[keep] for v in (rows, X, J, unique, a, held, r))
        return out, why

    def newton(
        self, X: FloatArray, K: NDArray[np.intp], S: FloatArray, free: BoolArray, unique: BoolArray
    ) -> tuple[FloatArray, FloatArray, NDArray[np.int8]]:
        """Newton's method from ``X`` ``(C, n)`` to the targets ``S`` past samples ``K``: the
        iterates, their task errors and codes (0: converged; else why the row stopped)."""
        X = X.copy()
        err, why = np.full(X.shape[0], np.inf), np.zeros(X.shape[0], dtype=np.int8)
        act = np.arange(X.shape[0])
        for _ in range(NEWTON_ITERATIONS):
            E, J = self.residuals(X[act], K[act], S[act])
            err[act] = np.abs(E).max(1)
            go = err[act] > 0.01 * self.tol
            act, E, J = act[go], E[go], J[go]
            if not act.size:
                return X, err, why
            step, w = self._steps(X[act], E, J, free[act], unique[act])
            w[(w == 0) & (np.abs(step).max(1) > MAX_JOINT_STEP)] = _NO_CONVERGENCE
            why[act] = w
            X[act[w == 0]] += step[w == 0]
            act = act[w == 0]
        E, _ = self.residuals(X[act], K[act], S[act])
        err[act] = np.abs(E).max(1)
        why[act] = np.where(err[act] <= self.tol, 0, _NO_CONVERGENCE)
        return X, err, why

    def _intervals(
        self, X: FloatArray, K: NDArray[np.intp], free: BoolArray, unique: BoolArray
    ) -> tuple[FloatArray, FloatArray, NDArray[np.int8]]:
        """From ``X`` (near samples ``K``) to samples ``K + 1``, bringing a row's target nearer
        on a failure and stepping out again on a success."""
        X, s, h = X.copy(), np.zeros(K.shape), np.ones(K.shape)
        err, why = np.zeros(K.shape), np.zeros(K.shape, dtype=np.int8)
        todo = np.arange(K.size)
        while todo.size:
            h[todo] = np.minimum(h[todo], 1.0 - s[todo])
            new, err[todo], why[todo] = self.newton(
                X[todo], K[todo], s[todo] + h[todo], free[todo], unique[todo]
            )
            ok = why[todo] == 0
            i, j = todo[ok], todo[~ok]
            X[i], s[i], h[i] = new[ok], s[i] + h[i], 2.0 * h[i]
            h[j] *= 0.5
            todo = np.concatenate([i[s[i] < 1.0], j[h[j] >= MIN_SUBSTEP]])
            todo.sort()
        return X, err, why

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
        q = np.asarray(q0, dtype=float)[None]
        f = np.asarray(free, dtype=bool)[None]
        return self.track_many(q, [start], f, stop=stop, null_step=null_step)[0]

    def track_many(
        self,
        Q0: FloatArray,
        starts: Sequence[int] | NDArray[np.intp],
        free: BoolArray,
        *,
        stop: int | None = None,
        null_step: NullStep | None = None,
        reference: FloatArray | None = None,
        keep: bool = True,
    ) -> list[Continuation]:
        """:meth:`track` for many starts at once, each row its own: row c follows the path
        from ``Q0[c]`` at sample ``starts[c]`` moving the joints ``free[c]``.

        Every pass advances each row still tracking by one sample (the predictor, then the
        substeps, both batched over the rows); a row's arithmetic does not depend on the
        others, so its continuation is the same whichever rows it is tracked with.

        Args:
            Q0: Configurations ``(C, n)`` [rad | m].
            starts: The samples they are at ``(C,)``.
            free: The joints that move ``(C, n)``.
            stop, null_step: As :meth:`track`.
            reference: A motion ``(S, n)`` the deviations are measured from (the planned one).
            keep: Keep every configuration reached (else only the last: memory O(C n)).
        """
        q = np.array(Q0, dtype=float, ndmin=2)
        first = np.array(starts, dtype=np.intp)
        k = first.copy()
        free = np.broadcast_to(np.asarray(free, dtype=bool), q.shape)
        end = self.path.samples - 1 if stop is None else stop
        unique = np.array([self.non_redundant(a, b) for a, b in zip(q, free, strict=True)])
        prev = np.full_like(q, np.nan)  # no predictor before the first step
        worst, why = np.zeros(k.size), np.zeros(k.size, dtype=np.int8)
        dev = np.full(k.size, np.nan) if reference is None else np.abs(q - reference[k]).max(1)
        out: list[list[FloatArray]] = [[row.copy()] for row in q]
        live = np.flatnonzero(k < end)
        while live.size:
            if null_step is not None:
                _, J = self.residuals(q[live], k[live], np.zeros(live.size))
                for j, row in enumerate(live):
                    q[row] = q[row] + null_step(q[row], J[j], free[row], int(k[row]))
            new, err = q[live].copy(), np.zeros(live.size)
            ok = np.zeros(live.size, dtype=bool)
            guess = 2.0 * q[live] - prev[live]  # the last step again
            p = np.flatnonzero(np.all((guess >= self.lower) & (guess <= self.upper), axis=1))
            if null_step is None and p.size:
                c = live[p]
                x, e, w = self.newton(guess[p], k[c], np.ones(p.size), free[c], unique[c])
                good = (w == 0) & (np.max(np.abs(x - q[c]), axis=1) <= MAX_JOINT_STEP)
                new[p[good]], err[p[good]], ok[p[good]] = x[good], e[good], True
            rest = np.flatnonzero(~ok)
            if rest.size:
                c = live[rest]
                new[rest], err[rest], why[c] = self._intervals(q[c], k[c], free[c], unique[c])
                ok[rest] = why[c] == 0
            q[live[~ok]] = new[~ok]  # where a row stopped
            c = live[ok]
            prev[c], q[c] = q[c], new[ok]
            worst[c] = np.maximum(worst[c], err[ok])
            k[c] += 1
            if reference is not None:
                dev[c] = np.maximum(dev[c], np.abs(q[c] - reference[k[c]]).max(1))
            for j in c if keep else ():
                out[j].append(q[j].copy())
            live = c[k[c] < end]
        result = []
        for r in range(k.size):
            reason, detail = ("", "")
            if why[r]:
                reason, detail = self._diagnose(_WHY[why[r]], q[r], int(k[r]), free[r])
            path = np.array(out[r] if keep else q[r : r + 1])
            tracked = not why[r]
            result.append(
                Continuation(
                    int(first[r]), path, tracked, float(worst[r]), float(dev[r]), reason, detail
                )
            )
        return result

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
