"""The one judgement of a tuning on labelled segments (docs/tuning.md), by hand and end to end."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from vibtool.series.segments import Segment
from vibtool.tuning.verify import Verification, judge, verification_lines

#: t = 0, 0.5, ..., 4.5; calm 0-2 s (samples 0-4), vibrating 2.5-4.5 s (samples 5-9).
T = np.arange(10) * 0.5
SEGMENTS = (Segment(0.0, 2.0, "calm"), Segment(2.5, 4.5, "vibrating"))


def test_a_hand_made_alarm():
    alarm = np.array([0, 1, 1, 0, 1, 0, 0, 1, 1, 0], dtype=bool)
    calm, vib = judge(T + 7.0, alarm, SEGMENTS, 0.5).segments  # counted from the first sample
    assert (calm.seconds, calm.below_s, calm.alarm_s, calm.false_alarms) == (2.5, 1.5, 1.5, 2)
    assert calm.share_below == 3 / 5 and not calm.passed
    assert vib.delay_s == 1.0 and vib.share_below == 2 / 5
    assert not vib.passed  # on for under half of it: an alarm that would not stop it


def test_a_calm_segment_may_recover_within_the_grace():
    alarm = np.array([1, 1, 0, 0, 0, 1, 1, 1, 1, 1], dtype=bool)
    j = judge(T, alarm, SEGMENTS, 0.5, grace=1.0)
    calm, vib = j.segments
    assert calm.below_s == 1.0 and calm.alarm_s == 0.0 and calm.false_alarms == 0
    assert vib.delay_s == 0.0 and vib.passed and j.passed
    assert j.fractions() == (1.0, 0.0) and j.detected == (1, 1)
    # without the grace the span open at its start is a false alarm
    assert judge(T, alarm, SEGMENTS, 0.5).segments[0].false_alarms == 1


def test_a_delay_on_the_segments_start_is_zero_not_rounding_noise():
    t = np.arange(100) * 0.1  # 0.30000000000000004 and its kind
    seg = Segment(0.3, 0.9, "vibrating")
    (check,) = judge(t, t >= 0.29, (seg,), 0.1).segments
    assert check.delay_s == 0.0
    j = judge(t, t > 0, (seg,), 0.1)
    said = "\n".join(verification_lines(Verification(j.segments, j.grace_s)))
    assert "from 0 s after its start" in said


def _calm_line(alarm: list[int], grace: float) -> str:
    j = judge(T, np.array(alarm, dtype=bool), SEGMENTS, 0.5, grace=grace)
    return verification_lines(Verification(j.segments, j.grace_s))[1].strip()


def test_a_calm_line_says_what_its_eta_below_1_was():
    """Its words follow its figures: none, all excused, all false, or some of each."""
    assert _calm_line([0] * 10, 1.0).startswith("calm 0:2: eta = 1 throughout (no false alarm)")
    excused = "eta < 1 for 1 s, all within the grace after a burst (no false alarm)"
    assert excused in _calm_line([1, 1, 0, 0, 0, 0, 0, 0, 0, 0], 1.0)
    assert "eta < 1 for 1 s, all of it a false alarm (1 alarm)" in _calm_line(
        [0, 1, 1] + [0] * 7, 1.0
    )
    both = "eta < 1 for 1.5 s: 0.5 s a false alarm (1 alarm), 1 s within the grace after a burst"
    assert both in _calm_line([1, 1, 0, 1, 0, 0, 0, 0, 0, 0], 1.0)


@given(
    st.lists(st.booleans(), min_size=10, max_size=60),
    st.floats(0.0, 3.0),
    st.integers(0, 9),
    st.integers(10, 59),
)
def test_the_figures_count_samples(on: list[bool], grace: float, lo: int, hi: int) -> None:
    alarm = np.array(on)
    t = np.arange(alarm.size) * 0.1
    hi = min(hi, alarm.size - 1)
    seg = Segment(lo * 0.1, hi * 0.1, "calm")
    inside = alarm[lo : hi + 1]
    (c,) = judge(t, alarm, (seg,), 0.1, grace=grace).segments
    assert c.below_s == np.count_nonzero(inside) * 0.1 and c.seconds == inside.size * 0.1
    assert 0 <= c.alarm_s <= c.below_s
    edges = np.count_nonzero(np.diff(np.concatenate(([0], inside.astype(int)))) == 1)
    assert c.false_alarms == (edges - 1 if c.alarm_s < c.below_s else edges)
    if not inside[0]:  # nothing to recover from: every alarm sample is a false alarm
        assert c.alarm_s == c.below_s
    (v,) = judge(t, alarm, (Segment(seg.start, seg.end, "vibrating"),), 0.1).segments
    first = np.flatnonzero(inside)
    assert v.delay_s == (round(first[0] * 0.1, 9) if first.size else None)
    assert v.passed == (inside.mean() >= 0.5)
