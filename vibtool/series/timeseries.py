"""TEMPORARY re-export module: the names of the former ``vibtool.series.timeseries``.

The module was split into :mod:`~vibtool.series.request`,
:mod:`~vibtool.series.naming`, :mod:`~vibtool.series.columns`,
:mod:`~vibtool.series.timebase`, :mod:`~vibtool.series.cells`,
:mod:`~vibtool.series.cleaning`, :mod:`~vibtool.series.sampling` and
:mod:`~vibtool.series.builder`; the naming rules of robot logs (ROS CSV
dialects, units in names, ``TIME_COLUMN_NAMES``, ``PLOTJUGGLER_TIME``) moved
to :mod:`vibtool.readers.dialects`. Import from those modules; this one goes
once no module imports it.

The functions here that read column names are the new ones with the robot-log
naming (:data:`~vibtool.readers.dialects.LOG_NAMING`) passed, as the old ones
had it built in; the new ones default to plain naming.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from . import builder, columns, timebase
from .builder import signal_from_numbers
from .naming import ColumnNaming
from .request import NAN_POLICIES, TIME_SOURCES, TIME_UNITS, Signal, SignalRequest
from .sampling import GAP_FACTOR, JITTER_TOLERANCE, Gaps, jitter_message
from .timebase import seconds_from_numbers

if TYPE_CHECKING:
    from collections.abc import Collection

    import numpy as np
    import pandas as pd

__all__ = [
    "GAP_FACTOR",
    "Gaps",
    "JITTER_TOLERANCE",
    "jitter_message",
    "NAN_POLICIES",
    "SampleBuilder",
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


def _log_naming() -> ColumnNaming:
    # Imported when called, not at import: vibtool.readers imports this module.
    from ..readers.dialects import LOG_NAMING

    return LOG_NAMING


class SampleBuilder(builder.SampleBuilder):
    """:class:`vibtool.series.builder.SampleBuilder` with the robot-log naming."""

    def __init__(self, request: SignalRequest, *, source: str) -> None:
        super().__init__(request, source=source, naming=_log_naming())


def signal_from_frame(frame: pd.DataFrame, request: SignalRequest, *, source: str) -> Signal:
    """:func:`vibtool.series.builder.signal_from_frame` with the robot-log naming.

    Parameters
    ----------
    frame, request, source
        As there.

    Returns
    -------
    Signal
    """
    return builder.signal_from_frame(frame, request, source=source, naming=_log_naming())


def choose_columns(
    names: list[str],
    request: SignalRequest,
    *,
    numeric: Collection[str] | None = None,
    source: str,
) -> tuple[str, str | None]:
    """:func:`vibtool.series.columns.choose_columns` with the robot-log naming.

    Parameters
    ----------
    names, request, numeric, source
        As there.

    Returns
    -------
    tuple of (str, str or None)
    """
    return columns.choose_columns(
        names, request, numeric=numeric, source=source, naming=_log_naming()
    )


def header_columns(
    names: list[str], request: SignalRequest, *, source: str
) -> tuple[str | None, str | None]:
    """:func:`vibtool.series.columns.header_columns` with the robot-log naming.

    Parameters
    ----------
    names, request, source
        As there.

    Returns
    -------
    tuple of (str or None, str or None)
    """
    return columns.header_columns(names, request, source=source, naming=_log_naming())


def parse_time(
    column: pd.Series, unit: str = "auto", *, name: str, strict: bool = True
) -> tuple[np.ndarray, str | None]:
    """:func:`vibtool.series.timebase.parse_time` with the robot-log naming.

    Parameters
    ----------
    column, unit, name, strict
        As there.

    Returns
    -------
    tuple of (ndarray, str or None)
    """
    return timebase.parse_time(column, unit, name=name, strict=strict, naming=_log_naming())


def parse_time_unit(
    column: pd.Series,
    unit: str = "auto",
    *,
    name: str,
    strict: bool = True,
    column_checks: bool = True,
) -> tuple[np.ndarray, str, str | None]:
    """:func:`vibtool.series.timebase.parse_time_unit` with the robot-log naming.

    Parameters
    ----------
    column, unit, name, strict, column_checks
        As there.

    Returns
    -------
    tuple of (ndarray, str, str or None)
    """
    return timebase.parse_time_unit(
        column,
        unit,
        name=name,
        strict=strict,
        column_checks=column_checks,
        naming=_log_naming(),
    )


def is_time_name(name: str) -> bool:
    """``LOG_NAMING.is_time_name`` (see :mod:`vibtool.readers.dialects`).

    Parameters
    ----------
    name : str

    Returns
    -------
    bool
    """
    return _log_naming().is_time_name(name)


def unit_from_name(name: str) -> str | None:
    """``LOG_NAMING.unit_from_name`` (see :mod:`vibtool.readers.dialects`).

    Parameters
    ----------
    name : str

    Returns
    -------
    str or None
    """
    return _log_naming().unit_from_name(name)
