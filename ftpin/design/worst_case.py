"""Worst-case optimal fault tolerance where no equal design exists (dissertation sec. 8.2).

Maximise the worst-case relative manipulability min_S rho_S over all m x n Jacobians. It
depends only on the null space (docs/theory.md §2), so the search runs on the Grassmannian of
r-dimensional subspaces of R^n, parametrised by a full-rank n x r matrix X with projector
P = X (X^T X)^-1 X^T and rho_S^2 = det(P[S, S]) (4.34). Steps, from each seeded random start:

1. smooth surrogate: minimise the soft-min (1/beta) log sum_S exp(-beta rho_S^2) with
   L-BFGS and the exact gradient dF/dX = 2 (I - P) D X (X^T X)^-1, D = sum_S dF/dg_S adj(P_SS)
   embedded, for an increasing beta;
2. polish: maximise t subject to rho_S^2 >= t for every S (SLSQP, exact constraint gradients).

The best start is kept: the first start, in start order, within :data:`START_TIE_RTOL`
(relative) of the best value (:func:`best_start`), so starts that tie up to rounding give the
same winner in any process. The value never exceeds the bound sqrt(C(r, f)/C(n, f)) (4.37), and
equals it exactly when an equally fault-tolerant design exists (e.g. (3, 6, 2): 1/sqrt 5).
Deterministic given ``seed``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from math import comb
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ftpin.checks import check_int
from ftpin.design import constructions as _con
from ftpin.design.design import Design, matrix_design, task_for
from ftpin.design.existence import check_mnf
from ftpin.design.realization import design_arm
from ftpin.design.result import Result
from ftpin.errors import DesignError
from ftpin.execution import best_starts, resolve_execution
from ftpin.indices import failure_sets, worst_case, worst_case_bound
from ftpin.io.urdf.links import LinkTubes
from ftpin.limits import MAX_DESIGN_FAILURE_SETS, limit_error
from ftpin.progress import progress_meter
from ftpin.tasks import Task

__all__ = [
    "START_TIE_RTOL",
    "OptimizeResult",
    "best_start",
    "optimize_design",
    "optimize_null_space",
    "softmin_objective",
]

FloatArray = NDArray[np.float64]


def _minors_and_adj(P: FloatArray, sets: NDArray[np.intp]) -> tuple[FloatArray, FloatArray]:
    """det(P_SS) and adj(P_SS) for every set (K, f) -> (K,), (K, f, f)."""
    f = sets.shape[1]
    sub = P[sets[:, :, None], sets[:, None, :]]
    if f == 1:
        return sub[:, 0, 0], np.ones_like(sub)
    if f == 2:
        a, b, c = sub[:, 0, 0], sub[:, 0, 1], sub[:, 1, 1]
        adj = np.stack([np.stack([c, -b], -1), np.stack([-b, a], -1)], -2)
        return a * c - b * b, adj
    det = np.linalg.det(sub)
    adj = np.empty_like(sub)
    for i in range(f):
        for j in range(f):
            minor = np.delete(np.delete(sub, i, axis=1), j, axis=2)
            adj[:, j, i] = (-1) ** (i + j) * np.linalg.det(minor)
    return det, adj


def _projector(X: FloatArray) -> tuple[FloatArray, FloatArray]:
    G = X.T @ X
    Ginv = np.linalg.inv(G)
    return X @ Ginv @ X.T, Ginv


def _grad_from_D(X: FloatArray, P: FloatArray, Ginv: FloatArray, D: FloatArray) -> FloatArray:
    D = 0.5 * (D + D.T)
    n = X.shape[0]
    return 2.0 * (np.eye(n) - P) @ D @ X @ Ginv


def softmin_objective(
    X: FloatArray, sets: NDArray[np.intp], beta: float
) -> tuple[float, FloatArray]:
    """Soft-min surrogate F = (1/beta) log sum_S exp(-beta g_S), g_S = det(P[S,S]), and dF/dX."""
    n = X.shape[0]
    P, Ginv = _projector(X)
    g, adj = _minors_and_adj(P, sets)
    z = -beta * g
    zmax = float(np.max(z))
    e = np.exp(z - zmax)
    F = (zmax + float(np.log(np.sum(e)))) / beta
    w = e / np.sum(e)  # dF/dg_S = -w_S
    D = np.zeros((n, n))
    np.add.at(D, (sets[:, :, None], sets[:, None, :]), -w[:, None, None] * adj)
    return F, _grad_from_D(X, P, Ginv, D)


START_TIE_RTOL: float = 1e-12
"""Relative tolerance within which two starts' worst-case values tie [1]. The same start,
optimised in another process, can round its last bits differently (about 1e-16 here); ties
within this tolerance go to the earlier start, so the winner does not depend on where the
starts ran."""


def best_start(values: Sequence[float], rtol: float = START_TIE_RTOL) -> int:
    """The index of the winning start: the first, in start order, whose value is at least
    max(values) - rtol |max(values)| (:func:`ftpin.execution.best_starts`).

    Raises:
        DesignError: No values.
    """
    if not values:
        raise DesignError("the optimiser needs at least one start")
    return best_starts(values, 1, rtol=rtol)[0]


@dataclass(frozen=True)
class OptimizeResult(Result):
    """Result of :func:`optimize_null_space`.

    Attributes:
        m: Task dimension.
        n: Joints.
        f: Failures.
        value: Best worst-case relative manipulability found.
        bound: sqrt(C(r, f)/C(n, f)) (4.37).
        gap: bound - value (0 when an equal design was found).
        null_space: (n, r) orthonormal basis of the best null space.
        jacobian: (m, n) a Jacobian with that null space (sqrt(n/m) U^T).
        start_values: Worst case reached from each start.
        best_start: Index of the winning start (:func:`best_start`).
        seed: The seed used.
    """

    m: int
    n: int
    f: int
    value: float
    bound: float
    gap: float = field(init=False)
    null_space: FloatArray
    jacobian: FloatArray
    start_values: tuple[float, ...]
    best_start: int
    seed: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "gap", self.bound - self.value)


def _polish(X: FloatArray, sets: NDArray[np.intp], maxiter: int) -> FloatArray:
    from scipy.optimize import minimize  # scipy loads slowly; only the optimiser needs it

    n, r = X.shape
    Q, _ = np.linalg.qr(X)
    P0 = Q @ Q.T
    t0 = float(np.min(_minors_and_adj(P0, sets)[0]))
    x0 = np.concatenate([Q.ravel(), [t0]])

    def cons(x: FloatArray) -> FloatArray:
        P, _ = _projector(x[:-1].reshape(n, r))
        return _minors_and_adj(P, sets)[0] - x[-1]

    def cons_jac(x: FloatArray) -> FloatArray:
        Xc = x[:-1].reshape(n, r)
        P, Ginv = _projector(Xc)
        _, adj = _minors_and_adj(P, sets)
        rows = np.empty((len(sets), n * r + 1))
        for k, S in enumerate(sets):
            D = np.zeros((n, n))
            D[np.ix_(S, S)] = adj[k]
            rows[k, :-1] = _grad_from_D(Xc, P, Ginv, D).ravel()
        rows[:, -1] = -1.0
        return rows

    def norm_con(x: FloatArray) -> FloatArray:
        Xc = x[:-1].reshape(n, r)
        return (Xc.T @ Xc - np.eye(r))[np.triu_indices(r)]

    def norm_jac(x: FloatArray) -> FloatArray:
        """d (X^T X)_ab / dX: X[:, b] in column a plus X[:, a] in column b, per a <= b."""
        Xt, (a, b) = x[:-1].reshape(n, r).T, np.triu_indices(r)
        d, k = np.zeros((len(a), n, r)), np.arange(len(a))
        d[k, :, a] += Xt[b]
        d[k, :, b] += Xt[a]
        return np.concatenate([d.reshape(len(a), -1), np.zeros((len(a), 1))], axis=1)

    res = minimize(
        lambda x: -x[-1],
        x0,
        jac=lambda x: np.concatenate([np.zeros(n * r), [-1.0]]),
        method="SLSQP",
        constraints=[
            {"type": "ineq", "fun": cons, "jac": cons_jac},
            {"type": "eq", "fun": norm_con, "jac": norm_jac},
        ],
        options={"maxiter": maxiter, "ftol": 1e-15},
    )
    Xp = res.x[:-1].reshape(n, r)
    Qp, _ = np.linalg.qr(Xp)
    return Qp


def _worst(N: FloatArray, sets: NDArray[np.intp]) -> float:
    g, _ = _minors_and_adj(N @ N.T, sets)
    return float(np.sqrt(max(float(np.min(g)), 0.0)))


def _request(
    m: object, n: object, f: object, restarts: object, seed: object
) -> tuple[int, int, int, int, int]:
    """(m, n, f) as :func:`ftpin.design.existence.check_mnf`, within the design limits, and the
    optimiser's starts and seed.

    Raises:
        DesignError: As :func:`~ftpin.design.existence.check_mnf`, restarts < 1 or a seed that
            is not an integer >= 0.
        ftpin.limits.LimitError: n over :data:`ftpin.limits.MAX_DESIGN_JOINTS`, more than
            :data:`ftpin.limits.MAX_DESIGN_FAILURE_SETS` failure sets C(n, f), or restarts
            over :data:`ftpin.limits.MAX_RESTARTS`.
    """
    m, n, f = check_mnf(m, n, f)
    check_int(n, "number of joints n", 1, limit="MAX_DESIGN_JOINTS", unit="joints")
    sets = comb(n, f)
    if sets > MAX_DESIGN_FAILURE_SETS:
        raise limit_error(
            f"the number of failure sets C({n}, {f})",
            sets,
            "MAX_DESIGN_FAILURE_SETS",
            unit="sets",
            hint="use fewer joints or failures",
        )
    restarts = check_int(restarts, "restarts", 1, limit="MAX_RESTARTS", unit="starts")
    return m, n, f, restarts, check_int(seed, "seed", 0)


@dataclass(frozen=True)
class _StartJob:
    """What every start of :func:`optimize_null_space` shares."""

    n: int
    r: int
    sets: NDArray[np.intp]
    bound: float
    polish_iter: int


def _optimize_start(job: _StartJob, X: FloatArray) -> tuple[float, FloatArray]:
    """One start: the soft-min continuation from ``X`` (n x r), then the SLSQP polish;
    returns the worst-case value and the null-space basis."""
    from scipy.optimize import minimize  # scipy loads slowly; only the optimiser needs it

    n, r, sets, bound = job.n, job.r, job.sets, job.bound
    for beta_scale in (10.0, 100.0, 1000.0):
        beta = beta_scale / max(bound**2, 1e-12)

        def fun(x: FloatArray, beta: float = beta) -> tuple[float, FloatArray]:
            F, G = softmin_objective(x.reshape(n, r), sets, beta)
            return F, G.ravel()

        res = minimize(
            fun, X.ravel(), jac=True, method="L-BFGS-B", options={"maxiter": 500, "gtol": 1e-12}
        )
        X, _ = np.linalg.qr(res.x.reshape(n, r))
    N = X
    try:
        Np = _polish(N, sets, job.polish_iter)
        if _worst(Np, sets) >= _worst(N, sets):
            N = Np
    except (np.linalg.LinAlgError, ValueError):  # pragma: no cover - keep the surrogate
        pass
    return _worst(N, sets), N


def optimize_null_space(
    m: int,
    n: int,
    f: int = 2,
    *,
    seed: int = 0,
    restarts: int = 8,
    polish_iter: int = 300,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> OptimizeResult:
    """Maximise min_S rho_S over null spaces of m x n Jacobians (see the module docstring).

    Args:
        m: Task dimension, >= 1.
        n: Joints, > m.
        f: Failures, 1 <= f <= n - m.
        seed: Seed of the random starts (the result is deterministic given it).
        restarts: Number of random starts, 1..:data:`ftpin.limits.MAX_RESTARTS`.
        polish_iter: SLSQP iterations of the polish step, at most
            :data:`ftpin.limits.MAX_POLISH_ITERATIONS`.
        client, workers, scheduler: Where the starts run: a Dask client, a local cluster of
            this many worker processes, or a scheduler address; default this process (see
            :func:`ftpin.execution.resolve_execution`). The starts are the same draws, but
            an optimiser's BLAS calls may round the last bit differently in another process,
            so the values agree to rounding (about 1e-16), not bit for bit; the winner is
            the first start within :data:`START_TIE_RTOL` of the best, the same start in
            any process.

    Raises:
        DesignError: Bad m, n, f (f > n - m: fewer joints than task dimensions remain),
            restarts < 1, or a seed that is not an integer >= 0.
        ftpin.limits.LimitError: n, C(n, f), restarts or polish_iter over their limits in
            :mod:`ftpin.limits` (checked before any work), or ``workers`` over the
            machine's bound.
        ftpin.ExecutionError: Bad ``workers``/``scheduler``, an unreachable scheduler.
    """
    m, n, f, restarts, seed = _request(m, n, f, restarts, seed)
    polish_iter = check_int(
        polish_iter, "polish_iter", 1, limit="MAX_POLISH_ITERATIONS", unit="iterations"
    )
    with resolve_execution(client, workers, scheduler) as ex:
        return _optimize(m, n, f, seed, restarts, polish_iter, ex)


def _optimize(
    m: int, n: int, f: int, seed: int, restarts: int, polish_iter: int, ex: Any
) -> OptimizeResult:
    """:func:`optimize_null_space` of checked arguments, its starts mapped by ``ex``."""
    sets = failure_sets(n, f)
    bound = worst_case_bound(n, m, f)
    rng = np.random.default_rng(seed)
    starts = [rng.standard_normal((n, n - m)) for _ in range(restarts)]  # the same draws
    job = _StartJob(n, n - m, sets, bound, polish_iter)
    with progress_meter(None, f"optimize {m}x{n}", unit="start") as meter:
        found = ex.map(_optimize_start, starts, shared=job, progress=meter)
    values = [float(val) for val, _ in found]
    win = best_start(values)  # ties within rounding: the earliest start, wherever they ran
    J = _con.task_jacobian_from_null_space(found[win][1])
    value = float(worst_case(J, f).value)
    return OptimizeResult(m, n, f, value, bound, found[win][1], J, tuple(values), win, seed)


def optimize_design(
    m: int,
    n: int,
    f: int = 2,
    *,
    task: str | Task | None = None,
    kind: str | None = None,
    seed: int = 0,
    restarts: int = 8,
    realise: bool = True,
    realise_restarts: int = 20,
    tubes: LinkTubes | None = None,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> Design:
    """Worst-case optimal m x n design for f failures, realised as an arm where possible.

    Args:
        m, n, f: As :func:`optimize_null_space` (m <= 6 for an arm).
        task: Task rows (default :data:`ftpin.design.design.DEFAULT_TASKS`), or ``kind``.
        seed: Seed of the optimisation and of the realisation search.
        restarts: Optimisation starts.
        realise: Build the arm (DH table).
        realise_restarts: Starts of the realisation search, at most
            :data:`ftpin.limits.MAX_RESTARTS`.
        tubes: What the emitted links are made of (default
            :class:`~ftpin.io.urdf.links.LinkTubes`).
        client, workers, scheduler: Where the optimisation starts run (see
            :func:`optimize_null_space`).

    Raises:
        DesignError: As :func:`optimize_null_space`, or a bad task.
        ftpin.ExecutionError: As :func:`optimize_null_space`.
        ftpin.limits.LimitError: n, C(n, f) or the restarts over their limits (checked
            before any work).
    """
    m, n, f, restarts, seed = _request(m, n, f, restarts, seed)
    check_int(realise_restarts, "realise_restarts", 1, limit="MAX_RESTARTS", unit="starts")
    T = task_for(m, task, kind)  # refuse a bad task before the search, not after it
    with resolve_execution(client, workers, scheduler) as ex:
        res = _optimize(m, n, f, seed, restarts, 300, ex)
    reason = (
        f"worst-case optimisation over the Grassmannian ({restarts} start(s), seed {seed}): "
        f"min rho = {res.value:.6f}, bound sqrt(C({n - m},{f})/C({n},{f})) = {res.bound:.6f}"
        + (" (attained: equally fault tolerant)" if res.gap <= 1e-6 else f", gap {res.gap:.3g}")
    )
    if not realise:
        return matrix_design("optimize", T, res.jacobian, f, reason=reason)
    return design_arm(
        res.jacobian,
        T,
        f,
        name="optimize",
        reason=reason,
        seed=seed,
        restarts=realise_restarts,
        robot_name=f"ftpin_optimal_{m}x{n}_f{f}",
        tubes=tubes,
    )
