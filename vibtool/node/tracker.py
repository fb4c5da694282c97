"""One signal of the node, no ROS in it: samples in as messages arrive, one output per
message (``analyze --stream``'s numbers), bad data counted and reported on ``/diagnostics``,
the parameters that may change while it runs (docs/robot.md)."""

from __future__ import annotations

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

__all__ = [
    "ERROR",
    "LIVE_FIELDS",
    "LOG_PERIOD",
    "OK",
    "SKIP_REASONS",
    "WARN",
    "Health",
    "Output",
    "SignalTracker",
    "Tally",
    "assess",
    "bad_line",
    "refusal",
    "set_live",
]

#: Why a sample is skipped, as :attr:`Tally.skipped` counts them, and as the log line says it.
SKIP_REASONS = {
    "not_finite": "not finite",
    "missing": "field missing",
    "time_not_increasing": "time not after the previous",
}


@dataclass(frozen=True)
class Output:
    """What one input message gives: the values the node publishes for it.

    Attributes
    ----------
    stamp_ns : int
        The input's time (ns): its ``header.stamp`` or when it was received.
    value : float
        The signal's value (NaN where the field was missing).
    index_raw, index, eta : float
        The observer's outputs; for a skipped sample, the previous ones.
    kept : bool
        False for a skipped sample.
    """

    stamp_ns: int
    value: float
    index_raw: float
    index: float
    eta: float
    kept: bool = True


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
    """The observer of one signal, fed one message at a time.

    Parameters
    ----------
    config : ObserverConfig
        The observer's parameters at the start.
    rate : float, optional
        The input's rate (Hz): ``T_s = 1 / rate`` from the first sample. Without it the first
        ``warmup`` samples are held back to measure ``T_s``.
    warmup : int
        Samples held back without a rate.
    """

    def __init__(
        self, config: ObserverConfig, rate: float | None = None, warmup: int = DEFAULT_WARMUP
    ) -> None:
        self.config = config
        self.warmup = warmup
        self.observer: StreamingObserver | None = None
        self.sample_period: float | None = None
        self.tally = Tally()
        self._origin_ns: int | None = None  # the first kept sample's time: t = 0
        self._last_ns: int | None = None  # the last kept sample's time
        self._last_t: float | None = None  # the same, in s from the origin
        self._last = _NOTHING
        # held back until T_s is known: (time in s, or None for a skipped sample; output)
        self._held: list[tuple[float | None, Output]] = []
        if rate is not None:
            if not rate > 0:
                raise InputError(f"{arg('rate')} must be > 0 Hz, was {rate!r}")
            self._start(1.0 / rate)

    @property
    def first_stamp_ns(self) -> int | None:
        """The first kept sample's time (ns), from which the observer's times count."""
        return self._origin_ns

    def set_ratio(self, **fields: float) -> ObserverConfig:
        """Change ``v_min``, ``v_max`` or ``eta_min`` from the next sample on.

        Returns
        -------
        ObserverConfig
            The new config (validated: ``ConfigError`` leaves the old one in force).
        """
        self.config = self.config.replace(**fields)
        return self.config

    def push(self, stamp_ns: int, value: float | None) -> list[Output]:
        """One input message: its time (ns) and value (None: the field was missing).

        Returns
        -------
        list of Output
            Its output, or none while ``T_s`` is being measured, or the held-back outputs
            and its own once it is; always in input order.
        """
        self.tally.messages += 1
        y = math.nan if value is None else float(value)
        reason = self._reason(stamp_ns, value)
        if reason is not None:
            self.tally.skipped[reason] += 1
            if self.observer is None:
                self._held.append((None, Output(stamp_ns, y, 0.0, 0.0, 1.0, kept=False)))
                return []
            self._last = self._repeat(stamp_ns, y)
            return [self._last]
        if self._origin_ns is None:
            self._origin_ns = stamp_ns
        t = (stamp_ns - self._origin_ns) / 10**9  # exact integers, one rounding (as ros2 CSV)
        self._last_ns = stamp_ns
        if self.observer is None:
            self._held.append((t, Output(stamp_ns, y, 0.0, 0.0, 1.0)))
            kept = [t for t, _ in self._held if t is not None]
            if len(kept) < self.warmup:
                return []
            self._start(median_period(np.array(kept)))
            return self._release()
        self._count_gap(t)
        raw, index, _ = self.observer.update(t, y)
        self._last = Output(stamp_ns, y, raw, index, self._eta(index))
        return [self._last]

    def _reason(self, stamp_ns: int, value: float | None) -> str | None:  # why it is skipped
        if value is None:
            return "missing"
        if not math.isfinite(value):
            return "not_finite"
        if self._last_ns is not None and not stamp_ns > self._last_ns:
            return "time_not_increasing"
        return None

    def _eta(self, index: float) -> float:
        c = self.config
        return float(control_ratio(index, c.v_min, c.v_max, c.eta_min))

    def _count_gap(self, t: float) -> None:
        assert self.sample_period is not None
        if self._last_t is not None and t - self._last_t > GAP_FACTOR * self.sample_period:
            self.tally.gaps += 1
        self._last_t = t

    def _repeat(self, stamp_ns: int, value: float) -> Output:
        last = self._last
        return Output(stamp_ns, value, last.index_raw, last.index, last.eta, kept=False)

    def _start(self, ts: float) -> None:
        self.sample_period = ts
        self.observer = StreamingObserver(self.config, ts)

    def _release(self) -> list[Output]:
        """The held-back samples through the observer in one chunk; the skipped ones repeat."""
        assert self.observer is not None
        held, self._held = self._held, []
        t = np.array([ti for ti, _ in held if ti is not None])
        y = np.array([out.value for ti, out in held if ti is not None])
        chunk = self.observer.process(t, y)
        for ti in t:
            self._count_gap(float(ti))
        done = iter(zip(chunk.index_raw, chunk.index))
        outs = []
        for ti, out in held:
            if ti is None:
                self._last = self._repeat(out.stamp_ns, out.value)
            else:
                raw, index = (float(v) for v in next(done))
                self._last = Output(out.stamp_ns, out.value, raw, index, self._eta(index))
            outs.append(self._last)
        return outs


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
    eta: float,
    index: float,
) -> Health:
    """The report on one signal, ``age_s`` after its last message (None: none yet)."""
    tally = tracker.tally
    skipped = sum(tally.skipped.values())
    values = {
        "messages": str(tally.messages),
        **{f"skipped_{reason}": str(tally.skipped[reason]) for reason in SKIP_REASONS},
        "gaps": str(tally.gaps),
        "index": repr(index),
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
    fields: dict[str, float] = {}
    for name, value in changes:
        why = refusal(name)
        if why is not None:
            return why
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"{name} must be a number, was {value!r}"
        fields[name] = float(value)
    try:  # each config checked before any changes, so a refusal leaves all as they were
        for tracker in trackers:
            tracker.config.replace(**fields)
    except ConfigError as exc:
        return str(exc)
    for tracker in trackers:
        tracker.set_ratio(**fields)
    return None
