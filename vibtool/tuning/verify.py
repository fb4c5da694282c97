"""A tuning judged as it will run: one observer pass over a whole log, read on its segments.

The pass includes the rate limiter and saturation, so a calm segment that follows
a burst starts with the burst still in its window, as it will on the robot. A
**calm** segment must keep ``eta = 1``, except for a span of ``eta < 1`` already
open when it began that closes within the grace ``T_w + recovery``
(:func:`grace_period`); a **vibrating** segment must have ``eta < 1`` for most of it
(:data:`MOST_OF_VIBRATION`). ``tune --from`` judges every tuning it writes this
way, and ``analyze --calm/--vibrating`` a tuning on another recording.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import number
from ..observer.config import ObserverConfig
from ..observer.offline import observe
from ..observer.timeline import ObserverResult
from ..series.segments import Segment
from .search import LabelledLog, labelled_log

#: A vibrating segment is caught when eta < 1 for at least this share of it.
MOST_OF_VIBRATION = 0.5


@dataclass(frozen=True)
class SegmentCheck:
    """One segment as the pass saw it.

    ``alarm_s`` (calm): seconds of ``eta < 1`` not excused as recovery from what came
    before; ``delay_s`` (vibrating): seconds from its start to the first ``eta < 1``
    (None: never; None for calm ones).
    """

    segment: Segment
    below_s: float
    share_below: float
    alarm_s: float
    delay_s: float | None
    peak_index: float

    @property
    def passed(self) -> bool:
        """Calm: no alarm. Vibrating: ``eta < 1`` for most of it."""
        if self.segment.kind == "calm":
            return self.alarm_s == 0.0
        return self.share_below >= MOST_OF_VIBRATION


@dataclass(frozen=True)
class Verification:
    """A tuning's one pass over a log, read on the log's segments.

    ``worst_recovery_s`` is the longest time from the raw index falling to ``V_min``
    to ``eta`` back at 1 (nan when no span of ``eta < 1`` ended);
    ``calm_index``, ``vibrating_index`` the raw index on the settled calm and the
    vibrating samples.
    """

    segments: tuple[SegmentCheck, ...]
    grace_s: float
    worst_recovery_s: float
    calm_index: np.ndarray
    vibrating_index: np.ndarray

    def _of(self, kind: str) -> list[SegmentCheck]:
        return [c for c in self.segments if c.segment.kind == kind]

    @property
    def calm_alarm_s(self) -> float:
        """Seconds of calm segments with ``eta < 1`` beyond the grace (false alarms)."""
        return sum(c.alarm_s for c in self._of("calm"))

    @property
    def calm_peak_index(self) -> float:
        """Largest index on the calm segments."""
        return max((c.peak_index for c in self._of("calm")), default=math.nan)

    @property
    def delays_s(self) -> tuple[float | None, ...]:
        """Per vibrating segment, its detection delay (None: never)."""
        return tuple(c.delay_s for c in self._of("vibrating"))

    @property
    def passed(self) -> bool:
        """Every segment passed: no calm alarm, every vibration caught."""
        return all(c.passed for c in self.segments)

    def problem(self) -> str | None:
        """Why the tuning fails on these segments, in words; None when it passes."""
        alarms = [c for c in self._of("calm") if not c.passed]
        missed = [c for c in self._of("vibrating") if not c.passed]
        said = []
        if alarms:
            said.append(
                "eta < 1 on calm "
                + ", ".join(f"{c.segment.label} for {number(c.alarm_s, 3)} s" for c in alarms)
                + f" (beyond the {number(self.grace_s, 3)} s a calm segment may take to "
                "recover from what came before)"
            )
        if missed:
            said.append(
                "eta < 1 for under "
                f"{MOST_OF_VIBRATION:.0%} of vibrating "
                + ", ".join(f"{c.segment.label} ({c.share_below:.0%})" for c in missed)
            )
        return "; ".join(said) if said else None


def recovery_bound(config: ObserverConfig) -> float:
    """Longest time (s) the index can take to fall to ``V_min`` once the raw index is there.

    ``(V_sat - V_min) / L_f``; 0 without a fall limit, inf without a saturation.
    """
    if config.fall_limit is None:
        return 0.0
    if config.saturation is None:
        return math.inf
    return max(config.saturation - config.v_min, 0.0) / config.fall_limit


def grace_period(config: ObserverConfig) -> float:
    """How long after its start a calm segment may still be recovering: ``T_w`` + recovery.

    The wide window remembers a burst's extrema for ``T_w`` after it; then the index
    needs up to :func:`recovery_bound` to fall (unbounded: ``T_w`` alone).
    """
    bound = recovery_bound(config)
    return config.wide_window + (bound if math.isfinite(bound) else 0.0)


def _first(since: np.ndarray, hit: np.ndarray) -> float | None:
    k = np.flatnonzero(hit)
    return float(since[k[0]]) if k.size else None


def _check(log: LabelledLog, run: ObserverResult, seg: Segment, grace: float) -> SegmentCheck:
    ts = log.sample_period
    inside = log.mask(seg)
    t = log.time[inside] - log.time[0] - seg.start
    below = run.eta[inside] < 1.0
    peak = float(run.index[inside].max()) if inside.any() else math.nan
    share = float(below.mean()) if below.size else 0.0
    if seg.kind == "vibrating":
        return SegmentCheck(
            seg, below.sum() * ts, share, 0.0, _first(np.maximum(t, 0), below), peak
        )
    excused = np.zeros_like(below)
    if below.size and below[0]:
        # a span open when the segment began: excused if it closes within the grace
        closes = np.flatnonzero(~below)
        end = int(closes[0]) if closes.size else below.size
        if end == below.size or t[end] <= grace:
            excused[:end] = True
    alarm = float(np.count_nonzero(below & ~excused)) * ts
    return SegmentCheck(seg, below.sum() * ts, share, alarm, None, peak)


def check_run(run: ObserverResult, segments: Sequence[Segment]) -> Verification:
    """Read one observer pass over a whole log on labelled segments (s from its first sample)."""
    log = labelled_log(run.time, run.value, segments, run.sample_period)
    grace = grace_period(run.config)
    checks = tuple(_check(log, run, seg, grace) for seg in segments)
    return Verification(
        checks,
        grace,
        run.summary().worst_recovery_s,
        run.index_raw[log.settled_calm(run.config.wide_window)],
        run.index_raw[log.vibrating],
    )


def verify(config: ObserverConfig, log: LabelledLog) -> Verification:
    """Run ``config`` once over the whole log and read it on the log's segments."""
    run = observe(log.time, log.value, config, sample_period=log.sample_period)
    return check_run(run, log.segments)
