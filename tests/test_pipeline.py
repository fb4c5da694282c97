"""The online pipeline behind --stream: any chunking gives the offline timeline."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import vibtool
from vibtool.analysis.stream import observe_chunks
from vibtool.errors import DataError

CONFIG = vibtool.ObserverConfig(
    wide_window=0.1, narrow_window=0.01, rise_limit=400.0, fall_limit=50.0, v_min=5.0, v_max=15.0
)


def signal(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 500.0
    y = np.round(0.02 * np.sin(2 * np.pi * 11 * t) + 0.004 * rng.standard_normal(n), 4)
    return t, y


def split(t, y, cuts):
    bounds = [0, *sorted(c for c in cuts if c <= len(t)), len(t)]
    return [(t[a:b], y[a:b]) for a, b in zip(bounds, bounds[1:])]


@given(
    n=st.integers(2, 700),
    seed=st.integers(0, 50),
    cuts=st.lists(st.integers(0, 700), max_size=12),
    warmup=st.sampled_from([2, 7, 64, 256, 1000]),
    given_ts=st.booleans(),
)
def test_any_chunking_gives_the_offline_timeline(n, seed, cuts, warmup, given_ts):
    t, y = signal(n, seed)
    ts = 0.002 if given_ts else None
    try:
        ref = vibtool.observe(t, y, CONFIG, sample_period=ts)
    except vibtool.ConfigError:
        return
    chunks = list(observe_chunks(split(t, y, cuts), CONFIG, sample_period=ts, warmup=warmup))
    for name in ("time", "value", "index_raw", "index", "eta"):
        got = np.concatenate([getattr(c, name) for c in chunks])
        np.testing.assert_array_equal(got, getattr(ref, name))
    k = ref.extrema_indices()
    times = [c.extrema_columns()["time"] for c in chunks]
    np.testing.assert_array_equal(np.concatenate(times), ref.time[k])
    np.testing.assert_array_equal(np.concatenate([c.extrema_kind for c in chunks]), ref.kind[k])


def test_times_must_increase_across_chunks():
    t, y = signal(400, 1)
    chunks = [(t[:300], y[:300]), (t[299:], y[299:])]
    with pytest.raises(DataError, match="strictly increase"):
        list(observe_chunks(chunks, CONFIG, sample_period=0.002))


def test_jitter_warns_once():
    t, y = signal(600, 2)
    t = t.copy()
    t[100::50] += 0.0003
    with pytest.warns(vibtool.VibtoolWarning, match="sample times are irregular"):
        list(observe_chunks(split(t, y, [50, 150, 400]), CONFIG, sample_period=0.002))


@given(
    gaps=st.lists(st.integers(1, 8), min_size=0, max_size=5, unique=True),
    cuts=st.lists(st.integers(0, 400), max_size=8),
)
def test_the_stream_counts_every_gap_whatever_the_chunking(gaps, cuts):
    # A gap of g missing samples at sample 50 * (i + 1): the stream's closing note must
    # count them all and name the largest, across chunk boundaries too.
    import warnings

    t, y = signal(400, 0)
    for i, g in enumerate(gaps):
        t[50 * (i + 1) :] += g * 0.002
    notes: list[str] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        list(observe_chunks(split(t, y, cuts), CONFIG, sample_period=0.002, notes=notes))
    if not gaps:
        assert notes == []
        return
    (note,) = notes
    count = f"{len(gaps)} {'gap' if len(gaps) == 1 else 'gaps'} in the stream"
    assert note.startswith(count)
    largest = max(gaps)
    at = float(t[50 * (gaps.index(largest) + 1)])
    assert f"the largest was {(largest + 1) * 0.002:.6g} s" in note
    assert f"before t = {at!r} s" in note


@given(
    n=st.integers(2, 600),
    seed=st.integers(0, 50),
    cuts=st.lists(st.integers(0, 600), max_size=10),
    updates=st.integers(0, 60),
)
def test_stream_chunks_place_their_extrema_after_any_updates(n, seed, cuts, updates):
    # StreamingObserver.process places the extrema it decides itself, also those that
    # lie before the chunk, and after per-sample update() calls (the Python state).
    t, y = signal(n, seed)
    ref = vibtool.observe(t, y, CONFIG, sample_period=0.002)
    obs = vibtool.StreamingObserver(CONFIG, 0.002)
    updates = min(updates, n)
    for i in range(updates):
        obs.update(t[i], y[i])
    chunks = [obs.process(a, b) for a, b in split(t[updates:], y[updates:], cuts)]
    h = obs.windows.half_narrow
    k = ref.extrema_indices()
    k = k[k >= updates - h]  # decided at sample k + h, by process()
    got = {
        name: np.concatenate([np.empty(0)] + [c.extrema_columns()[name] for c in chunks])
        for name in ("time", "value")
    }
    kinds = np.concatenate([np.empty(0)] + [c.extrema_kind for c in chunks])
    np.testing.assert_array_equal(got["time"], ref.time[k])
    np.testing.assert_array_equal(got["value"], ref.value[k])
    np.testing.assert_array_equal(kinds, ref.kind[k])
    for c in chunks:
        assert c.sample_period == 0.002 and len(c) == c.index.size
        assert list(c.extrema_columns()) == ["time", "value", "kind"]
