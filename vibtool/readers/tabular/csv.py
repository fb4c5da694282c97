"""Delimited text logs: CSV, TSV, semicolon-, pipe- and whitespace-separated.

Leading blank lines and lines starting with ``#`` (comments such as ``# logged
by x``) are skipped; the next line is the header (a line of numbers only is
taken as data and the columns are called ``column_1``, ``column_2``, ...).
Spaces around names and values are stripped, blank cells are missing values,
and in files not separated by commas a cell such as ``0,25`` is a decimal.

The lines are found by :mod:`vibtool.readers.tabular.delimited`, the dialect
(delimiter, column names) by :func:`~vibtool.readers.tabular.csv_dialect.read_dialect`
and the rows read by :meth:`~vibtool.readers.tabular.csv_dialect.Dialect.read`, which
``analyze --stream`` (:mod:`vibtool.readers.tabular.csv_stream`) uses as well. Column
names are read as robot logs write them (:data:`~vibtool.readers.tabular.dialects.LOG_NAMING`).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ...errors import InputError, VibtoolError
from ...series.request import Signal, SignalRequest
from ...series.whole import signal_from_frame
from ..base import TableReader, read_bytes, source_name
from ..contents import LogInventory
from ..outcome import SignalOutcome, attempt, recorded, shared
from .csv_dialect import Dialect, read_dialect
from .csv_plain import PLAIN_BYTES, plain_signal
from .decoding import UNICODE_MARKS, check_cells, decode_log
from .delimited import detect_delimiter as detect_delimiter  # shim: tests/test_readers.py
from .delimited import head, no_header_error
from .dialects import LOG_NAMING, preamble_request
from .ros2_csv import read_ros2_csv_signals

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["CsvReader", "parse_csv_text", "ros2_csv_outcomes"]


class CsvReader(TableReader):
    """Reader for delimited text; the fallback for any text file."""

    name = "csv"
    suffixes = (".csv", ".tsv", ".txt")

    def sniff(self, head: bytes) -> bool:
        """True if ``head`` is text: UTF-16 or UTF-32 with a byte-order mark, or valid UTF-8 without NUL bytes."""
        if head.startswith(UNICODE_MARKS):
            return True
        if not head or b"\x00" in head:
            return False
        try:
            head.decode("utf-8")
        except UnicodeDecodeError as exc:
            # A multi-byte character cut off at the end of the head is still text.
            return exc.start >= len(head) - 3 and exc.reason == "unexpected end of data"
        return True

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """Read delimited text into a table (see :func:`parse_csv_text`).

        Raises
        ------
        InputError
            If the file cannot be read, is empty, is not text (see
        :func:`~vibtool.readers.tabular.decoding.decode_log`) or is not
        consistently delimited.
        """
        name = source_name(source)
        return parse_csv_text(decode_log(read_bytes(source), source=name), source=name)

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read the signal ``request`` asks for.

        With ``request.ros2_csv`` the input is ``ros2 topic echo --csv`` output
        (see :mod:`vibtool.readers.tabular.ros2_csv`); otherwise as
        :func:`~vibtool.series.whole.signal_from_frame` on the table, with the
        time unit a header preamble implies (see
        :func:`~vibtool.readers.tabular.dialects.preamble_request`).
        """
        return self.read_signals(source, [request])[0]

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """The signals ``requests`` ask for from one reading and parsing of the file.

        Each is what :meth:`read_signal` gives for it alone, its error and
        warnings kept with it; an error of the file's text or header is raised.
        """
        if not requests:
            return []
        name = source_name(source)
        raw = read_bytes(source)
        if requests[0].ros2_csv is not None:
            return ros2_csv_outcomes(raw, requests, name)
        opening: list[warnings.WarningMessage] = []
        with shared(opening):
            dialect, data = _dialect(decode_log(raw, source=name), source=name)
        small = len(raw) <= PLAIN_BYTES
        outcomes: list[SignalOutcome | None] = []
        said: list[list[warnings.WarningMessage]] = []
        for r in requests:
            said.append(list(opening))
            outcomes.append(_plain_outcome(dialect, data, r, name, said[-1]) if small else None)
        rest = [k for k, outcome in enumerate(outcomes) if outcome is None]
        if rest:  # the table, parsed once for the rest
            parsing: list[warnings.WarningMessage] = []
            try:
                with recorded(parsing):
                    frame = dialect.read(data, source=name)
            except VibtoolError as exc:
                for k in rest:
                    outcomes[k] = SignalOutcome(error=exc, warnings=(*said[k], *parsing))
            else:
                for k in rest:
                    outcomes[k] = attempt(
                        partial(_table_signal, dialect, frame, requests[k], name),
                        (*said[k], *parsing),
                    )
        return [outcome for outcome in outcomes if outcome is not None]

    def inventory(
        self,
        source: Path | BinaryIO,
        *,
        label: str,
        ros_distro: str | None = None,
        timing: bool = True,
    ) -> LogInventory:
        """The columns, rows and time column, the times read as :meth:`read_signal` reads them."""
        name = source_name(source)
        dialect, frame = _parse(decode_log(read_bytes(source), source=name), source=name)
        try:
            request, notes = preamble_request(
                dialect.names, dialect.preamble, SignalRequest(), source=name
            )
        except InputError:  # no time column by name: the inventory says so
            request, notes = SignalRequest(), []
        return LogInventory.of_table(frame, label, self.name, request=request, notes=notes)


def _table_signal(
    dialect: Dialect, frame: pd.DataFrame, request: SignalRequest, name: str
) -> Signal:
    """One signal of a parsed file, with the time unit its header preamble implies."""
    request, notes = preamble_request(dialect.names, dialect.preamble, request, source=name)
    signal = signal_from_frame(frame, request, source=name, naming=LOG_NAMING)
    return replace(signal, notes=(*notes, *signal.notes)) if notes else signal


def parse_csv_text(text: str, *, source: str) -> pd.DataFrame:
    """Parse delimited text with a header row into a table.

    Parameters
    ----------
    text : str
        The whole file. Leading blank lines and ``#`` comment lines are skipped.
    source : str
        File name for messages.

    Returns
    -------
    pandas.DataFrame
        Columns in file order, names stripped; numeric columns as numbers,
        other columns as stripped text with blank cells missing. Zero rows if
        the file has only a header.

    Raises
    ------
    InputError
        If the text is empty, holds only comments, a row has more fields
        than the header, or a cell is longer than
        :data:`~vibtool.readers.tabular.decoding.MAX_CELL_BYTES`.
    """
    return _parse(text, source=source)[1]


def _plain_outcome(
    dialect: Dialect,
    data: str,
    request: SignalRequest,
    source: str,
    said: list[warnings.WarningMessage],
) -> SignalOutcome | None:
    """The outcome of reading the signal without a table, or None (its warnings left in ``said``)."""
    try:
        with recorded(said):
            signal = _plain(dialect, data, request, source)
    except VibtoolError as exc:
        return SignalOutcome(error=exc, warnings=tuple(said))
    return None if signal is None else SignalOutcome(signal=signal, warnings=tuple(said))


def ros2_csv_outcomes(
    raw: bytes, requests: Sequence[SignalRequest], name: str
) -> list[SignalOutcome]:
    """The fields of ``ros2 topic echo --csv`` output, each as read alone.

    Decoded once for all (:func:`~vibtool.readers.tabular.ros2_csv.read_ros2_csv_signals`),
    or, when that warns or fails, one field at a time from the same bytes.

    Parameters
    ----------
    raw : bytes
        The whole log.
    requests : sequence of SignalRequest
        One per field.
    name : str
        The log's name for messages.

    Returns
    -------
    list of SignalOutcome
    """
    said: list[warnings.WarningMessage] = []
    try:
        with recorded(said):
            signals = read_ros2_csv_signals(raw, requests, source=name)
    except VibtoolError as exc:
        if len(requests) == 1:
            return [SignalOutcome(error=exc, warnings=tuple(said))]
    else:
        if len(requests) == 1 or not said:
            return [SignalOutcome(signal=s, warnings=tuple(said)) for s in signals]
    return [attempt(partial(_ros2_signal, raw, r, name)) for r in requests]


def _ros2_signal(raw: bytes, request: SignalRequest, name: str) -> Signal:
    return read_ros2_csv_signals(raw, [request], source=name)[0]


def _plain(dialect: Dialect, data: str, request: SignalRequest, source: str) -> Signal | None:
    """The signal read without a table (:func:`~.csv_plain.plain_signal`), or None."""
    try:
        request, notes = preamble_request(dialect.names, dialect.preamble, request, source=source)
    except VibtoolError:
        return None  # the table's errors come first
    signal = plain_signal(dialect, data, request, source=source)
    if signal is None or not notes:
        return signal
    return replace(signal, notes=(*notes, *signal.notes))


def _parse(text: str, *, source: str) -> tuple[Dialect, pd.DataFrame]:
    """The dialect and the table of a whole file (see :func:`parse_csv_text`)."""
    dialect, data = _dialect(text, source=source)
    return dialect, dialect.read(data, source=source)


def _dialect(text: str, *, source: str) -> tuple[Dialect, str]:
    """The dialect of a whole file and its data lines (see :func:`parse_csv_text`)."""
    if not text.strip():
        raise no_header_error(source, comments=False)
    found = head(text)
    if found is None:
        raise no_header_error(source, comments=True)
    offset, header, after = found
    dialect = read_dialect(header, after)
    check_cells(header, dialect.delimiter, source=source, first_row=0)
    dialect.check_width(source)
    return dialect, text[offset:] if dialect.headerless else text[offset + len(header) :]
