"""The task-space grid (ftpin/workspace/grid.py): cells, centres and measures against closed
forms, positional tasks, and bad resolutions."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ftpin
from ftpin.errors import TaskError
from ftpin.limits import LimitError
from ftpin.workspace import ResolutionError, TaskGrid, failure_tolerant_workspace, position_axes


@pytest.fixture(scope="module")
def arm() -> ftpin.Arm:
    return ftpin.Arm.from_example("planar3r")


def test_grid_index_and_centres_round_trip() -> None:
    grid = TaskGrid.around((0, 1), np.zeros(3), 1.0, 0.1)
    pts = np.random.default_rng(0).uniform(-1, 1, (100, 3))
    idx = grid.index(pts)
    assert np.all(idx >= 0)
    c = grid.centres(idx)
    assert np.all(np.abs(c - pts[:, :2]) <= 0.05 + 1e-12)
    assert grid.index(np.array([[5.0, 0.0, 0.0]]))[0] == -1


def test_grid_boundary_of_a_square() -> None:
    grid = TaskGrid((0, 1), (0.0, 0.0), 1.0, (10, 10))
    m = np.zeros((10, 10), dtype=bool)
    m[2:7, 3:8] = True  # 5 x 5 block: 16 boundary cells
    assert grid.boundary(m.reshape(-1)).sum() == 16


def test_around_covers_the_ball_with_cells_of_the_stated_edge() -> None:
    """cells = ceil(2 r / h) + 2 per axis, centred on the centre: the ball of radius r fits
    with at least one cell to spare on each side."""
    centre = np.array([0.3, -0.2, 1.1])
    for axes, r, h in (((0, 1), 1.0, 0.1), ((0, 1, 2), 0.55, 0.07), ((1, 2), 2.0, 0.3)):
        g = TaskGrid.around(axes, centre, r, h)
        n = math.ceil(2 * r / h) + 2
        assert g.shape == (n,) * len(axes) and g.size == n ** len(axes) and g.dim == len(axes)
        lo = np.array(g.origin)
        hi = lo + n * h
        c = centre[list(axes)]
        np.testing.assert_allclose((lo + hi) / 2, c, atol=1e-12)
        assert np.all(lo <= c - r - h / 2 + 1e-12) and np.all(hi >= c + r + h / 2 - 1e-12)
        assert g.cell_measure == pytest.approx(h ** len(axes))
        np.testing.assert_allclose(g.coordinates(0), lo[0] + (np.arange(n) + 0.5) * h)


def test_centres_follow_the_row_major_flat_index() -> None:
    g = TaskGrid((0, 1, 2), (-1.0, 0.0, 2.0), 0.25, (3, 4, 5))
    ids = np.array([0, 1, 5, 20, 59])
    ijk = np.array([[i // 20, (i // 5) % 4, i % 5] for i in ids])
    np.testing.assert_allclose(g.centres(ids), np.array(g.origin) + (ijk + 0.5) * 0.25)
    world = np.zeros((len(ids), 3))
    world[:, :] = g.centres(ids)
    np.testing.assert_array_equal(g.index(world), ids)  # a centre lies in its own cell


@pytest.mark.parametrize("h", [0.05, 0.02])
def test_disk_measured_by_cell_centres_converges_to_pi_r_squared(h: float) -> None:
    """Cells whose centre lies in the disk |x| <= 1: their area is pi within the measure of
    the boundary cells (a band of width ~h along the circle, 2 pi r h)."""
    g = TaskGrid.around((0, 1), np.zeros(3), 1.0, h)
    inside = np.linalg.norm(g.centres(), axis=1) <= 1.0
    area = np.count_nonzero(inside) * g.cell_measure
    band = np.count_nonzero(g.boundary(inside)) * g.cell_measure
    assert abs(area - math.pi) < band / 4
    assert band == pytest.approx(2 * math.pi * h * 1.3, rel=0.35)  # ~ perimeter x h


def test_ball_volume_by_cells() -> None:
    g = TaskGrid.around((0, 1, 2), np.zeros(3), 0.5, 0.025)
    inside = np.linalg.norm(g.centres(), axis=1) <= 0.5
    assert np.count_nonzero(inside) * g.cell_measure == pytest.approx(
        4 / 3 * math.pi * 0.5**3, rel=0.01
    )


def test_position_axes_of_positional_tasks() -> None:
    assert position_axes("vx,vy") == (0, 1)
    assert position_axes("position") == (0, 1, 2)
    assert position_axes("vy,vz") == (1, 2)


def test_non_positional_task_names_the_allowed_rows(arm: ftpin.Arm) -> None:
    with pytest.raises(TaskError, match="vx, vy, vz"):
        failure_tolerant_workspace(arm, task="planar")
    with pytest.raises(TaskError, match="two"):
        failure_tolerant_workspace(arm, task="vx")


@pytest.mark.parametrize("h", [0.0, -0.1, math.nan])
def test_bad_resolution(arm: ftpin.Arm, h: float) -> None:
    with pytest.raises(ResolutionError, match="positive"):
        failure_tolerant_workspace(arm, resolution=h)


def test_resolution_over_the_memory_bound_says_what_it_costs() -> None:
    panda = ftpin.Arm.from_example("panda")
    with pytest.raises(LimitError, match="MAX_WORKSPACE_CELLS") as info:
        failure_tolerant_workspace(panda, resolution=0.005)
    assert "GiB" in str(info.value)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (((0, 1), np.zeros(3), 1e308, 1e-300), "over 1e308 cells"),  # was an OverflowError
        (((0, 1), np.zeros(3), math.nan, 0.1), "radius must be a positive finite"),
        (((0, 1), np.zeros(3), -1.0, 0.1), "radius must be a positive finite"),
        (((0, 5), np.zeros(3), 1.0, 0.1), "distinct axes"),  # was an IndexError
        (((0, 0), np.zeros(3), 1.0, 0.1), "distinct axes"),
        (((0, 1), [math.nan, 0, 0], 1.0, 0.1), "3 finite numbers"),  # was a grid at NaN
        (((0, 1), [0.0], 1.0, 0.1), "3 finite numbers"),  # was an IndexError
    ],
)
def test_around_refuses_bad_arguments(args: tuple, match: str) -> None:
    with pytest.raises(ftpin.FtpinError, match=match):
        TaskGrid.around(*args)


def test_a_grid_of_over_1e308_cells_is_refused_with_its_size() -> None:
    # a 1e300 m reach (a prismatic joint with limits of 1e300 m): the cell count, a Python int
    # of 901 digits, overflowed float64 in the message (OverflowError)
    with pytest.raises(LimitError, match=r"has about 1e901 cells \(about 1e89\d GiB\)"):
        TaskGrid.around((0, 1, 2), np.zeros(3), 1e300, 0.5)
    with pytest.raises(LimitError, match="has 36000024000004 cells") as exc:
        TaskGrid.around((0, 1), np.zeros(3), 3.0, 1e-6)  # (2 x 3 m / 1 um + 2)^2
    assert exc.value.value == 36000024000004  # small counts stay exact integers
