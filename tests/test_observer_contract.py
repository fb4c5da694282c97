"""Unit and property tests of the observer contract, one rule at a time.

Rounding of the windows, extremum detection (flat tops, "both means neither"),
causality, the "fewer than two extrema" rule, hand-computed index values, the
saturation and rate limiter, the control ratio, input checks, and bounded
streaming memory.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from reference import reference_control_ratio, reference_extrema
from test_agreement import Scenario, assert_bits_equal, config_for, scenarios

from vibtool import (
    ConfigError,
    DataError,
    ObserverConfig,
    StreamingObserver,
    observe,
    preset,
)
from vibtool.observer import kernel
from vibtool.observer.config import LIMIT_UNITS
from vibtool.observer.offline import check_samples, control_ratio
from vibtool.observer.windows import round_half_up, sample_period, window_sizes


# -- rounding of the windows -------------------------------------------------------
@pytest.mark.parametrize(
    ("x", "expected"),
    [
        (0.5, 1),
        (1.5, 2),
        (2.5, 3),
        (7.5, 8),
        (62.5, 63),  # exact halves round up
        (7.4, 7),
        (7.6, 8),
        (8.0, 8),
        (0.49, 0),
        (0.0, 0),
        (0.03 / (2 * 0.002), 8),  # 7.499999999999999 in binary: counts as the half
        (7.5 * (1 - 0.5e-9), 8),  # within 1e-9 relative of the half
        (7.5 * (1 + 0.5e-9), 8),
        (7.5 * (1 - 2e-9), 7),  # outside the tolerance: ordinary rounding
        (7.5 * (1 + 2e-9), 8),
        (0.5 * (1 - 0.5e-9), 1),
        (0.5 * (1 - 3e-9), 0),
    ],
)
def test_round_half_up(x, expected):
    assert round_half_up(x) == expected


def test_paper_windows_at_500_hz():
    # slider (section 7.1): h = 0.03 / 0.004 = 7.5 -> 8 (j = 17), w = 0.25 / 0.002 = 125
    win = window_sizes(0.25, 0.03, 0.002)
    assert (win.half_narrow, win.narrow, win.wide) == (8, 17, 125)
    # iad (section 7.2): h = 0.25 / 0.004 = 62.5 -> 63, w = 1 / 0.002 = 500
    win = window_sizes(1.0, 0.25, 0.002)
    assert (win.half_narrow, win.wide) == (63, 500)
    # the same from sample times (np.arange(N) / 500: the median step is not exactly 0.002)
    t = np.arange(1000) / 500.0
    res = observe(t, np.zeros_like(t), preset("slider"))
    assert (res.windows.half_narrow, res.windows.wide) == (8, 125)
    assert res.windows.sample_period == sample_period(t) == 1 / 500
    assert abs(sample_period(t) - float(np.median(np.diff(t)))) <= 1e-9 * sample_period(t)


def test_sample_period_snaps_only_float_noise():
    """A median within 1e-9 of 1/f (f whole hertz) is 1/f; anything further is kept."""
    assert sample_period(np.arange(20_000) * 0.002) == 0.002
    assert sample_period(np.arange(1000) / 300.0) == 1 / 300
    assert sample_period(np.array([0.0, 0.0021])) == 0.0021  # 476.19 Hz: not snapped
    assert sample_period(np.array([0.0, 0.002 * (1 + 1e-7)])) == 0.002 * (1 + 1e-7)


@given(m=st.integers(0, 10_000), ts=st.sampled_from([1.0, 0.002, 0.001, 1 / 3, 0.01, 1e-4, 0.03]))
def test_exact_halves_round_up(m, ts):
    """``T_n / (2 T_s) = m + 1/2`` in real arithmetic gives ``h = m + 1``, whatever the
    binary representation does to the quotient; likewise ``T_w / T_s = m + 1/2``."""
    assert window_sizes((4 * m + 8) * ts, (2 * m + 1) * ts, ts).half_narrow == m + 1
    if m >= 1:  # T_n = T_s: h = 1 (itself a half, 0.5 -> 1), so w = m + 1 >= 2 > h
        assert window_sizes((m + 0.5) * ts, ts, ts).wide == m + 1


def test_narrow_window_too_short_names_smallest_valid():
    ts = 0.002
    with pytest.raises(ConfigError) as info:
        window_sizes(0.25, 0.0009, ts)
    msg = str(info.value)
    assert "0.002" in msg and "smallest" in msg
    # the value named is indeed the smallest valid one: T_n = T_s gives h = 1 ...
    assert window_sizes(0.25, ts, ts).half_narrow == 1
    # ... and anything clearly shorter is rejected
    with pytest.raises(ConfigError):
        window_sizes(0.25, ts * (1 - 1e-6), ts)


def test_too_short_narrow_window_through_observe_and_stream():
    # the slider preset (T_n = 0.03 s) at 20 Hz: h = 0.03 / 0.1 = 0.3 -> 0
    t = np.arange(50) / 20.0
    with pytest.raises(ConfigError, match=r"sampled at 20 Hz \(T_s = 0\.05 s, Nyquist 10 Hz\)"):
        observe(t, np.zeros_like(t), preset("slider"))
    with pytest.raises(ConfigError, match=r"T_s = 0\.05 s"):
        StreamingObserver(preset("slider"), 0.05)


# -- extremum detection ------------------------------------------------------------
def kinds_of(y, h):
    y = np.asarray(y, dtype=np.float64)
    res = observe(
        np.arange(y.size, dtype=np.float64),
        y,
        config_for(h, max(2 * h, h + 1), 1.0),
        sample_period=1.0,
    )
    return res.kind.tolist()


def test_flat_top_every_plateau_sample_is_a_maximum():
    # h = 2: windows of k = 3, 4, 5 all contain a lower sample, and y_k == max
    assert kinds_of([0, 1, 2, 5, 5, 5, 2, 1, 0], 2) == [0, 0, 0, 1, 1, 1, 0, 0, 0]
    assert kinds_of([0, -1, -2, -5, -5, -5, -2, -1, 0], 2) == [0, 0, 0, -1, -1, -1, 0, 0, 0]
    # a long flat top: only the samples within h of an edge see a lower sample
    y = [0, 1, 4, 4, 4, 4, 4, 4, 4, 1, 0]
    assert kinds_of(y, 2) == [0, 0, 1, 1, 0, 0, 0, 1, 1, 0, 0]


def test_constant_window_is_neither():
    # h = 1, plateau of 3: the middle sample's window [5, 5, 5] is both max and min
    assert kinds_of([0, 1, 5, 5, 5, 1, 0], 1) == [0, 0, 1, 0, 1, 0, 0]
    assert kinds_of([3.0] * 12, 2) == [0] * 12
    res = observe(np.arange(40.0), np.full(40, 7.0), config_for(2, 10, 1.0), sample_period=1.0)
    assert not res.kind.any() and not res.index_raw.any() and not res.index.any()
    assert np.all(res.eta == 1.0)


def test_edges_are_never_judged():
    # samples k < h and k > N - 1 - h have no full narrow window
    y = [9, 0, 0, 0, 0, 0, -9]
    # k = 1: [9, 0, 0] -> min; k = 2..4: [0, 0, 0] -> neither; k = 5: [0, 0, -9] -> max
    assert kinds_of(y, 1) == [0, -1, 0, 0, 0, 1, 0]
    assert kinds_of([5.0, 1.0, 2.0], 2) == [0, 0, 0]


@given(
    h=st.integers(1, 6),
    runs=st.lists(st.tuples(st.integers(-2, 2), st.integers(1, 12)), min_size=1, max_size=30),
)
def test_kinds_match_reference_on_plateaus(h, runs):
    y = np.repeat([float(v) for v, _ in runs], [r for _, r in runs])
    assert kinds_of(y, h) == reference_extrema(y, h)


# -- causality -----------------------------------------------------------------
@given(sc=scenarios(max_n=200), data=st.data())
def test_causal(sc, data):
    """Changing samples (values and times) from sample m on leaves the outputs before m
    unchanged, bit for bit, and the kinds up to m - 1 - h (known by sample m - 1)."""
    n = len(sc.t)
    m = data.draw(st.integers(0, n), label="m")
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="seed"))
    y2 = sc.y.copy()
    y2[m:] = rng.normal(0.0, 1.0 + float(np.max(np.abs(sc.y), initial=0.0)), n - m)
    t2 = sc.t.copy()
    if 0 < m < n:  # later samples later still, and spaced differently
        t2[m:] = t2[m - 1] + np.cumsum(rng.uniform(0.1, 3.0, n - m)) * sc.ts
    a = observe(sc.t, sc.y, sc.config, sample_period=sc.ts)
    b = observe(t2, y2, sc.config, sample_period=sc.ts)
    for name in ("index_raw", "index", "eta"):
        assert_bits_equal(getattr(b, name)[:m], getattr(a, name)[:m], name)
    known = max(m - sc.h, 0)  # kinds of k <= m - 1 - h
    np.testing.assert_array_equal(b.kind[:known], a.kind[:known])


def test_extremum_known_h_samples_later():
    # h = 2, w = 20: a max at k = 5 and a min at k = 10 (t = k, y changes by 1 per sample)
    y = np.array([0, 1, 2, 3, 4, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9], dtype=float)
    res = observe(np.arange(20.0), y, config_for(2, 20, 1.0, scale=1.0), sample_period=1.0)
    assert np.flatnonzero(res.kind).tolist() == [5, 10]
    # the pair (5, 10) counts from n = 10 + h = 12 on: |0 - 5| / (10 - 5) = 1
    assert res.index_raw.tolist() == [0.0] * 12 + [1.0] * 8
    obs = StreamingObserver(config_for(2, 20, 1.0, scale=1.0), 1.0)
    decided = []
    for tk, yk in zip(np.arange(20.0), y, strict=True):
        obs.update(tk, yk)
        decided.append(obs.last_kind)
    assert np.flatnonzero(decided).tolist() == [7, 12]  # k + h


# -- fewer than two extrema --------------------------------------------------------
def test_no_extrema_is_zero():
    t = np.arange(100.0)
    res = observe(t, 0.5 * t, config_for(3, 30, 1.0), sample_period=1.0)  # a ramp
    assert not res.kind.any() and not res.index_raw.any() and np.all(res.eta == 1.0)


def test_one_extremum_is_zero():
    y = np.concatenate([np.arange(20.0), np.arange(18.0, -1.0, -1.0)])  # one peak at 19
    res = observe(np.arange(y.size, dtype=float), y, config_for(2, 30, 1.0), sample_period=1.0)
    assert np.flatnonzero(res.kind).tolist() == [19]
    assert not res.index_raw.any()


def test_two_extrema_only_together_in_a_wide_window():
    # y rises to 10 at k = 10 (max), falls by 1 per sample to -80 at k = 100 (min), then
    # rises again. With h = 2 both are considered at n iff n - w <= 10 and 100 <= n - 2.
    k = np.arange(140.0)
    y = np.where(k <= 10, k, np.where(k <= 100, 20 - k, -80 + 0.5 * (k - 100)))
    t = 0.5 * k  # T_s = 0.5 s
    # w = 30 samples: never together, so the index stays 0
    res = observe(t, y, config_for(2, 30, 0.5), sample_period=0.5)
    assert np.flatnonzero(res.kind).tolist() == [10, 100]
    assert not res.index_raw.any()
    # w = 95 samples: together for n in [102, 105]; index = 20 * |-80 - 10| / (45 s) = 40
    res = observe(t, y, config_for(2, 95, 0.5), sample_period=0.5)
    expected = np.zeros(140)
    expected[102:106] = 40.0
    np.testing.assert_array_equal(res.index_raw, expected)


def square(n=600):
    """+-0.1 square wave with a half-period of 20 samples at 500 Hz."""
    k = np.arange(n)
    return k / 500.0, np.where((k // 20) % 2 == 0, 0.1, -0.1)


# -- hand-computed index values --------------------------------------------------------
def test_triangle_wave_by_hand():
    """y = 0, 1, 0, -1, ... (period 4 samples), t = k s, h = 1, w = 8, lambda = 20.

    Extrema: maxima at k = 1, 5, 9, ..., minima at k = 3, 7, ...: every odd k, and each
    consecutive pair gives |2| / 2 s = 1, so raw = 20 * (number of odd k in
    [n - 8, n - 1] minus 1). n = 0..3: at most {1} -> 0; n = 4, 5: {1, 3} -> 20;
    n = 6, 7: {1, 3, 5} -> 40; n >= 8: four odd k in eight integers -> 60.
    """
    n = 40
    y = np.array([0.0, 1.0, 0.0, -1.0] * (n // 4))
    res = observe(np.arange(float(n)), y, config_for(1, 8, 1.0), sample_period=1.0)
    assert res.kind[1:-1].tolist() == [1, 0, -1, 0] * 9 + [1, 0]
    expected = [0, 0, 0, 0, 20, 20, 40, 40] + [60] * (n - 8)
    assert res.index_raw.tolist() == expected  # each term is exactly 1: no rounding at all


def test_square_wave_by_hand_slider_preset():
    """Square wave +-0.1 with half-period 20 samples at 500 Hz, slider preset (h = 8, w = 125).

    y_k = +0.1 for k in [0, 20), -0.1 for [20, 40), ...; a level change at e = 20, 40, ...
    Samples of a level within 8 samples of a change are extrema (flat tops count), the
    middle ones have a constant window (neither). Consecutive extrema on the same level
    add 0; across a change the pair (e - 1, e) adds 0.2 / 0.002 s = 100, times lambda = 20
    gives 2000. It is counted at n iff e - 1 >= n - 125 and e <= n - 8.
    At n = 200: e in {80, 100, 120, 140, 160, 180} -> raw = 6 * 2000 = 12000.
    """
    n = 2000
    t, y = square(n)
    res = observe(t, y, preset("slider"))
    assert (res.windows.half_narrow, res.windows.wide) == (8, 125)
    edges = np.arange(20, n, 20)
    expected = np.array(
        [2000.0 * np.count_nonzero((edges - 1 >= m - 125) & (edges <= m - 8)) for m in range(n)]
    )
    assert expected[200] == 12000.0
    np.testing.assert_allclose(res.index_raw, expected, rtol=1e-9, atol=0)
    # the rate limiter: +12.5/s * T_s = 0.025 per sample from the first non-zero raw
    first = int(np.argmax(expected > 0))
    assert first == 28  # e = 20 counts from n = 28
    rise_step = 12.5 * res.windows.sample_period
    assert not res.index[:first].any()
    steps = np.diff(res.index[first - 1 :])
    np.testing.assert_allclose(steps, rise_step, rtol=1e-9)
    # eta: 1 up to V_min = 17 (sample 28 + 680), then the ramp (34 - V) / 17 to V_max = 34
    assert np.all(res.eta[res.index <= 17.0] == 1.0)
    ramp = (res.index > 17.0) & (res.index < 34.0)
    assert ramp.any()
    np.testing.assert_allclose(
        res.eta[ramp], np.maximum((34.0 - res.index[ramp]) / 17.0, 0.02), rtol=1e-12
    )
    assert np.all(res.eta[res.index >= 34.0] == 0.02)


# -- saturation and the rate limiter ----------------------------------------------------
@st.composite
def unit_scenarios(draw, max_n: int = 250) -> Scenario:
    """:func:`scenarios` in each reading of the rate limits, with limits sized to bite."""
    s = draw(scenarios(max_n))
    unit = draw(st.sampled_from(LIMIT_UNITS))
    changes: dict[str, object] = {"limit_unit": unit}
    for name in ("rise_limit", "fall_limit"):
        value = getattr(s.config, name)
        if value is None or unit == "per-second":
            continue
        if unit == "relative":  # a fraction of the index per second: 0 to 3 of it a sample
            changes[name] = draw(st.sampled_from([0.0, 1.0]) | st.floats(0.0, 3.0)) / s.ts
        else:  # the same step as the per-second limit drawn
            changes[name] = value * s.ts if unit == "per-sample" else value / s.config.scale
    return dataclasses.replace(s, config=dataclasses.replace(s.config, **changes))


def limit_steps(cfg: ObserverConfig, ts: float) -> tuple[float, float]:
    """The largest rise and fall in one sample (times the index for ``relative``), by unit."""
    steps = []
    for limit in (cfg.rise_limit, cfg.fall_limit):
        if limit is None:
            steps.append(math.inf)
        elif cfg.limit_unit == "per-sample":
            steps.append(limit)
        else:
            steps.append(limit * cfg.scale * ts if cfg.limit_unit == "scaled" else limit * ts)
    return steps[0], steps[1]


@given(sc=unit_scenarios(max_n=200))
def test_rate_limiter_semantics(sc):
    """V_n = target if the step is within [-fall, rise] (exactly), else V_{n-1} + the limit;
    target = min(raw, V_sat); V_{-1} = 0. rise and fall are L T_s (per-second), L (per-sample),
    L lambda T_s (scaled), or L T_s max(V_{n-1}, target) (relative)."""
    cfg = sc.config
    res = observe(sc.t, sc.y, cfg, sample_period=sc.ts)
    rise, fall = limit_steps(cfg, sc.ts)
    prev = 0.0
    for n, (raw, v) in enumerate(zip(res.index_raw.tolist(), res.index.tolist(), strict=True)):
        target = raw if cfg.saturation is None else min(raw, cfg.saturation)
        step = target - prev
        hi, lo = rise, fall
        if cfg.limit_unit == "relative":  # inf * 0 is NaN: neither test holds, V = target
            hi, lo = hi * max(prev, target), lo * max(prev, target)
        if step > hi:
            expected = prev + hi
        elif step < -lo:
            expected = prev - lo
        else:
            expected = target
        assert v == expected, (n, prev, target, v)
        prev = v
    if cfg.saturation is not None:
        assert np.all(res.index <= cfg.saturation)
    assert np.all(res.index >= 0.0)


def test_scaled_limits_are_per_second_limits_times_lambda():
    t, y = square(3000)
    y[1500:] = 0.0
    cfg = preset("slider").replace(scale=7.0)
    scaled = observe(t, y, cfg.replace(limit_unit="scaled"))
    per_second = observe(t, y, cfg.replace(rise_limit=12.5 * 7.0, fall_limit=0.5 * 7.0))
    assert_bits_equal(scaled.index, per_second.index, "index")
    assert scaled.index.max() < scaled.index_raw.max()  # the limits bit


def test_relative_limits_reach_any_target_in_one_over_l_r_and_decay_at_l_f():
    """Rising, the index gains L_r T_s of its target a sample (the target within 1/L_r s);
    falling to a target of 0, it loses L_f T_s of itself a sample (exp(-L_f t))."""
    t, y = square(12000)
    y[1000:] = -0.1
    cfg = preset("slider").replace(limit_unit="relative", saturation=1000.0)
    res = observe(t, y, cfg)
    ts = res.windows.sample_period
    reached = np.flatnonzero(res.index == 1000.0)
    start = int(np.argmax(res.index > 0))
    assert reached[0] - start + 1 == math.ceil(1 / (12.5 * ts))  # 40 samples: 80 ms
    quiet = np.flatnonzero(res.index_raw == 0.0)
    quiet = quiet[quiet > reached[-1]]
    v = res.index[quiet[0] - 1 : quiet[0] + 2000]
    np.testing.assert_allclose(v[1:] / v[:-1], 1 - 0.5 * ts, rtol=1e-12)


def test_no_limits_index_is_exactly_the_saturated_raw():
    t, y = square()
    # (ObserverConfig.replace ignores None, so turn the limits off with dataclasses.replace)
    cfg = dataclasses.replace(preset("slider"), rise_limit=None, fall_limit=None)
    res = observe(t, y, cfg)
    assert_bits_equal(res.index, res.index_raw, "index")
    res = observe(t, y, cfg.replace(saturation=5000.0))
    assert res.index_raw.max() == pytest.approx(12000.0)  # raw is not saturated...
    assert_bits_equal(res.index, np.minimum(res.index_raw, 5000.0), "index")  # ...the index is


def test_huge_limits_return_exactly_the_target():
    # v + (target - v) is not always target in floating point; the limiter must return target
    t, y = square()
    cfg = preset("slider").replace(rise_limit=1e300, fall_limit=1e300)
    res = observe(t, y, cfg)
    assert_bits_equal(res.index, res.index_raw, "index")


def test_rise_then_fall_limits():
    # square wave for 300 samples, then flat: raw returns to 0 once the last change is
    # older than the wide window; the index then falls by L_f T_s = 0.001 per sample
    # and lands exactly on 0 (the last step is within the limit, so it is the target).
    # The last level change is at e = 300 (+0.1 -> -0.1), counted up to n = 300 + 124;
    # from n = 425 only the equal minima 300..307 are in the window: raw = 0.
    t, y = square(12000)
    y[300:] = -0.1
    res = observe(t, y, preset("slider"))
    ts = res.windows.sample_period
    peak = int(np.argmax(res.index))
    assert peak == 424
    assert res.index[peak] == pytest.approx((peak - 27) * 12.5 * ts, rel=1e-9)
    assert np.all(res.index_raw[peak + 1 :] == 0.0)
    falling = np.diff(res.index[peak:])
    moving = falling[falling != 0]
    np.testing.assert_allclose(moving[:-1], -0.5 * ts, rtol=1e-6)
    assert -0.5 * ts <= moving[-1] < 0
    assert res.index[-1] == 0.0


def test_zero_limits():
    t, y = square()
    res = observe(t, y, preset("slider").replace(rise_limit=0.0))
    assert not res.index.any()
    res = observe(
        t, np.concatenate([y[:300], np.zeros(300)]), preset("slider").replace(fall_limit=0.0)
    )
    assert np.all(np.diff(res.index) >= 0) and res.index[-1] > 0


# -- control ratio -----------------------------------------------------------------
@pytest.mark.parametrize(
    ("v", "expected"),
    [
        (-5.0, 1.0),
        (0.0, 1.0),
        (10.0, 1.0),
        (15.0, 0.75),
        (20.0, 0.5),
        (29.0, 0.05),
        (29.9, 0.02),
        (30.0, 0.02),
        (1e9, 0.02),
    ],
)
def test_control_ratio_values(v, expected):
    # V_min = 10, V_max = 30, eta_min = 0.02: eta = max((30 - V) / 20, 0.02) on the ramp
    got = control_ratio(v, 10.0, 30.0, 0.02)
    assert isinstance(got, float)
    assert got == pytest.approx(expected, rel=1e-12)


def test_control_ratio_boundaries():
    assert control_ratio(10.0, 10.0, 30.0, 0.0) == 1.0  # V <= V_min -> 1 (inclusive)
    assert control_ratio(30.0, 10.0, 30.0, 0.0) == 0.0  # V >= V_max -> 0 (inclusive)
    assert control_ratio(30.0, 10.0, 30.0, 0.3) == 0.3  # then max with eta_min
    assert control_ratio(20.0, 10.0, 30.0, 0.7) == 0.7
    assert np.all(control_ratio(np.linspace(0, 50, 11), 10.0, 30.0, 1.0) == 1.0)
    out = control_ratio(np.array([5.0, 20.0, 40.0]), 10.0, 30.0, 0.02)
    assert isinstance(out, np.ndarray) and out.tolist() == [1.0, 0.5, 0.02]


@given(
    v=st.floats(-1e6, 1e6),
    v_min=st.floats(-1e3, 1e3),
    width=st.floats(1e-6, 1e3),
    eta_min=st.floats(0.0, 1.0),
)
def test_control_ratio_matches_formula(v, v_min, width, eta_min):
    v_max = v_min + width
    assert control_ratio(v, v_min, v_max, eta_min) == reference_control_ratio(
        v, v_min, v_max, eta_min
    )
    assert eta_min <= control_ratio(v, v_min, v_max, eta_min) <= 1.0


@given(sc=scenarios(max_n=150))
def test_eta_is_control_ratio_of_index(sc):
    cfg = sc.config
    res = observe(sc.t, sc.y, cfg, sample_period=sc.ts)
    assert_bits_equal(res.eta, control_ratio(res.index, cfg.v_min, cfg.v_max, cfg.eta_min), "eta")
    expected = [reference_control_ratio(v, cfg.v_min, cfg.v_max, cfg.eta_min) for v in res.index]
    assert_bits_equal(res.eta, expected, "eta vs formula")


# -- input checks ----------------------------------------------------------------------
def test_bad_samples_are_data_errors():
    cfg = config_for(1, 4, 1.0)
    with pytest.raises(DataError, match="not finite"):
        check_samples([0.0, 1.0, 2.0], [0.0, math.nan, 1.0])
    with pytest.raises(DataError, match="not finite"):
        observe([0.0, math.inf, 2.0], [0.0, 1.0, 2.0], cfg)
    with pytest.raises(DataError, match="sample 2"):
        observe([0.0, 1.0, 1.0, 2.0], [0.0] * 4, cfg)
    with pytest.raises(DataError):
        observe([0.0, 1.0, 0.5], [0.0] * 3, cfg)
    with pytest.raises(DataError):
        observe([0.0, 1.0], [0.0] * 3, cfg)
    obs = StreamingObserver(cfg, 1.0)
    obs.update(0.0, 1.0)
    with pytest.raises(DataError):
        obs.update(0.0, 2.0)
    with pytest.raises(DataError):
        obs.update(1.0, math.nan)
    with pytest.raises(DataError):  # the rejected sample did not advance the time
        obs.process(np.array([0.0, 2.0]), np.array([0.0, 0.0]))
    obs.process(np.array([1.0, 2.0]), np.array([0.0, 0.0]))
    with pytest.raises(DataError):
        obs.update(2.0, 0.0)


def test_input_dtypes_and_strides():
    # ints, float32 and strided views are converted to contiguous float64 first
    t = np.arange(0, 400, 2)  # int64, T_s = 2
    y = (np.arange(200) % 7 - 3).astype(np.int32)
    cfg = config_for(2, 15, 2.0)
    ref = observe(t.astype(float), y.astype(float), cfg)
    for tt, yy in [
        (t, y),
        (t.astype(np.float32), y.astype(np.float32)),
        (np.arange(0, 400, 1.0)[::2], np.repeat(y.astype(float), 2)[::2]),
    ]:
        res = observe(tt, yy, cfg)
        assert_bits_equal(res.index, ref.index, "index")
        obs = StreamingObserver(cfg, 2.0)
        assert_bits_equal(obs.process(tt, yy).index, ref.index, "stream index")


def test_short_inputs():
    cfg = config_for(2, 8, 1.0)
    res = observe(np.array([]), np.array([]), cfg, sample_period=1.0)
    assert len(res) == 0 and res.kind.dtype == np.int8
    res = observe(np.array([0.0]), np.array([3.0]), cfg, sample_period=1.0)
    assert res.index_raw.tolist() == [0.0] and res.eta.tolist() == [1.0]
    with pytest.raises(DataError):  # the median step needs two samples
        observe(np.array([0.0]), np.array([3.0]), cfg)


# -- bounded streaming memory ------------------------------------------------------
def assert_state_bounded(obs: StreamingObserver, size: int) -> None:
    """The state's bytes never change size, and its queues stay within the windows."""
    h, w = obs.windows.half_narrow, obs.windows.wide
    assert len(obs._state) == size  # private state, read on purpose: it must not grow
    head = kernel.header(obs._state)
    assert head["ring_mask"] < 2 * (2 * h + 1) and head["pair_mask"] < 2 * (w + 1)
    assert head["tail"] - head["head"] <= w
    assert head["maxt"] - head["maxh"] <= 2 * h + 1
    assert head["mint"] - head["minh"] <= 2 * h + 1


def stress_signal(n, seed=0):
    """Alternating +-1 (with h = 1 every sample is an extremum) mixed with noise and plateaus."""
    rng = np.random.default_rng(seed)
    y = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    y[n // 3 : 2 * n // 3] = rng.integers(0, 2, 2 * n // 3 - n // 3)
    y[2 * n // 3 :] += rng.normal(0, 0.1, n - 2 * n // 3)
    return y


@pytest.mark.parametrize(("h", "w"), [(1, 2), (1, 40), (3, 17), (6, 60)])
def test_streaming_memory_is_bounded(h, w):
    cfg = config_for(h, w, 1.0)
    obs = StreamingObserver(cfg, 1.0)
    n = 3000
    y = stress_signal(n, seed=h * 100 + w)
    t = np.arange(float(n))
    size = len(obs._state)
    for i in range(n):
        obs.update(t[i], y[i])
        assert_state_bounded(obs, size)
    for start in range(n, 201 * n, 20 * n):  # 10 chunks of 20 n samples
        tt = np.arange(start, start + 20 * n, dtype=float)
        obs.process(tt, np.resize(y, tt.size))
        assert_state_bounded(obs, size)
    obs.update(float(201 * n), 0.0)
    assert_state_bounded(obs, size)
    assert kernel.header(obs._state)["n"] == 201 * n + 1  # private: the state's count


# -- amplitude deadband (min_amplitude) ----------------------------------------------
def test_deadband_by_hand():
    """y = 0, 4, 1, 1.5, 1, 4, 0 at t = k s, h = 1, w = 20, lambda = 1.

    Extrema: max 4 at k = 1, min 1 at k = 2, max 1.5 at k = 3, min 1 at k = 4, max 4
    at k = 5 (k = 0 and 6 are edges). Pairs and |dy| / dt: (1, 2) 3, (2, 3) 0.5,
    (3, 4) 0.5, (4, 5) 3; the pair ending at b counts from n = b + h. So without a
    deadband raw = 0, 0, 0, 3, 3.5, 4, 7. ``min_amplitude = 1`` removes the two 0.5
    pairs: 0, 0, 0, 3, 3, 3, 6. The rule is strict: 0.5 keeps them (|dy| = 0.5 is not
    closer than 0.5), 3 removes them but keeps the 3s, the next float above 3 removes all.
    All values are exact in binary, so the comparison is exact.
    """
    y = np.array([0.0, 4.0, 1.0, 1.5, 1.0, 4.0, 0.0])
    t = np.arange(7.0)
    paper = [0.0, 0.0, 0.0, 3.0, 3.5, 4.0, 7.0]
    cut = [0.0, 0.0, 0.0, 3.0, 3.0, 3.0, 6.0]
    for min_amplitude, expected in [
        (0.0, paper),
        (0.5, paper),
        (1.0, cut),
        (3.0, cut),
        (math.nextafter(3.0, math.inf), [0.0] * 7),
    ]:
        cfg = config_for(1, 20, 1.0, scale=1.0, min_amplitude=min_amplitude)
        res = observe(t, y, cfg, sample_period=1.0)
        assert res.kind.tolist() == [0, 1, -1, 1, -1, 1, 0]  # the deadband never changes these
        assert res.index_raw.tolist() == expected, min_amplitude
        obs = StreamingObserver(cfg, 1.0)
        assert [obs.update(tk, yk)[0] for tk, yk in zip(t, y, strict=True)] == expected
        assert StreamingObserver(cfg, 1.0).process(t, y).index_raw.tolist() == expected


@given(sc=scenarios(max_n=200), extra=st.floats(0.0, 3.0), data=st.data())
def test_index_non_increasing_in_min_amplitude(sc, extra, data):
    """A larger deadband never raises the index.

    ``index_raw`` exactly: the pair terms it zeroes are non-negative, the order in which
    the kernel adds the terms does not depend on their values, and rounded addition is
    monotone. The rate limiter's branch tests round, so the index and eta are compared
    with the tolerance of :func:`test_agreement.assert_close_to_reference`.
    """
    ptp = float(np.ptp(sc.y)) if len(sc.y) else 1.0
    low = sc.config.min_amplitude
    high = data.draw(st.sampled_from([low + extra * max(ptp, 1e-12), low * 2.0, low]), label="high")
    a = observe(sc.t, sc.y, sc.config, sample_period=sc.ts)
    b = observe(sc.t, sc.y, sc.config.replace(min_amplitude=high), sample_period=sc.ts)
    np.testing.assert_array_equal(b.kind, a.kind)
    assert np.all(b.index_raw <= a.index_raw)
    atol = (
        (sc.w + len(sc.t) + 2)
        * np.finfo(np.float64).eps
        * max(float(np.max(a.index_raw, initial=0.0)), 1e-300)
    )
    assert np.all(b.index <= a.index + atol)
    assert np.all(b.eta >= a.eta - atol / (sc.config.v_max - sc.config.v_min) - 4e-16)


@given(sc=scenarios(max_n=200), factor=st.floats(0.0, 10.0))
def test_deadband_above_peak_to_peak_gives_zero(sc, factor):
    """No two samples differ by more than the peak-to-peak value (and rounding keeps that
    order), so a deadband above it silences every pair: index 0, eta 1, throughout."""
    ptp = float(np.ptp(sc.y)) if len(sc.y) else 0.0
    m = math.nextafter(ptp, math.inf) * (1.0 + factor)
    cfg = sc.config.replace(min_amplitude=m)
    res = observe(sc.t, sc.y, cfg, sample_period=sc.ts)
    assert_bits_equal(res.index_raw, np.zeros(len(sc.t)), "index_raw")
    assert_bits_equal(res.index, np.zeros(len(sc.t)), "index")
    assert np.all(res.eta == 1.0)
    obs = StreamingObserver(cfg, sc.ts)
    assert all(obs.update(tk, yk) == (0.0, 0.0, 1.0) for tk, yk in zip(sc.t, sc.y, strict=True))
