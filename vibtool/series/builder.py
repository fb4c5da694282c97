"""From a table of logged columns to one clean, evenly sampled :class:`~vibtool.series.request.Signal`.

:func:`~vibtool.series.whole.signal_from_frame` picks the time and signal columns the user asked for
(or the obvious ones), converts times to float seconds, applies the NaN policy
and checks that times strictly increase and are (nearly) uniform, which is what
the observer assumes. Row numbers in messages are 1-based data rows, the
header not counted, so "row 57" is the 57th line of numbers in a CSV file.

The work is done by a :class:`SampleBuilder`, which ``analyze --stream``
(:mod:`vibtool.readers.tabular.csv_stream`) feeds chunk by chunk: every cell is read
on its own, so a stream gives the same samples as the whole table, and what
needs whole columns (column choice, the time unit ``auto`` resolves to) is
decided by the first table it is given.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from .bounds import TimesFrom, check_duration, check_sample_period
from .cells import count_rows, name_of, no_negative_zero, present
from .cleaning import (
    Last,
    Samples,
    bad_value_error,
    check_increasing,
    check_length,
    repeats,
    signal_values,
)
from .clock import TableClock, stamps_ns
from .columns import choose_columns, find_time_column, number_columns, unique_names
from .naming import PLAIN_NAMING, ColumnNaming
from .request import SignalRequest
from .timebase import guess_numeric_unit, seconds_from_numbers

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["SampleBuilder"]


class SampleBuilder:
    """Checked samples of one signal from a log's rows, in one table or in consecutive chunks.

    The offline readers give the whole log as one table to :meth:`add_frame`; a
    stream gives its rows chunk by chunk, in file order. Either way the first
    table decides what needs whole columns to decide (which columns to use, the
    time unit ``auto`` resolves to, whether the signal column holds text) and
    later chunks are read cell by cell the same way, so a chunked read gives
    the same samples as one read of the first chunk's decisions. Row numbers
    in messages count data rows from 1 across all chunks; times must strictly
    increase across chunk boundaries too. The first bad row wins: a time that
    does not increase is reported before a bad value further down.

    Parameters
    ----------
    request : SignalRequest
        Columns, time unit, rate and the treatment of bad samples.
    source : str
        File name for messages.
    naming : ColumnNaming
        The log's naming conventions (time names, units in names, aliases,
        rows without a sample).

    Attributes
    ----------
    signal_name, time_name : str or None
        The columns used, known after the first table (None before; ``time_name``
        stays None when times come from ``request.rate``).
    unit : str
        The time unit, resolved from ``auto`` by the first table.
    rows : int
        Data rows added so far.
    samples : int
        Samples kept so far.
    """

    def __init__(
        self, request: SignalRequest, *, source: str, naming: ColumnNaming = PLAIN_NAMING
    ) -> None:
        self.request = request
        self.source = source
        self.naming = naming
        self.signal_name: str | None = None
        self.time_name: str | None = None
        self.unit = request.time_unit
        self.rows = 0
        self.samples = 0
        self._started = False
        self._notes: list[str] = []
        self._last: Last | None = None
        self._dropped = 0
        self._first_dropped = 0
        self._repeats = 0
        self._first_repeat = 0
        self._unsampled = 0
        self._first_unsampled = 0
        self._start_at: tuple[float, int] | None = None  # the first sample's time and row
        self._period_checked = False
        self._clock: TableClock | None = None  # reads the time column, once it is known
        # the last chunk's time cells, their seconds and first row, for exact stamps
        self._cells: tuple[pd.Series | np.ndarray, np.ndarray, int] | None = None

    @property
    def started(self) -> bool:
        """True once the first table has decided columns and unit."""
        return self._started

    @property
    def start_utc_ns(self) -> int | None:
        """The first sample's time in ns since 1970, for times since 1970 (see :mod:`.clock`)."""
        return None if self._clock is None else self._clock.start_ns

    @property
    def notes(self) -> list[str]:
        """How the data were read or changed so far, as offline would say it."""
        notes = list(self._notes)
        start = None if self._clock is None else self._clock.start_note
        if start is not None:
            notes.append(start)
        if self._dropped:
            what = (
                "missing or non-numeric values"
                if self.request.nan == "drop"
                else "missing or unreadable times"
            )
            notes.append(
                f"dropped {count_rows(self._dropped)} with {what} (the first is row "
                f"{self._first_dropped})"
            )
        if self._unsampled:
            notes.append(
                f"skipped {count_rows(self._unsampled)} where {name_of(self.signal_name)} is empty (the "
                f"first is row {self._first_unsampled}): {self.naming.sparse_rows(self.time_name)}"
            )
        if self._repeats:
            # Notes are printed as they are (not spelled as flags), so the flag is written out.
            notes.append(
                f"dropped {self._repeats} repeated {'sample' if self._repeats == 1 else 'samples'}"
                f" (--dedupe: the same time and value as the sample before; the first is row "
                f"{self._first_repeat})"
            )
        return notes

    def _start(self, frame: pd.DataFrame) -> None:
        if len(frame.columns) == 0:
            raise InputError(f"{self.source} has no columns")
        names = list(frame.columns)
        self._choose(names, number_columns(frame))

    def start_numbers(self, names: list[str], times: np.ndarray | None) -> None:
        """Decide columns and unit without a table, for first rows of plain numbers.

        For a stream whose first rows hold finite numbers in the columns used,
        where :meth:`add_frame` would decide the same from names alone: the
        signal is named (or is the only column besides the time) and the time
        unit is given, written in the time column's name, or (``auto``) seconds
        because one of ``times`` (the time column's numbers) has a fractional
        part. The rows are then added with :meth:`add_numbers`.

        Raises
        ------
        ValueError
            If these rows do not decide the unit (whole numbers, ``auto``).
        """
        self._choose(names, None)
        if self.time_name is not None and self.unit == "auto":
            assert times is not None
            named = self.naming.unit_from_name(self.time_name)
            if named is None and bool(np.all(times == np.round(times))):
                raise ValueError("whole-number times need a table to decide their unit")
            # As parse_time_unit decides for a column with a fractional number.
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
        self._started = True

    def _rate_times(self, rows: np.ndarray) -> np.ndarray:
        # t = k / rate for the k-th data row, counting rows that are dropped later.
        return (rows - 1).astype(np.float64) / float(self.request.rate)  # type: ignore[arg-type]

    def _next_rows(self, n: int) -> np.ndarray:
        rows = np.arange(self.rows + 1, self.rows + n + 1)
        self.rows += n
        return rows

    def add_frame(self, frame: pd.DataFrame, *, whole: bool = False) -> Samples:
        """Add the next rows as a table; return their samples after the NaN policy.

        ``whole`` says the table is the whole log (only for the count of bad rows
        in messages). Raises as :func:`signal_from_frame` does.
        """
        frame = frame.set_axis(unique_names(frame.columns), axis=1)
        first = not self._started
        if first:
            self._start(frame)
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
            self._cells = (frame[self.time_name].reset_index(drop=True), t, first_row)
            if first:
                self.unit = read.unit
                if read.note:
                    self._notes.append(read.note)
        assert self.signal_name is not None
        y = signal_values(
            frame[self.signal_name], name=self.signal_name, source=self.source, column_checks=first
        )
        s = Samples(no_negative_zero(t), no_negative_zero(y), rows)
        return self._keep(s, frame, whole, far)

    def add_numbers(self, times: np.ndarray | None, values: np.ndarray) -> Samples:
        """Add the next rows already read as finite float64 numbers (a stream's fast path).

        ``times`` are in :attr:`unit` (``s``, ``ms``, ``us`` or ``ns``, below
        2**53 if not seconds), or None when times come from the rate. The first
        rows must come through :meth:`add_frame`.
        """
        if not self._started:
            raise RuntimeError("the first rows must be added with add_frame")
        rows = self._next_rows(values.size)
        if self.time_name is None:
            t = self._rate_times(rows)
        else:
            assert times is not None
            t = times if self.unit == "s" else seconds_from_numbers(times, self.unit)
            self._cells = (times, t, int(rows[0])) if rows.size else None
        s = Samples(no_negative_zero(t), no_negative_zero(values), rows)
        self._check(s)
        return s

    def _skip_unsampled(self, s: Samples, frame: pd.DataFrame) -> pd.DataFrame:
        """Drop the rows where the signal's cell is empty, if the naming says they hold no sample.

        (A PlotJuggler export, for one, has a row for each sample of any topic
        and leaves the cells of the other topics empty.) No NaN policy applies
        to such rows; a cell with text or ``nan`` in it is still a bad value.
        """
        if self.naming.sparse_rows(self.time_name) is None:
            return frame
        assert self.signal_name is not None
        empty = ~present(frame[self.signal_name])
        if not empty.any():
            return frame
        if not self._unsampled:
            self._first_unsampled = int(s.rows[empty][0])
        self._unsampled += int(empty.sum())
        s.keep(~empty)
        return frame[~empty]

    def _keep(
        self, s: Samples, frame: pd.DataFrame, whole: bool, far: np.ndarray | None
    ) -> Samples:
        """Apply the NaN policy (interpolation comes later) and check the times.

        ``far`` marks times out of range (see :class:`~vibtool.series.timebase.TimeColumn`).
        """
        if far is not None and self.naming.sparse_rows(self.time_name) is not None:
            far = far[present(frame[self.signal_name])]  # as _skip_unsampled keeps rows
        frame = self._skip_unsampled(s, frame)
        bad_t, bad_y = ~np.isfinite(s.t), ~np.isfinite(s.y)
        policy = self.request.nan
        if policy == "error":
            bad = bad_t | bad_y
            if bad.any():
                first = int(np.flatnonzero(bad)[0])
                self._check(Samples(s.t[:first], s.y[:first], s.rows[:first]))
                where = [("time", self.time_name, bad_t), ("signal", self.signal_name, bad_y)]
                raise bad_value_error(
                    frame, where, s.rows, self.source, whole=whole, out_of_range=far
                )
        else:
            drop = bad_t | bad_y if policy == "drop" else bad_t
            if drop.any():
                if not self._dropped:
                    self._first_dropped = int(s.rows[drop][0])
                self._dropped += int(drop.sum())
                s.keep(~drop)
        self._check(s)
        return s

    def _stamps(self, rows: np.ndarray) -> np.ndarray:
        """The exact stamps (ns since 1970) of the time cells of these rows of the last chunk."""
        assert self._cells is not None
        cells, seconds, first = self._cells
        at = rows - first
        picked = cells.iloc[at] if not isinstance(cells, np.ndarray) else cells[at]
        return stamps_ns(picked, self.unit, seconds[at])

    def _check(self, s: Samples) -> None:
        """Report times as the clock says, drop repeats (``dedupe``), check times increase."""
        if self._clock is not None and s.t.size:
            rows = s.rows
            s.t = self._clock.reported(s.t, lambda: self._stamps(rows))
        if self.request.dedupe:
            repeat = repeats(s, self._last)
            if repeat.any():
                if not self._repeats:
                    self._first_repeat = int(s.rows[repeat][0])
                self._repeats += int(repeat.sum())
                s.keep(~repeat)
        check_increasing(s, self.source, self._last)
        self._check_scale(s)
        if s.t.size:
            self._last = Last(float(s.t[-1]), float(s.y[-1]), int(s.rows[-1]))
            self.samples += s.t.size

    def _check_scale(self, s: Samples) -> None:
        """Refuse absurd time scales (see :mod:`~vibtool.series.bounds`) before anyone sizes from them.

        The sample period is checked once, on the first samples that make two
        (the whole log offline, the first chunk of a stream, whose median step is
        the stream's ``T_s``); the span on every chunk, so both name the same row.
        """
        if not s.t.size:
            return
        unit = self.unit if self.time_name is not None else None
        how = TimesFrom(unit, self.request.rate, self.time_name)
        if self._start_at is None:
            self._start_at = (float(s.t[0]), int(s.rows[0]))
        check_duration(s.t, s.rows, self._start_at, how, source=self.source)
        if not self._period_checked and self.samples + s.t.size >= 2:
            t = s.t if self._last is None else np.concatenate(([self._last.t], s.t))
            check_sample_period(t, how, source=self.source)
            self._period_checked = True

    def check_length(self) -> None:
        """Raise unless at least 2 samples were kept."""
        check_length(self.samples, self.source)
