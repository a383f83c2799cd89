"""Jacobians and inertias of a batch of configurations, filled from Pinocchio in one loop."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.tasks import Task

__all__ = ["fill_matrices"]

FloatArray = NDArray[np.float64]

_FAST_FILL_OK: dict[int, tuple[pin.Model, bool]] = {}


def _fast_fill_ok(arm: Arm) -> bool:
    """Whether crba(WORLD) + getFrameJacobian reproduces computeFrameJacobian for this arm,
    with a symmetric inertia matrix (checked at two random configurations, once per model)."""
    key = id(arm.model)
    if key not in _FAST_FILL_OK or _FAST_FILL_OK[key][0] is not arm.model:
        data = arm.model.createData()
        ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        ok = True
        for seed in (1, 2):
            q = arm.to_pinocchio_batch(arm.sample(1, seed=seed))[0]
            J1 = np.array(pin.computeFrameJacobian(arm.model, data, q, arm.tip_id, ref))
            H1 = np.array(pin.crba(arm.model, arm.model.createData(), q))  # fresh: see Arm.inertia
            H2 = np.array(pin.crba(arm.model, data, q, pin.Convention.WORLD))
            J2 = np.array(pin.getFrameJacobian(arm.model, data, arm.tip_id, ref))
            if not (np.all(np.isfinite(H1)) and np.all(np.isfinite(J1))):
                ok = False  # out of float64's range: the plain loop (its values are refused)
                break
            scale = 1e-12 * (1.0 + abs(J1).max() + abs(H1).max())
            ok = ok and bool(
                np.allclose(J1, J2, rtol=0, atol=scale)
                and np.allclose(np.triu(H1), np.triu(H2), rtol=0, atol=scale)
                and np.array_equal(H2, H2.T)
            )
        _FAST_FILL_OK[key] = (arm.model, ok)  # the model is kept: its id is not reused
    return _FAST_FILL_OK[key][1]


def fill_matrices(
    arm: Arm,
    Q: ArrayLike,
    task: str | Sequence[str] | Task = "spatial",
    *,
    dynamics: bool = False,
    J_out: FloatArray | None = None,
    H_out: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray | None]:
    """Task Jacobians and joint-space inertias of a batch, filled in one loop.

    Same values as :meth:`Arm.jacobian` and :meth:`Arm.inertia` (H symmetrised from its
    upper triangle), LOCAL_WORLD_ALIGNED at the tool frame. ``crba`` in the WORLD convention
    also leaves the joint Jacobians in Pinocchio's data, so ``getFrameJacobian`` gives J
    without a second kinematic pass (checked against ``computeFrameJacobian`` once per arm).

    Args:
        arm: The arm.
        Q: Configurations ``(N, n)`` (or one, ``(n,)``) [rad | m].
        task: Task rows.
        dynamics: Also fill H (requires physical inertia).
        J_out: Where to write J, ``(N, m, n)`` (Pinocchio's results go there directly when
            the task takes every row and column); returned.
        H_out: Where to write H, ``(N, n, n)``; returned.

    Returns:
        ``J`` of shape ``(N, m, n)`` and ``H`` of shape ``(N, n, n)`` (or ``None``).

    Raises:
        ConfigurationError: Q of the wrong shape, or a row with NaN/inf (names the row).
        TaskError: Unknown task row.
        DynamicsUnavailableError: ``dynamics`` on an arm without physical inertia.
    """
    rows = np.asarray(Task.parse(task).indices, dtype=np.intp)
    P = arm.to_pinocchio_batch(Q)
    N = P.shape[0]
    model, data = arm.model, arm.model.createData()
    fid = arm.tip_id
    ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    nv = model.nv
    cols = arm.velocity_columns
    full_cols = cols.size == nv and bool(np.all(cols == np.arange(nv)))
    all_rows = full_cols and rows.size == 6 and bool(np.all(rows == np.arange(6)))
    J6 = J_out if (all_rows and J_out is not None) else np.empty((N, 6, nv))
    if dynamics:
        arm.require_dynamics()
        H6 = H_out if (full_cols and H_out is not None) else np.empty((N, nv, nv))
        crba, gfj = pin.crba, pin.getFrameJacobian
        if _fast_fill_ok(arm):  # one pass: WORLD crba leaves the joint Jacobians in data
            world = pin.Convention.WORLD
            for k, qk in enumerate(P):  # row views by iteration: cheaper than P[k]
                H6[k] = crba(model, data, qk, world)
                J6[k] = gfj(model, data, fid, ref)
        else:  # pragma: no cover - Pinocchio versions where WORLD crba differs
            cfj = pin.computeFrameJacobian
            for k in range(N):
                J6[k] = cfj(model, data, P[k], fid, ref)
                H6[k] = crba(model, data, P[k])
            H6 = np.triu(H6) + np.swapaxes(np.triu(H6, 1), 1, 2)
        H = H6 if full_cols else H6[:, cols[:, None], cols[None, :]]
        if H_out is not None and H is not H_out:
            H_out[...] = H
            H = H_out
    else:
        cfj = pin.computeFrameJacobian
        for k, qk in enumerate(P):
            J6[k] = cfj(model, data, qk, fid, ref)
        H = None
    if all_rows:
        return J6, H
    J = J6[:, rows][:, :, cols] if not full_cols else J6[:, rows]
    if J_out is not None:
        J_out[...] = J
        J = J_out
    return J, H
