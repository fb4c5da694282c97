"""A log's times as float64 seconds, and the time model: one zero for every output and option of a run.

Reading: a time column of numbers is in seconds unless its unit is given,
written in its name (the log's :class:`~vibtool.series.columns.ColumnNaming`
reads it) or, for integers, plainly nanoseconds; text and datetime columns are
dates, seconds since 1970-01-01 UTC. Each cell gives the same seconds whether
it is read alone or in a column, so a stream read in chunks agrees with the
whole log. Dates and stamps in ms, us or ns outside
:data:`~vibtool.series.columns.EPOCH_RANGE_S` of 1970 (what int64 nanoseconds
hold) are marked out of range, not wrapped.

The model: everything a run prints, writes or takes (summary, timelines, plot
axes, ``--calm``/``--vibrating``, ``--start``/``--end``, notes, ``start_utc``)
uses one axis. A table whose time column holds run times keeps them as they
are; a log on an absolute clock (a bag, MCAP, ``ros2 topic echo --csv``, a
table of stamps since 1970: :func:`is_epoch`) is timed from its first sample,
t = 0, and says once when that was (``start_utc``); a table read at ``--rate``
starts at t = 0. So a span printed by one command is a segment of another as
it stands. Offsets from the first sample are computed in integer nanoseconds,
one rounding per cell (whole numbers and typed dates exactly, the rest to the
microsecond, which is all float64 holds of a time since 1970).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import TYPE_CHECKING

import numpy as np

from ..errors import DataError, InputError, arg, quote
from .columns import (
    EPOCH_FROM_S,
    EPOCH_RANGE_S,
    EPOCH_UNTIL_S,
    EXACT_FLOAT_INTS,
    PLAIN_NAMING,
    RANGE_NOTE,
    ColumnNaming,
    describe,
    name_of,
    present,
)
from .request import TIME_UNITS

if TYPE_CHECKING:
    import pandas as pd

#: Text longer than this many characters is not read as a date (no date is that long,
#: and date parsing is quadratic in a cell's length).
MAX_TIME_TEXT = 100

_DIVISORS = {"s": 1, "ms": 10**3, "us": 10**6, "ns": 10**9}
_NS_PER = {"s": 10**9, "ms": 10**6, "us": 10**3, "ns": 1}


def _datetime_note(name: str) -> str:
    return (
        f"time column {name_of(name)} read as dates and times, in seconds since 1970-01-01 UTC "
        f"(times without a zone taken as UTC)"
    )


@dataclass(frozen=True)
class TimeColumn:
    """A time column read as seconds (NaN for empty, unparseable and out-of-range cells),
    the unit ``auto`` resolved to, the note worth telling, and the out-of-range cells."""

    seconds: np.ndarray
    unit: str
    note: str | None
    out_of_range: np.ndarray


def _unparseable(
    column: pd.Series,
    seconds: np.ndarray,
    *,
    name: str,
    what: str,
    strict: bool,
    column_checks: bool = True,
    out_of_range: np.ndarray | None = None,
) -> None:
    """Raise on cells that hold something but did not parse.

    Strict: on the first such cell (out of range included). Else only when no
    cell parses and ``column_checks`` (a chunk of a stream after the first may be
    all bad cells).
    """
    far = np.zeros(len(seconds), dtype=bool) if out_of_range is None else out_of_range
    failed = present(column) & np.isnan(seconds)
    if not failed.any():
        return
    if strict and far.any() and int(np.flatnonzero(far)[0]) == int(np.flatnonzero(failed)[0]):
        row = int(np.flatnonzero(far)[0])
        raise DataError(
            f"time column {name_of(name)}: {describe(column.iloc[row])} at row {row + 1} is "
            f"{RANGE_NOTE}; check the log's clock or pass {arg('time_unit')}"
        )
    if not strict and (not column_checks or not (np.isnan(seconds) & ~far).all()):
        return
    row = int(np.flatnonzero(failed & ~far)[0]) if (failed & ~far).any() else -1
    if row < 0:
        return
    raw = column.iloc[row]
    raise DataError(
        f"time column {name_of(name)}: cannot read {describe(raw)} at row {row + 1} as {what}; "
        f"pass {arg('time_unit')} (one of {', '.join(TIME_UNITS)}) or choose another column "
        f"with {arg('time')}"
    )


def _integer_seconds(values: np.ndarray, divisor: int) -> np.ndarray:
    # Split whole and fractional seconds in integers first: int64 nanoseconds since
    # the epoch (~1.5e18) lose digits if divided as floats in one go. Unsigned
    # values (2**63 and more) stay unsigned: as int64 they would wrap.
    ints = values if values.dtype == np.uint64 else values.astype(np.int64)
    whole, frac = np.divmod(ints, divisor)
    return whole.astype(np.float64) + frac.astype(np.float64) / divisor


def _outside(seconds: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return np.abs(seconds) > EPOCH_RANGE_S


def guess_numeric_unit(
    values: np.ndarray, *, integral: bool, typed_int: bool, name: str, named_unit: str | None
) -> tuple[str, str | None]:
    """The unit ``auto`` stands for in a column of numbers (float64, NaN where missing),
    and a note if it was a guess; a unit the column's name gives wins."""
    if named_unit is not None:
        note = (
            None
            if named_unit == "s"
            else f"time column {name_of(name)} read as {named_unit} (from its name)"
        )
        return named_unit, note
    if not integral:
        return "s", None
    finite = values[np.isfinite(values)]
    step = float(np.median(np.abs(np.diff(finite)))) if finite.size > 1 else 0.0
    top = float(np.max(np.abs(finite))) if finite.size else 0.0
    if step >= 1e4 or top >= 1e15:
        return "ns", f"time column {name_of(name)} read as integer nanoseconds"
    if finite.size and EPOCH_FROM_S <= float(finite[0]) / 1e3 < EPOCH_UNTIL_S:  # as s: centuries
        unit = "integer milliseconds since 1970 (pass --time-unit s if they are seconds)"
        return "ms", f"time column {name_of(name)} read as {unit}"
    if not typed_int:
        return "s", None  # whole-number floats such as 0.0, 1.0 are plainly seconds
    # A note, not an error: notes are printed as they are, so the flag is spelled out.
    return "s", (
        f"time column {name_of(name)} holds integers, read as seconds "
        f"(pass --time-unit ms, us or ns if they are not)"
    )


def seconds_from_numbers(values: np.ndarray, unit: str) -> np.ndarray:
    """float64 numbers in ``unit`` as seconds, one correctly rounded division per cell.

    So a cell gives the same seconds alone or in a column of integers or of
    floats; integers of 2**53 and more are kept as integers by the readers and
    split by :func:`read_time_column` instead.
    """
    return values / _DIVISORS[unit]


def _numeric_seconds(column: pd.Series, unit: str, name: str, naming: ColumnNaming) -> TimeColumn:
    import pandas as pd

    values = column.to_numpy(dtype=np.float64, na_value=np.nan)
    is_int = pd.api.types.is_integer_dtype(column)
    finite = values[np.isfinite(values)]
    integral = is_int or (finite.size > 0 and bool(np.all(finite == np.round(finite))))
    note = None
    if unit == "auto":
        unit, note = guess_numeric_unit(
            values,
            integral=integral,
            typed_int=is_int,
            name=name,
            named_unit=naming.unit_from_name(name),
        )
    seconds = seconds_from_numbers(values, unit)
    divisor = _DIVISORS[unit]
    if is_int and divisor != 1:
        big = np.flatnonzero(np.abs(values) >= EXACT_FLOAT_INTS)
        if big.size:
            unsigned = pd.api.types.is_unsigned_integer_dtype(column)
            exact = column.iloc[big].to_numpy(dtype=np.uint64 if unsigned else np.int64)
            seconds[big] = _integer_seconds(exact, divisor)
    far = _outside(seconds) if divisor != 1 else np.zeros(seconds.size, dtype=bool)
    seconds[far] = np.nan
    return TimeColumn(seconds, unit, note, far)


def _naive_utc(dates: pd.Series) -> np.ndarray:
    if getattr(dates.dt, "tz", None) is not None:
        dates = dates.dt.tz_convert("UTC").dt.tz_localize(None)
    return dates.to_numpy()


def _datetime_seconds(parsed: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    """Seconds since 1970-01-01 UTC (NaN where ``parsed`` is NaT), and the out-of-range mask.

    Read in the column's own resolution (pandas keeps dates in s, ms, us or ns),
    never through nanoseconds, which would wrap a date past 2262 silently.
    """
    stamps = _naive_utc(parsed)
    if np.datetime_data(stamps.dtype)[0] not in _DIVISORS:
        stamps = stamps.astype("datetime64[s]")  # days, minutes: whole seconds hold them
    divisor = _DIVISORS[np.datetime_data(stamps.dtype)[0]]
    missing = np.isnat(stamps)
    seconds = _integer_seconds(np.where(missing, 0, stamps.view(np.int64)), divisor)
    seconds[missing] = np.nan
    far = _outside(seconds)
    seconds[far] = np.nan
    return seconds, far


def _date_seconds(text: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    import pandas as pd

    text = text.where(text.str.len() <= MAX_TIME_TEXT)
    # ISO 8601 is unambiguous and fast; "mixed" catches the rest element by element
    # (e.g. "01/20/2021 10:11:32.332", read month first). Naive times count as UTC.
    # Each part is read in its own resolution, so no cell is cast through another's.
    seconds, far = _datetime_seconds(
        pd.to_datetime(text, format="ISO8601", utc=True, errors="coerce")
    )
    retry = np.isnan(seconds) & ~far & text.notna().to_numpy(dtype=bool)
    if retry.any():
        again = pd.to_datetime(text[retry], format="mixed", utc=True, errors="coerce")
        seconds[retry], far[retry] = _datetime_seconds(again)
    return seconds, far


def _text_seconds(
    column: pd.Series,
    unit: str,
    name: str,
    strict: bool,
    column_checks: bool,
    naming: ColumnNaming,
) -> TimeColumn:
    import pandas as pd

    text = column.astype("string").str.strip().replace({"": pd.NA})
    numbers = pd.to_numeric(text, errors="coerce")
    dates = None
    if unit == "auto" and numbers.notna().sum() < text.notna().sum():
        # A numeric column with a few junk cells stays numeric; mostly dates are dates.
        dates = _date_seconds(text)
        if int((~np.isnan(dates[0]) | dates[1]).sum()) > numbers.notna().sum():
            unit = "datetime"
    if unit == "datetime":
        seconds, far = _date_seconds(text) if dates is None else dates
        _unparseable(
            column,
            seconds,
            name=name,
            what="a date and time",
            strict=strict,
            column_checks=column_checks,
            out_of_range=far,
        )
        return TimeColumn(seconds, "datetime", _datetime_note(name), far)
    read = _numeric_seconds(numbers, unit, name, naming)
    _unparseable(
        column,
        read.seconds,
        name=name,
        what="a number",
        strict=strict,
        column_checks=column_checks,
        out_of_range=read.out_of_range,
    )
    return read


def read_time_column(
    column: pd.Series,
    unit: str = "auto",
    *,
    name: str,
    strict: bool = True,
    column_checks: bool = True,
    naming: ColumnNaming = PLAIN_NAMING,
) -> TimeColumn:
    """Convert a time column to float64 seconds.

    ``unit`` ``auto``: floats are seconds; integers are seconds unless they look
    like nanoseconds (median step >= 1e4 or a value >= 1e15) or milliseconds
    since 1970; a unit written in the name (as ``naming`` reads it) wins; text
    and datetime columns are dates (ISO 8601, else per element). ``strict``
    raises :class:`DataError` on the first cell that holds something
    unparseable or out of range (its 1-based row named); otherwise such cells
    are NaN unless no cell parses. ``column_checks`` false is for a later chunk
    of a stream whose unit was decided: a chunk of only bad or empty cells is
    then NaN, not an error.
    """
    import pandas as pd

    types = pd.api.types
    if unit not in TIME_UNITS:
        raise InputError(f"unknown time unit {quote(unit)}; use one of {', '.join(TIME_UNITS)}")
    column = column.reset_index(drop=True)
    none = np.zeros(len(column), dtype=bool)
    if types.is_datetime64_any_dtype(column):
        if unit not in ("auto", "datetime"):
            raise DataError(
                f"time column {name_of(name)} holds dates and times; use "
                f"{arg('time_unit', 'datetime')} or auto"
            )
        seconds, far = _datetime_seconds(column)
        if strict:
            _unparseable(column, seconds, name=name, what="", strict=True, out_of_range=far)
        return TimeColumn(seconds, "datetime", _datetime_note(name), far)
    if types.is_timedelta64_dtype(column):
        seconds = column.dt.total_seconds().to_numpy(dtype=np.float64, na_value=np.nan)
        return TimeColumn(seconds, "s", None, none)
    if types.is_bool_dtype(column):
        raise DataError(
            f"time column {name_of(name)} holds true/false values, not times; pass "
            f"{arg('time', 'NAME')}"
        )
    if types.is_numeric_dtype(column):
        if unit == "datetime":
            if not column_checks and column.isna().all():
                return TimeColumn(np.full(len(column), np.nan), unit, None, none)  # empty cells
            raise DataError(
                f"time column {name_of(name)} holds numbers, not dates; use "
                f"{arg('time_unit')} s, ms, us or ns"
            )
        read = _numeric_seconds(column, unit, name, naming)
        if strict:
            _unparseable(
                column,
                read.seconds,
                name=name,
                what="",
                strict=True,
                out_of_range=read.out_of_range,
            )
        return read
    return _text_seconds(column, unit, name, strict, column_checks, naming)


def iso_utc(ns: int) -> str:
    """ISO 8601 UTC with nanoseconds, from integer ns since the epoch (no float rounding)."""
    sec, frac = divmod(int(ns), 1_000_000_000)
    return datetime.fromtimestamp(sec, UTC).strftime("%Y-%m-%dT%H:%M:%S") + f".{frac:09d}Z"


def start_utc(ns: int | None) -> str | None:
    """:func:`iso_utc` of ``ns``, or None for a log that does not know its absolute start."""
    return None if ns is None else iso_utc(ns)


def is_epoch(first_s: float, unit: str) -> bool:
    """Whether a time column is stamps since 1970, judged by its first sample (s).

    Dates are; numbers are from :data:`EPOCH_FROM_S` up to :data:`EPOCH_UNTIL_S`
    (no run lasts 31 years before its first sample).
    """
    if unit == "datetime":
        return True
    return EPOCH_FROM_S <= first_s < EPOCH_UNTIL_S


def _numbers_ns(values: np.ndarray, unit: str) -> np.ndarray:
    """int64 ns of numbers in ``unit`` (finite, within range): exact if whole, else to the us."""
    per = _NS_PER[unit]
    if values.dtype.kind in "iu":
        return values.astype(np.int64) * np.int64(per)
    whole = np.floor(values)
    frac = values - whole  # exact
    us = np.round(frac * (per / 1000)) if per >= 1000 else np.zeros_like(frac)
    return whole.astype(np.int64) * np.int64(per) + us.astype(np.int64) * np.int64(1000)


def _seconds_ns(seconds: np.ndarray) -> np.ndarray:
    """int64 ns of float seconds since 1970, to the microsecond."""
    whole = np.floor(seconds)
    us = np.round((seconds - whole) * 1e6)
    return whole.astype(np.int64) * np.int64(10**9) + us.astype(np.int64) * np.int64(1000)


def stamps_ns(raw: pd.Series | np.ndarray, unit: str, seconds: np.ndarray) -> np.ndarray:
    """Each cell's time as int64 ns since 1970 (see the module for the rounding).

    ``raw`` are the cells as read, ``seconds`` the same cells as
    :func:`read_time_column` read them; 0 where ``seconds`` is not finite or
    out of range.
    """
    import pandas as pd

    with np.errstate(invalid="ignore"):
        valid = np.isfinite(seconds) & (np.abs(seconds) < EPOCH_RANGE_S)
    out = np.zeros(len(seconds), dtype=np.int64)
    if not valid.any():
        return out
    if isinstance(raw, np.ndarray):
        numbers: np.ndarray | None = raw
    elif unit == "datetime":
        numbers = None
        if pd.api.types.is_datetime64_any_dtype(raw):
            stamps = _naive_utc(raw.reset_index(drop=True))
            res = np.datetime_data(stamps.dtype)[0]
            if res in _NS_PER:
                ints = stamps.view(np.int64)[valid]
                out[valid] = ints * np.int64(_NS_PER[res])
                return out
    elif pd.api.types.is_numeric_dtype(raw) and not pd.api.types.is_bool_dtype(raw):
        numbers = raw.to_numpy()
    else:
        text = raw.astype("string").str.strip().replace({"": pd.NA})
        numbers = pd.to_numeric(text, errors="coerce").to_numpy()
    if numbers is None or unit == "datetime" or numbers.dtype.kind not in "iuf":
        out[valid] = _seconds_ns(seconds[valid])
        return out
    picked = numbers[valid]
    if picked.dtype.kind == "u":
        picked = picked.astype(np.int64)  # within range, so below 2**63
    out[valid] = _numbers_ns(picked, unit)
    return out


class TableClock:
    """A table's time column as the samples' times, read chunk by chunk (see the module).

    The first chunk decides the unit ``auto`` stands for, the first sample
    whether the times are stamps since 1970 (:attr:`epoch`; then
    :attr:`start_ns` is the first sample's time in ns since 1970).
    """

    def __init__(self, name: str, unit: str = "auto", naming: ColumnNaming = PLAIN_NAMING) -> None:
        self.name = name
        self.unit = unit
        self.naming = naming
        self.note: str | None = None
        self.epoch: bool | None = None
        self.start_ns: int | None = None
        self._started = False
        self._origin_s = 0.0

    def start(self, unit: str, note: str | None) -> None:
        """Take ``unit`` as decided without reading a chunk (a stream's first plain numbers)."""
        self.unit, self.note, self._started = unit, note, True

    @property
    def start_note(self) -> str | None:
        """What the note on stamps since 1970 says, once the first sample decided."""
        if not self.epoch or self.start_ns is None:
            return None
        return (
            f"time column {name_of(self.name)} holds times since 1970: t is seconds from the "
            f"first sample, at {iso_utc(self.start_ns)}"
        )

    def read(self, column: pd.Series, *, strict: bool = False) -> TimeColumn:
        """The next chunk's times as absolute seconds (see :func:`read_time_column`)."""
        read = read_time_column(
            column,
            self.unit,
            name=self.name,
            strict=strict,
            column_checks=not self._started,
            naming=self.naming,
        )
        if not self._started:
            self.unit, self.note, self._started = read.unit, read.note, True
        return read

    def reported(self, seconds: np.ndarray, stamps: Callable[[], np.ndarray]) -> np.ndarray:
        """The times to report for consecutive finite samples as :meth:`read` gave them.

        ``stamps`` gives their :func:`stamps_ns`, called only for stamps since 1970,
        which are reported as seconds from the first sample.
        """
        if self.epoch is None and seconds.size:
            self.epoch = is_epoch(float(seconds[0]), self.unit)
            if self.epoch:
                self._origin_s = float(seconds[0])
                self.start_ns = int(stamps()[0])
        if not self.epoch or not seconds.size:
            return seconds
        assert self.start_ns is not None
        ns = stamps()
        with np.errstate(invalid="ignore"):
            exact = np.isfinite(seconds) & (np.abs(seconds) < EPOCH_RANGE_S)
        out = (ns - np.int64(self.start_ns)).astype(np.float64) / 1e9
        return np.where(exact, out, seconds - self._origin_s)

    def whole(self, column: pd.Series) -> np.ndarray:
        """A whole time column (not strict) as the times to report, NaN where unreadable."""
        column = column.reset_index(drop=True)
        read = self.read(column)
        out = np.full(len(column), np.nan)
        kept = np.flatnonzero(np.isfinite(read.seconds))
        out[kept] = self.reported(
            read.seconds[kept],
            lambda: stamps_ns(column.iloc[kept], self.unit, read.seconds[kept]),
        )
        return out
