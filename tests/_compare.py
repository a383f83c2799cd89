"""Comparison of report trees for tests: two ``Report.to_dict()`` results, number by number."""

from __future__ import annotations

import numpy as np

__all__ = ["assert_same"]


def assert_same(a, b, path: str = "", rtol: float = 1e-8) -> None:
    """Recursive comparison of two Report.to_dict() trees."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            if k in ("jacobian", "inertia") and a[k] is not None:  # round-off of Pinocchio
                A, B = np.array(a[k], float), np.array(b[k], float)
                np.testing.assert_allclose(A, B, rtol=0, atol=1e-12 * np.abs(B).max())
                continue
            assert_same(a[k], b[k], f"{path}.{k}", rtol)
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{path}[{i}]", rtol)
    elif isinstance(a, float) and isinstance(b, float):
        scale = max(abs(a), abs(b))
        assert abs(a - b) <= rtol * scale + 1e-300, f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"
