"""Incremental CSV reading for ``analyze --stream``: bounded memory, no waiting for EOF.

Reads whatever the input has (``os.read`` returns what is available, blocking
only when nothing is), parses the complete lines into a chunk, and tells the
caller whether more input is ready so output is flushed exactly when the input
goes quiet, not after every line.
"""

from __future__ import annotations

import io
import math
import os
import re
import select
from collections.abc import Iterator
from typing import BinaryIO

import numpy as np

from ..errors import DataError, InputError
from ..timeseries import SignalRequest, choose_columns, parse_time_unit, unit_from_name

__all__ = ["CsvStream"]

BLOCK_BYTES = 1 << 16
_DELIMITERS = (",", ";", "\t", "|")


class CsvStream:
    """Chunks of ``(t, y)`` from a CSV byte stream with a header row.

    Parameters
    ----------
    raw : binary file
        Standard input or an open file (must have a file descriptor).
    request : SignalRequest
        Column choice, time unit, rate and NaN policy (``interpolate`` needs the
        whole log and is refused).
    source : str
        Name for messages.
    """

    def __init__(self, raw: BinaryIO, request: SignalRequest, *, source: str = "<stdin>") -> None:
        if request.nan == "interpolate":
            raise InputError("--nan interpolate needs the whole log; use --nan drop with --stream")
        self._fd = raw.fileno()
        self._request = request
        self.source = source
        self._partial = b""
        self._eof = False
        self._row = 0  # data rows read, for messages (1-based when reported)
        self._k = 0  # samples emitted, for times made from --rate
        self._first_lines = self._read_header()
        names = [n.strip().strip('"').strip() for n in _split(self._header, self.delimiter)]
        self.names = names
        self.signal_name, self.time_name = choose_columns(
            names, request, numeric=None, source=source
        )
        self._si = names.index(self.signal_name)
        self._ti = None if self.time_name is None else names.index(self.time_name)
        self._unit = request.time_unit
        self.notes: list[str] = []

    # -- raw input -------------------------------------------------------------
    def _read_lines(self) -> list[bytes]:
        """The complete lines of the next block of input ([] at end of input)."""
        while not self._eof:
            block = os.read(self._fd, BLOCK_BYTES)
            if not block:
                self._eof = True
                tail, self._partial = self._partial, b""
                return [tail] if tail.strip() else []
            data = self._partial + block
            cut = data.rfind(b"\n") + 1
            self._partial = data[cut:]
            if cut:
                return data[:cut].splitlines()
        return []

    def _read_header(self) -> list[bytes]:
        while True:
            lines = self._read_lines()
            if not lines and self._eof:
                raise InputError(f"{self.source} is empty: expected a CSV header row")
            for i, line in enumerate(lines):
                text = line.decode("utf-8", "replace").strip().lstrip("\ufeff")
                if text and not text.startswith("#"):
                    self._header = text
                    self.delimiter = _sniff_delimiter(text)
                    return lines[i + 1 :]

    def pending(self) -> bool:
        """True when more input can be read right now without waiting."""
        if self._eof:
            return False
        ready, _, _ = select.select([self._fd], [], [], 0)
        return bool(ready)

    # -- parsing ---------------------------------------------------------------
    def chunks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield ``(t, y)`` float64 arrays, one per block of input (may be empty)."""
        lines = self._first_lines
        while True:
            if lines:
                yield self._parse(lines)
            if self._eof:
                if self._row == 0:
                    raise DataError(f"{self.source} has a header but no data rows")
                return
            lines = self._read_lines()

    def _parse(self, lines: list[bytes]) -> tuple[np.ndarray, np.ndarray]:
        fast = self._parse_numeric(lines)
        return fast if fast is not None else self._parse_lines(lines)

    def _parse_numeric(self, lines: list[bytes]) -> tuple[np.ndarray, np.ndarray] | None:
        """All-numbers blocks (the usual case) parsed by numpy's C reader; else None.

        Anything unusual (a NaN, a bad cell, a short row, a time that is not plain
        seconds) returns None, and the line-by-line parser gives the exact message.
        """
        if self._ti is not None and self._unit != "s":
            return None
        cols = (self._si,) if self._ti is None else (self._ti, self._si)
        try:
            table = np.loadtxt(
                io.BytesIO(b"\n".join(lines)), delimiter=self.delimiter, usecols=cols,
                dtype=np.float64, ndmin=2, comments=None, encoding="utf-8",
            )
        except ValueError:
            return None
        if table.shape[0] != len(lines) or not np.isfinite(table).all():
            return None
        self._row += len(lines)
        y = np.ascontiguousarray(table[:, -1])
        if self._ti is None:
            return self._times([], y.size), y
        self._k += y.size
        return np.ascontiguousarray(table[:, 0]), y

    def _parse_lines(self, lines: list[bytes]) -> tuple[np.ndarray, np.ndarray]:
        delim = self.delimiter
        si, ti = self._si, self._ti
        need = max(si, -1 if ti is None else ti) + 1
        times: list[str] = []
        values: list[float] = []
        drop = self._request.nan == "drop"
        for line in lines:
            text = line.decode("utf-8", "replace")
            parts = text.split(delim) if delim else text.split()
            if len(parts) < need:
                if not text.strip():
                    continue
                self._row += 1
                raise DataError(
                    f"{self.source}: row {self._row} has {len(parts)} fields, the header has "
                    f"{len(self.names)}"
                )
            self._row += 1
            try:
                y = float(parts[si])
            except ValueError:
                y = math.nan
                if parts[si].strip() and not drop:
                    raise DataError(
                        f"{self.source}: row {self._row}: {self.signal_name!r} value "
                        f"{parts[si].strip()!r} is not a number"
                    ) from None
            if y - y != 0.0:  # NaN or inf
                if drop:
                    continue
                raise DataError(
                    f"{self.source}: row {self._row}: {self.signal_name!r} value "
                    f"{parts[si].strip() or '(empty)'!r} is not finite; pass --nan drop to skip "
                    f"such rows"
                )
            values.append(y)
            if ti is not None:
                times.append(parts[ti].strip())
        y = np.array(values, dtype=np.float64)
        return self._times(times, y.size), y

    def _plain_seconds(self, seconds: np.ndarray) -> bool:
        """Whether ``auto`` means seconds for this column, decided without pandas.

        Auto reads fractional numbers as seconds unless the column name carries a
        unit; whole numbers need the integer heuristics of :func:`parse_time_unit`.
        """
        return (
            unit_from_name(self.time_name) is None
            and bool(np.isfinite(seconds).all())
            and not bool(np.all(seconds == np.round(seconds)))
        )

    def _times(self, texts: list[str], n: int) -> np.ndarray:
        if self._ti is None:
            rate = self._request.rate
            if rate is None:
                raise InputError("no time column: pass --time NAME or --rate HZ")
            t = np.arange(self._k, self._k + n) / rate
            self._k += n
            return t
        self._k += n
        if not texts:
            return np.empty(0)
        if self._unit in ("s", "auto"):
            # plain seconds: Python's float() is the correctly rounded parse the
            # offline reader does too, without a pandas call per chunk
            try:
                seconds = np.array([float(x) for x in texts], dtype=np.float64)
            except ValueError:
                seconds = None  # let parse_time_unit name the bad row
            if seconds is not None and (self._unit == "s" or self._plain_seconds(seconds)):
                self._unit = "s"
                return seconds
        import pandas as pd

        first_row = self._row - len(texts)
        try:
            seconds, unit, note = parse_time_unit(
                pd.Series(texts), self._unit, name=self.time_name, strict=True
            )
        except DataError as exc:
            raise DataError(f"{self.source}: {_shift_rows(str(exc), first_row)}") from None
        if self._unit == "auto":
            self._unit = unit
            if note:
                self.notes.append(note)
        return seconds


def _shift_rows(message: str, offset: int) -> str:
    """Renumber 'row N' of a chunk-relative message to the row in the whole stream."""
    return re.sub(r"row (\d+)", lambda m: f"row {int(m.group(1)) + offset}", message)


def _sniff_delimiter(header: str) -> str | None:
    counts = {d: header.count(d) for d in _DELIMITERS}
    best = max(counts, key=counts.get)
    return best if counts[best] else None


def _split(text: str, delimiter: str | None) -> list[str]:
    return text.split(delimiter) if delimiter else text.split()
