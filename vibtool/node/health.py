"""What ``/diagnostics`` says of a signal (levels: docs/robot.md), and the log line on bad data."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import number
from ..series.sampling import GAP_FACTOR
from .tracker import SKIP_REASONS, SignalTracker

__all__ = ["LOG_PERIOD", "OK", "WARN", "ERROR", "Health", "assess", "bad_line"]

#: diagnostic_msgs/msg/DiagnosticStatus levels.
OK, WARN, ERROR = 0, 1, 2
#: Seconds between two log lines on bad data of one signal, at least.
LOG_PERIOD = 5.0

_SAID = {
    "not_finite": "not finite",
    "missing": "field missing",
    "time_not_increasing": "time not after the previous",
}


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
    why = ", ".join(f"{_SAID[r]} {n}" for r, n in tally.skipped.items() if n)
    gaps = f"{tally.gaps} {'gap' if tally.gaps == 1 else 'gaps'}"
    ts = tracker.sample_period
    longer = (
        "" if ts is None else f" (steps over {GAP_FACTOR:g} T_s = {number(GAP_FACTOR * ts, 6)} s)"
    )
    return (
        f"{signal}: {skipped} of {tally.messages} samples skipped"
        f"{f' ({why})' if why else ''}; {gaps}{longer}"
    )
