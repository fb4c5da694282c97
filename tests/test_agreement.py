"""Property tests: every implementation path agrees with the others and with the reference.

Paths: whole-array :func:`vibtool.observe`, :meth:`StreamingObserver.process` over
random chunks (empty chunks and chunks of one included), one-sample-at-a-time
:meth:`StreamingObserver.update`, and random mixes of the two streaming calls.
The implementation claims these are *bit-identical*, so they are compared bit
for bit; the brute-force reference (``tests/reference.py``) is compared with a
tolerance justified in :func:`assert_close_to_reference`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st
from reference import reference_extrema, reference_observer

from vibtool import ConfigError, ObserverConfig, StreamingObserver, observe
from vibtool.observer import kernel
from vibtool.observer.windows import window_sizes

EPS = float(np.finfo(np.float64).eps)  # 2 u, u = 2**-53 the unit roundoff
TINY = 1e-300  # absolute floor: below ~2**-1022 rounding errors are absolute, not relative


# -- building blocks -------------------------------------------------------------
def config_for(h, w, ts, **kw) -> ObserverConfig:
    """A config whose windows are exactly ``h`` and ``w`` samples at ``T_s = ts``.

    ``T_n = (2h - 0.8) T_s`` gives ``T_n / (2 T_s) = h - 0.4`` (rounds to ``h``) and
    ``T_w = (w + 0.3) T_s`` rounds to ``w``; ``w >= 2h - 1`` keeps ``T_w > T_n``.
    """
    cfg = ObserverConfig(wide_window=(w + 0.3) * ts, narrow_window=(2 * h - 0.8) * ts, **kw)
    win = window_sizes(cfg.wide_window, cfg.narrow_window, ts)
    assert (win.half_narrow, win.wide) == (h, w)
    return cfg


def decided_from_kind(kind: np.ndarray, h: int) -> np.ndarray:
    """Streaming ``kind`` (sample ``n - h`` decided at ``n``) from observe's per-sample kind."""
    out = np.zeros(kind.shape[0], dtype=np.int8)
    out[h:] = kind[: max(kind.shape[0] - h, 0)]
    return out


def assert_bits_equal(actual, expected, what: str) -> None:
    """Exact equality of float64 arrays, bit for bit (so 0.0 and -0.0 differ)."""
    a = np.ascontiguousarray(actual, dtype=np.float64)
    b = np.ascontiguousarray(expected, dtype=np.float64)
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    diff = np.flatnonzero(a.view(np.uint64) != b.view(np.uint64))
    if diff.size:
        i = int(diff[0])
        raise AssertionError(
            f"{what}: {diff.size} of {a.size} samples differ; first at {i}: {a[i]!r} != {b[i]!r}"
        )


# -- strategies -----------------------------------------------------------------
FAMILIES = ("gauss", "sine", "chirp", "levels", "runs", "constant", "alternating", "floats")


@st.composite
def signals(draw, n: int) -> np.ndarray:
    family = draw(st.sampled_from(FAMILIES))
    amp = draw(st.sampled_from([1.0, 1e-3, 250.0]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    k = np.arange(n, dtype=np.float64)
    if family == "gauss":
        y = amp * rng.standard_normal(n)
    elif family == "sine":  # f in cycles per sample, plus noise
        f = draw(st.floats(0.005, 0.45))
        noise = draw(st.sampled_from([0.0, 0.01, 0.3]))
        y = amp * (np.sin(2 * np.pi * f * k + rng.uniform(0, 6.3)) + noise * rng.standard_normal(n))
    elif family == "chirp":
        f0, f1 = draw(st.floats(0.002, 0.2)), draw(st.floats(0.05, 0.45))
        y = amp * np.sin(2 * np.pi * (f0 * k + (f1 - f0) * k**2 / (2 * max(n, 1))))
    elif family == "levels":  # integers with few levels: ties everywhere
        y = amp * rng.integers(0, draw(st.integers(1, 4)), n).astype(np.float64)
    elif family == "runs":  # long flat runs (plateaus of any length, incl. 1)
        runs = draw(
            st.lists(st.tuples(st.integers(-2, 2), st.integers(1, 25)), min_size=1, max_size=40)
        )
        y = np.repeat([float(v) for v, _ in runs], [r for _, r in runs])
        y = amp * np.resize(y, n)
    elif family == "constant":
        y = np.full(n, draw(st.sampled_from([0.0, -0.0, 1.0, -3.5])) * amp)
    elif family == "alternating":  # with h = 1 every sample is an extremum
        y = amp * np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    else:  # arbitrary floats: signed zeros, subnormals, repeated values
        y = np.array(
            draw(
                st.lists(
                    st.one_of(
                        st.floats(-1e3, 1e3, allow_subnormal=True),
                        st.sampled_from([0.0, -0.0, 1.0, 5e-324]),
                    ),
                    min_size=n,
                    max_size=n,
                )
            ),
            dtype=np.float64,
        )
    return np.asarray(y, dtype=np.float64)


@st.composite
def times(draw, n: int, ts: float) -> np.ndarray:
    t0 = draw(st.sampled_from([0.0, 3.25, -100.0]))
    if draw(st.booleans()):
        t = t0 + np.arange(n) * ts
    else:  # irregular, still strictly increasing
        rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
        t = t0 + np.cumsum(ts * rng.uniform(0.3, 1.7, n))
    assert np.all(np.diff(t) > 0)
    return t


@dataclass
class Scenario:
    t: np.ndarray
    y: np.ndarray
    h: int
    w: int
    ts: float
    config: ObserverConfig


def draw_deadband(draw, y: np.ndarray, amp_scale: float):
    """An amplitude deadband for ``y``: off, a fraction of its size, or exactly a gap in it.

    Exact differences ``|y_i - y_j|`` of the signal's own values are drawn often, since
    a pair with ``|dy|`` equal to ``min_amplitude`` is the boundary of the strict rule
    (it still counts) and is common with the plateau and level families.
    """
    kind = draw(st.sampled_from(["off", "off", "fraction", "gap"]))
    if kind == "off":
        return 0.0
    if kind == "fraction" or y.size < 2:
        # mostly small (some pairs cut, some not), sometimes beyond the whole signal
        return draw(st.floats(0.0, 0.3) | st.floats(0.0, 2.5)) * amp_scale
    i = draw(st.integers(0, y.size - 1))
    j = draw(st.integers(0, y.size - 1))
    return abs(float(y[i]) - float(y[j]))


@st.composite
def scenarios(draw, max_n: int = 250, deadband: bool | None = None) -> Scenario:
    """Random signals, times and configs; ``deadband`` True forces ``min_amplitude > 0``,
    False forces 0 (the paper's observer), None draws either."""
    h = draw(st.integers(1, 6))
    w = draw(st.integers(max(2 * h - 1, h + 1), 60))
    ts = draw(st.sampled_from([1.0, 0.002, 0.01, 0.37]))
    n = draw(st.integers(0, max_n))
    y = draw(signals(n))
    t = draw(times(n, ts))
    scale = draw(st.sampled_from([20.0, 1.0, 0.37]))
    # a typical index magnitude, so that limits and thresholds actually bite
    mag = scale * max(float(np.max(np.abs(y))) if n else 1.0, 1e-6) / ts
    sat = draw(st.none() | st.floats(0.01, 30.0).map(lambda f: f * mag))
    rise = draw(st.none() | st.just(0.0) | st.floats(0.0, 3.0).map(lambda f: f * mag / ts))
    fall = draw(st.none() | st.just(0.0) | st.floats(0.0, 3.0).map(lambda f: f * mag / ts))
    v_min = draw(st.floats(0.0, 8.0)) * mag
    v_max = v_min + draw(st.floats(1e-3, 8.0)) * mag
    eta_min = draw(st.floats(0.0, 1.0))
    ptp = float(np.ptp(y)) if n else 0.0
    if deadband is False:
        min_amplitude = 0.0
    else:
        min_amplitude = draw_deadband(draw, y, max(ptp, 1e-12))
        if deadband and not min_amplitude > 0.0:
            min_amplitude = draw(st.floats(1e-6, 2.5)) * max(ptp, 1e-12)
    cfg = config_for(
        h,
        w,
        ts,
        scale=scale,
        saturation=sat,
        rise_limit=rise,
        fall_limit=fall,
        v_min=v_min,
        v_max=v_max,
        eta_min=eta_min,
        min_amplitude=min_amplitude,
    )
    return Scenario(t, y, h, w, ts, cfg)


# -- the streaming paths -----------------------------------------------------------
def run_chunked(sc: Scenario, cuts: list[int]):
    obs = StreamingObserver(sc.config, sc.ts)
    bounds = [0, *sorted(cuts), len(sc.t)]
    parts = [obs.process(sc.t[a:b], sc.y[a:b]) for a, b in zip(bounds, bounds[1:], strict=False)]
    return tuple(
        np.concatenate([getattr(p, f) for p in parts])
        for f in ("index_raw", "index", "eta", "kind")
    )


def run_updates(sc: Scenario, obs: StreamingObserver | None = None, start=0, stop=None):
    obs = obs or StreamingObserver(sc.config, sc.ts)
    stop = len(sc.t) if stop is None else stop
    raw, index, eta, kind = [], [], [], []
    for i in range(start, stop):
        r, v, e = obs.update(sc.t[i], sc.y[i])
        raw.append(r)
        index.append(v)
        eta.append(e)
        kind.append(obs.last_kind)
    return (
        np.array(raw, dtype=np.float64),
        np.array(index, dtype=np.float64),
        np.array(eta, dtype=np.float64),
        np.array(kind, dtype=np.int8),
    )


def run_mixed(sc: Scenario, ops: list[tuple[str, int]]):
    obs = StreamingObserver(sc.config, sc.ts)
    n = len(sc.t)
    pos = 0
    pieces = []
    for mode, size in [*ops, ("p", n), ("u", n)]:
        stop = min(pos + size, n)
        if mode == "u":
            pieces.append(run_updates(sc, obs, pos, stop))
        else:
            c = obs.process(sc.t[pos:stop], sc.y[pos:stop])
            pieces.append((c.index_raw, c.index, c.eta, c.kind))
        pos = stop
    assert kernel.header(obs._state)["n"] == n  # private: the count is the state's
    return tuple(np.concatenate([p[i] for p in pieces]) for i in range(4))


def assert_same_path(name, got, res, h):
    raw, index, eta, kind = got
    assert_bits_equal(raw, res.index_raw, f"{name} index_raw")
    assert_bits_equal(index, res.index, f"{name} index")
    assert_bits_equal(eta, res.eta, f"{name} eta")
    np.testing.assert_array_equal(kind, decided_from_kind(res.kind, h), err_msg=f"{name} kind")


def describe(res) -> None:
    """Label the example for ``--hypothesis-show-statistics`` (is each branch exercised?)."""
    cfg = res.config
    event(f"N {'>= 100' if len(res) >= 100 else '< 100'}")
    target = res.index_raw if cfg.saturation is None else np.minimum(res.index_raw, cfg.saturation)
    if cfg.saturation is not None and np.any(res.index_raw > cfg.saturation):
        event("saturation bites")
    if np.any(res.index != target):
        event("rate limiter bites")
    if np.any((res.eta > cfg.eta_min) & (res.eta < 1.0)):
        event("eta on the ramp")
    if np.any(res.index_raw > 0):
        event("raw index > 0")
    if cfg.min_amplitude > 0:
        event("deadband on")


# -- tests ------------------------------------------------------------------------
@given(sc=scenarios(), data=st.data())
def test_all_paths_bit_identical(sc, data):
    n = len(sc.t)
    # chunk boundaries anywhere, repeated ones giving empty chunks
    cuts = data.draw(st.lists(st.integers(0, n), max_size=15), label="cuts")
    # (mode, size) runs of update ("u") or process ("p") calls; the rest goes to process
    ops = data.draw(
        st.lists(st.tuples(st.sampled_from("up"), st.integers(0, 40)), max_size=20), label="ops"
    )
    res = observe(sc.t, sc.y, sc.config, sample_period=sc.ts)
    assert (res.windows.half_narrow, res.windows.wide) == (sc.h, sc.w)
    assert_same_path("chunked process", run_chunked(sc, cuts), res, sc.h)
    assert_same_path("update", run_updates(sc), res, sc.h)
    assert_same_path("mixed update/process", run_mixed(sc, ops), res, sc.h)


@given(sc=scenarios(max_n=120), size=st.integers(1, 3))
def test_small_chunks_bit_identical(sc, size):
    """Chunks of 1-3 samples (and every chunk boundary in between) through the kernel."""
    res = observe(sc.t, sc.y, sc.config, sample_period=sc.ts)
    cuts = list(range(0, len(sc.t), size))
    assert_same_path("small chunks", run_chunked(sc, cuts), res, sc.h)


def assert_close_to_reference(res, sc: Scenario) -> None:
    """Compare ``observe`` with the brute-force reference.

    Tolerances, with ``u = eps / 2`` the unit roundoff:

    * kinds: exact (only comparisons of identical values).
    * raw: each term ``|y_b - y_a| / (t_b - t_a)`` is computed by the same three
      operations in both, so the terms are identical. The implementation adds the
      ``m <= w`` non-negative terms in its own order (nothing is subtracted, no
      cancellation), so its sum has relative error <= (m - 1) u / (1 - (m - 1) u);
      the reference's ``math.fsum`` is correctly rounded; both then multiply by
      ``scale`` (one rounding each). Relative difference <= (m + 1) u ~ 4e-15 for
      w <= 60: ``rtol = 1e-9`` is ample. Zero is exact in both (no pairs, or all
      terms zero), so no absolute slack is needed except ``TINY`` for gradual
      underflow, where rounding errors are absolute (<= 2**-1075 per operation).
    * index: within the limits both return the target (raw's relative error);
      when limited both add the same step ``L * T_s`` to their previous value, so an
      earlier difference is carried, not amplified, plus at most one rounding
      (<= u |V|) per sample per path; near a branch boundary the two may take
      different branches, but then ``step ~ limit`` and both results are within the
      target's error. Since ``0 <= V <= max(raw)``, the absolute difference is at
      most ``(w + N + 2) eps max(raw)``: that is the atol (a decayed index can be
      far smaller than that carried error, so rtol alone would not be honest).
    * eta: the ramp has slope ``1 / (v_max - v_min)``, so the index's atol divided
      by it, plus a few eps for the ramp's own roundings.
    """
    cfg = sc.config
    raw, index, eta = reference_observer(
        sc.t,
        sc.y,
        sc.h,
        sc.w,
        cfg.scale,
        cfg.saturation,
        cfg.rise_limit,
        cfg.fall_limit,
        sc.ts,
        cfg.v_min,
        cfg.v_max,
        cfg.eta_min,
        cfg.min_amplitude,
    )
    np.testing.assert_array_equal(res.kind, reference_extrema(sc.y, sc.h), err_msg="kind")
    np.testing.assert_allclose(res.index_raw, raw, rtol=1e-9, atol=TINY, err_msg="index_raw")
    n = len(sc.t)
    atol_v = (sc.w + n + 2) * EPS * max(max(raw, default=0.0), TINY)
    np.testing.assert_allclose(res.index, index, rtol=1e-9, atol=atol_v, err_msg="index")
    atol_eta = atol_v / (cfg.v_max - cfg.v_min) + 4 * EPS
    np.testing.assert_allclose(res.eta, eta, rtol=1e-9, atol=atol_eta, err_msg="eta")


@given(sc=scenarios())
def test_observe_matches_reference(sc):
    res = observe(sc.t, sc.y, sc.config, sample_period=sc.ts)
    describe(res)
    assert_close_to_reference(res, sc)


@given(sc=scenarios(max_n=150))
def test_default_sample_period_matches_reference(sc):
    """Without ``sample_period`` observe uses the median step; check the windows follow."""
    if len(sc.t) < 2:
        return
    ts = float(np.median(np.diff(sc.t)))
    hertz = round(1 / ts)  # the documented snap of float noise to 1/f, f whole hertz
    if hertz >= 1 and abs(1 / ts - hertz) <= 1e-9 * hertz:
        ts = 1 / hertz
    cfg = sc.config
    try:
        win = window_sizes(cfg.wide_window, cfg.narrow_window, ts)
    except ConfigError:  # the median step of irregular times can make h < 1 or w <= h
        with pytest.raises(ConfigError):
            observe(sc.t, sc.y, cfg)
        return
    res = observe(sc.t, sc.y, cfg)
    assert res.windows == win
    sc2 = Scenario(sc.t, sc.y, win.half_narrow, win.wide, ts, cfg)
    assert_close_to_reference(res, sc2)


# -- the amplitude deadband (min_amplitude) --------------------------------------------
@given(sc=scenarios(deadband=True), data=st.data())
def test_deadband_all_paths_bit_identical_and_match_reference(sc, data):
    """With ``min_amplitude > 0`` every path still agrees bit for bit, and with the reference."""
    n = len(sc.t)
    cuts = data.draw(st.lists(st.integers(0, n), max_size=15), label="cuts")
    ops = data.draw(
        st.lists(st.tuples(st.sampled_from("up"), st.integers(0, 40)), max_size=20), label="ops"
    )
    res = observe(sc.t, sc.y, sc.config, sample_period=sc.ts)
    describe(res)
    assert sc.config.min_amplitude > 0
    off = observe(sc.t, sc.y, sc.config.replace(min_amplitude=0.0), sample_period=sc.ts)
    if np.any(res.index_raw < off.index_raw):
        event("deadband lowers the index")
    if np.any((res.index_raw > 0) & (res.index_raw < off.index_raw)):
        event("deadband lowers the index, not to 0")
    assert_same_path("chunked process", run_chunked(sc, cuts), res, sc.h)
    assert_same_path("update", run_updates(sc), res, sc.h)
    assert_same_path("mixed update/process", run_mixed(sc, ops), res, sc.h)
    assert_close_to_reference(res, sc)


def consecutive_gaps(res) -> np.ndarray:
    """``|dy|`` of every pair of consecutive extrema (whether or not a wide window holds both)."""
    return np.abs(np.diff(res.value[res.extrema_indices()]))


@given(sc=scenarios(deadband=False))
def test_deadband_up_to_the_smallest_gap_changes_nothing(sc):
    """``min_amplitude = 0`` is the paper's observer, and so is any deadband up to and
    including the smallest non-zero gap between consecutive extrema: the rule is strict
    (a pair with ``|dy| == min_amplitude`` counts) and a zero gap already adds exactly 0."""
    res = observe(sc.t, sc.y, sc.config, sample_period=sc.ts)
    assert sc.config.min_amplitude == 0.0
    gaps = consecutive_gaps(res)
    smallest = float(gaps[gaps > 0].min()) if np.any(gaps > 0) else 1.0
    cfg = sc.config.replace(min_amplitude=smallest)
    same = observe(sc.t, sc.y, cfg, sample_period=sc.ts)
    for name in ("index_raw", "index", "eta"):
        assert_bits_equal(
            getattr(same, name), getattr(res, name), f"min_amplitude={smallest!r} {name}"
        )
    np.testing.assert_array_equal(same.kind, res.kind)
