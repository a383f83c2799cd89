"""The quantile sketch (ftpin.analysis.sketch): DDSketch's relative-error guarantee against
numpy's order statistics of the same values, exact merges, zeros / NaN / inf counted apart.

Independent references: ``numpy.quantile(..., method="lower")`` (the order statistic of rank
floor(q (N - 1))) over the same values, numpy's min/max/count, and the sketch of the whole
set against the merge of the sketches of its parts.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from ftpin.analysis.errors import SketchError
from ftpin.analysis.sketch import DEFAULT_RELATIVE_ERROR, QuantileSketch
from ftpin.analysis.statistics import Moments
from ftpin.errors import FtpinError

LEVELS = (0.0, 1e-4, 0.001, 0.01, 0.05, 0.1, 0.25, 0.37, 0.5, 0.75, 0.9, 0.95, 0.99, 0.9999, 1.0)


def _values(seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        "lognormal, 20 decades": rng.lognormal(0.0, 8.0, 50_000),
        "uniform [0, 1)": rng.random(20_000),
        "near 1 (condition-number like)": 1.0 + rng.exponential(1e-3, 10_000),
        "both signs": rng.normal(0.0, 5.0, 30_000),
        "tiny": rng.random(5_000) * 1e-300,
    }


def _within(est: float, ref: float, alpha: float) -> bool:
    return abs(est - ref) <= alpha * abs(ref) * (1 + 1e-12)


@pytest.mark.parametrize("alpha", [DEFAULT_RELATIVE_ERROR, 0.01, 1e-5])
def test_quantiles_within_relative_alpha_of_numpy(alpha: float) -> None:
    for name, v in _values(3).items():
        s = QuantileSketch(alpha)
        s.add(v)
        assert s.count == v.size and s.min == v.min() and s.max == v.max(), name
        for q in LEVELS:
            ref = float(np.quantile(v, q, method="lower"))
            est = s.quantile(q)
            assert _within(est, ref, alpha), (name, q, est, ref)


def test_extremes_are_exact_and_the_error_is_the_bucket_width() -> None:
    v = np.random.default_rng(1).lognormal(0.0, 2.0, 10_000)
    s = QuantileSketch(0.01)
    s.add(v)
    assert s.quantile(0.0) == v.min() and s.quantile(1.0) == v.max()
    assert s.gamma == pytest.approx(1.01 / 0.99, rel=1e-15)
    # a single value: every quantile within alpha of it
    one = QuantileSketch(0.01)
    one.add([3.7])
    assert all(_within(one.quantile(q), 3.7, 0.01) for q in LEVELS)
    # the worst case of the bucket formula: values at a bucket's lower edge (just above
    # gamma^(i-1)) come back 2 gamma^i / (gamma + 1), relative error just under alpha
    g = s.gamma
    edge = QuantileSketch(0.01)
    x = g**5 * (1 + 1e-9)
    edge.add([x, x, x, 100.0])
    est = edge.quantile(0.5)
    assert est == pytest.approx(2 * g**6 / (g + 1), rel=1e-12)
    assert (est - x) / x == pytest.approx(0.01, rel=1e-6) and _within(est, x, 0.01)


def test_merge_of_two_halves_is_the_sketch_of_the_whole() -> None:
    for name, v in _values(8).items():
        whole = QuantileSketch()
        whole.add(v)
        k = v.size // 3
        a, b = QuantileSketch(), QuantileSketch()
        a.add(v[:k])
        b.add(v[k:])
        ab = QuantileSketch()
        ab.merge(a)
        ab.merge(b)
        ba = QuantileSketch()
        ba.merge(b)
        ba.merge(a)
        assert ab == whole and ba == whole, name  # every bucket's count, exactly
        assert [ab.quantile(q) for q in LEVELS] == [whole.quantile(q) for q in LEVELS]
        # in many pieces, shuffled: still the same
        pieces = np.array_split(np.random.default_rng(0).permutation(v), 17)
        many = QuantileSketch()
        for p in pieces:
            part = QuantileSketch()
            part.add(p)
            many.merge(part)
        assert many == whole, name


def test_zeros_nan_and_inf_are_counted_apart() -> None:
    rng = np.random.default_rng(5)
    finite = np.concatenate([np.zeros(3_000), rng.random(6_000), -rng.random(1_000)])
    v = rng.permutation(np.concatenate([finite, [np.nan] * 40, [np.inf] * 7, [-np.inf] * 2]))
    s = QuantileSketch()
    s.add(v)
    assert (s.count, s.zeros, s.nan, s.posinf, s.neginf) == (10_000, 3_000, 40, 7, 2)
    assert s.min == finite.min() and s.max == finite.max()
    for q in LEVELS:
        ref = float(np.quantile(finite, q, method="lower"))
        est = s.quantile(q)
        if ref == 0.0:
            assert est == 0.0, q  # ranks among the zeros give exactly 0
        else:
            assert _within(est, ref, DEFAULT_RELATIVE_ERROR), (q, est, ref)
    assert s.quantile(0.25) == 0.0 and s.quantile(0.35) == 0.0  # ranks 1000 .. 3999 are zeros
    empty = QuantileSketch()
    empty.add([np.nan, np.inf])
    assert empty.count == 0 and np.isnan(empty.quantile(0.5)) and np.isnan(empty.min)
    x, c = s.histogram()
    assert int(c.sum()) == s.count and np.all(np.diff(x) > 0) and 0.0 in x


def test_pickles_compactly_and_identically() -> None:
    v = np.random.default_rng(2).lognormal(0, 1, 4096)
    s = QuantileSketch()
    s.add(v)
    back = pickle.loads(pickle.dumps(s))
    assert back == s and back.quantile(0.3) == s.quantile(0.3)
    assert len(pickle.dumps(s)) < v.nbytes * 2  # only the non-empty buckets travel
    back.add([1.0])
    assert back != s and back.count == s.count + 1


def test_bad_input() -> None:
    for alpha in (0.0, 0.5, -1e-3, 1e-7, "0.01", True):
        with pytest.raises(SketchError, match="relative error of a quantile sketch"):
            QuantileSketch(alpha)  # type: ignore[arg-type]
    assert issubclass(SketchError, FtpinError)
    with pytest.raises(SketchError, match=r"cannot merge .* 0\.01 into one of 0\.001"):
        QuantileSketch().merge(QuantileSketch(0.01))
    with pytest.raises(SketchError, match=r"quantile level must be in \[0, 1\]"):
        QuantileSketch().quantile(1.5)


def test_moments_merged_in_order_equal_numpy() -> None:
    v = np.random.default_rng(4).lognormal(0, 2, 100_000)
    m = Moments()
    for p in np.array_split(v, 23):
        m = m.merged(Moments.of(p))
    assert m.count == v.size
    assert m.mean == pytest.approx(float(v.mean()), rel=1e-13)
    assert m.std == pytest.approx(float(v.std()), rel=1e-12)
    assert Moments.of(np.array([np.nan, np.inf])) == Moments() and np.isnan(Moments().std)
