"""One signal of the node, no ROS in it: samples in as messages arrive, one output per
message (``analyze --stream``'s numbers), bad data counted and reported on ``/diagnostics``,
the parameters that may change while it runs (docs/robot.md)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..analysis.stream import DEFAULT_WARMUP
from ..errors import ConfigError, InputError, arg, number
from ..observer.config import FIELD_NAMES, ObserverConfig
from ..observer.offline import control_ratio
from ..observer.streaming import StreamingObserver
from ..observer.windows import sample_period as median_period
from ..series.sampling import GAP_FACTOR

#: Why a sample is skipped, as :attr:`Tally.skipped` counts them, and as the log line says it.
SKIP_REASONS = {
    "not_finite": "not finite",
    "missing": "field missing",
    "time_not_increasing": "time not after the previous",
}


@dataclass(frozen=True)
class Output:
    """What the node publishes for one input: its time (ns), value (NaN: missing), outputs."""

    stamp_ns: int
    value: float
    index_raw: float
    index: float
    eta: float
    kept: bool = True  # False for a skipped sample, whose outputs repeat the previous ones


#: The output before any sample: no index, η 1.
_NOTHING = Output(0, math.nan, 0.0, 0.0, 1.0)


@dataclass
class Tally:
    """Inputs seen, skipped samples by reason (:data:`SKIP_REASONS`), gaps: since the start."""

    messages: int = 0
    skipped: dict[str, int] = field(default_factory=lambda: dict.fromkeys(SKIP_REASONS, 0))
    gaps: int = 0

    @property
    def bad(self) -> int:
        """Skipped samples and gaps together."""
        return sum(self.skipped.values()) + self.gaps


class SignalTracker:
    """One signal's observer, fed a message at a time; without a ``rate`` (Hz) the first
    ``warmup`` samples are held back to measure ``T_s``."""

    def __init__(
        self, config: ObserverConfig, rate: float | None = None, warmup: int = DEFAULT_WARMUP
    ) -> None:
        self.config = config
        self.warmup = warmup
        self.observer: StreamingObserver | None = None
        self.sample_period: float | None = None
        self.tally = Tally()
        self.first_stamp_ns: int | None = None  # the first kept sample's: t = 0
        self.last_ns: int | None = None  # the last kept sample's time
        self.last_t: float | None = None  # the same, in s from the first
        self.last = _NOTHING  # the last output: what the node published last
        # the pushes held back until T_s is known: time, value, why skipped (None: kept)
        self._held: list[tuple[int, float, str | None]] = []
        if rate is not None:
            if not rate > 0:
                raise InputError(f"{arg('rate')} must be > 0 Hz, was {rate!r}")
            self._start(1.0 / rate)

    def push(self, stamp_ns: int, value: float | None) -> list[Output]:
        """One input's time (ns) and value (None: missing); the outputs now due, in input order
        (none while ``T_s`` is measured, then the held-back ones with it)."""
        self.tally.messages += 1
        y = math.nan if value is None else float(value)
        reason = self._reason(stamp_ns, value)
        if reason is not None:
            self.tally.skipped[reason] += 1
        else:
            if self.first_stamp_ns is None:
                self.first_stamp_ns = stamp_ns
            self.last_ns = stamp_ns
        if self.observer is not None:
            return [self._output(stamp_ns, y, reason)]
        self._held.append((stamp_ns, y, reason))
        kept = [self._time(ns) for ns, _, why in self._held if why is None]
        if len(kept) < self.warmup:
            return []
        self._start(median_period(np.array(kept)))
        held, self._held = self._held, []
        return [self._output(*push) for push in held]

    def _reason(self, stamp_ns: int, value: float | None) -> str | None:  # why it is skipped
        if value is None:
            return "missing"
        if not math.isfinite(value):
            return "not_finite"
        if self.last_ns is not None and not stamp_ns > self.last_ns:
            return "time_not_increasing"
        return None

    def _time(self, stamp_ns: int) -> float:
        assert self.first_stamp_ns is not None
        return (stamp_ns - self.first_stamp_ns) / 10**9  # exact integers, one rounding

    def _output(self, stamp_ns: int, y: float, reason: str | None) -> Output:
        """A skipped sample repeats the last output; a kept one goes through the observer."""
        assert self.observer is not None and self.sample_period is not None
        last = self.last
        if reason is not None:
            self.last = Output(stamp_ns, y, last.index_raw, last.index, last.eta, kept=False)
            return self.last
        t = self._time(stamp_ns)
        if self.last_t is not None and t - self.last_t > GAP_FACTOR * self.sample_period:
            self.tally.gaps += 1
        self.last_t = t
        raw, index, _ = self.observer.update(t, y)
        c = self.config
        eta = float(control_ratio(index, c.v_min, c.v_max, c.eta_min))
        self.last = Output(stamp_ns, y, raw, index, eta)
        return self.last

    def _start(self, ts: float) -> None:
        self.sample_period = ts
        self.observer = StreamingObserver(self.config, ts)


#: diagnostic_msgs/msg/DiagnosticStatus levels.
OK, WARN, ERROR = 0, 1, 2
#: Seconds between two log lines on bad data of one signal, at least.
LOG_PERIOD = 5.0


@dataclass(frozen=True)
class Health:
    """A signal's report: :data:`OK`, :data:`WARN` or :data:`ERROR`, why, its counts and outputs."""

    level: int
    message: str
    values: dict[str, str]


def assess(
    tracker: SignalTracker,
    topic: str,
    *,
    age_s: float | None,
    stale_after: float,
    skipped_before: int,
) -> Health:
    """The report on one signal, ``age_s`` after its last message (None: none yet)."""
    tally, eta = tracker.tally, tracker.last.eta
    skipped = sum(tally.skipped.values())
    values = {
        "messages": str(tally.messages),
        **{f"skipped_{reason}": str(tally.skipped[reason]) for reason in SKIP_REASONS},
        "gaps": str(tally.gaps),
        "index": repr(tracker.last.index),
        "eta": repr(eta),
        "sample_period_s": "" if tracker.sample_period is None else repr(tracker.sample_period),
    }
    if age_s is None:
        return Health(WARN, f"no message on {topic} yet", values)
    if age_s > stale_after:
        return Health(ERROR, f"input stale: no message on {topic} for {number(age_s, 3)} s", values)
    if skipped > skipped_before:
        return Health(ERROR, f"{skipped - skipped_before} samples skipped", values)
    if tracker.sample_period is None:
        return Health(WARN, f"measuring T_s: {tally.messages} of {tracker.warmup} samples", values)
    if eta < 1.0:
        return Health(WARN, f"vibration: eta = {number(eta, 3)}", values)
    return Health(OK, "eta = 1", values)


def bad_line(signal: str, tracker: SignalTracker) -> str:
    """``/wrench.wrench.force.z: 3 of 1200 samples skipped (not finite 2, ...); 1 gap``."""
    tally = tracker.tally
    skipped = sum(tally.skipped.values())
    why = ", ".join(f"{SKIP_REASONS[r]} {n}" for r, n in tally.skipped.items() if n)
    gaps = f"{tally.gaps} {'gap' if tally.gaps == 1 else 'gaps'}"
    ts = tracker.sample_period
    longer = (
        ""
        if ts is None
        else f" (steps over {number(GAP_FACTOR)} T_s = {number(GAP_FACTOR * ts, 6)} s)"
    )
    return (
        f"{signal}: {skipped} of {tally.messages} samples skipped"
        f"{f' ({why})' if why else ''}; {gaps}{longer}"
    )


#: The fields that may be set while the node runs.
LIVE_FIELDS = ("v_min", "v_max", "eta_min")


def refusal(name: str) -> str | None:
    """Why the parameter ``name`` cannot be set now, or None if it can."""
    if name in LIVE_FIELDS:
        return None
    flag = "--" + name.replace("_", "-")
    if name in FIELD_NAMES:
        return (
            f"{name} fixes the observer's windows and rate limits when it starts; "
            f"restart the node with {flag} (or --config) to change it"
        )
    return f"{name} is not an observer parameter; the settable ones are {', '.join(LIVE_FIELDS)}"


def set_live(trackers: Sequence[SignalTracker], changes: Iterable[tuple[str, Any]]) -> str | None:
    """Apply ``(name, value)`` changes to every tracker, all or none: why not, or None."""
    fields = dict(changes)
    why = next(filter(None, map(refusal, fields)), None)
    if why is not None:
        return why
    try:  # every config made before any is set, so a refusal leaves all as they were
        # (dataclasses.replace: ObserverConfig.replace would skip a value None, not refuse it)
        configs = [dataclasses.replace(tracker.config, **fields) for tracker in trackers]
    except ConfigError as exc:
        return str(exc)
    for tracker, config in zip(trackers, configs, strict=True):
        tracker.config = config
    return None
