"""The summary builder: chunked and whole runs report the same figures."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import vibtool
from vibtool.observer.config import ObserverConfig
from vibtool.observer.summary import SummaryBuilder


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


def test_observer_result_has_the_timeline_methods():
    t = np.arange(2000) / 500.0
    y = np.where(t > 2.0, np.sin(2 * np.pi * 12 * t), 0.1 * np.sin(2 * np.pi * t))
    res = vibtool.observe(t, y, vibtool.preset("slider"), signal_name="v")
    assert callable(res.plot) and res.to_text().endswith("\n")
    columns = res.columns()
    assert list(columns) == ["time", "value", "index_raw", "index", "eta"]
    assert all(columns[name] is getattr(res, name) for name in columns)
    assert list(res.to_frame().columns) == list(columns)
    # the text is the summary the terminal shows, built as a stream would build it
    parts = SummaryBuilder("v", res.sample_period, res.config)
    for a in range(0, len(res), 700):
        b = a + 700
        k = res.extrema_indices()
        k = k[(k >= a) & (k < b)]
        rows = (res.time[a:b], res.index_raw[a:b], res.index[a:b], res.eta[a:b], res.kind[k])
        parts.add(*rows, value=res.value[a:b])
    assert res.summary() == parts.summary()
    assert res.to_text() == parts.summary().to_text()
    assert res.to_text().startswith("signal        v\n")
    assert res.extrema_kind.tolist() == res.kind[res.kind != 0].tolist()


def recoveries_by_hand(t, raw, eta, v_min):
    """Per span of eta < 1: time from the raw index's last fall to <= v_min (or the span's
    start, if later) to eta = 1."""
    out = []
    for i in range(1, len(t)):
        if eta[i] >= 1 > eta[i - 1]:
            start = i - 1
            while start > 0 and eta[start - 1] < 1:
                start -= 1
            if raw[i - 1] > v_min:
                out.append(0.0)
                continue
            k = i - 1
            while k > 0 and raw[k - 1] <= v_min:
                k -= 1
            out.append(t[i] - max(t[k], t[start]))
    if len(t) and eta[-1] < 1:
        out.append(math.nan)
    return out


@given(
    rows=st.lists(st.tuples(st.booleans(), st.integers(0, 3)), min_size=1, max_size=80),
    cuts=st.lists(st.integers(0, 80), max_size=6),
)
def test_recovery_is_the_time_from_a_calm_raw_index_to_eta_back_at_one(rows, cuts):
    n = len(rows)
    t = np.arange(n) * 0.5
    eta = np.array([0.5 if below else 1.0 for below, _ in rows])
    raw = np.array([float(level) for _, level in rows])  # calm when <= 1
    config = ObserverConfig(wide_window=2.0, narrow_window=0.5, v_min=1.0, v_max=2.0)
    whole = SummaryBuilder("v", 0.5, config)
    whole.add(t, raw, raw, eta, [])
    parts = SummaryBuilder("v", 0.5, config)
    bounds = [0, *sorted(c for c in cuts if c <= n), n]
    for a, b in zip(bounds, bounds[1:]):
        parts.add(t[a:b], raw[a:b], raw[a:b], eta[a:b], [])
    expected = recoveries_by_hand(t.tolist(), raw.tolist(), eta.tolist(), 1.0)
    got = whole.summary().eta_recovery_s
    assert len(got) == len(whole.summary().eta_spans)
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(parts.summary().eta_recovery_s, got)
