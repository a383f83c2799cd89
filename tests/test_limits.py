"""ftpin.limits: every bound is a positive number, and a refusal names it and the cost."""

from __future__ import annotations

import math
import numbers

import pytest

import ftpin.limits as limits
from ftpin.errors import FtpinError


def _constants() -> dict[str, float]:
    return {n: v for n, v in vars(limits).items() if n.startswith("MAX_")}


def test_every_limit_is_a_positive_finite_number_and_exported():
    c = _constants()
    assert len(c) >= 30
    for name, value in c.items():
        assert isinstance(value, numbers.Real) and not isinstance(value, bool), name
        assert math.isfinite(value) and value > 0, name
        assert name in limits.__all__, name
    assert set(limits.__all__) == set(c) | {"LimitError", "limit_error"}


def test_limit_error_says_the_value_the_bound_and_the_name():
    e = limits.limit_error(
        "--samples", 10**12, "MAX_CONFIGURATIONS", unit="configurations", hint="use fewer"
    )
    assert isinstance(e, FtpinError) and isinstance(e, ValueError)
    assert (e.limit, e.value, e.bound) == ("MAX_CONFIGURATIONS", 10**12, limits.MAX_CONFIGURATIONS)
    text = str(e)
    assert text.startswith("--samples is 1000000000000 configurations, over the limit of ")
    assert f"{limits.MAX_CONFIGURATIONS} configurations" in text
    assert "(ftpin.limits.MAX_CONFIGURATIONS); use fewer" in text and "\n" not in text


def test_an_unknown_limit_name_is_a_programming_error():
    with pytest.raises(KeyError):
        limits.limit_error("x", 1, "MAX_NO_SUCH_LIMIT")
