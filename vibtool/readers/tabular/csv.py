"""Delimited text logs (CSV, TSV, ``;``, ``|`` or whitespace), whole or streamed, by one parser."""

from __future__ import annotations

import csv
import re
from collections.abc import Iterator, Sequence
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from ...errors import DataError, InputError, VibtoolError
from ...series.columns import EPOCH_RANGE_S, EXACT_FLOAT_INTS, LOG_NAMING, header_columns
from ...series.request import Signal, SignalRequest
from ...series.whole import SampleBuilder, signal_from_frame, signal_from_plain
from ..base import BaseReader, SignalOutcome, attempt, read_bytes, source_name
from ..contents import LogInventory
from .dialects import preamble_request
from .text import (
    SNIFF_LINES,
    UNICODE_MARKS,
    Dialect,
    LineInput,
    decode,
    decode_log,
    head,
    needs_lines,
    no_header_error,
    read_dialect,
)

if TYPE_CHECKING:
    import pandas as pd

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
    """The cells of complete data lines by column (short rows padded); InputError for a row
    (from ``first_row``) past the header's fields or a quote not closed."""
    width, d = len(dialect.names), dialect.delimiter
    text = data_lines(text)
    if d is not None and '"' not in text:
        # Every line with the header's fields: one split of the whole block, no list a row.
        flat = text.replace("\n", d).split(d)
        if len(flat) == text.count("\n") * width + 1 and np.all(field_counts(text, d) == width):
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
        rows.append(row + [""] * (width - len(row)))
    return [list(c) for c in zip(*rows, strict=True)] if rows else [[] for _ in range(width)]


def data_lines(text: str) -> str:
    """The non-blank lines of ``text``, each with its line end."""
    text = text if text.endswith("\n") else text + "\n"
    if text.startswith(("\n", " ", "\t")) or any(m in text for m in ("\n\n", "\n ", "\n\t")):
        text = _BLANK_LINES.sub("", text)  # (only then: a regex over every line costs)
    return text


def field_counts(text: str, delimiter: str) -> np.ndarray:
    """The number of ``delimiter``-separated fields of each line of ``text`` (complete lines)."""
    data = np.frombuffer(text.encode("utf-8", "surrogatepass"), dtype=np.uint8)
    ends = np.flatnonzero(data == 10)
    marks = np.flatnonzero(data == ord(delimiter))
    return np.diff(np.searchsorted(marks, ends), prepend=0) + 1


def _not_delimited(source: str, why: str) -> InputError:
    return InputError(f"{source} is not consistently delimited text: {why}")


def typed(cells: Sequence[str], *, decimal_comma: bool) -> Any:
    """One column's cells: an int64, uint64 or float64 array; ``(dtype, ints, missing)`` for
    nullable integers (``"Int64"``, ``"UInt64"``); or stripped text, None where missing."""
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


def table(
    cells: list[list[str]],
    dialect: Dialect,
    *,
    columns: Sequence[str] | None = None,
    drop_empty: bool = True,
) -> pd.DataFrame:
    """A table of ``cells`` with the dialect's names, in file order; only ``columns`` typed."""
    import pandas as pd

    names = list(dialect.names)
    wanted = set(names if columns is None else columns)
    data: dict[str, Any] = {}
    for name, column in zip(names, cells, strict=True):
        column = typed(column, decimal_comma=dialect.decimal_comma) if name in wanted else column
        if not cells[0]:  # as typed columns would be: float64
            data[name] = np.array([], dtype=np.float64)
        elif isinstance(column, tuple):
            kind, ints, missing = column
            data[name] = pd.array(ints, dtype=kind)
            data[name][missing] = pd.NA
        elif isinstance(column, list):  # (object, not pandas' string dtype: as the series expect)
            data[name] = pd.Series(column, dtype=object)
        else:
            data[name] = column
    frame = pd.DataFrame(data, columns=names) if data else pd.DataFrame()
    if drop_empty:
        empty = [n for n in names if _UNNAMED.match(n) and frame[n].isna().all()]
        frame = frame.drop(columns=empty)
    return frame


def _read(source: Path | BinaryIO) -> tuple[str, Dialect, str]:
    """The name, dialect and data lines of a whole file."""
    name = source_name(source)
    text = decode_log(read_bytes(source), source=name)
    if not text.strip():
        raise no_header_error(name, comments=False)
    found = head(text)
    if found is None:
        raise no_header_error(name, comments=True)
    offset, header, after = found
    dialect = read_dialect(header, after, source=name)
    return name, dialect, text[offset:] if dialect.headerless else text[offset + len(header) :]


def finite_columns(
    cells: list[list[str]], dialect: Dialect, names: Sequence[str]
) -> list[np.ndarray] | None:
    """The columns ``names`` of ``cells`` as float64, or None unless all are finite numbers."""
    out = []
    for name in names:
        column = typed(cells[dialect.names.index(name)], decimal_comma=dialect.decimal_comma)
        if not isinstance(column, np.ndarray) or column.dtype == np.uint64 or not column.size:
            return None
        out.append(column.astype(np.float64))
        if not np.isfinite(out[-1]).all():
            return None
    return out


def _plain(
    cells: list[list[str]], dialect: Dialect, request: SignalRequest, *, source: str
) -> tuple[bool, np.ndarray | None, np.ndarray] | None:
    """``(decided, times, values)`` of rows whose used cells are finite numbers, else None;
    ``decided`` False while the table must decide the unit (``request``: after the preamble)."""
    names = list(dialect.names)
    if any(_UNNAMED.match(n) for n in names):
        return None
    try:
        signal, time = header_columns(names, request, source=source)
    except InputError:
        return None  # the table says what is wrong, in its order
    others = [n for n in names if n != time]
    signal = signal or (others[0] if len(others) == 1 else None)
    if signal is None or (time is not None and request.time_unit == "datetime"):
        return None
    found = finite_columns(cells, dialect, [n for n in (time, signal) if n is not None])
    if found is None:
        return None
    if time is None:
        return True, None, found[-1]
    times, unit = found[0], request.time_unit
    if unit == "auto":
        unit = LOG_NAMING.unit_from_name(str(time)) or ""
        if not unit and np.all(times == np.round(times)):
            return False, times, found[-1]  # (whole numbers: seconds or ns?)
    top = float(np.max(np.abs(times)))
    fits = unit not in _DIVISORS or (
        top < EXACT_FLOAT_INTS and top / _DIVISORS[unit] <= EPOCH_RANGE_S
    )
    return fits, times, found[-1]


def plain_signal(
    dialect: Dialect, cells: list[list[str]], request: SignalRequest, *, source: str
) -> Signal | None:
    """The signal of ``cells`` read without pandas; None when the table must decide."""
    plain = _plain(cells, dialect, request, source=source)
    if plain is None or not plain[0]:
        return None
    names, (_, times, values) = list(dialect.names), plain
    try:
        return signal_from_plain(names, times, values, request, source=source)
    except (ValueError, InputError):
        return None  # the table says what is wrong, in its order


class CsvStream(LineInput):
    """Chunks of ``(t, y)`` from a CSV byte stream with a file descriptor, as the whole file
    would give them, and its errors (Parquet, binary, no header, a column not there)."""

    def __init__(self, raw: BinaryIO, request: SignalRequest, *, source: str = "<stdin>") -> None:
        super().__init__(raw, request, source=source)
        self._fast = False  # later blocks of finite numbers skip the table's checks
        self.dialect = self._read_header()
        request, self._preamble_notes = preamble_request(
            self.dialect.names, self.dialect.preamble, request, source=source
        )
        self._request = request
        self._builder = SampleBuilder(request, source=source)
        #: The signal and time columns (the signal None until the first chunk if it is picked).
        self.signal_name, self.time_name = header_columns(
            list(self.dialect.names), request, source=source
        )

    @property
    def notes(self) -> list[str]:
        """How the data were read, as the whole file's reading says it."""
        return [*self._preamble_notes, *self._builder.notes]

    def _read_header(self) -> Dialect:
        """Read until the header and the lines its delimiter needs are in; the dialect."""
        comments = False
        while True:
            cut = self._buf.rfind(b"\n") + 1
            text = decode(self._buf[:cut])
            found = head(text)
            if found is None:  # blank and comment lines, dropped as they come
                comments = comments or bool(text.strip())
                self._buf = self._buf[cut:]
            elif self._eof or len(found[2]) >= SNIFF_LINES or cut >= WARMUP_BYTES:
                break
            elif not needs_lines(found[1]):
                break
            if self._eof:
                raise no_header_error(self.source, comments=comments)
            self._fill()
        offset, header, after = found
        dialect = read_dialect(header, after, source=self.source)
        # the data: after the line ends before them (the text's, as decoding keeps them)
        ends = text.count("\n", 0, offset if dialect.headerless else offset + len(header))
        self._buf = self._buf.split(b"\n", ends)[-1]
        return dialect

    def chunks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield ``(t, y)`` float64 arrays a block of input each; raise as the file would."""
        pos = rows = 0
        trying = True  # False once the first rows cannot decide early
        while True:
            grew = False
            while rows < WARMUP_ROWS and pos < WARMUP_BYTES:
                end = self._buf.find(b"\n", pos)
                if end < 0:
                    break
                rows += bool(self._buf[pos:end].strip(b" \t"))
                pos, grew = end + 1, True
            if rows >= WARMUP_ROWS or pos >= WARMUP_BYTES or self._eof:
                break
            if grew and rows and trying:
                plain = self._plain(self._buf[:pos])
                if plain is not None and plain[0]:
                    break
                trying = plain is not None  # not plain numbers stays so
            self._fill()
        block, self._buf = self._buf[:pos], self._buf[pos:]
        if not rows:
            raise DataError(f"{self.source} has a header but no data rows")
        yield self._add(block)
        for block in self.blocks():
            yield self._add(block)
        self._builder.check_length()

    def _plain(self, block: bytes) -> tuple[bool, np.ndarray | None, np.ndarray] | None:
        try:
            cells = parse_columns(decode(block), self.dialect, source=self.source)
        except InputError:
            return None  # (a row the table refuses: it says so)
        return _plain(cells, self.dialect, self._request, source=self.source)

    def _add(self, block: bytes) -> tuple[np.ndarray, np.ndarray]:
        """The next rows; the first decide columns and unit, as the whole file would on them."""
        b = self._builder
        cells = parse_columns(decode(block), self.dialect, source=self.source, first_row=b.rows + 1)
        if not b.started:
            plain = _plain(cells, self.dialect, self._request, source=self.source)
            if plain is not None and plain[0]:
                b.start_numbers(list(self.dialect.names), plain[1])
                s = b.add_numbers(plain[1], plain[2])
            else:
                s = b.add_frame(table(cells, self.dialect))
            self._fast = b.unit in ("s", "ms", "us", "ns") or b.time_name is None
            self.signal_name, self.time_name = b.signal_name, b.time_name
            return s.t, s.y
        used = [n for n in (b.time_name, b.signal_name) if n is not None]
        found = finite_columns(cells, self.dialect, used) if self._fast else None
        t = None if found is None or b.time_name is None else found[0]
        if found and (t is None or b.unit == "s" or np.max(np.abs(t)) < EXACT_FLOAT_INTS):
            s = b.add_numbers(t, found[-1])
        else:
            s = b.add_frame(table(cells, self.dialect, columns=used, drop_empty=False))
        return s.t, s.y


class CsvReader(BaseReader):
    """Delimited text: read, listed, streamed; the reader of input no other recognises."""

    name = "csv"
    kind = "CSV"
    suffixes = (".csv", ".tsv", ".txt")
    stream = CsvStream

    def sniff(self, head: bytes) -> bool:
        """True if ``head`` is text: UTF-16 or UTF-32 with a byte-order mark, or UTF-8 without NUL."""
        if head.startswith(UNICODE_MARKS):
            return True
        try:
            head.decode("utf-8")
        except UnicodeDecodeError as exc:
            # A multi-byte character cut off at the end of the head is still text.
            cut = exc.start >= len(head) - 3 and exc.reason == "unexpected end of data"
            return cut and b"\x00" not in head
        return bool(head) and b"\x00" not in head

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """Read delimited text into a table (errors: :func:`parse_columns`)."""
        name, dialect, data = _read(source)
        return table(parse_columns(data, dialect, source=name), dialect)

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """The signals ``requests`` ask for, from one reading of the file; an error of its
        text or header is raised, each signal's own kept with it."""
        if not requests:
            return []
        name, dialect, data = _read(source)
        try:
            cells = parse_columns(data, dialect, source=name)
        except VibtoolError as exc:
            return [SignalOutcome(error=exc) for _ in requests]
        frame: list[pd.DataFrame] = []  # the table, made once, for the signals it decides

        def read(request: SignalRequest) -> Signal:
            request, notes = preamble_request(dialect.names, dialect.preamble, request, source=name)
            signal = plain_signal(dialect, cells, request, source=name)
            if signal is None:
                if not frame:
                    frame.append(table(cells, dialect))
                signal = signal_from_frame(frame[0], request, source=name)
            return replace(signal, notes=(*notes, *signal.notes)) if notes else signal

        return [attempt(partial(read, r)) for r in requests]

    def inventory(
        self,
        source: Path | BinaryIO,
        *,
        label: str,
        ros_distro: str | None = None,
        timing: bool = True,
    ) -> LogInventory:
        """The columns, rows and time column, the times read as :meth:`read_signal` reads them."""
        name, dialect, data = _read(source)
        frame = table(parse_columns(data, dialect, source=name), dialect)
        try:
            request, notes = preamble_request(
                dialect.names, dialect.preamble, SignalRequest(), source=name
            )
        except InputError:  # no time column by name: the inventory says so
            request, notes = SignalRequest(), []
        return LogInventory.of_table(frame, label, self.name, request=request, notes=notes)
