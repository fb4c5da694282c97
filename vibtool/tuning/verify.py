"""How a tuning is judged: :func:`judge`, the one judgement of ``tune``, ``compare`` and
``analyze`` on segments (docs/tuning.md)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import number
from ..observer.config import ObserverConfig
from ..observer.offline import observe
from ..observer.timeline import ObserverResult
from ..series.segments import Segment
from .search import LabelledLog, inside

__all__ = ["Judgement", "SegmentCheck", "Verification", "judge", "verification_lines"]

#: A vibrating segment is detected when the alarm is on for at least this share of it.
MOST_OF_VIBRATION = 0.5


@dataclass(frozen=True)
class SegmentCheck:
    """One segment as an alarm timeline saw it (s: samples times ``T_s``; docs/tuning.md)."""

    segment: Segment
    seconds: float
    below_s: float
    share_below: float
    alarm_s: float
    false_alarms: int
    delay_s: float | None
    peak_index: float
    log: str = ""

    @property
    def passed(self) -> bool:
        """Calm: no false alarm. Vibrating: the alarm on for most of it (detected)."""
        if self.segment.kind == "calm":
            return self.alarm_s == 0.0
        return self.share_below >= MOST_OF_VIBRATION

    @property
    def name(self) -> str:
        """The segment as a labels table or ``--calm``/``--vibrating`` names it."""
        return f"{self.log} {self.segment.label}" if self.log else self.segment.label


@dataclass(frozen=True)
class Judgement:
    """An alarm timeline (or several recordings') read on labelled segments."""

    segments: tuple[SegmentCheck, ...]
    grace_s: float = 0.0

    def _of(self, kind: str) -> list[SegmentCheck]:
        return [c for c in self.segments if c.segment.kind == kind]

    @property
    def logs(self) -> tuple[str, ...]:
        """The recordings judged, in order ('' for one log)."""
        return tuple(dict.fromkeys(c.log for c in self.segments))

    def of_log(self, log: str) -> Judgement:
        """The judgement of one recording's segments."""
        return Judgement(tuple(c for c in self.segments if c.log == log), self.grace_s)

    @property
    def calm_alarm_s(self) -> float:
        """Seconds of false alarm on the calm segments."""
        return sum(c.alarm_s for c in self._of("calm"))

    @property
    def false_alarms(self) -> int:
        """Spans of false alarm on the calm segments."""
        return sum(c.false_alarms for c in self._of("calm"))

    @property
    def calm_peak_index(self) -> float:
        """Largest index on the calm segments."""
        return max((c.peak_index for c in self._of("calm")), default=math.nan)

    @property
    def delays_s(self) -> tuple[float | None, ...]:
        """Per vibrating segment, its detection delay (None: never)."""
        return tuple(c.delay_s for c in self._of("vibrating"))

    @property
    def detected(self) -> tuple[int, int]:
        """Vibrating segments detected, of how many."""
        vib = self._of("vibrating")
        return sum(c.passed for c in vib), len(vib)

    @property
    def passed(self) -> bool:
        """No false alarm, every vibration detected."""
        return all(c.passed for c in self.segments)

    def problem(self) -> str | None:
        """Why the tuning fails on these segments, in words; None when it passes."""
        alarms = [c for c in self._of("calm") if not c.passed]
        missed = [c for c in self._of("vibrating") if not c.passed]
        said = []
        if alarms:
            said.append(
                "eta < 1 on calm "
                + ", ".join(f"{c.name} for {number(c.alarm_s, 3)} s" for c in alarms)
                + f" (beyond the {number(self.grace_s, 3)} s a calm segment may take to "
                "recover from what came before)"
            )
        if missed:
            said.append(
                f"eta < 1 for under {MOST_OF_VIBRATION:.0%} of vibrating "
                + ", ".join(f"{c.name} ({c.share_below:.0%})" for c in missed)
            )
        return "; ".join(said) if said else None

    def fractions(self) -> tuple[float | None, float | None]:
        """Share of the vibrating time with the alarm on, and of the calm time with a false
        alarm (None without such segments)."""
        vib, calm = self._of("vibrating"), self._of("calm")
        on = sum(c.below_s for c in vib)
        return (on / sum(c.seconds for c in vib) if vib else None), (
            self.calm_alarm_s / sum(c.seconds for c in calm) if calm else None
        )


def _check(
    since: np.ndarray,
    alarm: np.ndarray,
    index: np.ndarray | None,
    seg: Segment,
    ts: float,
    grace: float,
    log: str,
) -> SegmentCheck:
    mask = inside(since, seg, ts)
    on = alarm[mask]
    t = since[mask] - seg.start
    peak = float(index[mask].max()) if index is not None and on.size else math.nan
    below = int(np.count_nonzero(on)) * ts
    share = float(on.mean()) if on.size else 0.0
    if seg.kind == "vibrating":
        hits = np.flatnonzero(on)
        # to the nanosecond: a first sample on the segment's start is 0, not 4e-16 s
        delay = round(max(float(t[hits[0]]), 0.0), 9) if hits.size else None
        return SegmentCheck(seg, on.size * ts, below, share, 0.0, 0, delay, peak, log)
    excused = np.zeros_like(on)
    if on.size and on[0]:
        # a span open when the segment began: excused if it closes within the grace
        closes = np.flatnonzero(~on)
        end = int(closes[0]) if closes.size else on.size
        if end == on.size or t[end] <= grace:
            excused[:end] = True
    false = on & ~excused
    spans = int(np.count_nonzero(false & ~np.concatenate(([False], false[:-1]))))
    alarm_s = int(np.count_nonzero(false)) * ts
    return SegmentCheck(seg, on.size * ts, below, share, alarm_s, spans, None, peak, log)


def judge(
    time: np.ndarray,
    alarm: np.ndarray,
    segments: Sequence[Segment],
    sample_period: float,
    *,
    grace: float = 0.0,
    index: np.ndarray | None = None,
    log: str = "",
) -> Judgement:
    """Read an alarm timeline on segments (from the first sample, ends included): the one
    judgement (docs/tuning.md); a calm segment's alarm open at its start is excused if it closes
    within ``grace`` s; ``index`` gives each segment's peak, ``log`` names its recording."""
    since = np.asarray(time, float) - float(time[0])
    alarm = np.asarray(alarm, bool)
    checks = tuple(_check(since, alarm, index, seg, sample_period, grace, log) for seg in segments)
    return Judgement(checks, grace)


@dataclass(frozen=True)
class Verification(Judgement):
    """A tuning's pass over each log, read on its segments, with the raw index on the settled
    calm and the vibrating samples, and the longest recovery (nan: none ended)."""

    worst_recovery_s: float = math.nan
    calm_index: np.ndarray = field(default_factory=lambda: np.zeros(0))
    vibrating_index: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @classmethod
    def of_logs(cls, parts: Sequence[Verification]) -> Verification:
        """Several recordings' verifications (of one tuning) as one."""
        recoveries = [p.worst_recovery_s for p in parts if math.isfinite(p.worst_recovery_s)]
        return cls(
            tuple(c for p in parts for c in p.segments),
            parts[0].grace_s,
            max(recoveries, default=math.nan),
            np.concatenate([p.calm_index for p in parts]),
            np.concatenate([p.vibrating_index for p in parts]),
        )


def grace_period(config: ObserverConfig) -> float:
    """How long a calm segment may recover: ``T_w``, then ``(V_sat - V_min) / L_f`` to fall."""
    if config.fall_limit is None or config.saturation is None:
        return config.wide_window
    return config.wide_window + max(config.saturation - config.v_min, 0.0) / config.fall_limit


def check_run(run: ObserverResult, segments: Sequence[Segment], log: str = "") -> Verification:
    """Read one observer pass over a whole log on its segments."""
    ts, grace = run.sample_period, grace_period(run.config)
    j = judge(run.time, run.eta < 1.0, segments, ts, grace=grace, index=run.index, log=log)
    labelled = LabelledLog(run.time, run.value, tuple(segments), ts)
    calm = run.index_raw[labelled.settled_calm(run.config.wide_window)]
    vibrating = run.index_raw[labelled.of_kind("vibrating")]
    return Verification(j.segments, j.grace_s, run.summary().worst_recovery_s, calm, vibrating)


def verify(config: ObserverConfig, log: LabelledLog, name: str = "") -> Verification:
    run = observe(log.time, log.value, config, sample_period=log.sample_period)
    return check_run(run, log.segments, name)


def verification_lines(v: Verification, recovery_s: float | None = None) -> list[str]:
    """One line per segment of a tuning's pass over each log, each log's total and the total:
    what ``tune`` and ``analyze`` on segments print."""
    recovery = "" if recovery_s is None else f"recovery {number(recovery_s, 3)} s, "
    which = "the whole log" if len(v.logs) == 1 else "each whole log"
    lines = [
        f"one pass over {which} ({recovery}grace {number(v.grace_s, 3)} s = T_w + "
        f"recovery for a calm segment that starts right after a burst):"
    ]
    for log in v.logs:
        part = v.of_log(log)
        indent = "    " if log else "  "
        if log:
            lines.append(f"  {log}:")
        lines += [f"{indent}{_segment_line(c)}" for c in part.segments]
        lines.append(f"{indent}total: {total_line(part)}")
    if len(v.logs) > 1:
        lines.append(f"  all logs: {total_line(v)}")
    if math.isfinite(v.worst_recovery_s):
        lines.append(
            f"  eta back to 1 at most {number(v.worst_recovery_s, 3)} s after the raw index "
            f"fell to V_min"
        )
    return lines


def _segment_line(c: SegmentCheck) -> str:
    peak = f"; peak index {number(c.peak_index, 3)}" if math.isfinite(c.peak_index) else ""
    if c.segment.kind == "calm":
        return f"calm {c.segment.label}: {_calm_said(c)}{peak}"
    delay = "never" if c.delay_s is None else f"from {number(c.delay_s, 3)} s after its start"
    return f"vibrating {c.segment.label}: eta < 1 for {c.share_below:.1%} of it, {delay}{peak}"


def _calm_said(c: SegmentCheck) -> str:
    if c.below_s == 0:
        return "eta = 1 throughout (no false alarm)"
    below = f"eta < 1 for {number(c.below_s, 3)} s"
    if c.alarm_s == 0:
        return f"{below}, all within the grace after a burst (no false alarm)"
    alarms = f"{c.false_alarms} alarm{'' if c.false_alarms == 1 else 's'}"
    if c.alarm_s == c.below_s:
        return f"{below}, all of it a false alarm ({alarms})"
    excused = number(c.below_s - c.alarm_s, 3)
    return (
        f"{below}: {number(c.alarm_s, 3)} s a false alarm ({alarms}), {excused} s within "
        f"the grace after a burst"
    )


def total_line(j: Judgement) -> str:
    on, false = j.fractions()
    found, of = j.detected
    said = []
    if false is not None:
        said.append(
            f"calm {number(j.calm_alarm_s, 3)} s false alarm ({false:.1%} of calm, "
            f"{j.false_alarms} alarms)"
        )
    if on is not None:
        said.append(f"vibrating {found} of {of} detected (eta < 1 for {on:.1%} of it)")
    return "; ".join(said)
