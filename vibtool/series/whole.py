"""From a log's rows to one clean, evenly sampled :class:`~vibtool.series.request.Signal`.

A whole table or a stream's chunks give the same samples, notes and errors:
every cell is read on its own, and what needs whole columns is decided by the
first table. Rows in messages are 1-based data rows; the first bad row wins.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Collection
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import DataError, InputError, VibtoolWarning, arg, quote
from ..observer.windows import sample_period
from .clock import TableClock, guess_numeric_unit, seconds_from_numbers
from .columns import (
    LOG_NAMING,
    RANGE_NOTE,
    ColumnNaming,
    choose_columns,
    count_rows,
    describe,
    find_time_column,
    name_of,
    number_columns,
    present,
    unique_names,
)
from .request import Signal, SignalRequest
from .sampling import (
    GAP_FACTOR,
    JITTER_TOLERANCE,
    Gaps,
    TimesFrom,
    check_duration,
    check_sample_count,
    check_sample_period,
    jitter_message,
)
from .units import unit_of_column

if TYPE_CHECKING:
    import pandas as pd


@dataclass
class Samples:
    """float64 times (s) and values, and the 1-based data row of each (-1 once resampled)."""

    t: np.ndarray
    y: np.ndarray
    rows: np.ndarray

    def keep(self, mask: np.ndarray | slice) -> None:
        self.t, self.y, self.rows = self.t[mask], self.y[mask], self.rows[mask]


def _signal_values(
    column: pd.Series, *, name: str, source: str, column_checks: bool = True
) -> np.ndarray:
    """float64, NaN where a cell is no number; raises on times, or (``column_checks``) only text."""
    import pandas as pd

    types = pd.api.types
    if types.is_datetime64_any_dtype(column) or types.is_timedelta64_dtype(column):
        raise InputError(
            f"{source}: column {name_of(name)} holds times, not signal values; pass {arg('signal')}"
        )
    if types.is_numeric_dtype(column):
        return column.to_numpy(dtype=np.float64, na_value=np.nan)
    numbers = pd.to_numeric(column.astype("string").str.strip(), errors="coerce")
    values = numbers.to_numpy(dtype=np.float64, na_value=np.nan)
    if column_checks and present(column).any() and np.isnan(values).all():
        raise InputError(
            f"{source}: column {name_of(name)} holds text such as "
            f"{quote(str(column.dropna().iloc[0]))}, "
            f"not numbers; choose a numeric column with {arg('signal', 'NAME')}"
        )
    return values


def _bad_value_error(
    frame: pd.DataFrame,
    where: list[tuple[str, str | None, np.ndarray]],
    rows: np.ndarray,
    source: str,
    *,
    whole: bool,
    out_of_range: np.ndarray | None = None,
) -> DataError:
    """The error for the first bad cell of ``(role, column, bad mask)``; ``whole``: bad rows
    can be counted."""
    firsts = [(int(np.flatnonzero(bad)[0]), role, col) for role, col, bad in where if bad.any()]
    index, role, col = min(firsts, key=lambda item: item[0])
    total = int(np.logical_or.reduce([bad for _, _, bad in where]).sum())
    raw = frame[col].iloc[index] if col is not None else None
    others = f" ({total} bad rows in all)" if whole and total > 1 else ""
    fix = f"{arg('nan', 'drop')} to skip such rows"
    if role == "signal":
        fix += f" or {arg('nan', 'interpolate')} to fill them from their neighbours"
    why = ""
    if role == "time" and out_of_range is not None and out_of_range[index]:
        why = f", {RANGE_NOTE}"
        fix = f"{fix}, or check the log's clock"
    return DataError(
        f"{source}: {role} column {name_of(col)} has {describe(raw)} at row {int(rows[index])}"
        f"{why}{others}; pass {fix}"
    )


def _interpolate_gaps(s: Samples, source: str) -> list[str]:
    """Fill inner non-finite values linearly in time, drop those at the ends; the notes."""
    good = np.isfinite(s.y)
    if good.all():
        return []
    if good.sum() < 2:
        raise DataError(
            f"{source} has only {int(good.sum())} finite signal values; cannot interpolate the rest"
        )
    finite = np.flatnonzero(good)
    first, last = int(finite[0]), int(finite[-1])
    edge = first + (s.y.size - 1 - last)
    s.keep(slice(first, last + 1))
    notes = []
    bad = ~np.isfinite(s.y)
    if bad.any():  # s.y is the builder's own array
        s.y[bad] = np.interp(s.t[bad], s.t[~bad], s.y[~bad])
        notes.append(
            f"interpolated {int(bad.sum())} missing signal values (the first at row "
            f"{int(s.rows[bad][0])})"
        )
    if edge:
        notes.append(f"dropped {count_rows(edge)} with missing signal values at the start or end")
    return notes


def _same(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # two NaNs count as equal: a NaN logged twice is a repeat
    return (a == b) | (np.isnan(a) & np.isnan(b))


def _with_before(s: Samples, before: Samples | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if before is None or not s.t.size:
        return s.t, s.y, s.rows
    return (
        np.concatenate((before.t, s.t)),
        np.concatenate((before.y, s.y)),
        np.concatenate((before.rows, s.rows)),
    )


def _repeats(s: Samples, before: Samples | None) -> np.ndarray:
    """Samples whose time and value equal the sample before them (in the log, which is the
    same as the last one kept: a run of equal samples all equal its first)."""
    t, y, _ = _with_before(s, before)
    repeat = (t[1:] == t[:-1]) & _same(y[1:], y[:-1])
    return repeat if t.size > s.t.size else np.concatenate(([False], repeat))[: s.t.size]


def _check_increasing(s: Samples, source: str, before: Samples | None = None) -> None:
    t, y, rows = _with_before(s, before)
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0)
    if not bad.size:
        return
    k = int(bad[0]) + 1
    where = (
        f"at row {int(rows[k])}: t = {float(t[k])!r} s after t = {float(t[k - 1])!r} s at "
        f"row {int(rows[k - 1])}"
    )
    if steps[k - 1] < 0:
        raise DataError(
            f"{source}: time goes backwards {where}; times must strictly increase (sort the "
            f"log by time and remove duplicate rows)"
        )
    if _same(y[k : k + 1], y[k - 1 : k])[0]:
        raise DataError(
            f"{source}: time repeats {where}, with the same value {float(y[k])!r}: the sample "
            f"was logged twice; pass {arg('dedupe', True)} to drop samples that repeat the time "
            f"and value of the one before"
        )
    raise DataError(
        f"{source}: time repeats {where}, with a different value ({float(y[k - 1])!r}, then "
        f"{float(y[k])!r}); times must strictly increase and {arg('dedupe')} drops only "
        f"repeats of both time and value, so sort the log by time and remove duplicate rows"
    )


def _check_length(count: int, source: str) -> None:
    if count < 2:
        raise DataError(
            f"{source} has {count} usable samples; the observer needs at least 2 "
            f"(and in practice many more than its wide window)"
        )


class SampleBuilder:
    """Checked samples of one signal from a log's rows: the whole log as one table, or a
    stream's chunks in file order (rows count on, and times must increase, across them)."""

    def __init__(
        self, request: SignalRequest, *, source: str, naming: ColumnNaming = LOG_NAMING
    ) -> None:
        self.request = request
        self.source = source
        self.naming = naming
        self.signal_name: str | None = None
        self.time_name: str | None = None
        self.unit = request.time_unit
        self.rows = 0
        self.samples = 0
        self.started = False  # the first table has decided columns and unit
        self._notes: list[str] = []
        self._last: Samples | None = None  # the last sample kept: where the next chunk goes on
        # [count, first row] of the samples dropped, skipped as unsampled, dropped as repeats
        self._tallies = {"dropped": [0, 0], "unsampled": [0, 0], "repeats": [0, 0]}
        self._start_at: tuple[float, int] | None = None  # the first sample's time and row
        self._period_checked = False
        self._clock: TableClock | None = None  # reads the time column, once it is known
        # the last chunk's time cells, their seconds and first row, for exact stamps
        self._cells: tuple[pd.Series | np.ndarray, int] | None = None

    @property
    def start_utc_ns(self) -> int | None:
        """The first sample's time in ns since 1970, for times since 1970."""
        return None if self._clock is None else self._clock.start_ns

    @property
    def notes(self) -> list[str]:
        """How the data were read or changed so far, as offline would say it."""
        notes = list(self._notes)
        (dropped, first_dropped), (unsampled, first_unsampled), (repeats, first_repeat) = (
            self._tallies.values()
        )
        start = None if self._clock is None else self._clock.start_note
        if start is not None:
            notes.append(start)
        if dropped:
            what = (
                "missing or non-numeric values"
                if self.request.nan == "drop"
                else "missing or unreadable times"
            )
            notes.append(
                f"dropped {count_rows(dropped)} with {what} (the first is row {first_dropped})"
            )
        if unsampled:
            notes.append(
                f"skipped {count_rows(unsampled)} where {name_of(self.signal_name)} is empty (the "
                f"first is row {first_unsampled}): {self.naming.sparse_rows(self.time_name)}"
            )
        if repeats:
            # Notes are printed as they are (not spelled as flags), so the flag is written out.
            notes.append(
                f"dropped {repeats} repeated {'sample' if repeats == 1 else 'samples'}"
                f" (--dedupe: the same time and value as the sample before; the first is row "
                f"{first_repeat})"
            )
        return notes

    def start_numbers(self, names: list[str], times: np.ndarray | None) -> None:
        """Decide columns and unit from names and first plain numbers (then :meth:`add_numbers`),
        where :meth:`add_frame` would decide the same (else ValueError)."""
        self._choose(names, None)
        if self.time_name is not None and self.unit == "auto":
            assert times is not None
            named = self.naming.unit_from_name(self.time_name)
            if named is None and bool(np.all(times == np.round(times))):
                raise ValueError("whole-number times need a table to decide their unit")
            # As read_time_column decides for a column with a fractional number.
            self.unit, note = guess_numeric_unit(
                times, integral=False, typed_int=False, name=self.time_name, named_unit=named
            )
            if note:
                self._notes.append(note)
        if self._clock is not None:
            self._clock.start(self.unit, None)

    def _choose(self, names: list[str], numeric: Collection[str] | None) -> None:
        request = self.request
        self.signal_name, self.time_name = choose_columns(
            names, request, numeric=numeric, source=self.source, naming=self.naming
        )
        ignored = find_time_column(names, self.naming) if request.rate is not None else None
        if ignored is not None and ignored != self.signal_name:
            self._notes.append(
                f"ignored time column {name_of(ignored)} because a sample rate was given"
            )
        if self.time_name is None:
            self._notes.append(
                f"times made from the sample rate: t = k / {float(request.rate):g} Hz"  # type: ignore[arg-type]
            )
        else:
            self._clock = TableClock(self.time_name, self.unit, self.naming)
        self.started = True

    def _rate_times(self, rows: np.ndarray) -> np.ndarray:
        # t = k / rate for the k-th data row, counting rows that are dropped later.
        return (rows - 1).astype(np.float64) / float(self.request.rate)  # type: ignore[arg-type]

    def _next_rows(self, n: int) -> np.ndarray:
        rows = np.arange(self.rows + 1, self.rows + n + 1)
        self.rows += n
        return rows

    def add_frame(self, frame: pd.DataFrame, *, whole: bool = False) -> Samples:
        """Add the next rows (``whole``: the whole log); their samples after the NaN policy."""
        frame = frame.set_axis(unique_names(frame.columns), axis=1)
        first = not self.started
        if first:
            if len(frame.columns) == 0:
                raise InputError(f"{self.source} has no columns")
            self._choose(list(frame.columns), number_columns(frame))
        rows = self._next_rows(len(frame))
        far = None
        if self.time_name is None:
            t = self._rate_times(rows)
        else:
            # Unparseable cells become NaN so that the NaN policy decides about them.
            assert self._clock is not None
            read = self._clock.read(frame[self.time_name])
            t, far = read.seconds, read.out_of_range
            first_row = int(rows[0]) if rows.size else 0
            self._cells = (frame[self.time_name].reset_index(drop=True), first_row)
            if first:
                self.unit = read.unit
                if read.note:
                    self._notes.append(read.note)
        assert self.signal_name is not None
        y = _signal_values(
            frame[self.signal_name], name=self.signal_name, source=self.source, column_checks=first
        )
        # + 0.0 makes -0.0 0.0: a cell -0 is -0.0 among floats but 0 among integers
        s = Samples(t + 0.0, y + 0.0, rows)
        return self._keep(s, frame, whole, far)

    def add_numbers(self, times: np.ndarray | None, values: np.ndarray) -> Samples:
        """Add the next rows as finite float64 numbers: ``times`` in :attr:`unit` (below 2**53
        if not seconds; None with a rate)."""
        if not self.started:
            raise RuntimeError("the first rows must be added with add_frame")
        rows = self._next_rows(values.size)
        if self.time_name is None:
            t = self._rate_times(rows)
        else:
            assert times is not None
            t = times if self.unit == "s" else seconds_from_numbers(times, self.unit)
            self._cells = (times, int(rows[0])) if rows.size else None
        s = Samples(t + 0.0, values + 0.0, rows)
        self._check(s)
        return s

    def _tally(self, what: str, s: Samples, out: np.ndarray) -> None:
        tally = self._tallies[what]
        if not tally[0]:
            tally[1] = int(s.rows[out][0])
        tally[0] += int(out.sum())
        s.keep(~out)

    def _keep(
        self, s: Samples, frame: pd.DataFrame, whole: bool, far: np.ndarray | None
    ) -> Samples:
        if self.naming.sparse_rows(self.time_name) is not None:
            # a row whose signal cell is empty holds no sample (a PlotJuggler export has a row
            # per sample of any topic): no NaN policy applies to it
            held = present(frame[self.signal_name])
            if not held.all():
                self._tally("unsampled", s, ~held)
                frame = frame[held]
                far = None if far is None else far[held]
        bad_t, bad_y = ~np.isfinite(s.t), ~np.isfinite(s.y)
        policy = self.request.nan
        if policy == "error":
            bad = bad_t | bad_y
            if bad.any():
                first = int(np.flatnonzero(bad)[0])
                self._check(Samples(s.t[:first], s.y[:first], s.rows[:first]))
                where = [("time", self.time_name, bad_t), ("signal", self.signal_name, bad_y)]
                raise _bad_value_error(
                    frame, where, s.rows, self.source, whole=whole, out_of_range=far
                )
        else:
            drop = bad_t | bad_y if policy == "drop" else bad_t
            if drop.any():
                self._tally("dropped", s, drop)
        self._check(s)
        return s

    def _check(self, s: Samples) -> None:
        if self._clock is not None and s.t.size:
            assert self._cells is not None
            cells, first = self._cells
            s.t = self._clock.reported(s.t, cells, s.rows - first)
        if self.request.dedupe:
            repeat = _repeats(s, self._last)
            if repeat.any():
                self._tally("repeats", s, repeat)
        _check_increasing(s, self.source, self._last)
        self._check_scale(s)
        if s.t.size:
            self._last = Samples(s.t[-1:].copy(), s.y[-1:].copy(), s.rows[-1:].copy())
            self.samples += s.t.size

    def _check_scale(self, s: Samples) -> None:
        # The period once, on the first samples that make two (the whole log, or a stream's
        # first chunk, whose median step is its T_s); the span on every chunk.
        if not s.t.size:
            return
        unit = self.unit if self.time_name is not None else None
        how = TimesFrom(unit, self.request.rate, self.time_name)
        if self._start_at is None:
            self._start_at = (float(s.t[0]), int(s.rows[0]))
        check_duration(s.t, s.rows, self._start_at, how, source=self.source)
        if not self._period_checked and self.samples + s.t.size >= 2:
            t = s.t if self._last is None else np.concatenate((self._last.t, s.t))
            check_sample_period(t, how, source=self.source)
            self._period_checked = True

    def check_length(self) -> None:
        _check_length(self.samples, self.source)


def _resample(s: Samples, ts: float, worst: float, source: str) -> str:
    """Interpolate linearly onto ``t0 + k T_s`` (a grid within the budget); the note."""
    n_in = s.t.size
    # The tolerance keeps the last sample when (t_end - t0) / T_s is a whole
    # number give or take rounding.
    span = float(s.t[-1] - s.t[0])
    steps = span / ts + 1e-9
    check_sample_count(
        math.floor(steps) + 1.0 if math.isfinite(steps) else steps,
        what=(
            f"resampling {n_in} samples over {span:.6g} s onto a uniform grid at the median "
            f"step T_s = {ts:.6g} s"
        ),
        fix=(
            f"the longest step is {float(np.max(np.diff(s.t))):.6g} s: analyse the parts "
            f"before and after it apart, or run without {arg('resample', True)}"
        ),
        source=source,
    )
    count = int(math.floor(steps)) + 1
    # Interpolating in time since the first sample keeps one rounding, not two,
    # when t holds epoch seconds (~1.7e9 s, so 2.4e-7 s per ulp).
    offset = np.arange(count, dtype=np.float64) * ts
    s.y = np.interp(offset, s.t - s.t[0], s.y)
    s.t = s.t[0] + offset
    s.rows = np.full(count, -1)
    return (
        f"resampled {n_in} samples onto a uniform grid of {count} at {1 / ts:.6g} Hz "
        f"(T_s = {ts:.6g} s, the median step; the largest deviation was {worst:.3g} s)"
    )


def _place(s: Samples, k: int) -> str:
    return f"before row {int(s.rows[k])} ({float(s.t[k] - s.t[0]):.6g} s in)"


def _gaps(s: Samples, ts: float) -> Gaps | None:
    steps = np.diff(s.t)
    long = np.flatnonzero(steps > GAP_FACTOR * ts)
    if not long.size:
        return None
    k = int(long[np.argmax(steps[long])])
    return Gaps(int(long.size), float(steps[k]), _place(s, k + 1), _place(s, int(long[0]) + 1))


def _check_timing(s: Samples, request: SignalRequest, source: str) -> list[str]:
    """Resample ``s`` in place if asked (the note), else warn once of irregular steps."""
    ts = sample_period(s.t)
    steps = np.diff(s.t)
    deviation = np.abs(steps - ts)
    k = int(np.argmax(deviation))
    step, worst = float(steps[k]), float(deviation[k])
    if request.resample:
        return [_resample(s, ts, worst, source)]
    if worst > JITTER_TOLERANCE * ts:
        fix = f"pass {arg('resample', True)} to interpolate onto a uniform grid"
        # Attributed to signal_from_frame (which calls this through its finish).
        warnings.warn(
            jitter_message(source, _place(s, k + 1), step, ts, fix, gaps=_gaps(s, ts)),
            VibtoolWarning,
            stacklevel=3,
        )
    return []


def signal_from_frame(
    frame: pd.DataFrame,
    request: SignalRequest,
    *,
    source: str,
    naming: ColumnNaming = LOG_NAMING,
) -> Signal:
    """One checked signal from a table, one row per sample in file order; ``source`` names it
    in messages, ``naming`` is the log's conventions. InputError on unknown or ambiguous
    columns, DataError on bad rows, times that do not increase or fewer than 2 samples; a
    VibtoolWarning on steps more than 5% off the median step (without ``resample``)."""
    if len(frame.columns) == 0:
        raise InputError(f"{source} has no columns")
    if len(frame) == 0:
        raise DataError(f"{source} has a header but no data rows")
    builder = SampleBuilder(request, source=source, naming=naming)
    return _finish(builder, builder.add_frame(frame, whole=True), request, source)


def signal_from_plain(
    names: list[str],
    times: np.ndarray | None,
    values: np.ndarray,
    request: SignalRequest,
    *,
    source: str,
    naming: ColumnNaming = LOG_NAMING,
) -> Signal:
    """:func:`signal_from_frame` of finite numbers without pandas: ``times`` in the time
    column's unit (None with a rate), decided from ``names`` and ``times`` alone."""
    builder = SampleBuilder(request, source=source, naming=naming)
    builder.start_numbers(names, times)
    return _finish(builder, builder.add_numbers(times, values), request, source)


def _finish(builder: SampleBuilder, s: Samples, request: SignalRequest, source: str) -> Signal:
    _check_length(s.t.size, source)
    notes = builder.notes
    if request.nan == "interpolate":
        notes += _interpolate_gaps(s, source)
        _check_length(s.t.size, source)
    notes += _check_timing(s, request, source)
    assert builder.signal_name is not None
    name = builder.signal_name
    return Signal(
        s.t,
        s.y,
        name,
        builder.time_name,
        source,
        tuple(notes),
        unit=unit_of_column(name),
        start_utc_ns=builder.start_utc_ns,
    )
