"""What an analysis reads: several signals of one log on shared times, and the given ``T_s``."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

from ..errors import InputError, arg
from ..readers import open_source
from ..series.request import Signal, SignalRequest
from .align import align_signals, check_same_times

__all__ = ["given_period", "read_columns"]


def given_period(request: SignalRequest, time_name: str | None) -> float | None:
    """The sample period the request gives, when the times were made from its rate.

    Parameters
    ----------
    request : SignalRequest
        Its ``rate`` (Hz), if any.
    time_name : str or None
        The time column the signal was read with (``Signal.time_name``); None
        when the times were made from the rate.

    Returns
    -------
    float or None
        ``1 / rate`` (s) when the times come from the rate: the period is given,
        not measured. None when the log has times: the observer then measures
        ``T_s`` (the median step).
    """
    return 1.0 / request.rate if time_name is None and request.rate else None


def _named(option: str) -> str:
    """``option`` in a message: an argument name, or (as older callers pass) a ``--flag``."""
    return option if option.startswith("-") else arg(option)


def read_columns(
    source: str | Path,
    request: SignalRequest,
    columns: Mapping[str, str | None],
    *,
    base: str | None = None,
) -> dict[str, Signal]:
    """Read several signals of one log, on one time base.

    Without ``base`` the signals must share their times. With it, signals of
    different topics of a message log are put on the times of ``columns[base]``
    by the rule of :mod:`vibtool.analysis.align` (linear interpolation inside
    their overlap); signals that share their times are returned as read.

    Parameters
    ----------
    source : str or Path
        A log, or ``"-"`` (read once).
    request : SignalRequest
        Time column and cleaning options; its ``signal`` is replaced by each column.
    columns : mapping of str to str or None
        Argument name (for messages, e.g. ``"force_column"``) to column name;
        None lets the reader choose the signal column (or say which there are).
    base : str, optional
        The key of ``columns`` whose times the others are put on.

    Returns
    -------
    dict of str to Signal
        Argument name to :class:`~vibtool.series.request.Signal`.

    Raises
    ------
    InputError
        If a column is missing (the message names the argument and lists the columns).
    DataError
        If the signals do not have the same times (e.g. after ``nan="drop"``),
        or (with ``base``) cannot be put on one time base.
    """
    # "-" is read once, into memory; a file is opened (and its errors named) per column
    stdin = open_source(source, request) if str(source) == "-" else None
    signals = {}
    for option, name in columns.items():
        req = dataclasses.replace(request, signal=name)
        try:
            handle, reader = stdin or open_source(source, req)
            if not isinstance(handle, Path):
                handle.seek(0)
            signals[option] = reader.read_signal(handle, req)
        except InputError as exc:
            raise InputError(f"{_named(option)}: {exc.unspelled}") from None
    if base is None:
        check_same_times(signals)
        return signals
    return align_signals(signals, base)
