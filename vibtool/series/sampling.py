"""A signal's sampling: its rate, jitter and gaps, and the bounds its times and sizes must keep.

The observer assumes a uniform rate. A step further than
:data:`JITTER_TOLERANCE` ``T_s`` from the median step ``T_s`` is jitter, and
steps longer than :data:`GAP_FACTOR` ``T_s`` are gaps: one warning says so.

A signal's times come from outside (a unit given or guessed, a rate typed), and
the observer sizes its windows from them, so an absurd time scale would be an
absurd allocation (``--time-unit ns`` on a log in seconds asked for a 128 GiB
window). The bounds refuse, before anything is allocated, what no log can be:
a median step under :data:`MIN_SAMPLE_PERIOD`, a log longer than
:data:`MAX_DURATION`, a signal vibtool makes (a resampling grid) of more than
:data:`MAX_SAMPLES`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import DataError, arg, number
from ..observer.budget import MEMORY_BUDGET
from ..observer.windows import sample_period
from .columns import name_of

#: A step further than this fraction of ``T_s`` from ``T_s`` counts as jitter.
JITTER_TOLERANCE = 0.05
#: A step longer than this many ``T_s`` is a gap (samples missing), named in the warning.
GAP_FACTOR = 1.5
#: The shortest median step a log may have, in s: 1 ns (a 1 GHz rate).
MIN_SAMPLE_PERIOD = 1e-9
#: The longest a log may last, in s (about 3.2 years).
MAX_DURATION = 1e8
#: The most samples a signal vibtool makes (a resampling grid) may hold: its times and
#: values as float64 within the one memory budget (2**26 for 1 GiB: 1.9 hours at 10 kHz).
MAX_SAMPLES = MEMORY_BUDGET // 16

# Nanosecond stamps one apart, as float seconds, can round to a hair under 1 ns.
_ROUNDING = 1e-6
_UNITS = {"s": 1.0, "ms": 1e3, "us": 1e6, "ns": 1e9}


def sample_rate(t: np.ndarray) -> float | None:
    """The rate a log is analysed at: ``1 / T_s``, ``T_s`` the median step."""
    steps = np.diff(t)
    if steps.size == 0 or not float(np.median(steps)) > 0:
        return None
    return 1.0 / sample_period(t)


@dataclass(frozen=True)
class Gaps:
    """Steps longer than :data:`GAP_FACTOR` ``T_s``: how many, the longest (s), and where
    the longest and the first end (``"before row 40"``)."""

    count: int
    largest: float
    where: str
    first: str


def jitter_message(
    source: str, where: str, step: float, ts: float, fix: str, *, gaps: Gaps | None = None
) -> str:
    """The warning for a step (``step`` s, ending ``where``) further than
    :data:`JITTER_TOLERANCE` from ``T_s``, offline and in a stream; with ``gaps``
    it counts them instead, ``fix`` ends it."""
    if gaps is None:
        return (
            f"{source}: sample times are irregular: the step {where} is {step:.6g} s, "
            f"{100 * abs(step - ts) / ts:.3g}% off the sample period T_s = {ts:.6g} s (more "
            f"than {100 * JITTER_TOLERANCE:g}%); the observer assumes a uniform rate, so {fix}"
        )
    first = "" if gaps.count == 1 else f", the first {gaps.first}"
    other = "" if gaps.where == where else f"; the most irregular step is {step:.6g} s {where}"
    return (
        f"{source}: sample times are irregular: {gaps.count} "
        f"{'gap' if gaps.count == 1 else 'gaps'} (steps longer than {GAP_FACTOR:g} T_s, "
        f"T_s = {ts:.6g} s the median step): the largest is {gaps.largest:.6g} s "
        f"({gaps.largest / ts:.3g} T_s) {gaps.where}{first}{other}; the observer assumes a "
        f"uniform rate, so {fix}"
    )


@dataclass(frozen=True)
class TimesFrom:
    """How a signal's times were made, for the bounds' messages: the unit of the time
    column (None: from ``rate``), the rate, and the time column."""

    unit: str | None
    rate: float | None
    time_name: str | None


def _rate(ts: float) -> str:
    return f"{number(1.0 / ts, 3)} Hz" if ts > 0 else "an infinite rate"


def _better_unit(raw_step: float, unit: str) -> str | None:
    """The unit that makes a step of ``raw_step`` (in the log's numbers) the most log-like."""
    fits = {
        u: raw_step / scale
        for u, scale in _UNITS.items()
        if MIN_SAMPLE_PERIOD <= raw_step / scale <= MAX_DURATION
    }
    if not fits:
        return None
    # A millisecond is the most common step of a robot log.
    best = min(fits, key=lambda u: abs(math.log10(fits[u]) + 3.0))
    return None if best == unit else best


def _read_as(how: TimesFrom) -> str:
    if how.time_name is None and how.rate is not None:
        return f"times made from the rate {number(how.rate)} Hz"
    if how.unit in _UNITS:
        return f"time column {name_of(how.time_name)} read in {how.unit}"
    return f"time column {name_of(how.time_name)} read as dates and times"


def _fix(how: TimesFrom, raw_step: float) -> str:
    if how.time_name is None:
        return f"pass the rate the log was sampled at with {arg('rate', 'HZ')}"
    better = _better_unit(raw_step, how.unit or "") if how.unit in _UNITS else None
    if better is not None:
        ts = raw_step / _UNITS[better]
        return (
            f"its numbers step by {number(raw_step, 4)}, so if they are {better} pass "
            f"{arg('time_unit', better)} (T_s = {number(ts, 4)} s, {_rate(ts)})"
        )
    return f"check the time column, or pass {arg('time', 'NAME')} or {arg('rate', 'HZ')}"


def check_sample_period(t: np.ndarray, how: TimesFrom, *, source: str) -> None:
    """Refuse increasing times whose median step is under :data:`MIN_SAMPLE_PERIOD`,
    with the likely fix (a time unit that makes the step a log's, or the rate)."""
    if t.size < 2:
        return
    ts = float(np.median(np.diff(t)))
    if ts >= MIN_SAMPLE_PERIOD * (1.0 - _ROUNDING):
        return
    raw = ts * _UNITS.get(how.unit or "", 1.0)
    raise DataError(
        f"{source}: {_read_as(how)}, the median step is {number(ts, 4)} s "
        f"({_rate(ts)}, over {number(float(t[-1] - t[0]), 4)} s for {t.size} samples); no "
        f"log is sampled faster than {number(1.0 / MIN_SAMPLE_PERIOD, 3)} Hz: {_fix(how, raw)}"
    )


def check_duration(
    t: np.ndarray, rows: np.ndarray, start: tuple[float, int], how: TimesFrom, *, source: str
) -> None:
    """Refuse a time more than :data:`MAX_DURATION` after the first sample (``start``: its
    time and row), naming the first such row, so that a stream and the whole log agree."""
    t0, row0 = start
    late = np.flatnonzero(t - t0 > MAX_DURATION)
    if not late.size:
        return
    k = int(late[0])
    span = float(t[k] - t0)
    raw = span * _UNITS.get(how.unit or "", 1.0) / max(int(rows[k]) - row0, 1)
    raise DataError(
        f"{source}: {_read_as(how)}, row {int(rows[k])} is {number(span, 4)} s "
        f"({number(span / 3.15576e7, 3)} years) after row {row0}; no log lasts more than "
        f"{number(MAX_DURATION, 3)} s: {_fix(how, raw)}"
    )


def check_sample_count(count: float, *, what: str, fix: str, source: str) -> None:
    """Refuse to make a signal of more than :data:`MAX_SAMPLES` samples (``count`` may be
    past any integer); ``what`` would be made, ``fix`` ends the message."""
    if count <= MAX_SAMPLES:
        return
    raise DataError(
        f"{source}: {what} would hold {number(count, 4)} samples, more than the "
        f"{MAX_SAMPLES} (2**{int(math.log2(MAX_SAMPLES))}) a signal vibtool makes may hold; "
        f"{fix}"
    )
