"""Incremental CSV reading for ``analyze --stream``: bounded memory, no waiting for EOF.

Reads lines as they arrive (:class:`~vibtool.readers.tabular.line_input.LineInput`),
turns the complete lines into a chunk of samples, and tells the caller whether
more input is ready so output is flushed exactly when the input goes quiet,
not after every line.

A stream gives the same samples, notes and errors as the offline reader
(:mod:`vibtool.readers.tabular.csv` and :func:`vibtool.series.whole.signal_from_frame`)
because it shares their code: the header, delimiter and names come from
:func:`~vibtool.readers.tabular.csv_dialect.read_dialect` (leading blank and ``#`` comment
lines skipped), rows are parsed by :meth:`~vibtool.readers.tabular.csv_dialect.Dialect.read`,
column names are read by :data:`~vibtool.readers.tabular.dialects.LOG_NAMING`, and a
:class:`~vibtool.series.builder.SampleBuilder` converts times, applies the NaN policy
and checks that times strictly increase across the whole stream. What offline
decides from whole columns (the time unit ``auto`` stands for, which column is
the one numeric signal, whether a column is text) the stream decides from its
first :data:`WARMUP_ROWS` rows (or all rows, if the input ends sooner, or as
many as fill :data:`WARMUP_BYTES`), exactly
as offline would on those rows; it decides sooner only when more rows cannot
change the answer: every cell so far a plain finite number, the signal column
named (or the only candidate), and the time unit given, written in the time
column's name, or seconds because a time has a fractional part.

Blocks of plain numbers (no quotes, every line with the header's number of
fields) are parsed by ``numpy.loadtxt``, which reads each cell exactly as the
offline parser does; any other block goes through the offline parser itself.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import BinaryIO

import numpy as np

from ...errors import DataError, InputError, arg
from ...series.builder import SampleBuilder
from ...series.cells import EXACT_FLOAT_INTS
from ...series.cleaning import Samples
from ...series.columns import header_columns
from ...series.request import SignalRequest
from .csv_cells import UNNAMED
from .csv_dialect import Dialect, read_dialect
from .csv_numbers import Numbers, decided_numbers, plain_numbers
from .decoding import check_cells, decode
from .delimited import (
    SNIFF_LINES,
    find_header,
    header_delimiters,
    is_blank,
    no_header_error,
)
from .dialects import LOG_NAMING, preamble_request
from .line_input import LineInput
from .parquet import MAGIC as PARQUET_MAGIC

__all__ = ["WARMUP_BYTES", "WARMUP_ROWS", "CsvStream"]

#: Rows read before deciding what offline decides from whole columns (see the module).
WARMUP_ROWS = 256
#: Bytes of rows held at most before deciding (and of lines read for the delimiter),
#: so that rows of huge lines do not fill memory: 4 MiB.
WARMUP_BYTES = 1 << 22


class CsvStream(LineInput):
    """Chunks of ``(t, y)`` from a CSV byte stream with a header row.

    Leading blank lines and lines starting with ``#`` are skipped, as offline.

    Parameters
    ----------
    raw : binary file
        Standard input or an open file (must have a file descriptor).
    request : SignalRequest
        Column choice, time unit, rate and NaN policy (``interpolate`` needs the
        whole log and is refused).
    source : str
        Name for messages.

    Attributes
    ----------
    dialect : Dialect
        Delimiter and column names, from the header.
    names : list of str
        Column names from the header.
    notes : list of str
        What offline would note (time unit guessed, rows dropped, ...), complete
        once :meth:`chunks` is exhausted.

    Raises
    ------
    InputError
        If the input is Parquet or binary, empty or only comments, or names a
        column the header does not have.
    """

    def __init__(self, raw: BinaryIO, request: SignalRequest, *, source: str = "<stdin>") -> None:
        if request.nan == "interpolate":
            raise InputError(
                f"{arg('nan', 'interpolate')} needs the whole log; use {arg('nan', 'drop')} "
                f"with {arg('stream', True)}"
            )
        self.source = source
        super().__init__(raw, source=source)
        self._cols: tuple[int, ...] | None = None  # fields numpy reads, once decided
        self.dialect = self._read_header()
        self.delimiter = self.dialect.delimiter
        self.names = list(self.dialect.names)
        # As offline: a header preamble can set the time unit (and says so first).
        request, self._preamble_notes = preamble_request(
            self.dialect.names, self.dialect.preamble, request, source=source
        )
        self._request = request
        self._builder = SampleBuilder(request, source=source, naming=LOG_NAMING)
        self._signal, self._time = header_columns(
            self.names, request, source=source, naming=LOG_NAMING
        )

    # -- what was decided ------------------------------------------------------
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
        """The first sample's time in ns since 1970, for times since 1970 (None before it)."""
        return self._builder.start_utc_ns

    @property
    def notes(self) -> list[str]:
        """How the data were read, as the offline reader says it."""
        return [*self._preamble_notes, *self._builder.notes]

    def _check_start(self, head: bytes) -> None:
        if head.startswith(PARQUET_MAGIC):
            raise InputError(
                f"{self.source} is Parquet; {arg('stream', True)} reads CSV: run without "
                f"{arg('stream', True)}"
            )

    def _read_header(self) -> Dialect:
        """Skip leading blank and comment lines, read the header and the lines the dialect needs.

        Lines are looked at once each as they arrive, and the lines after the
        header are held only up to :data:`SNIFF_LINES` (or :data:`WARMUP_BYTES`).
        """
        comments = False
        header: str | None = None  # the header line, once found (at the buffer's start)
        pos = size = 0  # bytes of the buffer looked at; of the header line
        after: list[str] = []
        while True:
            if header is None:
                drop = 0  # leading blank and comment lines, dropped as they come
                while True:
                    end = self._buf.find(b"\n", drop)
                    if end < 0:
                        break
                    text = decode(self._buf[drop : end + 1])
                    if find_header([text]) == 0:
                        header, pos = text, end + 1 - drop
                        size = pos
                        break
                    comments = comments or bool(text.strip())
                    drop = end + 1
                self._buf = self._buf[drop:]
            if header is not None:
                # Only a header with several candidate delimiters needs lines after it.
                needed = len(header_delimiters(header)) > 1
                while needed and len(after) < SNIFF_LINES and pos < WARMUP_BYTES:
                    end = self._buf.find(b"\n", pos)
                    if end < 0:
                        break
                    line = decode(self._buf[pos : end + 1])
                    if not is_blank(line):
                        after.append(line)
                    pos = end + 1
                if not needed or len(after) >= SNIFF_LINES or pos >= WARMUP_BYTES or self._eof:
                    dialect = read_dialect(header, after)
                    check_cells(header, dialect.delimiter, source=self.source, first_row=0)
                    dialect.check_width(self.source)
                    if not dialect.headerless:
                        self._buf = self._buf[size:]
                    return dialect
            if self._eof:
                raise no_header_error(self.source, comments=comments)
            self._fill()

    # -- chunks ----------------------------------------------------------------
    def chunks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield ``(t, y)`` float64 arrays, one per block of input (may be empty).

        Raises
        ------
        InputError, DataError
            As the offline reader would for the same rows (row numbers count data
            rows from 1), when the stream reaches them.
        """
        pos = rows = 0  # the complete lines scanned so far hold this many rows
        undecided = True  # False once the first rows cannot decide early
        while True:
            grew = False
            while rows < WARMUP_ROWS and pos < WARMUP_BYTES:
                end = self._buf.find(b"\n", pos)
                if end < 0:
                    break
                rows += not _blank(self._buf[pos:end])
                pos, grew = end + 1, True
            if rows >= WARMUP_ROWS or pos >= WARMUP_BYTES or self._eof:
                break
            if grew and rows and undecided:
                decided, _ = self._decided_by(self._buf[:pos])
                if decided:
                    break
                # Rows that are not all plain numbers stay so as more arrive.
                undecided = decided is not None
            self._fill()
        head, self._buf = self._buf[:pos], self._buf[pos:]
        if not rows:
            raise DataError(f"{self.source} has a header but no data rows")
        yield self._first(head)
        while True:
            block = self._take_lines()
            if block:
                yield self._block(block)
            if self._eof and not self._buf:
                break
            self._fill()
        self._builder.check_length()

    def _first(self, block: bytes) -> tuple[np.ndarray, np.ndarray]:
        """The first rows: they decide columns and unit, as offline would on them."""
        b = self._builder
        decided, fast = self._decided_by(block)
        if decided and fast is not None and not any(UNNAMED.match(n) for n in self.names):
            # Names and numbers alone decide: no need for the table parser.
            b.start_numbers(self.names, fast[0])
            s = self._add_numbers(*fast)
        else:
            s = None
        if s is None:
            s = b.add_frame(self.dialect.read(decode(block), source=self.source))
        if b.unit in ("s", "ms", "us", "ns") or b.time_name is None:
            assert b.signal_name is not None
            names = self.names
            self._cols = tuple(
                names.index(n) for n in (b.time_name, b.signal_name) if n is not None
            )
        return s.t, s.y

    def _block(self, block: bytes) -> tuple[np.ndarray, np.ndarray]:
        b = self._builder
        fast = self._numbers(block, self._cols)
        s = None if fast is None else self._add_numbers(*fast)
        if s is None:
            frame = self.dialect.read(
                decode(block),
                source=self.source,
                first_row=b.rows + 1,
                drop_empty=False,
                columns=[n for n in (b.time_name, b.signal_name) if n is not None],
            )
            s = b.add_frame(frame)
        return s.t, s.y

    def _add_numbers(self, t: np.ndarray | None, y: np.ndarray) -> Samples | None:
        """Add plain numbers to the samples; None if the times need their text.

        (Integers of 2**53 and more in ms, us or ns are exact only as text.)
        """
        b = self._builder
        if t is not None and b.unit != "s" and t.size and np.max(np.abs(t)) >= EXACT_FLOAT_INTS:
            return None
        return b.add_numbers(t, y)

    def _decided_by(self, block: bytes) -> tuple[bool | None, Numbers | None]:
        """Whether these first rows decide what the warm-up would (see the module).

        Returns ``(decided, numbers)``: ``decided`` is None when the rows are not
        all plain numbers, which more rows cannot change; ``numbers`` are theirs.
        """
        return decided_numbers(block, self.dialect, self._request, self._signal, self._time)

    def _numbers(self, block: bytes, cols: tuple[int, ...] | None) -> Numbers | None:
        """``(times or None, values)`` of a block of plain finite numbers, else None."""
        return plain_numbers(block, self.dialect, cols)


def _blank(line: bytes) -> bool:
    """A line the CSV parser skips (see :func:`vibtool.readers.tabular.delimited.is_blank`)."""
    return not line.strip(b" \t\r\n")
