"""What an analysis reads: several signals of one log on shared times, and the given ``T_s``."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..errors import DataError, InputError, arg
from ..readers import open_source
from ..series.request import Signal, SignalRequest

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
    source: str | Path, request: SignalRequest, columns: Mapping[str, str | None]
) -> dict[str, Signal]:
    """Read several signals of one log, on the same time column, checked to share their times.

    Parameters
    ----------
    source : str or Path
        A log, or ``"-"`` (read once).
    request : SignalRequest
        Time column and cleaning options; its ``signal`` is replaced by each column.
    columns : mapping of str to str or None
        Argument name (for messages, e.g. ``"force_column"``) to column name;
        None lets the reader choose the signal column (or say which there are).

    Returns
    -------
    dict of str to Signal
        Argument name to :class:`~vibtool.series.request.Signal`.

    Raises
    ------
    InputError
        If a column is missing (the message names the argument and lists the columns).
    DataError
        If the signals do not have the same times (e.g. after ``nan="drop"``).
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
            # the message as raised, so that its argument references keep their CLI spelling
            raise InputError(f"{_named(option)}: {Exception.__str__(exc)}") from None
    _check_same_times(signals)
    return signals


def _check_same_times(signals: dict[str, Signal]) -> None:
    (first, a), *rest = signals.items()
    for option, b in rest:
        if a.time.shape == b.time.shape and np.array_equal(a.time, b.time):
            continue
        if a.time.shape != b.time.shape:
            detail = f"{a.time.size} and {b.time.size} samples"
        else:
            k = int(np.flatnonzero(a.time != b.time)[0])
            detail = f"sample {k} at t = {float(a.time[k])!r} s and {float(b.time[k])!r} s"
        raise DataError(
            f"the {_named(first)} column {a.name!r} and the {_named(option)} column {b.name!r} "
            f"do not have the same times ({detail}); they must come from the same "
            f"rows (check {arg('nan')}, or the topics' time stamps)"
        )
