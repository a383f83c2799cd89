"""Statistics values, accumulation and plots (ftpin.analysis.statistics) against numpy."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import ftpin
from ftpin.analysis.statistics import (
    DEFAULT_QUANTILES,
    IndexStatistics,
    StatisticsAccumulator,
    batch_statistics,
    check_quantiles,
    image_format,
    plot_histogram,
)
from ftpin.analysis.stats import sample_statistics
from ftpin.arm import Arm
from ftpin.errors import FtpinError, OutputExistsError
from ftpin.robots import planar_3r_urdf


@pytest.fixture(scope="module")
def r3() -> Arm:
    return Arm.from_urdf(planar_3r_urdf(), tip="tool")


def test_index_statistics_equal_numpy_on_the_finite_values():
    rng = np.random.default_rng(0)
    v = rng.normal(size=1000)
    w = np.concatenate([v, [np.nan, np.inf, -np.inf]])
    s = IndexStatistics.of("x", w)
    assert s.count == 1000
    assert (s.min, s.max) == (v.min(), v.max())
    assert s.mean == pytest.approx(v.mean(), rel=1e-12) and s.std == pytest.approx(v.std())
    for p in DEFAULT_QUANTILES:
        assert s.quantiles[p] == pytest.approx(np.quantile(v, p), rel=1e-12)
    empty = IndexStatistics.of("y", np.array([np.nan]))
    assert empty.count == 0 and np.isnan(empty.min)
    assert empty.to_dict()["min"] is None and json.dumps(empty.to_dict(), allow_nan=False)


def test_accumulating_chunks_equals_one_batch(r3):
    Q = r3.sample(300, seed=5)
    whole = ftpin.analyze(r3, Q, task="vx,vy", failures=1)
    acc = StatisticsAccumulator()
    for part in (Q[:100], Q[100:250], Q[250:]):
        acc.add(ftpin.analyze(r3, part, task="vx,vy", failures=1))
    a, b = acc.result(DEFAULT_QUANTILES, None).to_dict(), whole.statistics().to_dict()
    assert a.keys() == b.keys() and a["count"] == 300
    for name, st in a["indices"].items():
        for key in ("min", "max", "count"):
            assert st[key] == b["indices"][name][key]
        assert st["mean"] == pytest.approx(b["indices"][name]["mean"], rel=1e-12)
    # the fraction of intolerant configurations from the values themselves
    rho = whole.worst_case[1].relative_manipulability
    ok = ~whole.singular
    assert a["fraction_intolerant"]["1"] == pytest.approx(np.mean(rho[ok] == 0.0))


def test_merging_chunk_accumulators_equals_adding_every_batch(r3):
    # what a Dask worker returns per chunk: an accumulator, pickled; merged in chunk order it
    # must give the numbers of one accumulator fed every batch, bit for bit
    Q = r3.sample(400, seed=9)
    kw = dict(task="vx,vy", failures=2, dynamics=True)
    batches = [ftpin.analyze(r3, Q[s : s + 150], **kw) for s in range(0, 400, 150)]
    one = StatisticsAccumulator()
    for b in batches:
        one.add(b)
    merged = StatisticsAccumulator()
    for b in batches:
        part = StatisticsAccumulator()
        part.add(b)
        shipped = pickle.dumps(part)
        # small: the summary values (one float64 per configuration and index), never the
        # Jacobians and inertias of the batch report
        assert len(shipped) < len(pickle.dumps(b)) / 2
        merged.merge(pickle.loads(shipped))
    a, b = merged.result(DEFAULT_QUANTILES, 9), one.result(DEFAULT_QUANTILES, 9)
    assert json.dumps(a.to_dict()) == json.dumps(b.to_dict())
    assert a.values.keys() == b.values.keys() and a.fraction_free_intolerant is not None
    for k, v in a.values.items():
        np.testing.assert_array_equal(v, b.values[k])
    assert a.count == 400 and a.bounds == b.bounds and a.units == b.units


def test_histogram(r3, tmp_path):
    st = sample_statistics(r3, 200, seed=1, task="vx,vy", failures=1, progress=False)
    png = tmp_path / "h.png"
    plot_histogram(st, "worst_relative:1", png)
    assert png.read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(OutputExistsError):
        st.histogram("worst_relative:1", png)
    st.histogram("manipulability", tmp_path / "h.svg", bins=10)
    with pytest.raises(FtpinError, match="available: manipulability"):
        plot_histogram(st, "nope", tmp_path / "x.png")
    with pytest.raises(FtpinError, match="bins"):
        plot_histogram(st, "manipulability", tmp_path / "x.png", bins=0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["h.png", "h.svg"]


def test_checks():
    assert check_quantiles([0, 0.5, 1]) == (0.0, 0.5, 1.0)
    with pytest.raises(FtpinError, match=r"\[0, 1\]"):
        check_quantiles([-0.1])
    assert image_format("a/b.PNG") == "png" and image_format("x.svg") == "svg"
    for bad in ("x.jpg", "x", "x.png.txt"):
        with pytest.raises(FtpinError, match=r"\.png or \.svg"):
            image_format(bad)


def test_summary_indices_carry_their_units(r3):
    st = sample_statistics(r3, 50, seed=2, task="vx,vy", failures=1, progress=False)
    u = ftpin.analyze(r3, r3.q_ref, task="vx,vy").units  # derived in ftpin.analysis.units
    assert st.units["manipulability"] == u.manipulability == "m^2"
    assert st.units["dynamic_manipulability"] == st.units["min_dynamic_free:1"] == u.dynamic
    assert st.units["worst_relative:1"] == "1" and set(st.units) == set(st.values)
    assert "[kg^-2 m^-2]" in st.to_text() and st.to_dict()["units"] == dict(st.units)


def test_quantile_levels_of_the_wrong_type(r3):
    for bad in (5, ["a"], [0.5, float("nan")], None):
        with pytest.raises(FtpinError, match="quantile levels"):
            sample_statistics(r3, 10, task="vx,vy", quantiles=bad)  # type: ignore[arg-type]


def test_statistics_functions_refuse_arguments_of_the_wrong_type(tmp_path) -> None:
    # each escaped as AttributeError or os.fspath's TypeError
    with pytest.raises(FtpinError, match="batch_statistics needs a BatchReport"):
        batch_statistics(None)  # type: ignore[arg-type]
    with pytest.raises(FtpinError, match="plot_histogram needs a SampleStatistics"):
        plot_histogram(None, "manipulability", tmp_path / "h.png")  # type: ignore[arg-type]
    with pytest.raises(FtpinError, match=r"image path must be a str or os\.PathLike"):
        image_format(None)  # type: ignore[arg-type]
    assert not (tmp_path / "h.png").exists()
