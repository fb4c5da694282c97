"""Times of a log as float64 seconds: numbers in a unit, dates and times, and unit guessing.

A time column of numbers is in seconds unless its unit is given, written in
its name (the log's :class:`~vibtool.series.naming.ColumnNaming` reads it) or,
for integers, plainly nanoseconds; text and datetime columns are dates, read
as seconds since 1970-01-01 UTC. Each cell gives the same seconds whether it
is read alone or in a column, so that a stream read in chunks agrees with the
whole log.

Dates and numbers in ms, us or ns are stamps since 1970, and such a stamp must
lie within :data:`~vibtool.series.cells.EPOCH_RANGE_S` of it (1677-09-21 to
2262-04-11, what int64 nanoseconds hold, as pandas, ROS and vibtool's outputs
keep times): a stamp outside is not silently wrapped but marked out of range
(:attr:`TimeColumn.out_of_range`), a bad time that messages explain. Text longer
than :data:`MAX_TIME_TEXT` characters is no date and is not parsed as one (date
parsing is quadratic in a cell's length).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import DataError, InputError, arg, quote
from .cells import (
    EPOCH_FROM_S,
    EPOCH_RANGE_S,
    EPOCH_UNTIL_S,
    EXACT_FLOAT_INTS,
    RANGE_NOTE,
    describe,
    name_of,
    present,
)
from .choices import TIME_UNITS
from .naming import PLAIN_NAMING, ColumnNaming

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "MAX_TIME_TEXT",
    "TimeColumn",
    "guess_numeric_unit",
    "parse_time",
    "parse_time_unit",
    "read_time_column",
    "seconds_from_numbers",
]

#: Text longer than this many characters is not read as a date (no date is that long).
MAX_TIME_TEXT = 100

_DIVISORS = {"s": 1, "ms": 10**3, "us": 10**6, "ns": 10**9}


def _datetime_note(name: str) -> str:
    return (
        f"time column {name_of(name)} read as dates and times, in seconds since 1970-01-01 UTC "
        f"(times without a zone taken as UTC)"
    )


@dataclass(frozen=True)
class TimeColumn:
    """A time column read as seconds (see :func:`read_time_column`).

    Attributes
    ----------
    seconds : ndarray
        float64 seconds; NaN for empty, unparseable and out-of-range cells.
    unit : str
        The unit used (what ``auto`` resolved to).
    note : str or None
        How the column was read, when that was a guess worth telling the user.
    out_of_range : ndarray of bool
        Cells holding a date or a stamp in ms, us or ns outside
        :data:`~vibtool.series.cells.EPOCH_RANGE_S` of 1970.
    """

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
    """Mask of finite-or-infinite seconds beyond :data:`EPOCH_RANGE_S` (NaN is not)."""
    with np.errstate(invalid="ignore"):
        return np.abs(seconds) > EPOCH_RANGE_S


def guess_numeric_unit(
    values: np.ndarray, *, integral: bool, typed_int: bool, name: str, named_unit: str | None
) -> tuple[str, str | None]:
    """The unit ``auto`` stands for in a column of numbers, and a note if it was a guess.

    Parameters
    ----------
    values : ndarray
        The column's numbers as float64 (NaN where missing).
    integral : bool
        Whether every finite number is whole.
    typed_int : bool
        Whether the column is stored as integers.
    name : str
        Column name, for the note.
    named_unit : str or None
        The unit the column's name gives (see
        :meth:`~vibtool.series.naming.ColumnNaming.unit_from_name`); it wins.

    Returns
    -------
    unit : str
        ``s``, ``ms``, ``us`` or ``ns``.
    note : str or None
        How the column was read, when the user should know.
    """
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

    So a cell gives the same seconds whether it was read alone or in a column
    of integers or of floats. Only integers of 2**53 and more (epoch
    nanoseconds) are not exact as floats; the table readers keep those as
    integers and :func:`parse_time_unit` splits them into whole and fractional
    seconds instead.

    Parameters
    ----------
    values : ndarray
        float64 numbers.
    unit : str
        ``s``, ``ms``, ``us`` or ``ns``.

    Returns
    -------
    ndarray
        float64 seconds.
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


def _datetime_seconds(parsed: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    """Seconds since 1970-01-01 UTC (NaN where ``parsed`` is NaT), and the out-of-range mask.

    Read in the column's own resolution (pandas keeps dates in s, ms, us or ns),
    never through nanoseconds, which would wrap a date past 2262 silently.
    """
    if getattr(parsed.dt, "tz", None) is not None:
        parsed = parsed.dt.tz_convert("UTC").dt.tz_localize(None)
    stamps = parsed.to_numpy()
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
    """Seconds and out-of-range mask of text cells read as dates (NaN where they are none)."""
    import pandas as pd

    # No date is longer; dateutil's parsing is quadratic in a cell's length.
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


def parse_time(
    column: pd.Series,
    unit: str = "auto",
    *,
    name: str,
    strict: bool = True,
    naming: ColumnNaming = PLAIN_NAMING,
) -> tuple[np.ndarray, str | None]:
    """Convert a time column to float64 seconds (see :func:`parse_time_unit`).

    Parameters
    ----------
    column : pandas.Series
        The time column, rows in file order.
    unit : str
        One of :data:`~vibtool.series.request.TIME_UNITS`.
    name : str
        Column name, for messages.
    strict : bool
        Raise on the first cell that holds something unparseable.
    naming : ColumnNaming
        Reads a unit written in ``name``.

    Returns
    -------
    seconds : ndarray
    note : str or None
    """
    seconds, _, note = parse_time_unit(column, unit, name=name, strict=strict, naming=naming)
    return seconds, note


def parse_time_unit(
    column: pd.Series,
    unit: str = "auto",
    *,
    name: str,
    strict: bool = True,
    column_checks: bool = True,
    naming: ColumnNaming = PLAIN_NAMING,
) -> tuple[np.ndarray, str, str | None]:
    """Convert a time column to float64 seconds (see :func:`read_time_column`).

    Parameters
    ----------
    column : pandas.Series
        The time column, rows in file order.
    unit : str
        One of :data:`~vibtool.series.request.TIME_UNITS` (see :func:`read_time_column`).
    name : str
        Column name, for messages.
    strict : bool
        Raise on the first cell that holds something unparseable or out of range.
    column_checks : bool
        See :func:`read_time_column`.
    naming : ColumnNaming
        Reads a unit written in ``name``.

    Returns
    -------
    seconds : ndarray
        float64 seconds; NaN for empty cells (and unparseable or out-of-range
        ones if not strict).
    unit : str
        The unit used (what ``auto`` resolved to).
    note : str or None
        How the column was read, when that was a guess worth telling the user.
    """
    read = read_time_column(
        column, unit, name=name, strict=strict, column_checks=column_checks, naming=naming
    )
    return read.seconds, read.unit, read.note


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

    Parameters
    ----------
    column : pandas.Series
        The time column, rows in file order.
    unit : str
        ``auto``: floats are seconds; integers are seconds unless they look like
        nanoseconds (median step >= 1e4 or a value >= 1e15); a unit written in
        the name (``time_ms``, ``t [us]``, as ``naming`` reads names) wins; text
        and datetime columns are parsed as dates (ISO 8601, else per element)
        and give seconds since the epoch. ``s``, ``ms``, ``us``, ``ns`` or
        ``datetime`` force the unit.
    name : str
        Column name, for messages.
    strict : bool
        Raise on the first cell that holds something unparseable or out of
        range. When false such cells become NaN (for the NaN policy to handle),
        unless no cell parses.
    column_checks : bool
        False for a later chunk of a stream whose ``unit`` was already decided:
        each cell is read on its own, so a chunk of nothing but bad or empty
        cells gives NaN (not an error) when not ``strict``.
    naming : ColumnNaming
        Reads a unit written in ``name``.

    Returns
    -------
    TimeColumn
        Seconds (NaN for empty cells, and unparseable or out-of-range ones if
        not strict), the unit used (what ``auto`` resolved to, so a stream can
        keep reading later chunks the same way), the note, and which cells were
        out of range.

    Raises
    ------
    InputError
        On an unknown unit.
    DataError
        On an unparseable or out-of-range cell (the message gives its 1-based
        row), or when the unit does not fit the column's type (e.g. ``ms`` for
        datetimes).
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
