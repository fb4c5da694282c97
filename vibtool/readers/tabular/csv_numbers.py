"""Rows of plain numbers read without a table: ``numpy.loadtxt`` where it reads as the table parser.

What :mod:`~vibtool.readers.tabular.csv_stream` (a stream's blocks) and
:mod:`~vibtool.readers.tabular.csv_plain` (a small file whole) read without
pandas: blocks whose every used cell is a plain finite number
(:func:`plain_numbers`), and whether such rows decide what the whole table
would (:func:`decided_numbers`). Anything else is for the table parser.
"""

from __future__ import annotations

import io

import numpy as np

from ...series.request import SignalRequest
from .csv_dialect import Dialect
from .decoding import cells_fit
from .dialects import LOG_NAMING

__all__ = ["Numbers", "decided_numbers", "plain_numbers"]

#: ``(times or None, values)``: the time column (None when times come from the
#: rate) and the signal column, float64.
Numbers = tuple[np.ndarray | None, np.ndarray]


def decided_numbers(
    block: bytes,
    dialect: Dialect,
    request: SignalRequest,
    signal: str | None,
    time: str | None,
) -> tuple[bool | None, Numbers | None]:
    """Whether these rows of plain numbers decide what the whole table would.

    They do when every cell used is a plain finite number (see
    :func:`plain_numbers`), the signal column is named or is the only column
    besides the time, and the time unit is given, written in the time column's
    name, or seconds because a time has a fractional part: then column names
    and these numbers alone give what
    :func:`~vibtool.series.whole.signal_from_frame` would decide from the table.

    Parameters
    ----------
    block : bytes
        Complete data lines (no header).
    dialect : Dialect
        The log's dialect.
    request : SignalRequest
        The request (after the header's preamble).
    signal, time : str or None
        As :func:`~vibtool.series.columns.header_columns` gives them.

    Returns
    -------
    decided : bool or None
        None when the rows are not all plain numbers (which more rows cannot
        change), False when they are but do not decide the time unit.
    numbers : tuple or None
        ``(times or None, values)`` when the rows are plain numbers.
    """
    names = list(dialect.names)
    others = [n for n in names if n != time]
    signal = signal or (others[0] if len(others) == 1 else None)
    if signal is None or (time is not None and request.time_unit == "datetime"):
        return None, None  # (numbers as dates: the table says what is wrong)
    cols = tuple(names.index(n) for n in (time, signal) if n is not None)
    fast = plain_numbers(block, dialect, cols)
    if fast is None:
        return None, None
    t, _ = fast
    if t is None or request.time_unit != "auto":
        return True, fast
    assert time is not None
    named = LOG_NAMING.unit_from_name(time) is not None
    return named or bool(np.any(t != np.round(t))), fast


def plain_numbers(block: bytes, dialect: Dialect, cols: tuple[int, ...] | None) -> Numbers | None:
    """``(times or None, values)`` of a block of plain finite numbers, else None.

    Plain: balanced quotes on every line (and then only numbers), no lone
    carriage returns, no blank lines, exactly the header's number of fields on
    every line, every used cell a finite number (decimal commas allowed where
    offline allows them). ``numpy.loadtxt`` reads each such cell as the table
    parser does.

    Parameters
    ----------
    block : bytes
        Complete data lines (no header), each ending in a line end.
    dialect : Dialect
        The log's dialect.
    cols : tuple of int, optional
        0-based positions of the time column (if any) and the signal column.

    Returns
    -------
    tuple or None
        ``(times or None, values)`` as contiguous float64 arrays.
    """
    if cols is None or not cells_fit(block, dialect.delimiter):
        return None  # (the table parser refuses the long cell)
    if dialect.decimal_comma and b"," in block:
        # Offline reads a cell such as 0,25 as 0.25 when it is no number as it
        # stands; no number has a comma, and two commas make none either way.
        block = block.replace(b",", b".")
    if b"\r" in block and block.count(b"\r") != block.count(b"\r\n"):
        return None
    lines = block.count(b"\n")
    fields = len(dialect.names)
    delimiter = dialect.delimiter
    quoted = b'"' in block
    if quoted and not _even_per_line(block, ord('"'), lines):
        return None  # a quoted cell would run over a line end
    if delimiter is None or quoted:
        # Every field must then be a number: numpy insists on the same number
        # of fields on every line only when it reads them all.
        table = _read_all(block, delimiter, fields, quoted, lines)
        if table is None:
            return None
        columns = [table[:, k] for k in cols]
    else:
        some = _read_some(block, delimiter, fields, cols, lines)
        if some is None:
            return None
        columns = some
    if not all(np.isfinite(c).all() for c in columns):
        return None
    values = np.ascontiguousarray(columns[-1])
    times = np.ascontiguousarray(columns[0]) if len(cols) == 2 else None
    return times, values


def _read_all(
    block: bytes, delimiter: str | None, fields: int, quoted: bool, lines: int
) -> np.ndarray | None:
    """Every field of every line as float64, or None."""
    try:
        table = np.loadtxt(
            io.BytesIO(block),
            delimiter=delimiter,
            dtype=np.float64,
            ndmin=2,
            comments=None,
            encoding=None,
            quotechar='"' if quoted else None,
        )
    except ValueError:
        return None
    return table if table.shape == (lines, fields) else None


def _read_some(
    block: bytes, delimiter: str, fields: int, cols: tuple[int, ...], lines: int
) -> list[np.ndarray] | None:
    """Fields ``cols`` of every line as float64, if every line has ``fields`` fields."""
    # The total count of delimiters is right and (reading the last field too)
    # no line has fewer than ``fields``: then none has more.
    if block.count(delimiter.encode()) != lines * (fields - 1):
        return None
    last = [] if fields - 1 in cols else [fields - 1]
    dtype = [(f"f{k}", np.float64) for k in range(len(cols))] + [("last", "S1")] * len(last)
    try:
        table = np.loadtxt(
            io.BytesIO(block),
            delimiter=delimiter,
            usecols=[*cols, *last],
            dtype=dtype,
            ndmin=1,
            comments=None,
            encoding=None,
            quotechar=None,
        )
    except ValueError:
        return None
    if table.shape[0] != lines:
        return None
    return [table[f"f{k}"] for k in range(len(cols))]


def _per_line(block: bytes, mark: int) -> np.ndarray:
    """How many bytes ``mark`` each line of ``block`` (complete lines) holds."""
    arr = np.frombuffer(block, dtype=np.uint8)
    at = np.flatnonzero(arr == mark)
    return np.diff(np.searchsorted(at, np.flatnonzero(arr == 10)), prepend=0)


def _even_per_line(block: bytes, mark: int, lines: int) -> bool:
    """Whether every line of ``block`` holds an even number of bytes ``mark``."""
    return not np.any(_per_line(block, mark) % 2)
