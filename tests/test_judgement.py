"""The one judgement of a tuning on labelled segments (docs/tuning.md), by hand and end to end."""

from __future__ import annotations

import numpy as np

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
