"""A whole log's samples to one :class:`~vibtool.series.request.Signal`, through a :class:`~vibtool.series.builder.SampleBuilder`.

:func:`signal_from_frame` takes a table (pandas), :func:`signal_from_numbers`
and :func:`signal_from_plain` arrays a reader already holds; all three end in
the same checks, so a log gives the same signal, notes and errors whichever
way it was read.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from ..errors import DataError, InputError
from ..observer.offline import check_samples
from .builder import SampleBuilder
from .cleaning import Samples, check_length, interpolate_gaps
from .naming import PLAIN_NAMING, ColumnNaming
from .request import Signal, SignalRequest
from .sampling import check_timing
from .units import unit_of_column

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["signal_from_frame", "signal_from_numbers", "signal_from_plain"]


def signal_from_frame(
    frame: pd.DataFrame,
    request: SignalRequest,
    *,
    source: str,
    naming: ColumnNaming = PLAIN_NAMING,
) -> Signal:
    """Pick, convert and check one signal from a table.

    Parameters
    ----------
    frame : pandas.DataFrame
        The log, one row per sample in file order.
    request : SignalRequest
        Which columns to use and how to treat bad samples.
    source : str
        File name (or ``"<stdin>"``) for messages.
    naming : ColumnNaming
        The log's naming conventions; the readers pass the one of their logs.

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
    builder = SampleBuilder(request, source=source, naming=naming)
    return _finish(builder, builder.add_frame(frame, whole=True), request, source)


def signal_from_numbers(
    time_s: np.ndarray, values: np.ndarray, request: SignalRequest, *, source: str, name: str
) -> Signal:
    """:func:`signal_from_frame` of a two-column table of finite numbers, without pandas.

    For readers that already hold the samples as arrays (bags, MCAP). Gives the
    same :class:`Signal`, notes and errors as a table with the columns ``time``
    and ``name`` would, at the cost of no table (importing pandas alone takes a
    third of a second).

    Parameters
    ----------
    time_s : ndarray
        Times in seconds, finite float64.
    values : ndarray
        Signal values, finite float64.
    request : SignalRequest
        How to treat bad samples; its column choice is replaced by ``name``.
    source : str
        Name for messages.
    name : str
        The signal's name.

    Returns
    -------
    Signal
    """
    request = dataclasses.replace(request, signal=name, time="time", time_unit="s", rate=None)
    builder = SampleBuilder(request, source=source)
    builder.start_numbers(["time", name], time_s)
    s = builder.add_numbers(
        np.asarray(time_s, dtype=np.float64), np.asarray(values, dtype=np.float64)
    )
    return _finish(builder, s, request, source)


def signal_from_plain(
    names: list[str],
    times: np.ndarray | None,
    values: np.ndarray,
    request: SignalRequest,
    *,
    source: str,
    naming: ColumnNaming = PLAIN_NAMING,
) -> Signal:
    """:func:`signal_from_frame` of a table whose used cells are all finite numbers, without pandas.

    For a small delimited log read whole as numbers
    (:mod:`vibtool.readers.tabular.csv_plain`): the columns and the time unit
    must be decided by ``names`` and ``times`` alone (see
    :meth:`SampleBuilder.start_numbers`); then the :class:`Signal`, notes and
    errors are those of the table.

    Parameters
    ----------
    names : list of str
        The log's column names, in file order.
    times : ndarray or None
        The time column's numbers (in its unit), or None when times come from ``request.rate``.
    values : ndarray
        The signal column's numbers.
    request : SignalRequest
        Columns, time unit (after any header preamble), rate and cleaning options.
    source : str
        Name for messages.
    naming : ColumnNaming
        The log's naming conventions.

    Returns
    -------
    Signal

    Raises
    ------
    ValueError
        If these numbers do not decide the time unit (whole numbers, ``auto``).
    InputError, DataError
        As :func:`signal_from_frame`.
    """
    builder = SampleBuilder(request, source=source, naming=naming)
    builder.start_numbers(names, times)
    return _finish(builder, builder.add_numbers(times, values), request, source)


def _finish(builder: SampleBuilder, s: Samples, request: SignalRequest, source: str) -> Signal:
    """The checks and notes after all rows are in: length, interpolation, timing."""
    check_length(s.t.size, source)
    notes = builder.notes
    if request.nan == "interpolate":
        notes += interpolate_gaps(s, source)
        check_length(s.t.size, source)
    notes += check_timing(s, request, source)
    t, y = check_samples(s.t, s.y)
    assert builder.signal_name is not None
    name = builder.signal_name
    return Signal(
        t,
        y,
        name,
        builder.time_name,
        source,
        tuple(notes),
        unit=unit_of_column(name),
        start_utc_ns=builder.start_utc_ns,
    )
