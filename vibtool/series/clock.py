"""The time model: one zero for every output and option of a run.

The rule
--------
A log's times are seconds on one axis, and everything a run prints, writes or
takes uses that axis: the summary (spans, peak times), the CSV, Parquet and
JSON timelines, plot axes, ``--calm``/``--vibrating`` (:mod:`.segments`),
``--start``/``--end``, the notes, and ``start_utc``:

* a table whose time column holds run times (seconds since the run began, say
  from 23.37 s) keeps its times as the column gives them: t is the column;
* a log on an absolute clock (a bag, an MCAP log, a ``ros2 topic echo --csv``
  pipe, a table whose time column holds stamps since 1970) is timed from its
  first sample, t = 0, and says once when that was: ``start_utc``, the first
  sample's absolute time (in the summary's ``start`` line and its JSON);
* a table without a time column (``--rate``) starts at t = 0.

So a span printed by one command (``eta < 1 ... 25.116-27.779 s``) is a
segment or a plot window of another as it stands. Code that must measure
from the first sample (the tuning's spectra, the judges) gets segments in
those terms from :func:`vibtool.series.segments.on_log`, at one place.

Tables
------
A :class:`TableClock` reads a log's time column chunk by chunk
(:func:`~vibtool.series.timebase.read_time_column`: the first chunk decides the
unit ``auto`` stands for) and decides, on the first sample, whether the times
are stamps since 1970 (:func:`is_epoch`):

* stamps since 1970 (dates and times, or numbers whose first sample, in
  seconds once the unit is applied, lies from :data:`EPOCH_FROM_S` to
  :data:`EPOCH_UNTIL_S`, 2001-09-09 to 2100-01-01 UTC) are reported as seconds
  from the first sample, and the first sample's absolute time is kept
  (:attr:`TableClock.start_ns`, what :attr:`~vibtool.series.request.Signal.start_utc_ns`
  holds), as bags and MCAP logs are;
* any other time column (seconds since the run began, say from 5.0) is
  reported as it stands.

Offsets from the first sample are computed in integer nanoseconds, one
rounding per cell, so that each cell gives the same time whether it is read in
a whole table or in a stream's chunk: whole numbers (seconds, ms, us, ns) and
dates of a date-typed column exactly; numbers with a fraction and dates written
as text to the microsecond (float64 holds a time since 1970 to about 0.24 us,
so finer digits were never there), so ``1396293906.007`` is 0.001 s after
``1396293906.006``.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import UTC, datetime
from typing import TYPE_CHECKING

import numpy as np

from .cells import EPOCH_FROM_S, EPOCH_RANGE_S, EPOCH_UNTIL_S, name_of
from .naming import PLAIN_NAMING, ColumnNaming
from .timebase import TimeColumn, read_time_column

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "EPOCH_FROM_S",
    "EPOCH_UNTIL_S",
    "TableClock",
    "is_epoch",
    "iso_utc",
    "stamps_ns",
    "start_utc",
]


_NS_PER = {"s": 10**9, "ms": 10**6, "us": 10**3, "ns": 1}


def iso_utc(ns: int) -> str:
    """ISO 8601 UTC with nanoseconds, from integer ns (no float rounding).

    Parameters
    ----------
    ns : int
        Nanoseconds since the epoch.

    Returns
    -------
    str
        E.g. ``"2024-03-01T12:00:00.000000001Z"``.
    """
    sec, frac = divmod(int(ns), 1_000_000_000)
    return datetime.fromtimestamp(sec, UTC).strftime("%Y-%m-%dT%H:%M:%S") + f".{frac:09d}Z"


def start_utc(ns: int | None) -> str | None:
    """:func:`iso_utc` of ``ns``, or None for a log that does not know its absolute start.

    Parameters
    ----------
    ns : int or None
        Nanoseconds since the epoch, or None.

    Returns
    -------
    str or None
    """
    return None if ns is None else iso_utc(ns)


def is_epoch(first_s: float, unit: str) -> bool:
    """Whether a time column is stamps since 1970, judged by its first sample.

    Parameters
    ----------
    first_s : float
        The first sample's time, in seconds once the column's unit is applied.
    unit : str
        The unit the column was read in (``datetime`` for dates and times).

    Returns
    -------
    bool
        True for dates, and for numbers from :data:`EPOCH_FROM_S` up to
        :data:`EPOCH_UNTIL_S` (no run lasts 31 years before its first sample).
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

    Parameters
    ----------
    raw : pandas.Series or ndarray
        The cells as read (numbers in ``unit``, dates, or text of either).
    unit : str
        The unit they were read in (``s``, ``ms``, ``us``, ``ns`` or ``datetime``).
    seconds : ndarray
        The same cells as :func:`~vibtool.series.timebase.read_time_column` read them.

    Returns
    -------
    ndarray of int64
        0 where ``seconds`` is not finite or lies outside
        :data:`~vibtool.series.cells.EPOCH_RANGE_S`.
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
            column = raw.reset_index(drop=True)
            if getattr(column.dt, "tz", None) is not None:
                column = column.dt.tz_convert("UTC").dt.tz_localize(None)
            stamps = column.to_numpy()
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
    """A table's time column as the samples' times (see the module).

    Parameters
    ----------
    name : str
        The time column.
    unit : str
        The unit asked for (``auto`` is resolved by the first chunk).
    naming : ColumnNaming
        Reads a unit written in ``name``.

    Attributes
    ----------
    unit : str
        The unit, once the first chunk was read.
    note : str or None
        How the first chunk's times were read, when the user should know.
    epoch : bool or None
        Whether the times are stamps since 1970; None before the first sample.
    start_ns : int or None
        The first sample's time in ns since 1970, for stamps since 1970.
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
        """The next chunk's times as absolute seconds (see :func:`read_time_column`).

        Unparseable cells are NaN unless ``strict``; the first chunk decides the unit.
        """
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
        """The times to report for consecutive samples (finite, in file order).

        Parameters
        ----------
        seconds : ndarray
            Their times as :meth:`read` gave them.
        stamps : callable
            Gives their :func:`stamps_ns` (only called for stamps since 1970).

        Returns
        -------
        ndarray
            ``seconds`` itself, or, for stamps since 1970, seconds from the first sample.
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
