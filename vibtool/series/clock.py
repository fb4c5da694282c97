"""A log's times as float64 seconds, and the time model: one zero for every output and option of a run.

Numbers are seconds unless a unit is given, written in the column's name or
(integers) plainly ns or ms since 1970; text and datetimes are dates. A cell
gives the same seconds alone or in a column, so chunks agree with the whole log.
A table of run times keeps them; stamps since 1970 (:func:`is_epoch`) are timed
from the first sample, said once (``start_utc``), offsets computed in integer
ns (whole numbers and typed dates exactly, the rest to the microsecond).
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime
from typing import TYPE_CHECKING

import numpy as np

from ..errors import DataError, arg
from .columns import (
    EPOCH_FROM_S,
    EPOCH_RANGE_S,
    EPOCH_UNTIL_S,
    EXACT_FLOAT_INTS,
    LOG_NAMING,
    ColumnNaming,
    describe,
    name_of,
    present,
)
from .request import TIME_UNITS

if TYPE_CHECKING:
    import pandas as pd

#: Longer text is no date (and date parsing is quadratic in a cell's length).
MAX_TIME_TEXT = 100

_DIVISORS = {"s": 1, "ms": 10**3, "us": 10**6, "ns": 10**9}


def _datetime_note(name: str) -> str:
    return (
        f"time column {name_of(name)} read as dates and times, in seconds since 1970-01-01 UTC "
        f"(times without a zone taken as UTC)"
    )


@dataclass(frozen=True)
class TimeColumn:
    """Seconds (NaN for empty, unparseable and out-of-range cells), the unit ``auto`` resolved
    to, the note worth telling, and the out-of-range cells."""

    seconds: np.ndarray
    unit: str
    note: str | None
    out_of_range: np.ndarray


def _integer_seconds(values: np.ndarray, divisor: int) -> np.ndarray:
    # Split whole and fractional seconds in integers: int64 ns since 1970 (~1.5e18) lose
    # digits if divided as floats. Unsigned values (2**63 and more) would wrap as int64.
    ints = values if values.dtype == np.uint64 else values.astype(np.int64)
    whole, frac = np.divmod(ints, divisor)
    return whole.astype(np.float64) + frac.astype(np.float64) / divisor


def _outside(seconds: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return np.abs(seconds) > EPOCH_RANGE_S


def guess_numeric_unit(
    values: np.ndarray, *, integral: bool, typed_int: bool, name: str, named_unit: str | None
) -> tuple[str, str | None]:
    """The unit ``auto`` stands for in numbers (NaN where missing), and a note if guessed."""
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
    """Numbers in ``unit`` as seconds: one correctly rounded division, so a cell gives the same
    alone or in a column (integers of 2**53 and more are split by :func:`read_time_column`)."""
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
    """Seconds since 1970 (NaN for NaT) and the out-of-range mask, read in the column's own
    resolution: through nanoseconds a date past 2262 would wrap."""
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
    # ISO 8601 is fast; "mixed" reads the rest cell by cell ("01/20/2021 10:11:32.332",
    # month first), each in its own resolution. Naive times count as UTC.
    seconds, far = _datetime_seconds(
        pd.to_datetime(text, format="ISO8601", utc=True, errors="coerce")
    )
    retry = np.isnan(seconds) & ~far & text.notna().to_numpy(dtype=bool)
    if retry.any():
        again = pd.to_datetime(text[retry], format="mixed", utc=True, errors="coerce")
        seconds[retry], far[retry] = _datetime_seconds(again)
    return seconds, far


def _text_seconds(
    column: pd.Series, unit: str, name: str, column_checks: bool, naming: ColumnNaming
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
        read = TimeColumn(seconds, "datetime", _datetime_note(name), far)
    else:
        read = _numeric_seconds(numbers, unit, name, naming)
    # A bad cell is the NaN policy's to judge; a column of which no cell reads is an error.
    unread = np.isnan(read.seconds) & ~read.out_of_range
    failed = present(column) & unread
    if column_checks and failed.any() and unread.all():
        row = int(np.flatnonzero(failed)[0])
        what = "a date and time" if unit == "datetime" else "a number"
        raise DataError(
            f"time column {name_of(name)}: cannot read {describe(column.iloc[row])} at row "
            f"{row + 1} as {what}; pass {arg('time_unit')} (one of {', '.join(TIME_UNITS)}) "
            f"or choose another column with {arg('time')}"
        )
    return read


def read_time_column(
    column: pd.Series,
    unit: str = "auto",
    *,
    name: str,
    column_checks: bool = True,
    naming: ColumnNaming = LOG_NAMING,
) -> TimeColumn:
    """A time column as float64 seconds."""
    import pandas as pd

    types = pd.api.types
    column = column.reset_index(drop=True)
    none = np.zeros(len(column), dtype=bool)
    if types.is_datetime64_any_dtype(column):
        if unit not in ("auto", "datetime"):
            raise DataError(
                f"time column {name_of(name)} holds dates and times; use "
                f"{arg('time_unit', 'datetime')} or auto"
            )
        seconds, far = _datetime_seconds(column)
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
        return _numeric_seconds(column, unit, name, naming)
    return _text_seconds(column, unit, name, column_checks, naming)


def iso_utc(ns: int) -> str:
    """ISO 8601 UTC with nanoseconds, from integer ns since the epoch (no float rounding)."""
    sec, frac = divmod(int(ns), 1_000_000_000)
    return datetime.fromtimestamp(sec, UTC).strftime("%Y-%m-%dT%H:%M:%S") + f".{frac:09d}Z"


def start_utc(ns: int | None) -> str | None:
    """:func:`iso_utc` of ``ns``, or None for a log that does not know its absolute start."""
    return None if ns is None else iso_utc(ns)


def is_epoch(first_s: float, unit: str) -> bool:
    """Whether times are stamps since 1970: dates, or a first sample (s) from
    :data:`EPOCH_FROM_S` to :data:`EPOCH_UNTIL_S` (no run lasts 31 years before it)."""
    if unit == "datetime":
        return True
    return EPOCH_FROM_S <= first_s < EPOCH_UNTIL_S


def _numbers_ns(values: np.ndarray, unit: str) -> np.ndarray:
    """int64 ns of numbers in ``unit`` (finite, within range): exact if whole, else to the us."""
    per = 10**9 // _DIVISORS[unit]
    if values.dtype.kind in "iu":
        return values.astype(np.int64) * np.int64(per)
    whole = np.floor(values)
    frac = values - whole  # exact
    us = np.round(frac * (per / 1000)) if per >= 1000 else np.zeros_like(frac)
    return whole.astype(np.int64) * np.int64(per) + us.astype(np.int64) * np.int64(1000)


def stamps_ns(raw: pd.Series | np.ndarray, unit: str, seconds: np.ndarray) -> np.ndarray:
    """Each cell's time as int64 ns since 1970 from the cells as read (``raw``) and as
    :func:`read_time_column` read them (``seconds``); 0 where those are not finite or in range."""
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
            if res in _DIVISORS:
                ints = stamps.view(np.int64)[valid]
                out[valid] = ints * np.int64(10**9 // _DIVISORS[res])
                return out
    elif pd.api.types.is_numeric_dtype(raw) and not pd.api.types.is_bool_dtype(raw):
        numbers = raw.to_numpy()
    else:
        text = raw.astype("string").str.strip().replace({"": pd.NA})
        numbers = pd.to_numeric(text, errors="coerce").to_numpy()
    if numbers is None or unit == "datetime" or numbers.dtype.kind not in "iuf":
        out[valid] = _numbers_ns(seconds[valid], "s")
        return out
    picked = numbers[valid]
    if picked.dtype.kind == "u":
        picked = picked.astype(np.int64)  # within range, so below 2**63
    out[valid] = _numbers_ns(picked, unit)
    return out


class TableClock:
    """A table's time column as the samples' times, chunk by chunk: the first chunk decides
    the unit, the first sample whether they are stamps since 1970 (:attr:`epoch`; then
    :attr:`start_ns` is its time in ns since 1970)."""

    def __init__(self, name: str, unit: str = "auto", naming: ColumnNaming = LOG_NAMING) -> None:
        self.name = name
        self.unit = unit
        self.naming = naming
        self.note: str | None = None
        self.epoch: bool | None = None
        self.start_ns: int | None = None
        self._started = False
        self._origin_s = 0.0

    def start(self, unit: str, note: str | None) -> None:
        self.unit, self.note, self._started = unit, note, True

    @property
    def start_note(self) -> str | None:
        if not self.epoch or self.start_ns is None:
            return None
        return (
            f"time column {name_of(self.name)} holds times since 1970: t is seconds from the "
            f"first sample, at {iso_utc(self.start_ns)}"
        )

    def read(self, column: pd.Series) -> TimeColumn:
        """The next chunk's times as absolute seconds (see :func:`read_time_column`)."""
        read = read_time_column(
            column,
            self.unit,
            name=self.name,
            column_checks=not self._started,
            naming=self.naming,
        )
        if not self._started:
            self.unit, self.note, self._started = read.unit, read.note, True
        return read

    def reported(
        self, seconds: np.ndarray, cells: pd.Series | np.ndarray, at: np.ndarray
    ) -> np.ndarray:
        """The times to report for consecutive finite samples as :meth:`read` gave them from
        ``cells`` at positions ``at`` (which give times since 1970 their exact stamps)."""
        if self.epoch is None and seconds.size:
            self.epoch = is_epoch(float(seconds[0]), self.unit)
        if not self.epoch or not seconds.size:
            return seconds
        picked = cells[at] if isinstance(cells, np.ndarray) else cells.iloc[at]
        ns = stamps_ns(picked, self.unit, seconds)
        if self.start_ns is None:
            self._origin_s, self.start_ns = float(seconds[0]), int(ns[0])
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
        out[kept] = self.reported(read.seconds[kept], column, kept)
        return out
