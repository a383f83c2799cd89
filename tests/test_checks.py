"""The shared argument checks: numbers as arrays, integers in a range or under a limit."""

from __future__ import annotations

import numpy as np
import pytest

from ftpin.checks import check_int, float_array, is_real, permutation_and_signs, positive_float
from ftpin.errors import ConfigurationError, DesignError, FtpinError
from ftpin.limits import MAX_RESTARTS, LimitError


def test_float_array_accepts_numbers_and_names_what_is_wrong():
    np.testing.assert_array_equal(float_array([[1, 2], [3, 4]], "J"), [[1.0, 2.0], [3.0, 4.0]])
    assert float_array(np.array([1 + 0j, 2 + 0j]), "v").dtype == np.float64  # real complex
    for bad in (["a", "b"], [[1, 2], [3]], np.array([1 + 1e-3j]), {"a": 1}, [10**400]):
        with pytest.raises(DesignError, match="the thing must be numbers"):
            float_array(bad, "the thing")
    with pytest.raises(ConfigurationError, match="q must be numbers"):
        float_array("x", "q", error=ConfigurationError)


def test_check_int_range_types_and_huge_values():
    assert check_int(np.int64(3), "n", 1) == 3 and type(check_int(np.int64(3), "n", 1)) is int
    for bad, shown in ((True, "True"), (2.0, "2.0"), ("3", "'3'"), (None, "None")):
        with pytest.raises(DesignError, match=f"n must be an integer >= 1; got {shown}"):
            check_int(bad, "n", 1)
    with pytest.raises(DesignError, match=r"n must be an integer 1\.\.5; got 6"):
        check_int(6, "n", 1, maximum=5)
    with pytest.raises(DesignError, match="got an integer of about 5000 digits"):
        check_int(-(10**4999), "n", 1)  # str() of it would raise in Python >= 3.11
    with pytest.raises(LimitError, match="restarts is 1001 starts, over the limit of 1000"):
        check_int(MAX_RESTARTS + 1, "restarts", 1, limit="MAX_RESTARTS", unit="starts")
    assert check_int(MAX_RESTARTS, "restarts", 1, limit="MAX_RESTARTS") == MAX_RESTARTS
    with pytest.raises(LimitError) as err:
        check_int(10**9, "restarts", 1, limit="MAX_RESTARTS")
    assert err.value.limit == "MAX_RESTARTS" and err.value.bound == MAX_RESTARTS
    assert isinstance(err.value, FtpinError) and isinstance(err.value, ValueError)


def test_positive_float_and_is_real():
    assert positive_float(np.float32(2.5), "x") == 2.5
    assert positive_float(0, "x", zero=True) == 0.0
    for bad in (0, -1.0, float("inf"), float("nan"), "1", True, None):
        with pytest.raises(DesignError, match="x must be a positive finite number"):
            positive_float(bad, "x")
    assert is_real(np.int8(1)) and is_real(1.5) and not is_real(True) and not is_real("1")


def test_permutation_and_signs_accepts_a_permutation_and_names_what_is_wrong():
    p, s = permutation_and_signs([2, 0, 1], None, 3)
    np.testing.assert_array_equal(p, [2, 0, 1])
    np.testing.assert_array_equal(s, [1.0, 1.0, 1.0])  # None: no flips
    np.testing.assert_array_equal(permutation_and_signs([0, 1], [-1, 1], 2)[1], [-1.0, 1.0])
    for perm in ([0, 0, 1], [0, 1], [1, 2, 3], [[0, 1, 2]], 5, None, [0, "a", 2]):
        with pytest.raises(DesignError, match=r"perm must be a permutation of 0\.\.2"):
            permutation_and_signs(perm, None, 3)
    for signs in ([1, 1], [1, 2, 1], [1, 0, -1], "xyz", [1, "a", 1], {1: 2}):
        with pytest.raises(DesignError, match="signs must be 3 values, each"):
            permutation_and_signs([0, 1, 2], signs, 3)
    with pytest.raises(ConfigurationError, match="perm must be"):
        permutation_and_signs([0], None, 2, error=ConfigurationError)
