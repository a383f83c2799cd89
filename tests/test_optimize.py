"""Worst-case optimisation over null spaces: the bound, known optima, determinism, the arm."""

from __future__ import annotations

import json
from math import pi, sin, sqrt
from pathlib import Path

import numpy as np
import pytest

from ftpin.design import constructions as con
from ftpin.design import measure_urdf, optimize_design, optimize_null_space
from ftpin.design.worst_case import softmin_objective
from ftpin.errors import DesignError
from ftpin.indices import failure_sets, worst_case, worst_case_bound
from ftpin.limits import LimitError

FIG = json.loads((Path(__file__).parent / "data" / "dissertation_figures.json").read_text())


def test_rediscovers_the_dissertation_design():
    res = optimize_null_space(3, 6, 2, seed=0, restarts=2)
    assert res.value == pytest.approx(1 / sqrt(5), abs=1e-6)
    assert res.value <= res.bound + 1e-12
    assert res.bound == pytest.approx(worst_case_bound(6, 3, 2))


def test_6_8_value_next_to_bound():
    res = optimize_null_space(6, 8, 2, seed=0, restarts=2)
    assert res.bound == pytest.approx(sqrt(1 / 28))
    assert res.value <= res.bound
    # r = 2: n equal-norm rows at angles pi k / n give (2/n) sin(pi/n); the optimum is no worse
    assert res.value >= (2 / 8) * sin(pi / 8) - 1e-9
    # and no worse than the dissertation's 6 x 8 Jacobian (5.15)
    seed_val = float(worst_case(np.array(FIG["jacobian_5_15"]["J"]), 2).value)
    assert res.value >= seed_val
    assert float(worst_case(res.jacobian, 2).value) == pytest.approx(res.value, abs=1e-12)


def test_2_5_value_next_to_bound():
    res = optimize_null_space(2, 5, 2, seed=1, restarts=2)
    assert res.value <= res.bound == pytest.approx(sqrt(3 / 10))
    harmonic = con.task_jacobian_from_null_space(con.harmonic_null_space(5, 3))
    assert res.value >= float(worst_case(harmonic, 2).value) - 1e-9


def test_deterministic_given_seed():
    a = optimize_null_space(4, 7, 2, seed=5, restarts=1)
    b = optimize_null_space(4, 7, 2, seed=5, restarts=1)
    assert a.value == b.value and np.array_equal(a.null_space, b.null_space)


def test_gradient_matches_finite_differences():
    rng = np.random.default_rng(0)
    for n, r, f in [(6, 3, 2), (7, 3, 3), (5, 2, 1)]:
        X = rng.standard_normal((n, r))
        sets = failure_sets(n, f)
        _, G = softmin_objective(X, sets, 20.0)
        h = 1e-6
        num = np.zeros_like(X)
        for idx in np.ndindex(*X.shape):
            E = np.zeros_like(X)
            E[idx] = h
            num[idx] = (
                softmin_objective(X + E, sets, 20.0)[0] - softmin_objective(X - E, sets, 20.0)[0]
            ) / (2 * h)
        assert np.allclose(G, num, atol=1e-7)


def test_design_emitted_and_measured(tmp_path):
    d = optimize_design(6, 8, 2, seed=0, restarts=1)
    assert d.realized
    urdf, _ = d.write(tmp_path / "arm8.urdf")
    rho = measure_urdf(urdf, "spatial", 2)
    assert float(np.min(rho)) == pytest.approx(d.value, abs=1e-6)
    assert d.value <= d.bound


@pytest.mark.parametrize(
    ("m", "n", "f", "kw", "needle"),
    [
        (3, 5, 3, {}, "fewer joints"),
        (3, 3, 1, {}, "exceed"),
        (3, 6, 2, {"restarts": 0}, "restarts"),
    ],
)
def test_bad_input(m, n, f, kw, needle):
    with pytest.raises(DesignError, match=needle):
        optimize_null_space(m, n, f, **kw)


def test_design_refuses_a_bad_task_before_searching(monkeypatch: pytest.MonkeyPatch) -> None:
    import ftpin.design.worst_case as opt

    def no_search(*args: object, **kwargs: object) -> None:
        raise AssertionError("the search ran before the task was checked")

    monkeypatch.setattr(opt, "optimize_null_space", no_search)
    with pytest.raises(DesignError, match=r"task 'spatial' has 6 rows .* but m = 5"):
        opt.optimize_design(5, 12, 2, kind="spatial")
    with pytest.raises(DesignError, match=r"m = 7 must be 1\.\.6"):
        opt.optimize_design(7, 9, 1)
    with pytest.raises(DesignError, match="f must be at most r"):
        opt.optimize_design(3, 5, 3)


def test_bad_seed_refused() -> None:
    # numpy's default_rng would raise a bare ValueError for a negative seed
    with pytest.raises(DesignError, match="seed must be an integer >= 0; got -1"):
        optimize_null_space(2, 4, 2, seed=-1)
    with pytest.raises(DesignError, match="seed must be an integer >= 0; got 'x'"):
        optimize_null_space(2, 4, 2, seed="x")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        ((3, 100_000, 2), {}, r"number of joints n is 100000 joints, over the limit of 32"),
        ((3, 33, 2), {}, "MAX_DESIGN_JOINTS"),
        ((3, 30, 4), {}, r"failure sets C\(30, 4\) is 27405 sets, over the limit of 20000"),
        ((2, 4, 1), {"restarts": 10**9}, "restarts is 1000000000 starts, over the limit"),
        ((2, 4, 1), {"restarts": 1001}, "MAX_RESTARTS"),
        ((2, 4, 1), {"polish_iter": 10**6}, "MAX_POLISH_ITERATIONS"),
    ],
)
def test_limits_refused_before_any_work(
    monkeypatch: pytest.MonkeyPatch, args: tuple, kwargs: dict, match: str
) -> None:
    import scipy.optimize

    def never(*a: object, **k: object) -> None:
        raise AssertionError("the optimiser started")

    monkeypatch.setattr(scipy.optimize, "minimize", never)
    with pytest.raises(LimitError, match=match):
        optimize_null_space(*args, **kwargs)
    if "polish_iter" not in kwargs:
        with pytest.raises(LimitError, match=match):
            optimize_design(*args, **kwargs)
    with pytest.raises(LimitError, match="realise_restarts"):
        optimize_design(2, 4, 1, realise_restarts=10**6)
    # within the limits the optimiser does start
    with pytest.raises(AssertionError, match="the optimiser started"):
        optimize_null_space(2, 4, 1, restarts=1)
