"""Realising an abstract design as joint lines: the closed forms, the least-squares search,
its bounds and its refusals (line conditions and null spaces checked independently)."""

from __future__ import annotations

import numpy as np
import pytest

from ftpin.design import constructions as con
from ftpin.design import line_residuals, realize_jacobian
from ftpin.design.realization import LINE_RESIDUAL_TOL, realization_tradeoff
from ftpin.errors import DesignError
from ftpin.indices import null_projector
from ftpin.limits import MAX_RESTARTS, LimitError


def test_realize_keeps_null_space_and_makes_lines():
    J0 = con.task_jacobian_from_null_space(con.etf_null_space(5, 10))
    r = realize_jacobian(J0, "vx,vy,vz,wx,wy", seed=3, restarts=10)
    assert r.found
    assert np.max(line_residuals(r.jacobian)) <= 1e-10
    assert np.allclose(null_projector(r.task_jacobian), null_projector(J0), atol=1e-9)
    assert np.allclose(r.task_jacobian, r.left_factor @ J0, atol=1e-12)
    # deterministic given the seed
    r2 = realize_jacobian(J0, "vx,vy,vz,wx,wy", seed=3, restarts=10)
    assert np.array_equal(r.jacobian, r2.jacobian)


def test_closed_forms_make_lines_with_the_design_null_space():
    # position: moments A J0 with rms 1 m; orientation with equal column norms: unit axes
    for task, N in (("position", con.pentagon_null_space()), ("orientation", None)):
        J0 = (
            con.task_jacobian_from_null_space(N)
            if N is not None
            else con.task_jacobian_from_null_space(con.harmonic_null_space(5, 2))
        )
        for moments in ("unit", "zero"):
            r = realize_jacobian(J0, task, moments=moments)
            assert r.found and r.method == "closed-form"
            assert np.allclose(null_projector(r.task_jacobian), null_projector(J0), atol=1e-12)
            if task == "position" or moments == "unit":
                # independent check of the line conditions |z| = 1, m . z = 0
                v, w = r.jacobian[:3], r.jacobian[3:]
                assert np.allclose((w * w).sum(axis=0), 1.0, atol=1e-12)
                assert np.allclose((v * w).sum(axis=0), 0.0, atol=1e-12)
            else:
                assert np.allclose(r.jacobian[:3], 0.0)  # a spherical wrist: zero moments
    assert float(np.sqrt(np.mean((r.jacobian[3:] ** 2).sum(axis=0)))) == pytest.approx(1.0)


def test_line_residuals_of_known_lines():
    z = np.array([0.0, 0.0, 1.0])
    good = np.concatenate([np.cross([1.0, 2.0, 0.0], z), z])  # m = p x z
    bad = np.concatenate([[0.3, 0.0, 0.4], [0.0, 0.0, 2.0]])  # |z|^2 - 1 = 3, m . z = 0.8
    prism = np.array([0.6, 0.8, 0.0, 0.0, 0.0, 0.0])
    res = line_residuals(np.column_stack([good, bad, prism]), "RRP")
    np.testing.assert_allclose(res, [0.0, 3.0, 0.0], atol=1e-15)
    assert line_residuals(np.column_stack([good]), None)[0] <= LINE_RESIDUAL_TOL


def test_tradeoff_residuals_fall_on_a_realisable_design():
    J0 = con.task_jacobian_from_null_space(con.harmonic_null_space(5, 3))
    rows = realization_tradeoff(J0, "vx,wx", weights=(1e-2, 1e-6), restarts=1)
    assert [w for w, _, _ in rows] == [1e-2, 1e-6]
    assert rows[-1][1] < 1e-10 and rows[-1][2] < 1e3


def test_bad_input():
    with pytest.raises(DesignError, match="rows"):
        realize_jacobian(np.ones((3, 5)), "vx,vy")
    with pytest.raises(DesignError, match="singular"):
        realize_jacobian(np.ones((2, 5)), "vx,vy")
    with pytest.raises(DesignError, match="joint_types"):
        realize_jacobian(np.eye(2, 4), "vx,vy", joint_types="RRX")
    with pytest.raises(DesignError, match="moments"):
        realize_jacobian(np.eye(3, 4) + 0.1, "orientation", moments="huge")
    with pytest.raises(DesignError, match="design Jacobian must be numbers"):
        realize_jacobian([["a", "b"]], "vx")
    with pytest.raises(DesignError, match="restarts must be an integer"):
        realize_jacobian(np.eye(2, 4) + 0.1, "vx,vy", restarts="3")
    with pytest.raises(DesignError, match="spatial Jacobian must be numbers"):
        line_residuals("lines")
    with pytest.raises(DesignError, match="seed must be an integer >= 0; got -1"):
        realize_jacobian(np.eye(2, 4) + 0.1, "vx,vy", seed=-1)


def test_restarts_bound_is_checked_before_the_search():
    J0 = con.task_jacobian_from_null_space(con.etf_null_space(5, 10))
    for restarts in (MAX_RESTARTS + 1, 10**9, 10**4000):
        with pytest.raises(LimitError, match=r"restarts is .* over the limit of 1000 starts"):
            realize_jacobian(J0, "vx,vy,vz,wx,wy", restarts=restarts)
        with pytest.raises(LimitError, match="MAX_RESTARTS"):
            realization_tradeoff(J0, "vx,vy,vz,wx,wy", restarts=restarts)
    with pytest.raises(DesignError, match=r"restarts must be an integer >= 1; got 1000000000\.0"):
        realize_jacobian(J0, "vx,vy,vz,wx,wy", restarts=1e9)  # type: ignore[arg-type]


def test_line_residuals_refuse_nan_and_wrong_joint_types() -> None:
    J = np.vstack([np.zeros((3, 2)), np.eye(3)[:, :2]])  # two revolute lines through 0
    np.testing.assert_array_equal(line_residuals(J), [0.0, 0.0])
    with pytest.raises(DesignError, match="non-finite"):  # was a residual of NaN
        line_residuals(np.where(J == 1, np.nan, J))
    # "R" for two columns left the second residual as np.empty's uninitialised memory
    for types in ("R", "RRR", "RX", 5):
        with pytest.raises(DesignError, match="2 letters R or P"):
            line_residuals(J, types)  # type: ignore[arg-type]
