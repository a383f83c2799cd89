"""Task selection (ftpin.tasks): names, row lists, their indices into the spatial Jacobian."""

from __future__ import annotations

import pytest

from ftpin.errors import TaskError
from ftpin.tasks import ROW_NAMES, TASKS, Task, task_rows


@pytest.mark.parametrize(
    "given,name,indices",
    [
        ("spatial", "spatial", (0, 1, 2, 3, 4, 5)),
        (" Position ", "position", (0, 1, 2)),
        ("orientation", "orientation", (3, 4, 5)),
        ("planar", "planar", (0, 1, 5)),
        ("vx,vy,vz", "position", (0, 1, 2)),  # the rows of a named task are that task
        ("wz, vx", "wz,vx", (5, 0)),  # order as given
        (["VY"], "vy", (1,)),
        (("wx", "wy", "wz"), "orientation", (3, 4, 5)),
    ],
)
def test_parse(given, name, indices):
    t = Task.parse(given)
    assert t.name == name and t.indices == indices and t.m == len(indices)
    assert tuple(ROW_NAMES[i] for i in indices) == t.rows
    assert task_rows(given) == indices
    assert Task.parse(t) is t


def test_named_tasks_are_rows_of_the_spatial_jacobian():
    assert ROW_NAMES == ("vx", "vy", "vz", "wx", "wy", "wz")
    for name, rows in TASKS.items():
        assert Task.parse(name).rows == rows and set(rows) <= set(ROW_NAMES)


@pytest.mark.parametrize(
    "bad,message",
    [
        ("vq", "unknown task row 'vq'"),
        ("vx,vx", "repeats a row"),
        ("", "empty task"),
        (" , ", "empty task"),
        ([], "empty task"),
        (123, "got 123 of type int"),
        (None, "of type NoneType"),
        ([1, 2], "of type list"),
        (b"vx", "of type bytes"),
    ],
)
def test_bad_tasks(bad, message):
    with pytest.raises(TaskError, match=message):
        Task.parse(bad)  # type: ignore[arg-type]
