"""Delimited text logs (CSV, TSV, ``;``, ``|`` or whitespace), whole or streamed, by one parser."""

from __future__ import annotations

import csv
import re
import warnings
from collections.abc import Iterator, Sequence
from contextlib import AbstractContextManager
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from ...errors import DataError, InputError, VibtoolError, arg
from ...series.columns import EPOCH_RANGE_S, EXACT_FLOAT_INTS, header_columns
from ...series.request import Signal, SignalRequest
from ...series.whole import SampleBuilder, signal_from_frame, signal_from_plain
from ..base import (
    SignalOutcome,
    SignalStream,
    TableReader,
    attempt,
    read_bytes,
    say,
    shared,
    signals_of,
    source_name,
    stream_from,
)
from ..contents import LogInventory
from .dialects import LOG_NAMING, preamble_request
from .text import (
    SNIFF_LINES,
    UNICODE_MARKS,
    Dialect,
    LineInput,
    check_cells,
    decode,
    decode_log,
    head,
    is_header,
    needs_lines,
    no_header_error,
    no_interpolation,
    read_dialect,
)

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "PLAIN_BYTES",
    "WARMUP_ROWS",
    "CsvReader",
    "CsvStream",
]

#: The largest log (bytes) read without a table when its used cells are plain numbers
#: (any size: the rows are parsed once either way; tests set it below 0 to force the table).
PLAIN_BYTES = 1 << 62
#: Rows a stream reads before deciding what the whole file decides from whole columns.
WARMUP_ROWS = 256
#: Bytes of rows a stream holds at most before deciding (4 MiB).
WARMUP_BYTES = 1 << 22

#: Cells read as missing values: blank, and the words pandas' CSV reader takes for NaN.
MISSING = frozenset(
    ["", "#N/A", "#N/A N/A", "#NA", "-1.#IND", "-1.#QNAN", "-NaN", "-nan", "1.#IND"]
    + ["1.#QNAN", "<NA>", "N/A", "NA", "NULL", "NaN", "None", "n/a", "nan", "null"]
)
_NUMBER = re.compile(
    r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?|nan)", re.IGNORECASE | re.ASCII
)
_INTEGER = re.compile(r"[+-]?\d+", re.ASCII)
# What the cells of a column of plain numbers are made of (joined): checked before
# numpy converts them, since Python's conversion also takes "1_000" and "١٢".
_PLAIN = re.compile(r"[0-9+\-.eE \t\r]*", re.ASCII)
_DIGITS = re.compile(r"[0-9+\- \t\r]*", re.ASCII)
_UNNAMED = re.compile(r"^Unnamed: \d+$")
_BLANK_LINES = re.compile(r"^[ \t]*\n", re.MULTILINE)
_INT64 = 2**63
# Seconds per unit, as the table converts them.
_DIVISORS = {"ms": 1e3, "us": 1e6, "ns": 1e9}


def parse_columns(
    text: str, dialect: Dialect, *, source: str, first_row: int = 1
) -> list[list[str]]:
    """The cells of complete data lines, column by column (blank lines are no rows; short
    rows padded with blank cells); raises :class:`InputError` if a row (counted from
    ``first_row``) has more fields than the header, a quoted cell runs past its line end, or
    a cell is longer than :data:`~vibtool.readers.tabular.text.MAX_CELL_BYTES`."""
    check_cells(text, dialect.delimiter, source=source, first_row=first_row)
    width, d = len(dialect.names), dialect.delimiter
    if "\r" in text:
        text = text.replace("\r\n", "\n")  # (a lone "\r" was made a line end)
    text = text if text.endswith("\n") else text + "\n"
    if text.startswith(("\n", " ", "\t")) or any(m in text for m in ("\n\n", "\n ", "\n\t")):
        text = _BLANK_LINES.sub("", text)  # (only then: a regex over every line costs)
    if d is not None and '"' not in text:
        # Every line with the header's fields: one split of the whole block, no list a row.
        flat = text.replace("\n", d).split(d)
        lines = text.count("\n")
        if len(flat) == lines * width + 1 and _each_line_has(text, d, width - 1):
            return [flat[j : len(flat) - 1 : width] for j in range(width)]
    rows = []
    for k, line in enumerate(text.split("\n")[:-1]):
        try:
            row = dialect.split(line)
        except csv.Error:
            raise _not_delimited(
                source,
                f"row {first_row + k} has a quoted cell that runs past the end of its "
                f'line (a " that is not closed); cells cannot hold line breaks',
            ) from None
        if len(row) > width:
            raise _not_delimited(
                source, f"row {first_row + k} has {len(row)} fields, the header has {width}"
            )
        rows.append(row + [""] * (width - len(row)) if len(row) < width else row)
    return [list(c) for c in zip(*rows, strict=True)] if rows else [[] for _ in range(width)]


def _each_line_has(text: str, delimiter: str, count: int) -> bool:
    """Whether every line of ``text`` (complete lines) holds ``count`` delimiters."""
    data = np.frombuffer(text.encode("utf-8", "surrogatepass"), dtype=np.uint8)
    ends = np.flatnonzero(data == 10)
    marks = np.flatnonzero(data == ord(delimiter))
    return bool(np.all(np.diff(np.searchsorted(marks, ends), prepend=0) == count))


def _not_delimited(source: str, why: str) -> InputError:
    return InputError(f"{source} is not consistently delimited text: {why}")


def typed(cells: Sequence[str], *, decimal_comma: bool) -> Any:
    """One column's cells as numbers or text (see the module): an int64, uint64 or float64
    array; ``(dtype, ints, missing)`` for nullable integers (``"Int64"``, ``"UInt64"``); or a
    list of stripped text, None where missing."""
    joined = "".join(cells)
    if len(joined) < 1 << 26 and _PLAIN.fullmatch(joined) and "" not in cells:
        try:
            if _DIGITS.fullmatch(joined):
                return np.array(cells, dtype=np.int64)
            return np.array(cells, dtype=np.float64)
        except (ValueError, OverflowError):
            pass  # a blank cell, "1-2", an integer past int64: cell by cell
    words: list[str | None] = []
    numbers: list[str] = []
    for cell in cells:
        cell = cell.strip()
        if cell in MISSING:
            words.append(None)
            continue
        if decimal_comma and not _NUMBER.fullmatch(cell) and "," in cell:
            point = cell.replace(",", ".", 1)
            if _NUMBER.fullmatch(point):
                cell = point
        words.append(cell)
        numbers.append(cell)
    if any(not _NUMBER.fullmatch(n) for n in numbers):
        return words
    gaps = len(numbers) < len(words)
    if numbers and all(_INTEGER.fullmatch(n) for n in numbers):
        try:
            ints = [0 if w is None else int(w) for w in words]
        except ValueError:  # (past Python's 4300 digits: no int64 anyway)
            ints = []
        if ints and -_INT64 <= min(ints) and max(ints) < 2 * _INT64:
            unsigned = max(ints) >= _INT64
            if not gaps:
                return np.array(ints, dtype=np.uint64 if unsigned else np.int64)
            if unsigned or max(map(abs, ints)) >= EXACT_FLOAT_INTS:
                missing = np.array([w is None for w in words])
                return ("UInt64" if unsigned else "Int64", ints, missing)
    return np.array([np.nan if w is None else float(w) for w in words], dtype=np.float64)


def _frame(names: Sequence[str], columns: Sequence[Any]) -> pd.DataFrame:
    """A table of :func:`typed` columns, in file order."""
    import pandas as pd

    data: dict[str, Any] = {}
    for name, column in zip(names, columns, strict=True):
        if isinstance(column, tuple):
            kind, ints, missing = column
            data[name] = pd.array(ints, dtype=kind)
            data[name][missing] = pd.NA
        elif isinstance(column, list):  # (object, not pandas' string dtype: as the series expect)
            data[name] = pd.Series(column, dtype=object)
        else:
            data[name] = column
    if not data:
        return pd.DataFrame()
    return pd.DataFrame(data, columns=list(names))


def table(
    text: str,
    dialect: Dialect,
    *,
    source: str,
    first_row: int = 1,
    columns: Sequence[str] | None = None,
    drop_empty: bool = True,
    cells: list[list[str]] | None = None,
) -> pd.DataFrame:
    """Data lines (or their ``cells``, parsed) as a table with :attr:`~Dialect.names`."""
    if cells is None:
        cells = parse_columns(text, dialect, source=source, first_row=first_row)
    names = list(dialect.names)
    if not cells or not cells[0]:  # as typed columns would be: float64
        frame = _frame(names, [np.array([], dtype=np.float64)] * len(names))
    else:
        wanted = set(names if columns is None else columns)
        typed_cells = [
            typed(c, decimal_comma=dialect.decimal_comma) if n in wanted else list(c)
            for n, c in zip(names, cells, strict=True)
        ]
        frame = _frame(names, typed_cells)
    if drop_empty:
        empty = [n for n in names if _UNNAMED.match(n) and frame[n].isna().all()]
        frame = frame.drop(columns=empty)
    return frame


def _dialect(text: str, *, source: str) -> tuple[Dialect, str]:
    """The dialect of a whole file and its data lines."""
    if not text.strip():
        raise no_header_error(source, comments=False)
    found = head(text)
    if found is None:
        raise no_header_error(source, comments=True)
    offset, header, after = found
    dialect = read_dialect(header, after).check(source, header)
    return dialect, text[offset:] if dialect.headerless else text[offset + len(header) :]


def _plain_numbers(
    cells: list[list[str]],
    dialect: Dialect,
    request: SignalRequest,
    columns: tuple[str | None, str | None],
) -> tuple[bool | None, np.ndarray | None, np.ndarray]:
    """``(decided, times, values)`` of rows whose used cells are all finite numbers."""
    signal, time = columns
    others = [n for n in dialect.names if n != time]
    signal = signal or (others[0] if len(others) == 1 else None)
    if signal is None or (time is not None and request.time_unit == "datetime"):
        raise ValueError("the table decides")
    numbers = []
    for name in (time, signal):
        if name is not None:
            j = dialect.names.index(name)
            column = typed(cells[j], decimal_comma=dialect.decimal_comma)
            if not isinstance(column, np.ndarray) or column.dtype == np.uint64:
                raise ValueError("not numbers")
            column = column.astype(np.float64)
            if not column.size or not np.isfinite(column).all():
                raise ValueError("not finite numbers")
            numbers.append(column)
    times = numbers[0] if time is not None else None
    if times is None:
        return True, None, numbers[-1]
    unit = request.time_unit
    if unit == "auto":
        unit = LOG_NAMING.unit_from_name(str(time)) or ""
        if not unit and np.all(times == np.round(times)):
            return False, times, numbers[-1]  # (whole numbers: seconds or ns?)
    top = float(np.max(np.abs(times)))
    fits = unit not in _DIVISORS or (
        top < EXACT_FLOAT_INTS and top / _DIVISORS[unit] <= EPOCH_RANGE_S
    )
    return fits, times, numbers[-1]


def plain_signal(
    dialect: Dialect, cells: list[list[str]], request: SignalRequest, *, source: str
) -> Signal | None:
    """The signal the table of ``cells`` gives, read without pandas; None when the table must
    decide (see :func:`_plain_numbers`, and a column without a name, which the table may
    drop). ``request`` is the one after the header's preamble."""
    names = list(dialect.names)
    if any(_UNNAMED.match(n) for n in names):
        return None
    try:
        columns = header_columns(names, request, source=source, naming=LOG_NAMING)
        decided, times, values = _plain_numbers(cells, dialect, request, columns)
        if not decided:
            return None
        return signal_from_plain(names, times, values, request, source=source, naming=LOG_NAMING)
    except (ValueError, InputError):
        return None  # the table decides, or says what is wrong in its order


def _with_notes(signal: Signal, notes: list[str]) -> Signal:
    return replace(signal, notes=(*notes, *signal.notes)) if notes else signal


class CsvReader(TableReader):
    """Delimited text: read, listed, streamed; the reader of input no other recognises."""

    name = "csv"
    kind = "CSV"
    suffixes = (".csv", ".tsv", ".txt")

    def sniff(self, head: bytes) -> bool:
        """True if ``head`` is text: UTF-16 or UTF-32 with a byte-order mark, or UTF-8 without NUL."""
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
        """Read delimited text into a table; raises :class:`InputError` if it is empty, holds
        only comments, or a row cannot be read (:func:`parse_columns`)."""
        name = source_name(source)
        dialect, data = _dialect(decode_log(read_bytes(source), source=name), source=name)
        return table(data, dialect, source=name)

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read the signal ``request`` asks for, with the time unit a header preamble implies."""
        return say(signals_of(self.read_signal_outcomes(source, [request])), 2)[0]

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """The signals ``requests`` ask for, from one reading of the file; an error of its
        text or header is raised, each signal's own kept with it."""
        if not requests:
            return []
        name = source_name(source)
        raw = read_bytes(source)
        opening: list[warnings.WarningMessage] = []
        with shared(opening):
            dialect, data = _dialect(decode_log(raw, source=name), source=name)
        try:
            cells = parse_columns(data, dialect, source=name)
        except VibtoolError as exc:
            return [SignalOutcome(error=exc, warnings=tuple(opening)) for _ in requests]
        frame: list[pd.DataFrame] = []  # the table, made once, for the signals it decides

        def read(request: SignalRequest) -> Signal:
            signal = self._plain(dialect, cells, request, name) if len(raw) <= PLAIN_BYTES else None
            if signal is not None:
                return signal
            if not frame:
                frame.append(table(data, dialect, source=name, cells=cells))
            request, notes = preamble_request(dialect.names, dialect.preamble, request, source=name)
            signal = signal_from_frame(frame[0], request, source=name, naming=LOG_NAMING)
            return _with_notes(signal, notes)

        return [attempt(partial(read, r), opening) for r in requests]

    @staticmethod
    def _plain(
        dialect: Dialect, cells: list[list[str]], request: SignalRequest, source: str
    ) -> Signal | None:
        try:
            request, notes = preamble_request(
                dialect.names, dialect.preamble, request, source=source
            )
        except VibtoolError:
            return None  # the table's errors come first
        signal = plain_signal(dialect, cells, request, source=source)
        return None if signal is None else _with_notes(signal, notes)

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
        dialect, data = _dialect(decode_log(read_bytes(source), source=name), source=name)
        frame = table(data, dialect, source=name)
        try:
            request, notes = preamble_request(
                dialect.names, dialect.preamble, SignalRequest(), source=name
            )
        except InputError:  # no time column by name: the inventory says so
            request, notes = SignalRequest(), []
        return LogInventory.of_table(frame, label, self.name, request=request, notes=notes)

    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> AbstractContextManager[SignalStream]:
        """Chunks of the signal as rows arrive (see :class:`CsvStream`)."""
        return stream_from(CsvStream, source, request, label=label)


class CsvStream(LineInput):
    """Chunks of ``(t, y)`` from a CSV byte stream (``raw``: it must have a file descriptor)
    as the whole file would give them; raises :class:`InputError` if the input is Parquet or
    binary, empty or only comments, or lacks a column ``request`` names."""

    def __init__(self, raw: BinaryIO, request: SignalRequest, *, source: str = "<stdin>") -> None:
        no_interpolation(request)
        super().__init__(raw, source=source)
        self._fast = False  # later blocks of finite numbers skip the table's checks
        self.dialect = self._read_header()
        self.names = list(self.dialect.names)
        request, self._preamble_notes = preamble_request(
            self.dialect.names, self.dialect.preamble, request, source=source
        )
        self._request = request
        self._builder = SampleBuilder(request, source=source, naming=LOG_NAMING)
        self._signal, self._time = header_columns(
            self.names, request, source=source, naming=LOG_NAMING
        )

    @property
    def signal_name(self) -> str | None:
        """The signal column (None until the first chunk if it had to be picked)."""
        return self._builder.signal_name if self._builder.started else self._signal

    @property
    def time_name(self) -> str | None:
        """The time column; None when times come from ``rate``."""
        return self._builder.time_name if self._builder.started else self._time

    @property
    def start_utc_ns(self) -> int | None:
        """The first sample's time in ns since 1970, for times since 1970."""
        return self._builder.start_utc_ns

    @property
    def notes(self) -> list[str]:
        """How the data were read, as the whole file's reading says it."""
        return [*self._preamble_notes, *self._builder.notes]

    def _check_start(self, head: bytes) -> None:
        if head.startswith(b"PAR1"):
            raise InputError(
                f"{self.source} is Parquet; {arg('stream', True)} reads CSV: run without "
                f"{arg('stream', True)}"
            )

    def _read_header(self) -> Dialect:
        """Skip blank and comment lines; read the header and the lines the delimiter needs."""
        comments = False
        while True:
            drop = 0  # leading blank and comment lines, dropped as they come
            end = self._buf.find(b"\n")
            while end >= 0:
                line = decode(self._buf[drop : end + 1])
                if is_header(line):
                    self._buf = self._buf[drop:]
                    return self._dialect_of(line, end + 1 - drop)
                comments = comments or bool(line.strip())
                drop = end + 1
                end = self._buf.find(b"\n", drop)
            self._buf = self._buf[drop:]
            if self._eof:
                raise no_header_error(self.source, comments=comments)
            self._fill()

    def _dialect_of(self, header: str, size: int) -> Dialect:
        """The dialect of ``header`` (the first ``size`` bytes of the buffer)."""
        if needs_lines(header):
            while not self._eof and len(self._buf) < WARMUP_BYTES:
                lines = self._buf[size:].split(b"\n")[:-1]
                if sum(1 for line in lines if line.strip(b" \t\r")) >= SNIFF_LINES:
                    break
                self._fill()
        after = decode(self._buf[size:]).split("\n")[:-1]
        dialect = read_dialect(header, [f"{line}\n" for line in after])
        dialect.check(self.source, header)
        if not dialect.headerless:
            self._buf = self._buf[size:]
        return dialect

    def chunks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield ``(t, y)`` float64 arrays, one per block of input (may be empty); raise as the
        whole file's reading would for the same rows, when the stream reaches them."""
        pos = rows = 0
        undecided = True  # False once the first rows cannot decide early
        while True:
            grew = False
            while rows < WARMUP_ROWS and pos < WARMUP_BYTES:
                end = self._buf.find(b"\n", pos)
                if end < 0:
                    break
                rows += bool(self._buf[pos:end].strip(b" \t\r\n"))
                pos, grew = end + 1, True
            if rows >= WARMUP_ROWS or pos >= WARMUP_BYTES or self._eof:
                break
            if grew and rows and undecided:
                decided = self._plain(self._buf[:pos])[0]
                if decided:
                    break
                undecided = decided is not None  # not plain numbers stays so
            self._fill()
        block, self._buf = self._buf[:pos], self._buf[pos:]
        if not rows:
            raise DataError(f"{self.source} has a header but no data rows")
        yield self._first(block)
        while True:
            block = self._take_lines()
            if block:
                yield self._next(block)
            if self._eof and not self._buf:
                break
            self._fill()
        self._builder.check_length()

    def _plain(self, block: bytes) -> tuple[bool | None, np.ndarray | None, np.ndarray | None]:
        """:func:`_plain_numbers` of the first rows; ``decided`` None if they are not plain."""
        if any(_UNNAMED.match(n) for n in self.names):
            return None, None, None
        try:
            cells = parse_columns(decode(block), self.dialect, source=self.source)
            columns = (self._signal, self._time)
            return _plain_numbers(cells, self.dialect, self._request, columns)
        except (ValueError, InputError):
            return None, None, None  # (a row the table refuses: it says so)

    def _first(self, block: bytes) -> tuple[np.ndarray, np.ndarray]:
        """The first rows: they decide columns and unit, as the whole file would on them."""
        b = self._builder
        decided, times, values = self._plain(block)
        if decided and values is not None:
            b.start_numbers(self.names, times)
            s = b.add_numbers(times, values)
        else:
            s = b.add_frame(table(decode(block), self.dialect, source=self.source))
        if b.unit in ("s", "ms", "us", "ns") or b.time_name is None:
            self._fast = True
        return s.t, s.y

    def _next(self, block: bytes) -> tuple[np.ndarray, np.ndarray]:
        b = self._builder
        text = decode(block)
        cells = parse_columns(text, self.dialect, source=self.source, first_row=b.rows + 1)
        used = [n for n in (b.time_name, b.signal_name) if n is not None]
        if self._fast and cells and cells[0]:
            at = [self.dialect.names.index(n) for n in used]
            comma = self.dialect.decimal_comma
            numbers = [typed(cells[j], decimal_comma=comma) for j in at]
            if all(isinstance(c, np.ndarray) and c.dtype.kind in "if" for c in numbers):
                numbers = [c.astype(np.float64) for c in numbers]
                t = numbers[0] if b.time_name is not None else None
                exact = t is None or b.unit == "s" or np.max(np.abs(t)) < EXACT_FLOAT_INTS
                if exact and all(np.isfinite(c).all() for c in numbers):
                    s = b.add_numbers(t, numbers[-1])
                    return s.t, s.y
        frame = table(
            text, self.dialect, source=self.source, columns=used, drop_empty=False, cells=cells
        )
        s = b.add_frame(frame)
        return s.t, s.y
