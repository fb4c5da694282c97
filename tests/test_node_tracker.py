"""The node's per-signal core without ROS: one output per input, bad data skipped, parameters.

The reference is :func:`vibtool.observe` over the samples that were kept, an independent
path (the whole-array run) from the message-at-a-time one under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vibtool import observe, preset
from vibtool.node.tracker import (
    ERROR,
    LIVE_FIELDS,
    OK,
    WARN,
    SignalTracker,
    assess,
    refusal,
    set_live,
)

CONFIG = preset("slider").replace(rise_limit=2000.0, fall_limit=2000.0)
START = 1_750_000_000_000_000_000
STEP = 2_000_000  # 500 Hz


def vibration(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    return 0.012 * (k / n) * np.sin(2 * np.pi * 10 * k * 0.002) + rng.normal(0, 1e-4, n)


# what may happen to a sample: nothing, or one of the kinds of bad data
FAULTS = st.sampled_from(["ok"] * 12 + ["nan", "inf", "missing", "repeat", "back"])


@given(
    faults=st.lists(FAULTS, min_size=300, max_size=420),
    rate=st.sampled_from([None, 500.0]),
    seed=st.integers(0, 2**16),
)
def test_kept_samples_are_observed_as_offline(faults: list[str], rate: float | None, seed: int):
    """Every input gives one output, in order; a skipped one repeats the output before it;
    the kept ones are what the whole-array observer gives for the kept samples."""
    y = vibration(len(faults), seed)
    tracker = SignalTracker(CONFIG, rate)
    outs, kept_t, kept_y, skipped = [], [], [], []
    for k, fault in enumerate(faults):
        stamp = START + STEP * k
        value: float | None = float(y[k])
        if fault == "nan":
            value = math.nan
        elif fault == "inf":
            value = -math.inf
        elif fault == "missing":
            value = None
        elif fault == "repeat" and kept_t:
            stamp = START + kept_t[-1]
        elif fault == "back" and kept_t:
            stamp = START + kept_t[-1] - STEP
        bad = fault != "ok" and (fault not in ("repeat", "back") or bool(kept_t))
        if bad:
            skipped.append(k)
        else:
            kept_t.append(stamp - START)
            kept_y.append(float(y[k]))
        outs += tracker.push(stamp, value)
    if len(kept_t) < tracker.warmup and rate is None:
        assert outs == []  # still measuring T_s: nothing yet, and nothing lost
        return
    assert len(outs) == len(faults)  # one per input
    assert [not o.kept for o in outs] == [k in skipped for k in range(len(faults))]
    for k in skipped:
        before = outs[k - 1] if k else None
        assert outs[k].eta == (before.eta if before else 1.0)
        assert outs[k].index == (before.index if before else 0.0)
    origin = kept_t[0]
    t = (np.array(kept_t) - origin) / 10**9
    ts = None if rate is None else 1.0 / rate
    whole = observe(t, np.array(kept_y), CONFIG, sample_period=ts)
    got = [o for o in outs if o.kept]
    np.testing.assert_array_equal([o.eta for o in got], whole.eta)
    np.testing.assert_array_equal([o.index for o in got], whole.index)
    np.testing.assert_array_equal([o.index_raw for o in got], whole.index_raw)
    assert sum(tracker.tally.skipped.values()) == len(skipped)


def test_warm_up_outputs_come_together_once_t_s_is_known():
    tracker = SignalTracker(CONFIG, warmup=10)
    outs = [tracker.push(START + STEP * k, 0.0) for k in range(12)]
    assert [len(o) for o in outs] == [0] * 9 + [10, 1, 1]
    assert tracker.sample_period == 0.002


def test_gaps_are_counted_and_used():
    tracker = SignalTracker(CONFIG, rate=500.0)
    for k in (0, 1, 2, 10, 11, 13):
        assert len(tracker.push(START + STEP * k, 0.0)) == 1
    assert tracker.tally.gaps == 2 and tracker.tally.bad == 2


def test_ratio_changes_apply_from_the_next_sample_and_are_checked():
    trackers = [SignalTracker(CONFIG, rate=500.0), SignalTracker(CONFIG, rate=500.0)]
    assert set_live(trackers, [("v_min", 1.0), ("v_max", 2.0)]) is None
    assert all((t.config.v_min, t.config.v_max) == (1.0, 2.0) for t in trackers)
    why = set_live(trackers, [("v_max", 3.0), ("v_min", 5.0)])
    assert why is not None and "v_min (5.0) must be smaller than v_max (3.0)" in why
    assert all((t.config.v_min, t.config.v_max) == (1.0, 2.0) for t in trackers)  # unchanged
    assert (
        set_live(trackers, [("eta_min", "low")]) == "eta_min must be a number, was the string 'low'"
    )
    assert set_live(trackers, [("eta_min", 2.0)]) == "eta_min must be between 0 and 1, was 2.0"
    assert set_live(trackers, [("v_min", None)]) == "v_min must be a number, was NoneType None"
    assert trackers[0].config.eta_min == CONFIG.eta_min


@pytest.mark.parametrize("name", [f for f in CONFIG.to_dict() if f not in LIVE_FIELDS])
def test_other_fields_are_refused_with_the_reason(name: str):
    why = refusal(name)
    assert why is not None and f"--{name.replace('_', '-')}" in why
    assert set_live([SignalTracker(CONFIG, rate=500.0)], [(name, 1.0)]) == why


def test_health_levels():
    tracker = SignalTracker(CONFIG, rate=500.0)

    def level(**kw: float | None) -> int:
        args = {"age_s": 0.0, "stale_after": 0.1, "skipped_before": 0}
        return assess(tracker, "/wrench", **{**args, **kw}).level  # type: ignore[arg-type]

    assert level(age_s=None) == WARN  # nothing yet
    tracker.push(START, 0.0)
    assert level() == OK
    assert level(age_s=0.2) == ERROR
    tracker.push(START, 0.0)  # the same time: skipped
    assert level() == ERROR
    assert level(skipped_before=1) == OK
    assert (
        set_live([tracker], [("v_min", -2.0), ("v_max", -1.0)]) is None
    )  # any index is above V_max: eta falls
    tracker.push(START + STEP, 0.0)
    assert tracker.last.eta < 1.0
    assert level(skipped_before=1) == WARN
