"""From a table of logged columns to one clean, evenly sampled signal.

The readers in :mod:`vibtool.readers` turn files into :class:`pandas.DataFrame`
tables; :func:`signal_from_frame` picks the time and signal columns the user
asked for (or the obvious ones), converts times to float seconds, applies the
NaN policy and checks that times strictly increase and are (nearly) uniform,
which is what the observer assumes.

Row numbers in messages are 1-based data rows, the header not counted, so
"row 57" is the 57th line of numbers in a CSV file.

Real logs repeat and skip samples. A time that repeats with the same value is
a message logged twice: an error that suggests ``--dedupe``, which drops such
samples (and notes how many); a repeated time with another value stays an
error. Steps longer than :data:`GAP_FACTOR` ``T_s`` are gaps, counted in the
one jitter warning, which points to ``--resample``. In a PlotJuggler export
(time column ``__time``) an empty signal cell means the topic had no sample
in that row, which is skipped rather than treated as a missing value.

The work is done by a :class:`SampleBuilder`, which ``analyze --stream``
(:mod:`vibtool.readers.csv_stream`) feeds chunk by chunk: every cell is read
on its own, so a stream gives the same samples as the whole table, and what
needs whole columns (column choice, the time unit ``auto`` resolves to) is
decided by the first table it is given.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import warnings
from collections.abc import Collection
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import DataError, InputError, VibtoolWarning
from ..observer.offline import check_samples
from ..observer.windows import sample_period

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "GAP_FACTOR",
    "Gaps",
    "JITTER_TOLERANCE",
    "jitter_message",
    "NAN_POLICIES",
    "PLOTJUGGLER_TIME",
    "SampleBuilder",
    "TIME_COLUMN_NAMES",
    "TIME_SOURCES",
    "TIME_UNITS",
    "Signal",
    "SignalRequest",
    "choose_columns",
    "header_columns",
    "is_time_name",
    "parse_time",
    "parse_time_unit",
    "seconds_from_numbers",
    "signal_from_frame",
    "signal_from_numbers",
    "unit_from_name",
]

#: Column names taken as the time column when ``--time`` is not given (any case),
#: also with a unit at the end (``time_ms``, ``time [s]``, ``t (us)``, ``stamp_ns``).
TIME_COLUMN_NAMES = ("time", "t", "timestamp", "stamp", "__time", "%time", "time_s", "seconds")
TIME_UNITS = ("auto", "s", "ms", "us", "ns", "datetime")
NAN_POLICIES = ("error", "drop", "interpolate")
#: Where message logs take a sample's time: ``header`` (``header.stamp``), ``log``
#: (when the recorder logged it), or ``auto`` (the header where there is one).
TIME_SOURCES = ("auto", "header", "log")
#: A step further than this fraction of ``T_s`` from ``T_s`` counts as jitter.
JITTER_TOLERANCE = 0.05
#: A step longer than this many ``T_s`` is a gap (samples missing), named in the warning.
GAP_FACTOR = 1.5

_DIVISORS = {"s": 1, "ms": 10**3, "us": 10**6, "ns": 10**9}
# "time_ms", "t [us]", "stamp(ns)": a unit written in the name beats guessing.
_UNIT_IN_NAME = re.compile(r"(?:^|[^a-z0-9])(s|ms|us|µs|ns)[\])]?$")
# Integers from this size on are not all exact in float64.
_EXACT_FLOAT_INTS = 2.0**53
_MAX_LISTED = 20
# rostopic echo -p names fields "field.position0" for position[0].
_FIELD_PREFIX = "field."
_INDEX = re.compile(r"\[(\d+)\]")
# "objectLeftFx (N)", "speed [m/s]": a unit in brackets at the end of a column name.
_UNIT_SUFFIX = re.compile(r"\s*[(\[][^()\[\]]*[)\]]\s*$")
#: The time column of a PlotJuggler CSV export: a row per sample of any topic.
PLOTJUGGLER_TIME = "__time"


@dataclass(frozen=True)
class SignalRequest:
    """What the user asked for, usually built from command-line flags.

    Attributes
    ----------
    signal : str or None
        Signal column name, or its 1-based position as a string such as ``"3"``;
        None picks the only numeric column that is not the time.
    time : str or None
        Time column name or 1-based position; None finds it by name
        (:data:`TIME_COLUMN_NAMES`) unless ``rate`` is given.
    time_unit : str
        One of :data:`TIME_UNITS`.
    rate : float or None
        Sample rate in Hz for logs without a time column: ``t = k / rate``.
    nan : str
        What to do with missing or non-numeric values: ``error``, ``drop`` or
        ``interpolate`` (signal values only; bad times can only be dropped).
    resample : bool
        Put the samples on a uniform grid by linear interpolation.
    dedupe : bool
        Drop a sample whose time and value repeat the previous one (a message
        logged twice).
    time_source : str
        For message logs (bags, MCAP): one of :data:`TIME_SOURCES`.
    ros_distro : str or None
        For message logs without type definitions: the ROS distribution whose
        message types to assume; None uses the default.
    ros2_csv : str or None
        A ROS 2 message type such as ``geometry_msgs/msg/WrenchStamped``: the
        input is ``ros2 topic echo --csv`` output of that type (no header).

    Raises
    ------
    InputError
        On an unknown unit or NaN policy, a non-positive rate, or both
        ``time`` and ``rate``.
    """

    signal: str | None = None
    time: str | None = None
    time_unit: str = "auto"
    rate: float | None = None
    nan: str = "error"
    resample: bool = False
    dedupe: bool = False
    time_source: str = "auto"
    ros_distro: str | None = None
    ros2_csv: str | None = None

    def __post_init__(self) -> None:
        if self.time_source not in TIME_SOURCES:
            raise InputError(
                f"unknown time source {self.time_source!r}; use one of {', '.join(TIME_SOURCES)}"
            )
        if self.time_unit not in TIME_UNITS:
            raise InputError(
                f"unknown time unit {self.time_unit!r}; use one of {', '.join(TIME_UNITS)}"
            )
        if self.nan not in NAN_POLICIES:
            raise InputError(
                f"unknown NaN policy {self.nan!r}; use one of {', '.join(NAN_POLICIES)}"
            )
        if self.rate is not None and not (math.isfinite(self.rate) and self.rate > 0):
            raise InputError(f"--rate must be a positive number of Hz, got {self.rate!r}")
        if self.rate is not None and self.time is not None:
            raise InputError(
                "pass either --time (use a time column) or --rate (the log has no time "
                "column and was sampled at a fixed rate), not both"
            )


@dataclass(frozen=True)
class Signal:
    """One signal, ready for the observer.

    Attributes
    ----------
    time : ndarray
        float64 seconds, strictly increasing.
    value : ndarray
        float64 signal values.
    name : str
        Signal column name.
    time_name : str or None
        Time column used; None when times were made from ``rate``.
    source : str
        File name, or ``"<stdin>"``.
    notes : tuple of str
        How the data were interpreted or changed, for the user to read.
    """

    time: np.ndarray
    value: np.ndarray
    name: str
    time_name: str | None
    source: str
    notes: tuple[str, ...] = ()


# --------------------------------------------------------------------------- columns


def _list_columns(names: list[str]) -> str:
    shown = ", ".join(repr(n) for n in names[:_MAX_LISTED])
    more = len(names) - _MAX_LISTED
    return shown + (f", ... ({more} more)" if more > 0 else "")


def _resolve_column(names: list[str], key: str, *, role: str, source: str) -> str:
    """Find ``key`` by exact name, then by name in any case, then as a 1-based position."""
    key = str(key).strip()
    if key in names:
        return key
    folded = [n for n in names if n.lower() == key.lower()]
    if len(folded) == 1:
        return folded[0]
    if len(folded) > 1:
        raise InputError(
            f"{source}: {role} column {key!r} matches several columns when case is ignored: "
            f"{_list_columns(folded)}; give the exact name"
        )
    if key.isdigit():
        position = int(key)
        if 1 <= position <= len(names):
            return names[position - 1]
        raise InputError(
            f"{source}: {role} column position {position} is out of range; positions start "
            f"at 1 and the file has {len(names)} columns: {_list_columns(names)}"
        )
    aliases = _alias_matches(names, key)
    if len(aliases) == 1:
        return aliases[0]
    if aliases:
        raise InputError(
            f"{source}: {role} column {key!r} could be any of {_list_columns(aliases)}; "
            f"give the exact name"
        )
    close = difflib.get_close_matches(key, names, n=3)
    hint = f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""
    raise InputError(
        f"{source} has no {role} column {key!r}{hint}; its columns are: "
        f"{_list_columns(names)}. Pass a column name or a 1-based position"
    )


def _canonical(name: str) -> str:
    """``name`` in lower case, ``[k]`` written ``k``, without rostopic's ``field.`` prefix."""
    key = _INDEX.sub(r"\1", str(name).strip().lower())
    return key.removeprefix(_FIELD_PREFIX)


def _alias_matches(names: list[str], key: str) -> list[str]:
    """Columns ``key`` names once the optional parts of a name are left out.

    ``rostopic echo -p`` writes ``field.position0`` for ``position[0]``, so
    ``position0``, ``position[0]`` and ``field.position[0]`` all name it; a unit
    at the end of a name (``objectLeftFx (N)``, ``speed [m/s]``) may be left
    out too, if no column is called just that.
    """
    want = _canonical(key)
    same = [n for n in names if _canonical(n) == want]
    if same:
        return same
    return [n for n in names if _UNIT_SUFFIX.sub("", _canonical(n)) == want]


def _unique_names(columns: Any) -> list[str]:
    """Column names as strings, repeats numbered ``a.1``, ``a.2`` as pandas does for CSV."""
    names: list[str] = []
    for column in columns:
        name, k = str(column), 0
        while name in names:
            k += 1
            name = f"{column}.{k}"
        names.append(name)
    return names


def is_time_name(name: str) -> bool:
    """Whether ``name`` is one of :data:`TIME_COLUMN_NAMES`, in any case, perhaps with a unit.

    ``time_ms``, ``time [s]``, ``t (us)`` and ``stamp_ns`` are time names: the
    unit at the end (see :func:`unit_from_name`) is taken off first.
    """
    key = str(name).strip().lower()
    if key in TIME_COLUMN_NAMES:
        return True
    match = _UNIT_IN_NAME.search(key)
    return match is not None and key[: match.start(1)].strip(" _-.[(") in TIME_COLUMN_NAMES


def _find_time_column(names: list[str]) -> str | None:
    """The first column named exactly like a time column, else the first with a unit."""
    wanted = set(TIME_COLUMN_NAMES)
    exact = next((n for n in names if n.strip().lower() in wanted), None)
    return exact if exact is not None else next((n for n in names if is_time_name(n)), None)


def _is_number_column(column: pd.Series) -> bool:
    """Numeric, or text whose cells are mostly numbers (a log with a few corrupt cells)."""
    import pandas as pd

    types = pd.api.types
    if types.is_bool_dtype(column) or types.is_datetime64_any_dtype(column):
        return False
    if types.is_numeric_dtype(column):
        return True
    if types.is_timedelta64_dtype(column):
        return False
    text = column.astype("string").str.strip().replace("", pd.NA)
    numbers = pd.to_numeric(text, errors="coerce")
    return bool(numbers.notna().sum() * 2 > text.notna().sum())


def _pick_signal(
    names: list[str], numeric: Collection[str] | None, exclude: set[str], source: str
) -> str:
    """The only numeric column that is not the time, or an error listing the choices."""
    kind = "numeric " if numeric is not None else ""
    choices = [n for n in names if n not in exclude and (numeric is None or n in numeric)]
    if len(choices) == 1:
        return choices[0]
    if not choices:
        raise InputError(
            f"{source} has no {kind}column to use as the signal; its columns are: "
            f"{_list_columns(names)}. Pass --signal NAME"
        )
    raise InputError(
        f"{source} has {len(choices)} {kind}columns besides the time: {_list_columns(choices)}; "
        f"choose one with --signal NAME (or a 1-based column position)"
    )


def _header_stamp(names: list[str], source: str) -> str:
    """The column of message header stamps (``field.header.stamp`` of ``rostopic echo -p``)."""
    found = _alias_matches(names, "header.stamp")
    if len(found) != 1:
        raise InputError(
            f"{source}: --time-source header needs one header stamp column such as "
            f"'field.header.stamp'; its columns are: {_list_columns(names)}. Pass --time NAME"
        )
    return found[0]


def _time_column(names: list[str], request: SignalRequest, source: str) -> str | None:
    if request.time is not None:
        return _resolve_column(names, request.time, role="time", source=source)
    if request.time_source == "header" and request.rate is None:
        return _header_stamp(names, source)
    found = _find_time_column(names)
    if found is None and request.rate is None:
        raise InputError(
            f"{source} has no time column (looked for {', '.join(TIME_COLUMN_NAMES)}); "
            f"its columns are: {_list_columns(names)}. Pass --time NAME to name it, "
            f"or --rate HZ if the log was sampled at a fixed rate"
        )
    return found


def choose_columns(
    names: list[str],
    request: SignalRequest,
    *,
    numeric: Collection[str] | None = None,
    source: str,
) -> tuple[str, str | None]:
    """Pick the signal and time columns ``request`` asks for among ``names``.

    Parameters
    ----------
    names : list of str
        Column names in file order.
    request : SignalRequest
        ``signal`` and ``time`` by name (exact, then any case) or 1-based position.
    numeric : collection of str, optional
        Names of the numeric columns, the candidates when ``request.signal`` is
        None; None (e.g. only a header is known) makes every column a candidate.
    source : str
        File name for messages.

    Returns
    -------
    signal_name : str
    time_name : str or None
        None when times come from ``request.rate``.

    Raises
    ------
    InputError
        On an unknown or ambiguous column (the message lists the columns), no
        time column and no rate, or no single obvious signal column.
    """
    time_name = _time_column(names, request, source)
    # Even when --rate replaces it, a time column is never offered as the signal.
    exclude = {time_name} if time_name is not None else set()
    if request.signal is None:
        signal_name = _pick_signal(names, numeric, exclude, source)
    else:
        signal_name = _resolve_column(names, request.signal, role="signal", source=source)
        if signal_name in exclude and request.rate is None:
            raise InputError(
                f"{source}: column {signal_name!r} is the time column and cannot also be the "
                f"signal; pass --time NAME to use another time column, or --rate HZ"
            )
    return signal_name, (None if request.rate is not None else time_name)


def header_columns(
    names: list[str], request: SignalRequest, *, source: str
) -> tuple[str | None, str | None]:
    """What column names alone decide, for a stream that has read only its header.

    Returns ``(signal, time)`` as :func:`choose_columns` would, except that
    ``signal`` is None when ``request.signal`` is None: picking the one numeric
    column needs data. Raises the same errors as :func:`choose_columns` for
    unknown or ambiguous names, no time column and no rate, or no candidate.
    """
    time_name = _time_column(names, request, source)
    if request.signal is None:
        if not [n for n in names if n != time_name]:
            _pick_signal(names, None, {time_name}, source)  # raises: no candidate
        return None, (None if request.rate is not None else time_name)
    return choose_columns(names, request, source=source)


# --------------------------------------------------------------------------- time


def _describe(raw: Any) -> str:
    """Say what a bad cell held, in words a user recognises from the file."""
    if isinstance(raw, str):
        return f"the text {raw.strip()!r}" if raw.strip() else "an empty cell"
    if isinstance(raw, np.generic):
        raw = raw.item()
    if isinstance(raw, int | float) and not isinstance(raw, bool) and not math.isnan(raw):
        return f"the value {raw!r}"
    return "a missing value (empty cell or NaN)"


def _present(column: pd.Series) -> np.ndarray:
    """Mask of cells that hold something (not NaN/None, not blank text)."""
    import pandas as pd

    present = column.notna().to_numpy(dtype=bool)
    if pd.api.types.is_numeric_dtype(column):
        return present
    text = column.astype("string").str.strip()
    return present & (text != "").fillna(False).to_numpy(dtype=bool)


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
    failed = _present(column) & np.isnan(seconds)
    if not failed.any():
        return
    if not strict and (not column_checks or not np.isnan(seconds).all()):
        return
    row = int(np.flatnonzero(failed)[0])
    raw = column.iloc[row]
    raise DataError(
        f"time column {name!r}: cannot read {_describe(raw)} at row {row + 1} as {what}; "
        f"pass --time-unit (one of {', '.join(TIME_UNITS)}) or choose another column with --time"
    )


def _integer_seconds(values: np.ndarray, divisor: int) -> np.ndarray:
    # Split whole and fractional seconds in integers first: int64 nanoseconds since
    # the epoch (~1.5e18) lose digits if divided as floats in one go.
    whole, frac = np.divmod(values.astype(np.int64), divisor)
    return whole.astype(np.float64) + frac.astype(np.float64) / divisor


def unit_from_name(name: str) -> str | None:
    match = _UNIT_IN_NAME.search(name.strip().lower())
    if match is None:
        return None
    return "us" if match.group(1) == "µs" else match.group(1)


def _guess_numeric_unit(
    values: np.ndarray, integral: bool, typed_int: bool, name: str
) -> tuple[str, str | None]:
    """Unit for ``--time-unit auto`` on numbers, and a note if it was a guess."""
    named = unit_from_name(name)
    if named is not None:
        note = None if named == "s" else f"time column {name!r} read as {named} (from its name)"
        return named, note
    if not integral:
        return "s", None
    finite = values[np.isfinite(values)]
    step = float(np.median(np.abs(np.diff(finite)))) if finite.size > 1 else 0.0
    top = float(np.max(np.abs(finite))) if finite.size else 0.0
    if step >= 1e4 or top >= 1e15:
        return "ns", f"time column {name!r} read as integer nanoseconds"
    if not typed_int:
        return "s", None  # whole-number floats such as 0.0, 1.0 are plainly seconds
    return "s", (
        f"time column {name!r} holds integers, read as seconds "
        f"(pass --time-unit ms, us or ns if they are not)"
    )


def seconds_from_numbers(values: np.ndarray, unit: str) -> np.ndarray:
    """float64 numbers in ``unit`` (``s``, ``ms``, ``us`` or ``ns``) as seconds.

    One correctly rounded division per cell, so a cell gives the same seconds
    whether it was read alone or in a column of integers or of floats. Only
    integers of 2**53 and more (epoch nanoseconds) are not exact as floats; the
    table readers keep those as integers and :func:`parse_time_unit` splits them
    into whole and fractional seconds instead.
    """
    return values / _DIVISORS[unit]


def _numeric_seconds(column: pd.Series, unit: str, name: str) -> tuple[np.ndarray, str, str | None]:
    import pandas as pd

    values = column.to_numpy(dtype=np.float64, na_value=np.nan)
    is_int = pd.api.types.is_integer_dtype(column)
    finite = values[np.isfinite(values)]
    integral = is_int or (finite.size > 0 and bool(np.all(finite == np.round(finite))))
    note = None
    if unit == "auto":
        unit, note = _guess_numeric_unit(values, integral, is_int, name)
    seconds = seconds_from_numbers(values, unit)
    divisor = _DIVISORS[unit]
    if is_int and divisor != 1:
        big = np.flatnonzero(np.abs(values) >= _EXACT_FLOAT_INTS)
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


_DATETIME_NOTE = (
    "time column {name!r} read as dates and times, in seconds since 1970-01-01 UTC "
    "(times without a zone taken as UTC)"
)


def _text_seconds(
    column: pd.Series, unit: str, name: str, strict: bool, column_checks: bool
) -> tuple[np.ndarray, str, str | None]:
    import pandas as pd

    text = column.astype("string").str.strip().replace("", pd.NA)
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
    seconds, unit, note = _numeric_seconds(numbers, unit, name)
    _unparseable(
        column, seconds, name=name, what="a number", strict=strict, column_checks=column_checks
    )
    return seconds, unit, note


def parse_time(
    column: pd.Series, unit: str = "auto", *, name: str, strict: bool = True
) -> tuple[np.ndarray, str | None]:
    """Convert a time column to float64 seconds; return ``(seconds, note)``.

    See :func:`parse_time_unit`, which also returns the unit ``auto`` chose.
    """
    seconds, _, note = parse_time_unit(column, unit, name=name, strict=strict)
    return seconds, note


def parse_time_unit(
    column: pd.Series,
    unit: str = "auto",
    *,
    name: str,
    strict: bool = True,
    column_checks: bool = True,
) -> tuple[np.ndarray, str, str | None]:
    """Convert a time column to float64 seconds.

    Parameters
    ----------
    column : pandas.Series
        The time column, rows in file order.
    unit : str
        ``auto``: floats are seconds; integers are seconds unless they look like
        nanoseconds (median step >= 1e4 or a value >= 1e15); a unit at the end of
        the name (``time_ms``, ``t [us]``) wins; text and datetime columns are
        parsed as dates (ISO 8601, else per element) and give seconds since the
        epoch. ``s``, ``ms``, ``us``, ``ns`` or ``datetime`` force the unit.
    name : str
        Column name, for messages.
    strict : bool
        Raise on the first cell that holds something unparseable. When false such
        cells become NaN (for the NaN policy to handle), unless no cell parses.
    column_checks : bool
        False for a later chunk of a stream whose ``unit`` was already decided:
        each cell is read on its own, so a chunk of nothing but bad or empty
        cells gives NaN (not an error) when not ``strict``.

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
                f"time column {name!r} holds dates and times; use --time-unit datetime or auto"
            )
        return _datetime_seconds(column), "datetime", _DATETIME_NOTE.format(name=name)
    if types.is_timedelta64_dtype(column):
        seconds = column.dt.total_seconds().to_numpy(dtype=np.float64, na_value=np.nan)
        return seconds, "s", None
    if types.is_bool_dtype(column):
        raise DataError(
            f"time column {name!r} holds true/false values, not times; pass --time NAME"
        )
    if types.is_numeric_dtype(column):
        if unit == "datetime":
            if not column_checks and column.isna().all():
                return np.full(len(column), np.nan), unit, None  # empty cells only
            raise DataError(
                f"time column {name!r} holds numbers, not dates; use --time-unit s, ms, us or ns"
            )
        return _numeric_seconds(column, unit, name)
    return _text_seconds(column, unit, name, strict, column_checks)


# --------------------------------------------------------------------------- values


def _signal_values(
    column: pd.Series, *, name: str, source: str, column_checks: bool = True
) -> np.ndarray:
    import pandas as pd

    types = pd.api.types
    if types.is_datetime64_any_dtype(column) or types.is_timedelta64_dtype(column):
        raise InputError(f"{source}: column {name!r} holds times, not signal values; pass --signal")
    if types.is_numeric_dtype(column):
        return column.to_numpy(dtype=np.float64, na_value=np.nan)
    values = pd.to_numeric(column.astype("string").str.strip(), errors="coerce")
    values = values.to_numpy(dtype=np.float64, na_value=np.nan)
    if column_checks and _present(column).any() and np.isnan(values).all():
        raise InputError(
            f"{source}: column {name!r} holds text such as {str(column.dropna().iloc[0])!r}, "
            f"not numbers; choose a numeric column with --signal NAME"
        )
    return values


def _rows(count: int) -> str:
    return f"{count} row" if count == 1 else f"{count} rows"


@dataclass
class _Samples:
    """Samples being cleaned, with the 1-based file row each came from."""

    t: np.ndarray
    y: np.ndarray
    rows: np.ndarray

    def keep(self, mask: np.ndarray) -> None:
        self.t, self.y, self.rows = self.t[mask], self.y[mask], self.rows[mask]


def _bad_value_error(
    frame: pd.DataFrame,
    where: list[tuple[str, str | None, np.ndarray]],
    rows: np.ndarray,
    source: str,
    *,
    whole: bool,
) -> DataError:
    """The message for the first bad cell over the time and signal columns.

    ``rows`` are the file rows of ``frame``'s rows; ``whole`` says ``frame`` is
    the whole log, so the count of bad rows in all can be given.
    """
    firsts = [(int(np.flatnonzero(bad)[0]), role, col) for role, col, bad in where if bad.any()]
    index, role, col = min(firsts, key=lambda item: item[0])
    total = int(np.logical_or.reduce([bad for _, _, bad in where]).sum())
    raw = frame[col].iloc[index] if col is not None else None
    others = f" ({total} bad rows in all)" if whole and total > 1 else ""
    fix = "--nan drop to skip such rows"
    if role == "signal":
        fix += " or --nan interpolate to fill them from their neighbours"
    return DataError(
        f"{source}: {role} column {col!r} has {_describe(raw)} at row {int(rows[index])}"
        f"{others}; pass {fix}"
    )


def _interpolate_gaps(s: _Samples, source: str) -> list[str]:
    """Fill interior non-finite values linearly in time; drop leading and trailing ones."""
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
    if bad.any():
        good = ~bad
        s.y = s.y.copy()
        s.y[bad] = np.interp(s.t[bad], s.t[good], s.y[good])
        notes.append(
            f"interpolated {int(bad.sum())} missing signal values (the first at row "
            f"{int(s.rows[bad][0])})"
        )
    if edge:
        notes.append(f"dropped {_rows(edge)} with missing signal values at the start or end")
    return notes


# --------------------------------------------------------------------------- timing


@dataclass(frozen=True)
class _Last:
    """The last sample kept so far: where a later chunk's times continue from."""

    t: float
    y: float
    row: int


def _same(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Elementwise equality where two NaNs count as equal (a NaN logged twice is a repeat)."""
    return (a == b) | (np.isnan(a) & np.isnan(b))


def _with_before(s: _Samples, before: _Last | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if before is None or not s.t.size:
        return s.t, s.y, s.rows
    return (
        np.concatenate(([before.t], s.t)),
        np.concatenate(([before.y], s.y)),
        np.concatenate(([before.row], s.rows)),
    )


def _repeats(s: _Samples, before: _Last | None) -> np.ndarray:
    """Mask of samples whose time and value equal the sample just before them.

    Comparing with the sample before in the log (not the last one kept) is the
    same thing: a run of equal samples all equal its first.
    """
    t, y, _ = _with_before(s, before)
    repeat = (t[1:] == t[:-1]) & _same(y[1:], y[:-1])
    return repeat if t.size > s.t.size else np.concatenate(([False], repeat))[: s.t.size]


def _check_increasing(s: _Samples, source: str, before: _Last | None = None) -> None:
    """Raise unless times strictly increase; ``before`` is the sample before ``s``."""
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
            f"was logged twice; pass --dedupe to drop samples that repeat the time and value "
            f"of the one before"
        )
    raise DataError(
        f"{source}: time repeats {where}, with a different value ({float(y[k - 1])!r}, then "
        f"{float(y[k])!r}); times must strictly increase and --dedupe drops only repeats of "
        f"both time and value, so sort the log by time and remove duplicate rows"
    )


def _check_length(count: int, source: str) -> None:
    if count < 2:
        raise DataError(
            f"{source} has {count} usable samples; the observer needs at least 2 "
            f"(and in practice many more than its wide window)"
        )


def _jitter(s: _Samples) -> tuple[float, float, float, int]:
    """``(T_s, worst step, its |step - T_s|, index of the sample after that step)``."""
    ts = sample_period(s.t)
    steps = np.diff(s.t)
    deviation = np.abs(steps - ts)
    k = int(np.argmax(deviation))
    return ts, float(steps[k]), float(deviation[k]), k + 1


def _resample(s: _Samples, ts: float, worst: float) -> str:
    """Interpolate linearly onto ``t0 + k T_s``; return the note."""
    n_in = s.t.size
    # The tolerance keeps the last sample when (t_end - t0) / T_s is a whole
    # number give or take rounding.
    count = int(math.floor((s.t[-1] - s.t[0]) / ts + 1e-9)) + 1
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


@dataclass(frozen=True)
class Gaps:
    """Steps longer than :data:`GAP_FACTOR` ``T_s`` in a log, for the jitter warning.

    Attributes
    ----------
    count : int
        How many such steps.
    largest : float
        The longest step, in s.
    where, first : str
        Where the longest and the first gap end, e.g. ``"before row 40"``.
    """

    count: int
    largest: float
    where: str
    first: str


def _gaps(s: _Samples, ts: float) -> Gaps | None:
    """The steps longer than :data:`GAP_FACTOR` ``T_s``: how many, the largest, where."""
    steps = np.diff(s.t)
    long = np.flatnonzero(steps > GAP_FACTOR * ts)
    if not long.size:
        return None
    k = int(long[np.argmax(steps[long])])
    return Gaps(int(long.size), float(steps[k]), _place(s, k + 1), _place(s, int(long[0]) + 1))


def _place(s: _Samples, k: int) -> str:
    """Where sample ``k`` is, by row and by time into the log (epoch times are unreadable)."""
    return f"before row {int(s.rows[k])} ({float(s.t[k] - s.t[0]):.6g} s in)"


def _timing(s: _Samples, request: SignalRequest, source: str) -> list[str]:
    ts, step, worst, after = _jitter(s)
    if request.resample:
        return [_resample(s, ts, worst)]
    if worst > JITTER_TOLERANCE * ts:
        fix = "pass --resample to interpolate onto a uniform grid"
        gaps = _gaps(s, ts)
        if gaps is not None:
            fix = "pass --resample to fill the gaps by interpolating onto a uniform grid"
        warnings.warn(
            jitter_message(source, _place(s, after), step, ts, fix, gaps=gaps),
            VibtoolWarning,
            stacklevel=3,
        )
    return []


def jitter_message(
    source: str, where: str, step: float, ts: float, fix: str, *, gaps: Gaps | None = None
) -> str:
    """The warning for a step further than ``JITTER_TOLERANCE`` from ``T_s`` (offline and stream).

    With ``gaps``, the warning says how many steps are longer than
    :data:`GAP_FACTOR` ``T_s``, the largest and where, instead of the worst step
    alone (which is then usually the largest gap).
    """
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


# --------------------------------------------------------------------------- assembly


def _no_negative_zero(values: np.ndarray) -> np.ndarray:
    """``values`` with -0.0 made 0.0: a cell ``-0`` is -0.0 in a column of floats but 0
    in a column of integers, so only this makes a cell's value independent of its column."""
    return values + 0.0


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

    def __init__(self, request: SignalRequest, *, source: str) -> None:
        self.request = request
        self.source = source
        self.signal_name: str | None = None
        self.time_name: str | None = None
        self.unit = request.time_unit
        self.rows = 0
        self.samples = 0
        self._started = False
        self._notes: list[str] = []
        self._last: _Last | None = None
        self._dropped = 0
        self._first_dropped = 0
        self._repeats = 0
        self._first_repeat = 0
        self._unsampled = 0
        self._first_unsampled = 0

    @property
    def started(self) -> bool:
        """True once the first table has decided columns and unit."""
        return self._started

    @property
    def notes(self) -> list[str]:
        """How the data were read or changed so far, as offline would say it."""
        notes = list(self._notes)
        if self._dropped:
            what = (
                "missing or non-numeric values"
                if self.request.nan == "drop"
                else "missing or unreadable times"
            )
            notes.append(
                f"dropped {_rows(self._dropped)} with {what} (the first is row "
                f"{self._first_dropped})"
            )
        if self._unsampled:
            notes.append(
                f"skipped {_rows(self._unsampled)} where {self.signal_name!r} is empty (the "
                f"first is row {self._first_unsampled}): in a PlotJuggler export (time column "
                f"{PLOTJUGGLER_TIME!r}) each row is a sample of some topic, and an empty cell "
                f"means this one had none then"
            )
        if self._repeats:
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
        self._choose(names, {n for n in names if _is_number_column(frame[n])})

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
            named = unit_from_name(self.time_name) is not None
            if not named and bool(np.all(times == np.round(times))):
                raise ValueError("whole-number times need a table to decide their unit")
            # As _numeric_seconds decides for a column with a fractional number.
            self.unit, note = _guess_numeric_unit(times, False, False, self.time_name)
            if note:
                self._notes.append(note)

    def _choose(self, names: list[str], numeric: Collection[str] | None) -> None:
        request = self.request
        self.signal_name, self.time_name = choose_columns(
            names, request, numeric=numeric, source=self.source
        )
        ignored = _find_time_column(names) if request.rate is not None else None
        if ignored is not None and ignored != self.signal_name:
            self._notes.append(f"ignored time column {ignored!r} because a sample rate was given")
        if self.time_name is None:
            self._notes.append(
                f"times made from the sample rate: t = k / {float(request.rate):g} Hz"  # type: ignore[arg-type]
            )
        self._started = True

    def _rate_times(self, rows: np.ndarray) -> np.ndarray:
        # t = k / rate for the k-th data row, counting rows that are dropped later.
        return (rows - 1).astype(np.float64) / float(self.request.rate)  # type: ignore[arg-type]

    def _next_rows(self, n: int) -> np.ndarray:
        rows = np.arange(self.rows + 1, self.rows + n + 1)
        self.rows += n
        return rows

    def add_frame(self, frame: pd.DataFrame, *, whole: bool = False) -> _Samples:
        """Add the next rows as a table; return their samples after the NaN policy.

        ``whole`` says the table is the whole log (only for the count of bad rows
        in messages). Raises as :func:`signal_from_frame` does.
        """
        frame = frame.set_axis(_unique_names(frame.columns), axis=1)
        first = not self._started
        if first:
            self._start(frame)
        rows = self._next_rows(len(frame))
        if self.time_name is None:
            t = self._rate_times(rows)
        else:
            # Unparseable cells become NaN so that the NaN policy decides about them.
            t, unit, note = parse_time_unit(
                frame[self.time_name],
                self.unit,
                name=self.time_name,
                strict=False,
                column_checks=first,
            )
            if first:
                self.unit = unit
                if note:
                    self._notes.append(note)
        assert self.signal_name is not None
        y = _signal_values(
            frame[self.signal_name], name=self.signal_name, source=self.source, column_checks=first
        )
        return self._keep(_Samples(_no_negative_zero(t), _no_negative_zero(y), rows), frame, whole)

    def add_numbers(self, times: np.ndarray | None, values: np.ndarray) -> _Samples:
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
        s = _Samples(_no_negative_zero(t), _no_negative_zero(values), rows)
        self._check(s)
        return s

    def _skip_unsampled(self, s: _Samples, frame: pd.DataFrame) -> pd.DataFrame:
        """In a PlotJuggler export, drop the rows where the signal's cell is empty.

        Such an export has a row for each sample of any topic, and leaves the
        cells of the other topics empty: those rows are not this signal's
        samples, so no NaN policy applies to them. A cell with text or ``nan``
        in it is still a bad value.
        """
        if self.time_name != PLOTJUGGLER_TIME:
            return frame
        assert self.signal_name is not None
        empty = ~_present(frame[self.signal_name])
        if not empty.any():
            return frame
        if not self._unsampled:
            self._first_unsampled = int(s.rows[empty][0])
        self._unsampled += int(empty.sum())
        s.keep(~empty)
        return frame[~empty]

    def _keep(self, s: _Samples, frame: pd.DataFrame, whole: bool) -> _Samples:
        """Apply the NaN policy (interpolation comes later) and check the times."""
        frame = self._skip_unsampled(s, frame)
        bad_t, bad_y = ~np.isfinite(s.t), ~np.isfinite(s.y)
        policy = self.request.nan
        if policy == "error":
            bad = bad_t | bad_y
            if bad.any():
                first = int(np.flatnonzero(bad)[0])
                self._check(_Samples(s.t[:first], s.y[:first], s.rows[:first]))
                where = [("time", self.time_name, bad_t), ("signal", self.signal_name, bad_y)]
                raise _bad_value_error(frame, where, s.rows, self.source, whole=whole)
        else:
            drop = bad_t | bad_y if policy == "drop" else bad_t
            if drop.any():
                if not self._dropped:
                    self._first_dropped = int(s.rows[drop][0])
                self._dropped += int(drop.sum())
                s.keep(~drop)
        self._check(s)
        return s

    def _check(self, s: _Samples) -> None:
        """Drop repeats (``dedupe``), then check that times strictly increase."""
        if self.request.dedupe:
            repeat = _repeats(s, self._last)
            if repeat.any():
                if not self._repeats:
                    self._first_repeat = int(s.rows[repeat][0])
                self._repeats += int(repeat.sum())
                s.keep(~repeat)
        _check_increasing(s, self.source, self._last)
        if s.t.size:
            self._last = _Last(float(s.t[-1]), float(s.y[-1]), int(s.rows[-1]))
            self.samples += s.t.size

    def check_length(self) -> None:
        """Raise unless at least 2 samples were kept."""
        _check_length(self.samples, self.source)


def signal_from_frame(frame: pd.DataFrame, request: SignalRequest, *, source: str) -> Signal:
    """Pick, convert and check one signal from a table.

    Parameters
    ----------
    frame : pandas.DataFrame
        The log, one row per sample in file order.
    request : SignalRequest
        Which columns to use and how to treat bad samples.
    source : str
        File name (or ``"<stdin>"``) for messages.

    Returns
    -------
    Signal
        float64 contiguous arrays with strictly increasing times.

    Raises
    ------
    InputError
        On unknown or ambiguous columns, or when no time column or rate is known.
    DataError
        On no data rows, bad cells (unless dropped or interpolated), times that do
        not strictly increase, or fewer than 2 samples. Messages give 1-based rows;
        the first bad row wins (see :class:`SampleBuilder`).

    Warns
    -----
    VibtoolWarning
        When a step differs from the median step by more than 5% and
        ``request.resample`` is false (one warning, which counts the gaps).
    """
    if len(frame.columns) == 0:
        raise InputError(f"{source} has no columns")
    if len(frame) == 0:
        raise DataError(f"{source} has a header but no data rows")
    builder = SampleBuilder(request, source=source)
    return _finish(builder, builder.add_frame(frame, whole=True), request, source)


def signal_from_numbers(
    time_s: np.ndarray, values: np.ndarray, request: SignalRequest, *, source: str, name: str
) -> Signal:
    """:func:`signal_from_frame` of a two-column table of finite numbers, without pandas.

    For readers that already hold the samples as arrays (bags, MCAP): ``time_s``
    in seconds and ``values``, both finite float64. Gives the same
    :class:`Signal`, notes and errors as a table with the columns ``time`` and
    ``name`` would, at the cost of no table (importing pandas alone takes a
    third of a second).
    """
    request = dataclasses.replace(request, signal=name, time="time", time_unit="s", rate=None)
    builder = SampleBuilder(request, source=source)
    builder.start_numbers(["time", name], time_s)
    s = builder.add_numbers(
        np.asarray(time_s, dtype=np.float64), np.asarray(values, dtype=np.float64)
    )
    return _finish(builder, s, request, source)


def _finish(builder: SampleBuilder, s: _Samples, request: SignalRequest, source: str) -> Signal:
    """The checks and notes after all rows are in: length, interpolation, timing."""
    _check_length(s.t.size, source)
    notes = builder.notes
    if request.nan == "interpolate":
        notes += _interpolate_gaps(s, source)
        _check_length(s.t.size, source)
    notes += _timing(s, request, source)
    t, y = check_samples(s.t, s.y)
    assert builder.signal_name is not None
    return Signal(t, y, builder.signal_name, builder.time_name, source, tuple(notes))
