"""Safe lock angles: where a joint may lock with every task point still reachable.

docs/theory.md §10.5. For task points X (a tool path, a box of points, the FTW cells of a saved
workspace) and a set F of one or two joints, a lock angle θ_F is *safe* when every x ∈ X lies
in the post-failure workspace W_F(θ_F) = x({θ_F} × Π_{j∉F} Φ_j), the free joints on their
physical ranges (§7.1). On a grid of lock angles over Φ_F (step :data:`LOCK_STEP`, for pairs
:data:`PAIR_STEP`) each (θ, x) is

* **reached**: Newton's method of the tracker (:meth:`Tracker.newton`, the free joints held
  within their limits) puts the tool within ``tol`` of x; it starts from the
  :data:`NEAREST` uniform samples of the free joints whose tool points lie nearest to x
  (:data:`SAMPLES` per lock angle, doubled up to :data:`ROUNDS` times while it finds more),
  and from the solution at a neighbouring lock angle;
* **out of reach**: proven by :class:`ftpin.motion.reach.ReachProof` (the exact annuli of a
  planar 3R, the reach of the free joints);
* **not reached** otherwise: no proof either way (a point near the boundary of W_F(θ)).

A lock angle is safe when every point is reached (each with a configuration to show for it),
unsafe when a point is out of reach, undecided otherwise. A pair (θ_k, θ_l) can only be safe
where θ_k and θ_l are (W_kl(θ_k, θ_l) ⊆ W_k(θ_k)); only those pairs are tried.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import is_real
from ftpin.errors import FailureSetError, FtpinError
from ftpin.io.files import check_writable, write_figure
from ftpin.limits import MAX_LOCK_TESTS, limit_error
from ftpin.motion.continuation import TRACKING_TOL, Tracker
from ftpin.motion.path import ToolPath
from ftpin.motion.points import as_task_points
from ftpin.motion.reach import ReachProof
from ftpin.tasks import Task
from ftpin.workspace.chain import KinematicChain

__all__ = [
    "LOCK_STEP",
    "NEAREST",
    "NOT_REACHED",
    "OUT_OF_REACH",
    "PAIR_STEP",
    "REACHED",
    "ROUNDS",
    "SAFE",
    "SAMPLES",
    "UNDECIDED",
    "UNSAFE",
    "SafeLockAngles",
    "safe_lock_angles",
]

FloatArray = NDArray[np.float64]

LOCK_STEP = math.radians(5.0)
"""Step of the lock angles of one joint [rad] (lengths are stepped by Φ's span / 72)."""

PAIR_STEP = math.radians(15.0)
"""Step of the lock angles of a pair of joints [rad]: every round(PAIR_STEP / step)-th angle of
each joint's grid."""

SAMPLES = 4096
"""Uniform samples of the free joints per lock angle in the first round."""

ROUNDS = 3
"""Rounds of sampling at most, each with twice the samples of the one before."""

NEAREST = 2
"""Samples nearest to a point that Newton's method starts from."""

REACHED, OUT_OF_REACH, NOT_REACHED = 0, 1, 2
"""The codes of a (lock angle, task point) pair."""
SAFE, UNSAFE, UNDECIDED = 0, 1, 2
"""The codes of a lock angle."""
_STATUS = ("safe", "unsafe", "undecided")


@dataclass(frozen=True)
class SafeLockAngles:
    """The lock angles of each failure set at which every task point stays reachable.

    Attributes:
        robot: The arm's name.
        task: The positional task rows the points are matched in.
        points: The task points (N, 3), world [m].
        failures: f: sets of 1..f joints.
        tol: Largest distance of the tool from a point that counts as reaching it [m].
        failure_sets: The sets of joint names.
        angles: Per set, the lock angles tried, ``(L, |F|)`` [rad | m].
        reach: Per set, ``(L, N)`` codes: 0 reached, 1 out of reach (proven), 2 not reached.
        status: Per set, ``(L,)``: 0 safe, 1 unsafe, 2 undecided.
        configurations: Per set, ``(L, N, n)`` the configuration that reaches each point
            (the set at its lock angle), NaN where none was found [rad | m].
        prismatic: The prismatic joints among the sets' joints (their lock values are shown
            in [m], the revolute ones' in [deg]).
    """

    robot: str
    task: Task
    points: FloatArray
    failures: int
    tol: float
    failure_sets: tuple[tuple[str, ...], ...]
    angles: tuple[FloatArray, ...]
    reach: tuple[NDArray[np.int8], ...]
    status: tuple[NDArray[np.int8], ...]
    configurations: tuple[FloatArray, ...]
    prismatic: frozenset[str] = frozenset()

    def _shown(self, joint: str, value: FloatArray | float) -> FloatArray:
        """A lock value as shown: [deg] for a revolute joint, [m] for a prismatic one."""
        v = np.asarray(value, dtype=float)
        return v if joint in self.prismatic else np.degrees(v)

    def _unit(self, joint: str) -> str:
        return "m" if joint in self.prismatic else "deg"

    def share(self, i: int) -> FloatArray:
        """Share of the points reached at each lock angle of set ``i``, ``(L,)``."""
        return np.mean(self.reach[i] == REACHED, axis=1)

    def intervals(self, i: int) -> list[tuple[float, float]]:
        """The safe lock angles of single joint set ``i`` as runs ``(first, last)`` of grid
        angles [rad | m] (a run may wrap around a full circle)."""
        safe = self.status[i] == SAFE
        a = self.angles[i][:, 0]
        runs: list[list[int]] = []
        for j in np.flatnonzero(safe):
            if runs and runs[-1][1] == j - 1:
                runs[-1][1] = int(j)
            else:
                runs.append([int(j), int(j)])
        full = a.size > 1 and abs((a[-1] - a[0]) + (a[1] - a[0]) - 2 * math.pi) < 1e-9
        if full and len(runs) > 1 and runs[0][0] == 0 and runs[-1][1] == a.size - 1:
            runs[0][0] = runs.pop()[0]  # wraps around: one run through -pi
        return [(float(a[s]), float(a[e])) for s, e in runs]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready [rad | m]: per set the angles, the share of points reached, the status
        of each angle, and (single joints) the safe intervals."""
        sets: dict[str, Any] = {}
        for i, F in enumerate(self.failure_sets):
            entry: dict[str, Any] = {
                "angles": self.angles[i].tolist(),
                "share_reached": self.share(i).tolist(),
                "status": [_STATUS[c] for c in self.status[i]],
                "counts": {s: int(np.sum(self.status[i] == c)) for c, s in enumerate(_STATUS)},
            }
            if len(F) == 1:
                entry["safe_intervals"] = [list(r) for r in self.intervals(i)]
            sets["+".join(F)] = entry
        return {
            "robot": self.robot,
            "task": list(self.task.rows),
            "points": int(self.points.shape[0]),
            "failures": self.failures,
            "tolerance": self.tol,
            "failure_sets": list(sets),
            "sets": sets,
        }

    def summary(self) -> str:
        """A table: per joint the safe lock angles [deg] (prismatic: [m]), then the pairs'
        counts."""
        lines = [
            f"{self.robot}: safe lock angles for {self.points.shape[0]} task points "
            f"({self.task.name}), f = {self.failures}"
        ]
        for i, F in enumerate(self.failure_sets):
            c = [int(np.sum(self.status[i] == k)) for k in range(3)]
            counts = f"{c[0]} safe, {c[1]} unsafe, {c[2]} undecided of {len(self.status[i])}"
            if len(F) == 1:
                fmt = ".4g" if F[0] in self.prismatic else ".1f"
                runs = ", ".join(
                    f"{self._shown(F[0], a):{fmt}}:{self._shown(F[0], b):{fmt}}"
                    for a, b in self.intervals(i)
                )
                unit = self._unit(F[0])
                lines.append(f"  {F[0]}: safe {runs or 'nowhere'} {unit} ({counts})")
            else:
                lines.append(f"  {'+'.join(F)}: {counts} angle pairs")
        return "\n".join(lines)

    def plot(self, path: str | os.PathLike[str], *, force: bool = False) -> None:
        """PNG: per joint, the share of points reached against the lock angle, the safe
        angles shaded; per pair, a map of the safe angle pairs."""
        check_writable(path, force=force)
        from matplotlib.figure import Figure  # not pyplot: the caller's backend stays

        idx = list(range(len(self.failure_sets)))
        fig = Figure(figsize=(7.0, 2.2 * len(idx)))
        axes = fig.subplots(len(idx), 1, squeeze=False)
        for ax, i in zip(axes[:, 0], idx, strict=True):
            F = self.failure_sets[i]
            a = np.stack([self._shown(j, self.angles[i][:, c]) for c, j in enumerate(F)], 1)
            if len(F) == 1:
                ax.plot(a[:, 0], 100 * self.share(i), color="k", lw=1)
                ax.fill_between(
                    a[:, 0],
                    0,
                    100,
                    where=self.status[i] == SAFE,
                    color="#2ca02c",
                    alpha=0.3,
                    step="mid",
                    label="safe",
                )
                ax.set_xlabel(f"lock value of {F[0]} [{self._unit(F[0])}]")
                ax.set_ylabel("points reached [%]")
                ax.set_ylim(0, 105)
                ax.legend(loc="lower right")
            else:
                ax.scatter(
                    a[:, 0],
                    a[:, 1],
                    c=np.array(["#2ca02c", "#d62728", "#bbbbbb"])[self.status[i]],
                    s=8,
                    marker="s",
                )
                ax.set_xlabel(f"lock value of {F[0]} [{self._unit(F[0])}]")
                ax.set_ylabel(f"lock value of {F[1]} [{self._unit(F[1])}]")
                ax.set_title("green safe, red unsafe, grey undecided", fontsize=8)
        fig.suptitle(f"{self.robot}: lock angles that keep every task point reachable")
        fig.tight_layout()
        write_figure(path, fig, dpi=100, tight=False, force=force)


def _grid(arm: Arm, proof: ReachProof, k: int, step: float) -> FloatArray:
    """Lock values of joint k [rad | m]: [-pi, pi) at ``step`` for a full circle, else lo..hi
    in steps of at most ``step`` (a prismatic joint: its span in 2 pi / step steps)."""
    lo, hi = proof.physical.lower[k], proof.physical.upper[k]
    if proof.physical.full_circle[k]:
        count = max(4, round(2 * math.pi / step))
        return -math.pi + 2 * math.pi * np.arange(count) / count
    if arm.joint_types[k] == "prismatic":
        count = round(2 * math.pi / step)
    else:
        count = max(1, math.ceil((hi - lo) / step - 1e-9))
    return np.linspace(lo, hi, count + 1)


def _coarse(size: int, every: int, circle: bool) -> NDArray[np.intp]:
    """Every ``every``-th index of a lock grid of ``size`` (and its last, on a segment)."""
    idx = np.arange(0, size, every)
    return idx if circle or idx[-1] == size - 1 else np.append(idx, size - 1)


def _neighbours(shape: tuple[int, ...], wrap: tuple[bool, ...]) -> NDArray[np.intp]:
    """For a lock grid of ``shape`` (flattened), the flat index of each point's neighbour
    -1 and +1 along every axis (-1 where there is none), ``(L, 2 dim)``."""
    idx = np.arange(math.prod(shape)).reshape(shape)
    out = []
    for ax, w in enumerate(wrap):
        for d in (-1, 1):
            nb = np.roll(idx, -d, axis=ax)
            if not w:
                edge = [slice(None)] * len(shape)
                edge[ax] = slice(-1, None) if d == 1 else slice(0, 1)
                nb[tuple(edge)] = -1
            out.append(nb.ravel())
    return np.stack(out, axis=1)


def _solve(tr: Tracker, X: FloatArray, K: NDArray[np.intp], free: NDArray[np.bool_]) -> FloatArray:
    """Newton from configurations X to the points K; NaN rows where it fails."""
    if not K.size:
        return X
    F = np.broadcast_to(free, X.shape)
    new, _, why = tr.newton(X, K, np.zeros(K.size), F, np.zeros(K.size, dtype=bool))
    new[why != 0] = np.nan
    return new


def _reach_set(
    tr: Tracker,
    chain: KinematicChain,
    proof: ReachProof,
    F: tuple[int, ...],
    theta: FloatArray,
    nbrs: NDArray[np.intp],
    candidate: NDArray[np.bool_],
    rng: np.random.Generator,
) -> tuple[NDArray[np.int8], FloatArray]:
    """The (L, N) codes of the lock angles ``theta`` (L, |F|) of set F (module docstring) and
    the (L, N, n) configurations that reach; angles not ``candidate`` are left not reached."""
    from scipy.spatial import cKDTree  # scipy loads slowly (0.7 s); only this search needs it

    P, n, rows = tr.path.positions, tr.arm.n, list(proof.rows)
    L, N = theta.shape[0], P.shape[0]
    code = np.full((L, N), NOT_REACHED, dtype=np.int8)
    sol = np.full((L, N, n), np.nan)
    free = np.ones(n, dtype=bool)
    free[list(F)] = False
    lo, hi = proof.physical.lo, proof.physical.hi
    tried = np.zeros((L, nbrs.shape[1], N), dtype=bool)
    base = np.zeros(n)
    for lk in np.flatnonzero(candidate):
        q = base.copy()
        q[list(F)] = theta[lk]
        code[lk, proof.outside(tr, F, q, P, tr.tol)[0]] = OUT_OF_REACH

    def accept(lk: NDArray[np.intp], x: NDArray[np.intp], new: FloatArray) -> int:
        ok = ~np.isnan(new[:, 0]) & (code[lk, x] == NOT_REACHED)
        code[lk[ok], x[ok]], sol[lk[ok], x[ok]] = REACHED, new[ok]
        return int(np.count_nonzero(ok))

    for r in range(ROUNDS):
        found = 0
        todo = np.flatnonzero(candidate & np.any(code == NOT_REACHED, axis=1))
        starts, ls, xs = [], [], []
        for lk in todo:  # the samples nearest to each point not reached yet
            Q = rng.uniform(lo, hi, size=(SAMPLES << r, n))
            Q[:, list(F)] = theta[lk]
            tree = cKDTree(chain.positions(Q)[:, rows])
            x = np.flatnonzero(code[lk] == NOT_REACHED)
            near = tree.query(P[x][:, rows], k=NEAREST)[1].reshape(x.size, -1)
            for c in range(near.shape[1]):
                starts.append(Q[near[:, c]])
                ls.append(np.full(x.size, lk))
                xs.append(x)
        if starts:
            lk_, x_ = np.concatenate(ls), np.concatenate(xs)
            found += accept(lk_, x_, _solve(tr, np.concatenate(starts), x_, free))
        while True:  # from a neighbouring lock angle's solution, each neighbour tried once
            lk_, d_, x_ = np.nonzero(
                (code == NOT_REACHED)[:, None, :]
                & candidate[:, None, None]
                & (nbrs[:, :, None] >= 0)
                & (code[np.maximum(nbrs, 0)] == REACHED)
                & ~tried
            )
            if not lk_.size:
                break
            tried[lk_, d_, x_] = True
            X = sol[nbrs[lk_, d_], x_]
            X[:, list(F)] = theta[lk_]
            X = np.clip(X, lo, hi)
            found += accept(lk_, x_, _solve(tr, X, x_, free))
        if not found:
            break
    return code, sol


def safe_lock_angles(
    arm: Arm,
    points: ToolPath | ArrayLike,
    *,
    task: str | Task | None = None,
    failures: int = 1,
    step: float = LOCK_STEP,
    tol: float = TRACKING_TOL,
    seed: int = 0,
) -> SafeLockAngles:
    """The lock angles of every set of 1..f joints that keep all ``points`` reachable
    (module docstring; docs/theory.md §10.5).

    Args:
        arm: The arm (a serial chain of one-axis joints).
        points: Task points: a :class:`ToolPath` (its positions and task), or world
            positions ``(N, 3)`` [m].
        task: Positional task rows the points are matched in (``"vx,vy"``, ``"position"``;
            default the path's task, else the arm's positional rows).
        failures: f in 1..2.
        step: Step of a single joint's lock angles [rad] (pairs: at least :data:`PAIR_STEP`).
        tol: Largest distance of the tool from a reached point [m].
        seed: Seed of the samples of the free joints.

    Raises:
        FailureSetError: f not 1 or 2, or not below the joint count.
        FtpinError: An orientation row in the task, no points, a bad step or tol, an arm that
            is not a serial chain.
        LimitError: Points x lock angles over :data:`ftpin.limits.MAX_LOCK_TESTS`.
    """
    if isinstance(failures, bool) or failures not in (1, 2) or failures >= arm.n:
        raise FailureSetError(
            f"failures must be 1 or 2 and below the {arm.n} joints (joints that lock); "
            f"got {failures!r}"
        )
    if not (is_real(step) and 0 < float(step) <= math.pi / 2):
        raise FtpinError(f"step must be a lock-angle step in (0, pi/2] rad; got {step!r}")
    if not (is_real(tol) and 0 < float(tol) < math.inf):
        raise FtpinError(f"tol must be a positive distance [m]; got {tol!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise FtpinError(f"seed must be an integer >= 0; got {seed!r}")
    path = as_task_points(arm, points, task)
    chain = KinematicChain.from_arm(arm)
    proof = ReachProof.of(arm, path.task)
    tr = Tracker(arm, path, float(tol))
    singles = [(k,) for k in range(arm.n)]
    pairs = list(combinations(range(arm.n), 2)) if failures == 2 else []
    grids = [_grid(arm, proof, k, step) for k in range(arm.n)]
    full = proof.physical.full_circle
    every = max(1, round(PAIR_STEP / step))
    coarse = [_coarse(g.size, every, bool(full[k])) for k, g in enumerate(grids)]
    tests = path.samples * (
        sum(g.size for g in grids) + sum(coarse[k].size * coarse[m].size for k, m in pairs)
    )
    if tests > MAX_LOCK_TESTS:
        raise limit_error(
            "the task points x lock angles to test",
            f"{tests:,}",
            "MAX_LOCK_TESTS",
            hint="give fewer task points (a coarser --resolution) or f = 1",
        )
    rng = np.random.default_rng(seed)
    angles: list[FloatArray] = []
    reach: list[NDArray[np.int8]] = []
    status: list[NDArray[np.int8]] = []
    found: list[FloatArray] = []
    for F in [*singles, *pairs]:
        sub = [coarse[k] if len(F) == 2 else np.arange(grids[k].size) for k in F]
        g = [grids[k][i] for k, i in zip(F, sub, strict=True)]
        theta = np.stack([m.ravel() for m in np.meshgrid(*g, indexing="ij")], axis=1)
        nbrs = _neighbours(tuple(x.size for x in g), tuple(bool(full[k]) for k in F))
        cand = np.ones(theta.shape[0], dtype=bool)
        worse = np.zeros(theta.shape[0], dtype=bool)
        if len(F) == 2:  # safe only where both joints alone are (W_kl ⊆ W_k), unsafe where one is
            (k, m), (i, j) = F, sub
            sk, sm = np.repeat(status[k][i], j.size), np.tile(status[m][j], i.size)
            cand, worse = (sk == SAFE) & (sm == SAFE), (sk == UNSAFE) | (sm == UNSAFE)
        code, sol = _reach_set(tr, chain, proof, F, theta, nbrs, cand, rng)
        st = np.where(np.all(code == REACHED, axis=1), SAFE, UNDECIDED).astype(np.int8)
        st[np.any(code == OUT_OF_REACH, axis=1) | worse] = UNSAFE
        angles.append(theta)
        reach.append(code)
        status.append(st)
        found.append(sol)
    names = tuple(tuple(arm.joint_names[k] for k in F) for F in [*singles, *pairs])
    return SafeLockAngles(
        arm.name,
        path.task,
        path.positions,
        int(failures),
        float(tol),
        names,
        tuple(angles),
        tuple(reach),
        tuple(status),
        tuple(found),
        frozenset(
            n for n, t in zip(arm.joint_names, arm.joint_types, strict=True) if t == "prismatic"
        ),
    )
