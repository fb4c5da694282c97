"""Cleaning samples: signal values, the NaN policy, repeated samples, increasing times.

:class:`Samples` are the samples of a log being cleaned, each with the 1-based
data row it came from, so that every message can say which row is at fault.
A time that repeats with the same value is a message logged twice (which
``dedupe`` drops); a repeated time with another value stays an error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import DataError, InputError, arg, quote
from .cells import RANGE_NOTE, count_rows, describe, name_of, present

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "Last",
    "Samples",
    "bad_value_error",
    "check_increasing",
    "check_length",
    "interpolate_gaps",
    "repeats",
    "signal_values",
]


@dataclass
class Samples:
    """Samples being cleaned, with the 1-based file row each came from.

    Attributes
    ----------
    t, y : ndarray
        float64 times (s) and values.
    rows : ndarray
        The data row of each sample (-1 once resampled).
    """

    t: np.ndarray
    y: np.ndarray
    rows: np.ndarray

    def keep(self, mask: np.ndarray | slice) -> None:
        """Keep only the samples ``mask`` selects."""
        self.t, self.y, self.rows = self.t[mask], self.y[mask], self.rows[mask]


@dataclass(frozen=True)
class Last:
    """The last sample kept so far: where a later chunk's times continue from."""

    t: float
    y: float
    row: int


def signal_values(
    column: pd.Series, *, name: str, source: str, column_checks: bool = True
) -> np.ndarray:
    """The signal column as float64, NaN where a cell is missing or not a number.

    Parameters
    ----------
    column : pandas.Series
        The signal column.
    name : str
        Its name, for messages.
    source : str
        File name, for messages.
    column_checks : bool
        False for a later chunk of a stream: a chunk of nothing but text is then
        bad values, not a text column.

    Returns
    -------
    ndarray

    Raises
    ------
    InputError
        If the column holds times, or (with ``column_checks``) only text.
    """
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


def bad_value_error(
    frame: pd.DataFrame,
    where: list[tuple[str, str | None, np.ndarray]],
    rows: np.ndarray,
    source: str,
    *,
    whole: bool,
    out_of_range: np.ndarray | None = None,
) -> DataError:
    """The error for the first bad cell over the time and signal columns.

    Parameters
    ----------
    frame : pandas.DataFrame
        The rows the cells are in.
    where : list of (str, str or None, ndarray)
        ``(role, column, bad mask)`` for the time and the signal column.
    rows : ndarray
        The file rows of ``frame``'s rows.
    source : str
        File name, for the message.
    whole : bool
        ``frame`` is the whole log, so the count of bad rows in all can be given.
    out_of_range : ndarray of bool, optional
        Time cells that were read but are out of range (see
        :class:`~vibtool.series.timebase.TimeColumn`): the message says so.

    Returns
    -------
    DataError
    """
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


def interpolate_gaps(s: Samples, source: str) -> list[str]:
    """Fill interior non-finite values linearly in time; drop leading and trailing ones.

    Parameters
    ----------
    s : Samples
        Changed in place.
    source : str
        File name, for messages.

    Returns
    -------
    list of str
        Notes on what was filled and dropped.

    Raises
    ------
    DataError
        If fewer than 2 values are finite.
    """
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
        notes.append(f"dropped {count_rows(edge)} with missing signal values at the start or end")
    return notes


def _same(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Elementwise equality where two NaNs count as equal (a NaN logged twice is a repeat)."""
    return (a == b) | (np.isnan(a) & np.isnan(b))


def _with_before(s: Samples, before: Last | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if before is None or not s.t.size:
        return s.t, s.y, s.rows
    return (
        np.concatenate(([before.t], s.t)),
        np.concatenate(([before.y], s.y)),
        np.concatenate(([before.row], s.rows)),
    )


def repeats(s: Samples, before: Last | None) -> np.ndarray:
    """Mask of samples whose time and value equal the sample just before them.

    Comparing with the sample before in the log (not the last one kept) is the
    same thing: a run of equal samples all equal its first.

    Parameters
    ----------
    s : Samples
    before : Last or None
        The sample before ``s`` (from an earlier chunk), if any.

    Returns
    -------
    ndarray of bool
    """
    t, y, _ = _with_before(s, before)
    repeat = (t[1:] == t[:-1]) & _same(y[1:], y[:-1])
    return repeat if t.size > s.t.size else np.concatenate(([False], repeat))[: s.t.size]


def check_increasing(s: Samples, source: str, before: Last | None = None) -> None:
    """Raise unless times strictly increase.

    Parameters
    ----------
    s : Samples
    source : str
        File name, for messages.
    before : Last or None
        The sample before ``s`` (from an earlier chunk), if any.

    Returns
    -------
    None

    Raises
    ------
    DataError
        Where time goes backwards or repeats (with the same value: suggests ``dedupe``).
    """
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


def check_length(count: int, source: str) -> None:
    """Raise unless there are at least 2 samples.

    Parameters
    ----------
    count : int
        Samples kept.
    source : str
        File name, for the message.

    Returns
    -------
    None

    Raises
    ------
    DataError
    """
    if count < 2:
        raise DataError(
            f"{source} has {count} usable samples; the observer needs at least 2 "
            f"(and in practice many more than its wide window)"
        )
