"""The summary builder: chunked and whole runs report the same figures."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from vibtool.outputs.summary import SummaryBuilder


def spans_by_hand(t, eta):
    spans, start = [], None
    for i, e in enumerate(eta):
        if e < 1 and start is None:
            start = t[i]
        if e >= 1 and start is not None:
            spans.append((start, t[i - 1]))
            start = None
    if start is not None:
        spans.append((start, t[-1]))
    return spans


@given(
    below=st.lists(st.booleans(), min_size=1, max_size=80),
    cuts=st.lists(st.integers(0, 80), max_size=6),
)
def test_chunked_summary_equals_whole(below, cuts):
    n = len(below)
    t = np.arange(n) * 0.5
    eta = np.where(below, 0.25, 1.0)
    index = np.arange(n) * 3.0
    raw = index[::-1].copy()
    whole = SummaryBuilder("v", 0.5)
    whole.add(t, raw, index, eta, np.array([1, -1]))
    parts = SummaryBuilder("v", 0.5)
    bounds = [0, *sorted(c for c in cuts if c <= n), n]
    for i, (a, b) in enumerate(zip(bounds, bounds[1:])):
        parts.add(t[a:b], raw[a:b], index[a:b], eta[a:b], np.array([1, -1]) if i == 0 else [])
    assert parts.summary() == whole.summary()
    assert list(whole.summary().eta_spans) == spans_by_hand(t.tolist(), eta.tolist())
    assert whole.summary().time_below_one_s == sum(below) * 0.5
    assert whole.summary().peak_index == 3.0 * (n - 1) and whole.summary().maxima == 1
