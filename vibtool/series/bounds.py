"""How far a signal's times and sizes may go: bounds checked before anything is allocated.

A signal's times come from outside: a log's numbers in a unit that was given or
guessed, or a rate that was typed. The observer sizes its windows from the
sample period, and resampling sizes its grid from the log's span, so an absurd
time scale becomes an absurd allocation (``--time-unit ns`` on a log in seconds
asked for a 128 GiB window). The bounds here refuse what no log can be, with
the figures and the likely fix:

* :data:`MIN_SAMPLE_PERIOD`: the median step is at least 1 ns (no log is sampled
  faster than 1 GHz; nanosecond stamps one apart are the finest a log holds);
* :data:`MAX_DURATION`: a log lasts at most 1e8 s (over three years);
* :data:`MAX_SAMPLES`: the memory budget of what vibtool makes rather than reads:
  no signal it makes (a resampling grid) holds more samples than this.

Bounds on the observer's windows against a log's length are the observer's
(:mod:`vibtool.observer`); they can rely on these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import DataError, arg, number
from ..observer.budget import MEMORY_BUDGET
from .cells import name_of

__all__ = [
    "MAX_DURATION",
    "MAX_SAMPLES",
    "MIN_SAMPLE_PERIOD",
    "TimesFrom",
    "check_duration",
    "check_sample_count",
    "check_sample_period",
]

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


@dataclass(frozen=True)
class TimesFrom:
    """How a signal's times were made, for the messages of the bounds.

    Attributes
    ----------
    unit : str or None
        The unit the time column was read in (``s``, ``ms``, ``us``, ``ns`` or
        ``datetime``); None when times come from ``rate``.
    rate : float or None
        The rate (Hz) times were made from, if they were.
    time_name : str or None
        The time column; None when times come from ``rate``.
    """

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
    """Refuse times whose median step is under :data:`MIN_SAMPLE_PERIOD`.

    Parameters
    ----------
    t : ndarray
        Strictly increasing times in s (at least 2 to check anything).
    how : TimesFrom
        How they were made, for the message.
    source : str
        File name, for the message.

    Returns
    -------
    None

    Raises
    ------
    DataError
        With the median step, the rate it means and the likely fix (a time unit
        that makes the step that of a log, or the rate).
    """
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
    """Refuse a time more than :data:`MAX_DURATION` after the first sample.

    Parameters
    ----------
    t : ndarray
        Times in s of the samples being added.
    rows : ndarray
        Their 1-based data rows.
    start : tuple of (float, int)
        Time (s) and row of the first sample of the log.
    how : TimesFrom
        How the times were made, for the message.
    source : str
        File name, for the message.

    Returns
    -------
    None

    Raises
    ------
    DataError
        Naming the first such row, so that a stream and the whole log name the same.
    """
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
    """Refuse to make a signal of more than :data:`MAX_SAMPLES` samples.

    Parameters
    ----------
    count : float
        The samples it would hold (a float: it may be past any integer).
    what : str
        What would be made and why it is that large, for the message.
    fix : str
        What to do instead, the end of the message.
    source : str
        File name, for the message.

    Returns
    -------
    None

    Raises
    ------
    DataError
    """
    if count <= MAX_SAMPLES:
        return
    raise DataError(
        f"{source}: {what} would hold {number(count, 4)} samples, more than the "
        f"{MAX_SAMPLES} (2**{int(math.log2(MAX_SAMPLES))}) a signal vibtool makes may hold; "
        f"{fix}"
    )
