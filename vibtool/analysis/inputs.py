"""What an analysis reads: the given ``T_s``, and several signals of one log on one time base
(a table's columns share their times; a message log's signals are interpolated onto the
base's inside their overlap, docs/baselines.md says when that is refused)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..errors import DataError, InputError, arg, number
from ..series.request import Signal, SignalRequest

__all__ = ["GAP_STEPS", "MAX_RATE_RATIO", "align_signals", "given_period", "read_columns"]

#: Most the two median sample steps may differ by (either way) for one to be interpolated.
MAX_RATE_RATIO = 10.0
#: A step of an interpolated signal longer than this many times the longer median step is a gap.
GAP_STEPS = 5.0


def given_period(request: SignalRequest, time_name: str | None) -> float | None:
    """``1 / rate`` (s) when the signal's times were made from it; None: the observer measures ``T_s``."""
    return 1.0 / request.rate if time_name is None and request.rate else None


def read_columns(
    source: str | Path, request: SignalRequest, columns: Mapping[str, str | None], *, base: str
) -> dict[str, Signal]:
    """Several signals of one log, read at once, on the times of ``columns[base]``
    (:func:`align_signals`); ``columns`` maps an argument name (for messages) to a column."""
    from ..readers import read_signal_outcomes
    from ..readers.base import say

    requests = [dataclasses.replace(request, signal=name) for name in columns.values()]
    signals = {}
    option = next(iter(columns))
    try:
        for option, read in zip(columns, read_signal_outcomes(source, requests)):
            signals[option] = read.result()
    except InputError as exc:
        raise InputError(f"{_named(option)}: {exc.unspelled}") from None
    say(list(signals.values()))
    return align_signals(signals, base)


def _named(option: str) -> str:
    """``option`` in a message: an argument name, or a ``--flag``."""
    return option if option.startswith("-") else arg(option)


def _word(option: str) -> str:
    """``force_column`` → ``force``: the signal's role, for notes (printed as they are)."""
    return option.lstrip("-").removesuffix("_column").removesuffix("-column")


def _clock(signal: Signal) -> str:
    return "the log time" if signal.time_name == "log_time" else "header.stamp"


def _rate(step: float) -> str:
    return f"{number(1.0 / step, 4)} Hz"


def _same_instants(a: Signal, b: Signal) -> bool:
    """Equal times that stand for the same instants: from one origin, on one clock."""
    same = a.origin_ns == b.origin_ns and _clock(a) == _clock(b) and a.time.shape == b.time.shape
    return same and bool(np.array_equal(a.time, b.time))


def _refuse_other_rows(first: str, a: Signal, option: str, b: Signal) -> None:
    if a.time.shape != b.time.shape:
        detail = f"{a.time.size} and {b.time.size} samples"
    else:
        k = int(np.flatnonzero(a.time != b.time)[0])
        detail = f"sample {k} at t = {float(a.time[k])!r} s and {float(b.time[k])!r} s"
    raise DataError(
        f"the {_named(first)} column {a.name!r} and the {_named(option)} column {b.name!r} "
        f"do not have the same times ({detail}); they must come from the same "
        f"rows (check {arg('nan')}, or the topics' time stamps)"
    )


def align_signals(signals: dict[str, Signal], base: str) -> dict[str, Signal]:
    """``signals`` (by argument name) on the times of ``signals[base]``, each interpolated
    one with a note saying so; DataError where the module's rule refuses."""
    b = signals[base]
    others = [k for k, s in signals.items() if k != base and not _same_instants(b, s)]
    if not others:
        return signals
    for option in others:
        s = signals[option]
        if b.origin_ns is None or s.origin_ns is None:
            _refuse_other_rows(base, b, option, s)
        if _clock(b) != _clock(s):
            raise DataError(
                f"the {_named(option)} signal {s.name!r} is timed by {_clock(s)} and the "
                f"{_named(base)} signal {b.name!r} by {_clock(b)}, which need not be the same "
                f"clock; pass {arg('time_source', 'log')} to time both by the log"
            )
    # each other signal's times on the base's axis: origins differ by whole ns, exactly
    zero = b.origin_ns or 0  # checked above: every origin is known
    shifted = {k: signals[k].time + ((signals[k].origin_ns or 0) - zero) / 1e9 for k in others}
    lo = max([float(b.time[0])] + [float(x[0]) for x in shifted.values()])
    hi = min([float(b.time[-1])] + [float(x[-1]) for x in shifted.values()])
    keep = (b.time >= lo) & (b.time <= hi)
    kept = int(np.count_nonzero(keep))
    if kept < 2:
        spans = ", ".join(
            f"{_named(k)} {_span(shifted[k] if k in shifted else s.time)}"
            for k, s in signals.items()
        )
        raise DataError(
            f"the signals do not overlap in time ({spans}, in s from the first "
            f"{_named(base)} sample): they cannot be put on one time base"
        )
    t = b.time[keep]
    before = int(np.count_nonzero(b.time < lo))
    after = b.time.size - kept - before
    step_b = _median_step(b)
    out = {}
    for option, s in signals.items():
        if option not in shifted:
            out[option] = dataclasses.replace(s, time=t, value=s.value[keep])
            continue
        x = shifted[option]
        _check_steps(option, s, x, t, base, b, step_b)
        note = (
            f"the {_word(option)} {s.name} ({_rate(_median_step(s))}) was interpolated "
            f"linearly onto the times of the {_word(base)} {b.name} ({_rate(step_b)}): "
            f"{kept} samples, where both have data"
        )
        if before or after:
            note += f" ({before} {_word(base)} samples before and {after} after were dropped)"
        out[option] = dataclasses.replace(
            s,
            time=t,
            value=np.interp(t, x, s.value),
            time_name=b.time_name,
            notes=(*s.notes, note),
            start_utc_ns=b.start_utc_ns,
            origin_ns=b.origin_ns,
            log_clock=b.log_clock,  # its times are the base's now
        )
    return out


def _span(x: np.ndarray) -> str:
    return f"{number(float(x[0]))} to {number(float(x[-1]))}"


def _median_step(s: Signal) -> float:
    if s.time.size < 2:
        raise DataError(f"the signal {s.name!r} has {s.time.size} sample; it needs 2 or more")
    return float(np.median(np.diff(s.time)))


def _check_steps(
    option: str, s: Signal, x: np.ndarray, t: np.ndarray, base: str, b: Signal, step_b: float
) -> None:
    """Refuse rates too far apart, and gaps of ``s`` (times ``x``) with base samples inside."""
    step_s = _median_step(s)
    ratio = max(step_s, step_b) / min(step_s, step_b)
    if ratio > MAX_RATE_RATIO:
        raise DataError(
            f"the {_named(option)} signal {s.name!r} ({_rate(step_s)}) and the {_named(base)} "
            f"signal {b.name!r} ({_rate(step_b)}) differ in rate by a factor of "
            f"{number(ratio, 3)}, more than {number(MAX_RATE_RATIO)}: one cannot be "
            f"interpolated onto the other's times faithfully"
        )
    # the step of ``s`` around each base sample it is interpolated at (exact hits need none)
    right = np.clip(np.searchsorted(x, t, side="right"), 1, x.size - 1)
    steps = np.where(x[right - 1] == t, 0.0, x[right] - x[right - 1])
    limit = GAP_STEPS * max(step_s, step_b)
    wide = np.flatnonzero(steps > limit)
    if wide.size:
        k = int(right[wide[0]])
        raise DataError(
            f"the {_named(option)} signal {s.name!r} has a gap of {number(float(x[k] - x[k - 1]))} s "
            f"after t = {number(float(x[k - 1]))} s (more than {number(GAP_STEPS)} times the "
            f"longer median step, {number(max(step_s, step_b))} s), with {_named(base)} samples "
            f"inside: it cannot be interpolated across it"
        )
