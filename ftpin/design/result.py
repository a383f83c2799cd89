"""The JSON form the designers' frozen results share: their fields, in order."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ftpin.tasks import Task

__all__ = ["Result", "plain"]


def plain(value: Any) -> Any:
    """``value`` JSON-ready: arrays and tuples as lists, a task as its rows, a result (anything
    with ``to_dict``) as its dictionary."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Task):
        return list(value.rows)
    if isinstance(value, (tuple, list)):
        return [plain(v) for v in value]
    return value.to_dict() if hasattr(value, "to_dict") else value


class Result:
    """Base of a frozen result dataclass whose JSON form is its fields in declaration order."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary, keys as the attributes (:func:`plain` values)."""
        return {f.name: plain(getattr(self, f.name)) for f in dataclasses.fields(self)}  # type: ignore[arg-type]
