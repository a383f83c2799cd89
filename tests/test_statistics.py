"""Sample statistics (ftpin.analysis.statistics): values, accumulation and plots against numpy;
streaming in chunks gives the in-memory numbers; the fractions of fault-intolerant
configurations match the dissertation's planar 3R facts (6.15), (6.19), (6.25)."""

from __future__ import annotations

import json
import math
import pickle
import time
import warnings

import numpy as np
import pytest

import ftpin
from ftpin.analysis import sample_statistics, statistics_of
from ftpin.analysis.statistics import (
    DEFAULT_QUANTILES,
    IndexStatistics,
    StatisticsAccumulator,
    batch_statistics,
    check_quantiles,
    image_format,
    plot_histogram,
)
from ftpin.arm import Arm, FtpinWarning
from ftpin.errors import ConfigurationError, FtpinError, OutputExistsError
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
    assert "[kg^-2 m^-2]" in str(st) and st.to_dict()["units"] == dict(st.units)


def test_quantile_levels_of_the_wrong_type(r3):
    for bad in (5, ["a"], [0.5, float("nan")], None):
        with pytest.raises(FtpinError, match="quantile levels"):
            sample_statistics(r3, 10, task="vx,vy", quantiles=bad)  # type: ignore[arg-type]


def test_statistics_functions_refuse_arguments_of_the_wrong_type(tmp_path) -> None:
    # each escaped as AttributeError or os.fspath's TypeError
    with pytest.raises(FtpinError, match="batch_statistics needs the report of a batch"):
        batch_statistics(None)  # type: ignore[arg-type]
    with pytest.raises(FtpinError, match="plot_histogram needs a SampleStatistics"):
        plot_histogram(None, "manipulability", tmp_path / "h.png")  # type: ignore[arg-type]
    with pytest.raises(FtpinError, match=r"image path must be a str or os\.PathLike"):
        image_format(None)  # type: ignore[arg-type]
    assert not (tmp_path / "h.png").exists()


def test_fractions_from_the_dissertations_facts(r3):
    Q = np.radians(
        [
            [0, 30, -60],  # (6.15): locked joint 3 fault intolerant; (6.18): s2 != 0, free ok
            [0, 0, 60],  # (6.25): free joint 3 fault intolerant, locked ok (6.24)
            [0, 45, 20],  # neither
            [10, 0, 100],  # theta2 = 0: free joint 3 intolerant (6.19)
            [0, 0, 0],  # singular (stretched)
        ]
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FtpinWarning)
        st = statistics_of(r3, Q, task="vx,vy", failures=1)
    assert st.count == 5
    assert st.fraction_singular == pytest.approx(1 / 5)
    assert st.fraction_intolerant[1] == pytest.approx(1 / 4)
    assert st.fraction_free_intolerant[1] == pytest.approx(2 / 4)
    # the breakdown per joint: all from joint 3, locked at the first, free at the 2nd and 4th
    assert st.intolerant_by_set == {1: {("joint1",): 0.0, ("joint2",): 0.0, ("joint3",): 0.25}}
    assert st.free_intolerant_by_set == {1: {("joint1",): 0, ("joint2",): 0, ("joint3",): 0.5}}
    assert str(st).splitlines()[2:4] == [
        "some 1-joint locked failure fault-intolerant: 25 % (joint3: 25 %, others 0 %)",
        "some 1-joint free-swinging failure fault-intolerant: 50 % (joint3: 50 %, others 0 %)",
    ]
    wr = st.indices["worst_relative:1"]
    assert wr.count == 4  # undefined at the singular configuration
    assert wr.min == 0.0
    assert wr.max <= st.bounds[1] + 1e-12
    assert st.bounds[1] == pytest.approx(1 / math.sqrt(3))  # (4.37), n = 3, r = 1


def test_streamed_equals_in_memory(r3):
    st = sample_statistics(r3, 300, seed=4, task="vx,vy", failures=2, chunk=37, progress=False)
    batch = ftpin.analyze(r3, r3.sample(300, seed=4), task="vx,vy", failures=2)
    mem = batch_statistics(batch)
    assert st.to_dict() | {"seed": None} == mem.to_dict()
    # the distribution against numpy on the raw per-configuration values
    w = batch.manipulability
    s = st.indices["manipulability"]
    assert s.min == w.min() and s.max == w.max() and s.mean == pytest.approx(w.mean())
    for p in DEFAULT_QUANTILES:
        assert s.quantiles[p] == pytest.approx(np.quantile(w, p))
    json.dumps(st.to_dict(), allow_nan=False)
    assert "worst_relative:1" in str(st)


def test_fresh_entropy_reports_its_seed(r3):
    """seed=None draws a seed and reports it (the text said "given configurations")."""
    st = sample_statistics(r3, 40, seed=None, task="vx,vy", failures=1, progress=False)
    assert isinstance(st.seed, int) and "given configurations" not in str(st)
    again = sample_statistics(r3, 40, seed=st.seed, task="vx,vy", failures=1, progress=False)
    assert again.to_dict() == st.to_dict()
    batch = ftpin.analyze(r3, r3.sample(40, seed=st.seed), task="vx,vy", failures=1)
    assert batch_statistics(batch).to_dict() == st.to_dict() | {"seed": None}


def test_panda_worst_case_distribution_below_the_bound():
    panda = Arm.from_example("panda")
    st = sample_statistics(panda, 400, seed=0, failures=2, progress=False)
    assert st.indices["worst_relative:1"].max <= st.bounds[1]
    assert st.bounds[2] == 0.0 and st.fraction_intolerant[2] == 1.0  # f = 2 > r = 1
    assert len(st.values["condition_number"]) == 400


def test_bad_input(r3):
    for bad in (0, -5, 2.5, True):
        with pytest.raises(ConfigurationError, match="positive integer"):
            sample_statistics(r3, bad, task="vx,vy")  # type: ignore[arg-type]
    with pytest.raises(FtpinError, match=r"\[0, 1\]"):
        sample_statistics(r3, 10, task="vx,vy", quantiles=(0.5, 1.5))
    Q = r3.sample(5, seed=0)
    Q[3, 1] = np.inf
    with pytest.raises(ConfigurationError, match="row 3"):
        statistics_of(r3, Q, task="vx,vy")
    with pytest.raises(ConfigurationError, match="N = 0"):
        statistics_of(r3, np.zeros((0, 3)), task="vx,vy")


# --------------------------------------------------------------------------- quantile sketches
def test_sketched_statistics_against_the_exact_values():
    """Above MAX_STATISTICS_MB the chunks return sketches: counts, min, max, fractions exact;
    every quantile within relative 0.001 of numpy's order statistic of the same values; mean
    and std equal to rounding (per-chunk moments merged in order)."""
    panda = Arm.from_example("panda")
    kw = dict(seed=3, failures=2, chunk=700, progress=False)
    exact = sample_statistics(panda, 3000, **kw)
    sk = sample_statistics(panda, 3000, exact_quantiles=False, **kw)
    assert exact.relative_error is None and exact.to_dict()["quantiles"] == "exact"
    assert sk.relative_error == 1e-3 and sk.to_dict()["quantiles"] == {
        "sketch": {"relative_error": 1e-3}
    }
    assert sk.values == {} and sk.sketches.keys() == exact.values.keys()
    assert (sk.fraction_singular, sk.fraction_intolerant) == (
        exact.fraction_singular,
        exact.fraction_intolerant,
    )
    assert sk.fraction_free_intolerant == exact.fraction_free_intolerant
    assert sk.indices.keys() == exact.indices.keys() and sk.units == exact.units
    for name, e in exact.indices.items():
        s = sk.indices[name]
        v = exact.values[name]
        v = v[np.isfinite(v)]
        assert (s.count, s.min, s.max) == (e.count, e.min, e.max), name
        assert s.mean == pytest.approx(e.mean, rel=1e-12, abs=1e-300), name
        assert s.std == pytest.approx(e.std, rel=1e-9, abs=1e-300), name
        for p, x in s.quantiles.items():
            ref = float(np.quantile(v, p, method="lower"))
            assert abs(x - ref) <= 1e-3 * abs(ref) * (1 + 1e-12), (name, p, x, ref)
    assert "quantiles from a sketch" in str(sk)
    assert "quantiles from a sketch" not in str(exact)
    json.dumps(sk.to_dict(), allow_nan=False)
    # a sketched index plots from its buckets
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        sk.histogram("manipulability", Path(d) / "h.png")
        assert (Path(d) / "h.png").read_bytes()[:4] == b"\x89PNG"


def test_sketch_is_chosen_above_the_memory_bound(r3, monkeypatch):
    from ftpin import limits

    kw = dict(seed=1, task="vx,vy", failures=1, progress=False)
    assert sample_statistics(r3, 2000, **kw).relative_error is None  # fits: exact
    # 2000 configurations x 7 summary values x 8 B = 0.112 MB
    monkeypatch.setattr(limits, "MAX_STATISTICS_MB", 0.1)
    auto = sample_statistics(r3, 2000, **kw)
    assert auto.relative_error == 1e-3 and auto.values == {}
    assert auto.to_dict() == sample_statistics(r3, 2000, exact_quantiles=False, **kw).to_dict()
    with pytest.raises(limits.LimitError, match="MAX_STATISTICS_MB") as e:
        sample_statistics(r3, 2000, exact_quantiles=True, **kw)
    assert "exact_quantiles" in str(e.value)
    assert sample_statistics(r3, 1000, **kw).relative_error is None  # 0.056 MB: exact
    with pytest.raises(ConfigurationError, match="exact_quantiles must be"):
        sample_statistics(r3, 10, exact_quantiles="yes", **kw)  # type: ignore[arg-type]


def test_sketched_numbers_do_not_depend_on_the_chunking_but_the_moments_rounding(r3):
    kw = dict(seed=6, task="vx,vy", failures=1, progress=False, exact_quantiles=False)
    a = sample_statistics(r3, 5000, chunk=333, **kw)
    b = sample_statistics(r3, 5000, chunk=4096, **kw)
    for name, s in a.indices.items():
        t = b.indices[name]
        assert (s.count, s.min, s.max, s.quantiles) == (t.count, t.min, t.max, t.quantiles)
        assert a.sketches[name] == b.sketches[name]  # the same integer counts
        assert s.mean == pytest.approx(t.mean, rel=1e-13)


def test_more_than_max_configurations_is_refused(r3):
    from ftpin.limits import MAX_CONFIGURATIONS, LimitError

    t0 = time.perf_counter()
    with pytest.raises(LimitError, match="MAX_CONFIGURATIONS"):
        sample_statistics(r3, MAX_CONFIGURATIONS + 1, task="vx,vy")
    assert time.perf_counter() - t0 < 2


def test_panda_intolerant_shares_per_joint_against_one_analysis_per_configuration():
    """The Panda's free-swinging joint 7 (its axis through the tool point) is intolerant at
    every configuration: the share over all failures is 100 %, and the breakdown says it is
    joint 7's. Counted again with ftpin.analyze per configuration, failure by failure."""
    arm = ftpin.Arm.from_example("panda")
    Q = arm.sample(40, seed=11)
    st = statistics_of(arm, Q, failures=2, chunk=16, progress=False)
    sets = {1: [(j,) for j in arm.joint_names]}
    sets[2] = [(a, b) for i, a in enumerate(arm.joint_names) for b in arm.joint_names[i + 1 :]]
    counts: dict[tuple[bool, tuple[str, ...]], int] = {}
    any_free = np.zeros((len(Q), 3), dtype=bool)
    any_locked = np.zeros((len(Q), 3), dtype=bool)
    nonsingular = 0
    for k, q in enumerate(Q):
        rep = ftpin.analyze(arm, q, failures=2)
        if rep.singular:
            continue
        nonsingular += 1
        for f, group in sets.items():
            for s in group:
                for free in (False, True):
                    fr = rep.failure(free=s) if free else rep.failure(locked=s)
                    if fr.fault_intolerant:
                        counts[free, s] = counts.get((free, s), 0) + 1
                        (any_free if free else any_locked)[k, f] = True
    assert nonsingular == len(Q)
    for f, group in sets.items():
        for s in group:
            assert st.intolerant_by_set[f][s] == counts.get((False, s), 0) / nonsingular
            assert st.free_intolerant_by_set[f][s] == counts.get((True, s), 0) / nonsingular
        assert st.fraction_free_intolerant[f] == np.mean(any_free[:, f])
        assert st.fraction_intolerant[f] == np.mean(any_locked[:, f])
    assert st.free_intolerant_by_set[1][("panda_joint7",)] == 1.0
    assert st.fraction_free_intolerant[1] == 1.0
    d = st.to_dict()
    assert d["free_intolerant_by_set"]["1"]["panda_joint7"] == 1.0
    assert len(d["intolerant_by_set"]["2"]) == 21 and json.dumps(d, allow_nan=False)
    text = str(st).splitlines()
    assert [counts.get((True, (j,)), 0) for j in arm.joint_names] == [0] * 6 + [40]
    assert (
        "some 1-joint free-swinging failure fault-intolerant: 100 % (panda_joint7: 100 %, "
        "others 0 %)"
    ) in text
    # 5 working joints cannot span 6 task directions: every pair is intolerant, both ways
    assert all(counts[free, s] == 40 for s in sets[2] for free in (False, True))
    for kind in ("locked", "free-swinging"):
        assert (
            f"some 2-joint {kind} failure fault-intolerant: 100 % (each of the 21 sets: 100 %)"
            in text
        )
    sketched = sample_statistics(arm, 40, seed=11, failures=1, chunk=7, exact_quantiles=False)
    exact = sample_statistics(arm, 40, seed=11, failures=1, chunk=40)
    assert sketched.free_intolerant_by_set == exact.free_intolerant_by_set  # merged by chunk
    assert sketched.intolerant_by_set == exact.intolerant_by_set


def test_float32_values_from_their_count_against_float64(r3, monkeypatch):
    # from FLOAT32_FROM configurations the values are kept as float32: each equal to the
    # float64 value rounded to float32, and every statistic within 2^-24 relative of the
    # float64 one (numpy on the float64 values); counts and fractions identical
    from ftpin.analysis import statistics as st

    kw = dict(seed=4, task="vx,vy", failures=2, progress=False)
    exact = sample_statistics(r3, 600, **kw)
    monkeypatch.setattr(st, "FLOAT32_FROM", 600)
    single = sample_statistics(r3, 600, **kw)
    assert exact.float32 == () and exact.quantile_method == "exact"
    assert single.float32 == tuple(single.values) and len(single.float32) == 10
    assert single.to_dict()["quantiles"] == {
        "float32": {"relative_error": 2.0**-24, "indices": list(single.values)}
    }
    assert "values kept as float32" in str(single) and "float32" not in str(exact)
    assert (single.fraction_intolerant, single.fraction_free_intolerant) == (
        exact.fraction_intolerant,
        exact.fraction_free_intolerant,
    )
    for name, e in exact.indices.items():
        v = exact.values[name]
        np.testing.assert_array_equal(single.values[name], v.astype(np.float32))
        s, f = single.indices[name], v[np.isfinite(v)]
        assert s.count == e.count == f.size, name
        pairs = [(s.min, f.min()), (s.max, f.max()), (s.mean, f.mean())]
        pairs += [(s.quantiles[p], np.quantile(f, p)) for p in DEFAULT_QUANTILES]
        for x, ref in pairs:
            assert abs(x - ref) <= 2.0**-24 * abs(ref) * (1 + 1e-9), (name, x, ref)


def test_float32_values_fall_back_to_float64_outside_its_range(monkeypatch):
    from ftpin.analysis import statistics as st

    monkeypatch.setattr(st, "FLOAT32_FROM", 4)
    col = st._Column(4)
    col.extend(np.array([0.0, 1.5, np.inf, np.nan]))
    assert col.view().dtype == np.float32
    col.extend(np.array([1e-40, 3.0]))  # below float32's normal range: float64 from here
    assert col.view().dtype == np.float64 and col.view()[4] == 1e-40
    np.testing.assert_array_equal(col.view(), [0.0, 1.5, np.inf, np.nan, 1e-40, 3.0])
    big = st._Column(4)
    big.extend(np.array([1e39]))  # above float32's largest: kept, not rounded to inf
    assert big.view().dtype == np.float64 and big.view()[0] == 1e39
