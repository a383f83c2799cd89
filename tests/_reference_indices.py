"""Test helper (not a test module): a second method for every index, to compare ftpin's kernel
against, and the indices in 40-digit arithmetic.

The definitions of docs/theory.md §2-§3 evaluated with numpy's SVD and solves (the math of
ftpin.indices before the compiled kernel), with no tolerance but the singular one:

* w = prod sigma(J) (4.1), w_L = w(J_A) (4.3), rho_L = w_L / w (4.4);
* every dynamic index w(K X) (§3) as w(K) w(Vᵀ X), K = U Sigma Vᵀ, with K = J_A - J_F G,
  G = rows F of (H_CC)^-1 H_CA (C = F physical, C = L u F published) and X the inverse
  inertia of the working joints (the product form keeps the digits the SVD of K X loses);
* the relative index of a failure: rho_L (locked), d^u_F / d (free), rho_L d^m / d^l_L
  (mixed).

:func:`exact` evaluates the same definitions with mpmath at 40 digits on the float64 J and H.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["REF_RTOL", "exact", "reference"]

REF_RTOL = 1e-8
"""The singularity rule of J (sigma_min <= REF_RTOL sigma_max), as ftpin's."""


def _wedge(M: np.ndarray) -> np.ndarray:
    m, k = M.shape[-2:]
    if k < m:
        return np.zeros(M.shape[:-2])
    return np.prod(np.linalg.svd(M, compute_uv=False), axis=-1)


def _dyn(J: np.ndarray, H: np.ndarray, L: Sequence[int], F: Sequence[int], published: bool):
    n, m = J.shape[-1], J.shape[-2]
    A = [j for j in range(n) if j not in L and j not in F]
    if len(A) < m:
        return np.zeros(J.shape[:-2])
    system = list(range(n)) if published else [j for j in range(n) if j not in L]
    if F:
        C = sorted(set(L) | set(F)) if published else list(F)
        G = np.linalg.solve(H[..., C, :][..., :, C], H[..., C, :][..., :, A])
        K = J[..., :, A] - J[..., :, list(F)] @ G[..., [C.index(j) for j in F], :]
    else:
        K = J[..., :, A]
    _, s, Vt = np.linalg.svd(K, full_matrices=False)
    pos = [system.index(j) for j in A]
    V = np.zeros((*Vt.shape[:-2], len(system), m))
    V[..., pos, :] = np.swapaxes(Vt, -1, -2)
    XV = np.linalg.solve(H[..., system, :][..., :, system], V)[..., pos, :]
    return np.prod(s, axis=-1) * np.prod(np.linalg.svd(XV, compute_uv=False), axis=-1)


def reference(
    J: np.ndarray, H: np.ndarray | None, L: Sequence[int] = (), F: Sequence[int] = ()
) -> dict[str, np.ndarray]:
    """Every index of the failure (L locked, F free) of a stack ``J (N, m, n)``, ``H``: keys
    ``singular w smin cond d relative reduced dynamic published`` (``d``, ``dynamic``,
    ``published`` with H only); the relative index is ``nan`` where J is singular."""
    J = np.asarray(J, dtype=float)
    m, n = J.shape[-2:]
    s = np.linalg.svd(J, compute_uv=False)
    sing = (s[..., -1] <= REF_RTOL * s[..., 0]) if n >= m else np.ones(J.shape[:-2], bool)
    w = np.where(sing, 0.0, np.prod(s, axis=-1) if n >= m else 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = {
            "singular": sing,
            "w": w,
            "smin": np.where(sing, 0.0, s[..., -1]),
            "cond": np.where(sing, np.inf, s[..., 0] / s[..., -1]),
        }
        A = [j for j in range(n) if j not in L]
        red = _wedge(J[..., :, A])
        rho_l = red / np.where(sing, 1.0, w)
        out["reduced"] = np.where(sing, 0.0, red)
        if H is None:
            out["relative"] = np.where(sing, np.nan, rho_l)
            return out
        H = 0.5 * (H + np.swapaxes(H, -1, -2))
        d = np.where(sing, 0.0, _dyn(J, H, (), (), False))
        dyn = np.where(sing, 0.0, _dyn(J, H, L, F, False))
        out["d"], out["dynamic"] = d, dyn
        out["published"] = np.where(sing, 0.0, _dyn(J, H, L, F, True))
        if not F:
            rel = rho_l
        elif not L:
            rel = dyn / np.where(sing, 1.0, d)
        else:
            dl = _dyn(J, H, L, (), False)
            rel = rho_l * dyn / np.where(dl > 0, dl, 1.0)
        out["relative"] = np.where(sing, np.nan, rel)
    return out


def exact(
    J: np.ndarray,
    H: np.ndarray | None,
    L: Sequence[int] = (),
    F: Sequence[int] = (),
    kind: str = "dynamic",
) -> float:
    """One index of one configuration in 40-digit arithmetic (mpmath) on the float64 J, H.

    ``kind``: ``w``, ``d``, ``smin``, ``cond``, ``reduced``, ``relative`` (the failure's
    relative index), ``dynamic`` (physical) or ``published``.
    """
    import mpmath as mp

    mp.mp.dps = 40
    m, n = J.shape
    Jm = mp.matrix(np.asarray(J, dtype=float).tolist())

    def wedge(M):  # type: ignore[no-untyped-def]
        return mp.sqrt(abs(mp.det(M * M.T))) if M.cols >= M.rows else mp.mpf(0)

    def sub(M, rows, cols):  # type: ignore[no-untyped-def]
        out = mp.matrix(len(rows), len(cols))
        for a, i in enumerate(rows):
            for b, j in enumerate(cols):
                out[a, b] = M[i, j]
        return out

    R = [j for j in range(n) if j not in L]
    A = [j for j in R if j not in F]
    rows = list(range(m))
    if kind == "w":
        return float(wedge(Jm))
    if kind in ("smin", "cond"):
        sv = sorted(mp.svd_r(Jm, compute_uv=False)[k] for k in range(m))
        return float(sv[0] if kind == "smin" else sv[-1] / sv[0])
    if kind == "reduced":
        return float(wedge(sub(Jm, rows, A)))
    Hm = mp.matrix(np.asarray(0.5 * (H + H.T), dtype=float).tolist())

    def index(Ls, Fs, published):  # type: ignore[no-untyped-def]
        Rs = [j for j in range(n) if j not in Ls]
        As = [j for j in Rs if j not in Fs]
        if published:
            X = sub(Hm**-1, Rs, As)
        else:
            X = sub(sub(Hm, Rs, Rs) ** -1, list(range(len(Rs))), [Rs.index(j) for j in As])
        return wedge(sub(Jm, rows, Rs) * X)

    if kind == "d":
        return float(wedge(Jm * Hm**-1))
    if kind == "relative":
        rho_l = wedge(sub(Jm, rows, R)) / wedge(Jm)
        if not F:
            return float(rho_l)
        return float(rho_l * index(L, F, False) / index(L, (), False))
    return float(index(L, F, kind == "published"))
