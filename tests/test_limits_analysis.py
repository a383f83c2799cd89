"""Bounds of the analysis (ftpin.limits, analysis section): refused before work starts, with
a message that names the limit and what the input would cost."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from _robots import random_arm_urdf

import ftpin
from ftpin import indices as ix
from ftpin.analysis import AnalysisRequest, configuration_map, sample_statistics, statistics_of
from ftpin.arm import Arm
from ftpin.limits import (
    MAX_BATCH_MB,
    MAX_FAILURE_SETS,
    MAX_MAP_GRID_POINTS,
    MAX_SAMPLE_VALUES,
    LimitError,
)


@pytest.fixture(scope="module")
def arm30() -> Arm:
    return Arm.from_urdf(random_arm_urdf(30, 1), tip="tool")


def quick(call) -> LimitError:
    """The call raises LimitError, fast (before any work)."""
    t0 = time.perf_counter()
    with pytest.raises(LimitError) as err:
        call()
    assert time.perf_counter() - t0 < 2.0
    return err.value


def test_failure_sets(arm30):
    total = sum(math.comb(30, k) for k in range(1, 16))  # 1.55e8 sets for failures=15
    e = quick(lambda: ftpin.analyze(arm30, failures=15))
    assert e.limit == "MAX_FAILURE_SETS" and e.bound == MAX_FAILURE_SETS
    assert f"{total:,}" in str(e) and "failures=15" in str(e)
    assert len(AnalysisRequest(failures=5).bind(arm30).kernel_failures) == 2 * 174_436  # allowed
    quick(lambda: AnalysisRequest(failures=6, task="position").bind(arm30))  # 768,211 sets
    e2 = quick(lambda: ix.failure_sets(30, 15))  # the same check, the same message
    assert str(e2) == str(e) and e2.limit == "MAX_FAILURE_SETS"
    assert ix.failure_sets(30, 2).shape == (435, 2)  # below the bound: fine
    req = AnalysisRequest(failures=3, dynamics=False).bind(arm30)
    assert len(req.kernel_failures) == 30 + 435 + 4060


def test_configurations(panda):
    count = 10**13
    e = quick(lambda: panda.sample(count))
    assert e.limit == "MAX_SAMPLE_VALUES" and f"{count * 7:,}" in str(e)
    assert panda.sample(MAX_SAMPLE_VALUES // 7 // 1000).shape[1] == 7
    e = quick(lambda: sample_statistics(panda, 10**12, exact_quantiles=True))
    assert e.limit == "MAX_STATISTICS_MB" and "1,000,000,000,000 configurations" in str(e)
    # without asking for exact quantiles the values are sketched; the count is still bounded
    e = quick(lambda: sample_statistics(panda, 10**12))
    assert e.limit == "MAX_CONFIGURATIONS" and "1000000000000 configurations" in str(e)
    # a batch report that would keep more than MAX_BATCH_MB: refused before any filling
    req = AnalysisRequest(failures=2).bind(panda)
    rows = int(MAX_BATCH_MB * 1e6 / req.bytes_per_configuration()) + 1
    Q = np.broadcast_to(panda.q_ref, (rows, 7))
    e = quick(lambda: ftpin.analyze(panda, Q, failures=2))
    assert e.limit == "MAX_BATCH_MB" and "iter_analyze" in str(e)
    big = np.broadcast_to(panda.q_ref, (10**8, 7))
    quick(lambda: statistics_of(panda, big))


def test_map_grid(panda):
    side = math.isqrt(MAX_MAP_GRID_POINTS) + 1
    e = quick(lambda: configuration_map(panda, "manipulability", [0, 1], grid=side, progress=False))
    assert e.limit == "MAX_MAP_GRID_POINTS" and f"{side * side:,}" in str(e)
    assert "would take about" in str(e)
