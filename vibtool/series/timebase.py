"""Times of a log as float64 seconds: numbers in a unit, dates and times, and unit guessing.

A time column of numbers is in seconds unless its unit is given, written in
its name (the log's :class:`~vibtool.series.naming.ColumnNaming` reads it) or,
for integers, plainly nanoseconds; text and datetime columns are dates, read
as seconds since 1970-01-01 UTC. Each cell gives the same seconds whether it
is read alone or in a column, so that a stream read in chunks agrees with the
whole log.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import DataError, InputError, arg
from .cells import EXACT_FLOAT_INTS, describe, present
from .choices import TIME_UNITS
from .naming import PLAIN_NAMING, ColumnNaming

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["guess_numeric_unit", "parse_time", "parse_time_unit", "seconds_from_numbers"]

_DIVISORS = {"s": 1, "ms": 10**3, "us": 10**6, "ns": 10**9}
_DATETIME_NOTE = (
    "time column {name!r} read as dates and times, in seconds since 1970-01-01 UTC "
    "(times without a zone taken as UTC)"
)


def _unparseable(
    column: pd.Series,
    seconds: np.ndarray,
    *,
    name: str,
    what: str,
    strict: bool,
    column_checks: bool = True,
) -> None:
    """Raise on cells that hold something but did not parse.

    Strict: on the first such cell. Else only when no cell parses and
    ``column_checks`` (a chunk of a stream after the first may be all bad cells).
    """
    failed = present(column) & np.isnan(seconds)
    if not failed.any():
        return
    if not strict and (not column_checks or not np.isnan(seconds).all()):
        return
    row = int(np.flatnonzero(failed)[0])
    raw = column.iloc[row]
    raise DataError(
        f"time column {name!r}: cannot read {describe(raw)} at row {row + 1} as {what}; "
        f"pass {arg('time_unit')} (one of {', '.join(TIME_UNITS)}) or choose another column "
        f"with {arg('time')}"
    )


def _integer_seconds(values: np.ndarray, divisor: int) -> np.ndarray:
    # Split whole and fractional seconds in integers first: int64 nanoseconds since
    # the epoch (~1.5e18) lose digits if divided as floats in one go.
    whole, frac = np.divmod(values.astype(np.int64), divisor)
    return whole.astype(np.float64) + frac.astype(np.float64) / divisor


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
            else f"time column {name!r} read as {named_unit} (from its name)"
        )
        return named_unit, note
    if not integral:
        return "s", None
    finite = values[np.isfinite(values)]
    step = float(np.median(np.abs(np.diff(finite)))) if finite.size > 1 else 0.0
    top = float(np.max(np.abs(finite))) if finite.size else 0.0
    if step >= 1e4 or top >= 1e15:
        return "ns", f"time column {name!r} read as integer nanoseconds"
    if not typed_int:
        return "s", None  # whole-number floats such as 0.0, 1.0 are plainly seconds
    # A note, not an error: notes are printed as they are, so the flag is spelled out.
    return "s", (
        f"time column {name!r} holds integers, read as seconds "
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


def _numeric_seconds(
    column: pd.Series, unit: str, name: str, naming: ColumnNaming
) -> tuple[np.ndarray, str, str | None]:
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
            exact = column.iloc[big].to_numpy(dtype=np.int64)
            seconds[big] = _integer_seconds(exact, divisor)
    return seconds, unit, note


def _datetime_seconds(parsed: pd.Series) -> np.ndarray:
    """Seconds since 1970-01-01 UTC; NaN where ``parsed`` is NaT."""
    if getattr(parsed.dt, "tz", None) is not None:
        parsed = parsed.dt.tz_convert("UTC").dt.tz_localize(None)
    stamps = parsed.to_numpy(dtype="datetime64[ns]")
    missing = np.isnat(stamps)
    seconds = _integer_seconds(np.where(missing, 0, stamps.view(np.int64)), 10**9)
    seconds[missing] = np.nan
    return seconds


def _parse_datetimes(text: pd.Series) -> pd.Series:
    import pandas as pd

    # ISO 8601 is unambiguous and fast; "mixed" catches the rest element by element
    # (e.g. "01/20/2021 10:11:32.332", read month first). Naive times count as UTC.
    parsed = pd.to_datetime(text, format="ISO8601", utc=True, errors="coerce")
    retry = parsed.isna() & text.notna()
    if retry.any():
        parsed = parsed.astype("datetime64[ns, UTC]")
        parsed[retry] = pd.to_datetime(text[retry], format="mixed", utc=True, errors="coerce")
    return parsed


def _text_seconds(
    column: pd.Series,
    unit: str,
    name: str,
    strict: bool,
    column_checks: bool,
    naming: ColumnNaming,
) -> tuple[np.ndarray, str, str | None]:
    import pandas as pd

    text = column.astype("string").str.strip().replace({"": pd.NA})
    numbers = pd.to_numeric(text, errors="coerce")
    dates = None
    if unit == "auto" and numbers.notna().sum() < text.notna().sum():
        # A numeric column with a few junk cells stays numeric; mostly dates are dates.
        dates = _parse_datetimes(text)
        if dates.notna().sum() > numbers.notna().sum():
            unit = "datetime"
    if unit == "datetime":
        seconds = _datetime_seconds(_parse_datetimes(text) if dates is None else dates)
        _unparseable(
            column,
            seconds,
            name=name,
            what="a date and time",
            strict=strict,
            column_checks=column_checks,
        )
        return seconds, "datetime", _DATETIME_NOTE.format(name=name)
    seconds, unit, note = _numeric_seconds(numbers, unit, name, naming)
    _unparseable(
        column, seconds, name=name, what="a number", strict=strict, column_checks=column_checks
    )
    return seconds, unit, note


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
        Raise on the first cell that holds something unparseable. When false such
        cells become NaN (for the NaN policy to handle), unless no cell parses.
    column_checks : bool
        False for a later chunk of a stream whose ``unit`` was already decided:
        each cell is read on its own, so a chunk of nothing but bad or empty
        cells gives NaN (not an error) when not ``strict``.
    naming : ColumnNaming
        Reads a unit written in ``name``.

    Returns
    -------
    seconds : ndarray
        float64 seconds; NaN for empty cells (and unparseable ones if not strict).
    unit : str
        The unit used (what ``auto`` resolved to), so a stream can keep reading
        later chunks the same way.
    note : str or None
        How the column was read, when that was a guess worth telling the user.

    Raises
    ------
    InputError
        On an unknown unit.
    DataError
        On an unparseable cell (the message gives its 1-based row), or when the
        unit does not fit the column's type (e.g. ``ms`` for datetimes).
    """
    import pandas as pd

    types = pd.api.types
    if unit not in TIME_UNITS:
        raise InputError(f"unknown time unit {unit!r}; use one of {', '.join(TIME_UNITS)}")
    column = column.reset_index(drop=True)
    if types.is_datetime64_any_dtype(column):
        if unit not in ("auto", "datetime"):
            raise DataError(
                f"time column {name!r} holds dates and times; use "
                f"{arg('time_unit', 'datetime')} or auto"
            )
        return _datetime_seconds(column), "datetime", _DATETIME_NOTE.format(name=name)
    if types.is_timedelta64_dtype(column):
        seconds = column.dt.total_seconds().to_numpy(dtype=np.float64, na_value=np.nan)
        return seconds, "s", None
    if types.is_bool_dtype(column):
        raise DataError(
            f"time column {name!r} holds true/false values, not times; pass {arg('time', 'NAME')}"
        )
    if types.is_numeric_dtype(column):
        if unit == "datetime":
            if not column_checks and column.isna().all():
                return np.full(len(column), np.nan), unit, None  # empty cells only
            raise DataError(
                f"time column {name!r} holds numbers, not dates; use {arg('time_unit')} s, "
                f"ms, us or ns"
            )
        return _numeric_seconds(column, unit, name, naming)
    return _text_seconds(column, unit, name, strict, column_checks, naming)
