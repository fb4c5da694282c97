"""Numbers in messages: meaningful digits, never a figure that misreads against its limit."""

from __future__ import annotations

import math

from hypothesis import assume, given
from hypothesis import strategies as st

from vibtool.errors import exact, number, number_over

finite = st.floats(allow_nan=False, allow_infinity=False, min_value=-1e300, max_value=1e300)


@given(finite, finite)
def test_a_figure_over_its_limit_reads_as_over_it(a, b):
    value, limit = max(a, b), min(a, b)
    assume(value > limit)
    text = number_over(value, limit)
    assert float(text) > limit  # never "34 exceeds 34", nor below the limit
    assert float(exact(limit)) == limit  # the limit as typed, exactly
    assert text == repr(value) or text != number(limit, len(text))
    # no more digits than it needs: six at least, and one fewer would not do
    digits = len(text.lstrip("-").split("e")[0].replace(".", "").lstrip("0"))
    if text != repr(value) and digits > 6:
        shorter = number(value, digits - 1)
        assert shorter == number(limit, digits - 1) or float(shorter) <= limit


def test_the_figures_a_gate_message_shows():
    assert number_over(46.81957855048209, 34.0) == "46.8196"
    assert number_over(34.000021978020655, 34.0) == "34.00002"
    assert exact(34.0) == "34" and exact(0.1 + 0.2) == repr(0.1 + 0.2)
    assert not math.isnan(float(number_over(1e-300, 0.0)))
