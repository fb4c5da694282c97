"""What ``/diagnostics`` says of a signal, and the rate-limited log line on bad data.

One ``diagnostic_msgs/msg/DiagnosticStatus`` per signal, each second, named
``vibtool: <signal>``; its level, first match wins:

* ERROR, input stale: no message for longer than ``--stale-after`` since the last one;
* ERROR, samples skipped since the previous report (the rules of :mod:`vibtool.node.tracker`);
* WARN, no message yet, or ``T_s`` still being measured (no η published yet);
* WARN while η < 1 (the observer sees a vibration);
* OK otherwise.

Its values (strings, as the message type has them) are the counts since the start, the last
index and η, and ``T_s``.
"""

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
    """A signal's state for one diagnostics report.

    Attributes
    ----------
    level : int
        :data:`OK`, :data:`WARN` or :data:`ERROR`.
    message : str
        Why, in a few words.
    values : dict of str to str
        The counts and last outputs.
    """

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
    """The report on one signal.

    Parameters
    ----------
    tracker : SignalTracker
        The signal's state.
    topic : str
        Its input topic, for the message.
    age_s : float or None
        Seconds since its last message (None: none yet).
    stale_after : float
        Seconds without a message that make the input stale.
    skipped_before : int
        Samples skipped up to the previous report.
    eta, index : float
        The last published η and index.

    Returns
    -------
    Health
    """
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
    """The log line on a signal's bad data: every count since the start.

    Parameters
    ----------
    signal : str
        The signal's name.
    tracker : SignalTracker
        Its state.

    Returns
    -------
    str
        E.g. ``"/wrench.wrench.force.z: 3 of 1200 samples skipped (not finite 2, ...); 1 gap"``.
    """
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
