"""The one rule of every JSON answer (tractive.io.jsonable and the web API's float arrays,
tractive.web.inputs.round_significant): NaN and ±inf as null, floats to 13 significant digits,
numpy values as Python ones. Checked against Python's own decimal formatting (``.13g``), the
independent reference."""

from __future__ import annotations

import json
import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tractive.io.jsonable import SIGNIFICANT_DIGITS, jsonable
from tractive.web.inputs import dumps, round_significant


def test_conversion_noise_is_gone_and_values_stay():
    """A line speed read back from m/s, a time summed from dt = 0.1 s: written as the engineer
    gave them; a value with 13 digits of its own keeps them."""
    line_speed = 130_000 / 3600  # 130 km/h as pint converts it, m/s
    assert jsonable(line_speed * 3.6) == 130.0 != line_speed * 3.6
    assert jsonable(sum([0.1] * 10)) == 1.0
    assert jsonable(60 * 1.609344) == 96.56064
    assert jsonable(1.234567890123) == 1.234567890123
    assert jsonable(-2.5e-300) == -2.5e-300  # tiny and huge magnitudes keep their exponent
    assert jsonable(1e300 / 3) == float(f"{1e300 / 3:.13g}")


def test_nan_inf_numpy_and_containers():
    got = jsonable({1: [np.float64(np.nan), math.inf, np.arange(3.0) / 3], "n": np.int64(4)})
    assert got == {"1": [None, None, [0.0, 0.3333333333333, 0.6666666666667]], "n": 4}
    assert json.dumps(got)  # strict JSON


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_scalar_rule_is_pythons_13_digit_decimal(x):
    y = jsonable(x)
    assert y == float(f"{x:.{SIGNIFICANT_DIGITS}g}")
    if abs(x) >= 1e-300:  # normal doubles (a subnormal has fewer digits of its own)
        assert abs(y / x - 1) <= 5.0001 * 10.0**-SIGNIFICANT_DIGITS


def test_array_rule_equals_the_scalar_rule_everywhere():
    """round_significant (vectorised, for the web's float arrays) writes every value as
    jsonable does: all magnitudes, signs, zeros; non-finite values are kept for orjson."""
    rng = np.random.default_rng(7)
    x = rng.normal(size=40_000) * 10.0 ** rng.integers(-320, 308, 40_000)
    x = np.concatenate([x, [0.0, -0.0, 5e-324, 1e22, 1e23, 9.999999999999999e22, 130 / 36]])
    got = round_significant(x.reshape(-1, 1))[:, 0]
    assert [jsonable(float(v)) for v in x] == got.tolist()
    odd = round_significant(np.array([np.nan, np.inf, -np.inf]))
    assert np.isnan(odd[0]) and odd[1] == np.inf and odd[2] == -np.inf


def test_array_rule_equals_the_scalar_rule_at_half_way_values():
    """Found by an audit: values of everyday magnitude half-way between two 13-digit decimals
    (a time of 521.50000000005 s from summed steps) were rounded the other way by the array
    rule (46 of 234,026 values of a WLTC answer), whose decimal shift v·10**k is itself
    rounded; those now go through the scalar rule."""
    rng = np.random.default_rng(3)
    m = rng.integers(10**12, 10**13, 30_000).astype(float) + 0.5
    x = np.concatenate(
        [m / 10.0 ** rng.integers(0, 16, m.size), [521.50000000005, 960.8000000001499]]
    )
    x = np.concatenate([x, -x, rng.uniform(0, 3000, 30_000).round(1) + 5e-11])
    assert round_significant(x).tolist() == [jsonable(float(v)) for v in x]


def test_web_dumps_writes_floats_and_arrays_alike():
    body = {"a": np.array([130_000 / 3600 * 3.6, np.nan]), "b": 0.1 + 0.2, "c": [np.float32(0.5)]}
    assert json.loads(dumps(body)) == {"a": [130.0, None], "b": 0.3, "c": [0.5]}
