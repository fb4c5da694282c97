"""Output writers for timelines and extrema: CSV, JSON, Parquet and a terminal table.

Every writer takes columns chunk by chunk, so the offline run (one chunk) and
``--stream`` (many) produce the same bytes. Floats are written as ``repr``
writes them, the shortest text that round-trips to the same float64; a CSV
chunk of float columns only is formatted in C (``_vibtool_observer.csv_rows``:
the same bytes, five times faster).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO, Protocol, TypeGuard

import numpy as np

from _vibtool_observer import csv_rows as _csv_rows

from ..errors import InputError

if TYPE_CHECKING:
    import pyarrow.parquet as pq

__all__ = [
    "FORMATS",
    "SUFFIX_FORMATS",
    "RowWriter",
    "format_for_path",
    "open_writer",
    "write_columns",
    "write_parts",
]

#: Formats of columns: files and pipes take all but ``table``, which is for a terminal.
FORMATS = ("csv", "json", "parquet", "table")
#: The format of a columns file by its suffix.
SUFFIX_FORMATS = {".csv": "csv", ".json": "json", ".parquet": "parquet", ".pq": "parquet"}
#: Rows formatted at a time when writing whole columns (bounds the text in memory).
WRITE_ROWS = 1 << 16


class RowWriter(Protocol):
    """Writes rows given as equal-length columns; ``close`` finishes the document."""

    def write(self, columns: Mapping[str, np.ndarray | Sequence]) -> None: ...

    def close(self) -> None: ...


def format_for_path(path: str | Path, default: str = "csv") -> str:
    """The output format implied by a file's suffix (``.csv``, ``.json``, ``.parquet``).

    Parameters
    ----------
    path : str or Path
        The file.
    default : str
        The format for any other suffix.

    Returns
    -------
    str
        A format of :data:`FORMATS`.
    """
    return SUFFIX_FORMATS.get(Path(path).suffix.lower(), default)


def _text_columns(columns: Mapping[str, np.ndarray | Sequence]) -> list[list]:
    # tolist() turns float64 into Python floats, whose repr round-trips
    return [c.tolist() if isinstance(c, np.ndarray) else list(c) for c in columns.values()]


#: Float dtypes whose ``tolist()`` gives Python floats of the same values.
_FLOATS = (np.dtype(np.float64), np.dtype(np.float32))


def _is_floats(column: np.ndarray | Sequence) -> TypeGuard[np.ndarray]:
    return isinstance(column, np.ndarray) and column.ndim == 1 and column.dtype in _FLOATS


def _float_texts(column: np.ndarray) -> list[str]:
    """``repr`` of each value as a Python float: the shortest text that round-trips.

    A column that holds runs of one value (a flag, an index that rests) is
    formatted once a run: runs are told apart by the bits of the values, so
    ``-0.0`` and ``0.0``, and NaNs, keep their own text.
    """
    values = np.ascontiguousarray(column, dtype=np.float64)
    if values.size > 1:
        bits = values.view(np.int64)
        starts = np.flatnonzero(bits[1:] != bits[:-1]) + 1
        if 4 * starts.size < values.size:
            starts = np.concatenate(([0], starts))
            texts = np.array(list(map(float.__repr__, values[starts].tolist())), dtype=object)
            return np.repeat(texts, np.diff(np.append(starts, values.size))).tolist()
    return list(map(float.__repr__, values.tolist()))


def _cell_texts(column: np.ndarray | Sequence) -> list[str]:
    """The CSV text of each cell: ``repr`` of floats (round-trip), ``str`` of the rest, quoted if need be."""
    if _is_floats(column):
        return _float_texts(column)
    cells = column.tolist() if isinstance(column, np.ndarray) else list(column)
    if not cells:
        return []
    if isinstance(cells[0], float):  # a column is formatted as its first cell is
        return list(map(repr, cells))
    if isinstance(cells[0], str) and _needs_quotes(cells):
        cells = [_csv_cell(v) for v in cells]
    return list(map(str, cells))


def _json_texts(column: np.ndarray | Sequence) -> list[str]:
    """The JSON text of each cell: ``repr`` of finite floats, null for the others, strings for the rest."""
    if _is_floats(column):
        texts = _float_texts(column)
        bad = np.flatnonzero(~np.isfinite(column))
        for k in bad.tolist():
            texts[k] = "null"
        return texts
    cells = column.tolist() if isinstance(column, np.ndarray) else list(column)
    return [_json_cell(v) for v in cells]


def _json_cell(value: object) -> str:
    if isinstance(value, float):
        # JSON has no inf or NaN: null, rather than a file json.load rejects
        return repr(value) if math.isfinite(value) else "null"
    return json.dumps(str(value), ensure_ascii=False)


def _csv_cell(text: str) -> str:
    """``text`` as a CSV field: quoted (quotes doubled) when it holds a comma, quote or line break."""
    if any(c in text for c in ',"\r\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


def _needs_quotes(column: list) -> bool:
    return any(_csv_cell(v) is not v for v in set(column))


class CsvWriter:
    """Comma-separated rows with a header line."""

    def __init__(self, out: BinaryIO, names: Sequence[str]) -> None:
        self._out = out
        self._names = list(names)
        out.write((",".join(self._names) + "\n").encode())

    def write(self, columns: Mapping[str, np.ndarray | Sequence]) -> None:
        values = list(columns.values())
        if values and all(map(_is_floats, values)):
            self._out.write(_csv_rows([np.ascontiguousarray(c, dtype=np.float64) for c in values]))
            return
        # each column's cells formatted at once, then the rows joined
        cols = [_cell_texts(c) for c in values]
        if not cols or not cols[0]:
            return
        self._out.write(("\n".join(map(",".join, zip(*cols))) + "\n").encode())

    def close(self) -> None:
        self._out.flush()


class JsonWriter:
    """A JSON array of row objects, written incrementally."""

    def __init__(self, out: BinaryIO, names: Sequence[str]) -> None:
        self._out = out
        keys = [f'"{n}": '.replace("%", "%%") for n in names]
        # one %-format a row, of the cells' texts
        self._row = "{" + ", ".join(k + "%s" for k in keys) + "}"
        self._width = len(keys)
        self._first = True
        out.write(b"[")

    def write(self, columns: Mapping[str, np.ndarray | Sequence]) -> None:
        cols = [_json_texts(c) for c in columns.values()]
        if len(cols) != self._width:
            raise ValueError(f"{len(cols)} columns, not the {self._width} named")
        text = ",\n".join(map(self._row.__mod__, zip(*cols))) if cols else ""
        if not text:
            return
        self._out.write((("\n" if self._first else ",\n") + text).encode())
        self._first = False

    def close(self) -> None:
        self._out.write(b"\n]\n")
        self._out.flush()


def _arrow_array(column: np.ndarray | Sequence):
    """``column`` as a pyarrow array; float64 without a copy and without pandas.

    ``pa.array`` and ``pa.table`` first ask whether their argument is a pandas
    object, which imports pandas (a third of a second) just to say no.
    """
    import pyarrow as pa

    if isinstance(column, pa.Array):
        return column
    values = np.asarray(column)
    if values.dtype != np.float64:
        return pa.array(values)
    values = np.ascontiguousarray(values)
    return pa.Array.from_buffers(pa.float64(), values.size, [None, pa.py_buffer(values)])


def _repeated(text: str, rows: int):
    """``text`` ``rows`` times as a pyarrow dictionary array: one value, zero indices.

    Built from buffers: ``pa.repeat(pa.scalar(text))`` imports pandas (a fifth
    of a second) and pyarrow.compute, and makes ``rows`` strings that the
    Parquet writer then has to encode one by one.
    """
    import pyarrow as pa

    data = text.encode()
    offsets = np.array([0, len(data)], dtype=np.int32)
    values = pa.Array.from_buffers(
        pa.string(), 1, [None, pa.py_buffer(offsets), pa.py_buffer(data)]
    )
    zeros = np.zeros(rows, dtype=np.int32)
    indices = pa.Array.from_buffers(pa.int32(), rows, [None, pa.py_buffer(zeros)])
    return pa.DictionaryArray.from_arrays(indices, values)


class ParquetWriter:
    """One Parquet row group per chunk (constant memory while streaming).

    ``key`` names a column that each chunk gives as a dictionary array (one
    name repeated, :func:`write_parts`): it is written dictionary-encoded and,
    without pyarrow's schema in the file, read back as plain strings.
    """

    def __init__(self, out: BinaryIO, names: Sequence[str], key: str | None = None) -> None:
        self._out = out
        self._names = list(names)
        self._key = key
        self._writer: pq.ParquetWriter | None = None

    def write(self, columns: Mapping[str, np.ndarray | Sequence]) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_arrays(
            [_arrow_array(col) for col in columns.values()], names=list(columns)
        )
        if self._writer is None:
            # Dictionary encoding suits repeated values, not float measurements: trying
            # it costs six times the rest of the write and saves ~3% of the size.
            if self._key is None:
                self._writer = pq.ParquetWriter(self._out, table.schema, use_dictionary=False)
            else:  # pyarrow's schema would say dictionary: readers would make it categorical
                self._writer = pq.ParquetWriter(
                    self._out, table.schema, use_dictionary=[self._key], store_schema=False
                )
        self._writer.write_table(table)

    def close(self) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        if self._writer is None:  # no rows: still a valid, empty file with the columns
            schema = pa.schema([(n, pa.float64()) for n in self._names])
            self._writer = pq.ParquetWriter(self._out, schema)
        self._writer.close()
        self._out.flush()


class TableWriter:
    """Aligned columns for a person watching a terminal."""

    def __init__(self, out: BinaryIO, names: Sequence[str]) -> None:
        self._out = out
        out.write(("".join(f"{n:>14}" for n in names) + "\n").encode())

    def write(self, columns: Mapping[str, np.ndarray | Sequence]) -> None:
        cols = _text_columns(columns)
        text = "".join(
            "".join(f"{v:>14.6g}" if isinstance(v, float) else f"{v!s:>14}" for v in row) + "\n"
            for row in zip(*cols)
        )
        self._out.write(text.encode())

    def close(self) -> None:
        self._out.flush()


_WRITERS: dict[str, Callable[[BinaryIO, Sequence[str]], RowWriter]] = {
    "csv": CsvWriter,
    "json": JsonWriter,
    "parquet": ParquetWriter,
    "table": TableWriter,
}


def open_writer(fmt: str, out: BinaryIO, names: Sequence[str]) -> RowWriter:
    """Return a writer of format ``fmt`` on binary stream ``out``.

    Parameters
    ----------
    fmt : str
        One of :data:`FORMATS`.
    out : binary file
        Where the rows go.
    names : sequence of str
        The column names, in order (the header).

    Returns
    -------
    RowWriter
        Call ``write`` with each chunk of columns, then ``close``.

    Raises
    ------
    InputError
        For an unknown format.
    """
    try:
        cls = _WRITERS[fmt]
    except KeyError:
        raise InputError(f"unknown output format {fmt!r}; valid: {', '.join(FORMATS)}") from None
    return cls(out, names)


def write_columns(
    out: BinaryIO | str | Path, fmt: str, columns: Mapping[str, np.ndarray | Sequence]
) -> None:
    """Write whole columns in format ``fmt``, a block of :data:`WRITE_ROWS` rows at a time.

    The bytes are those of writing the same rows chunk by chunk (``--stream``).

    Parameters
    ----------
    out : binary file, str or Path
        A stream (left open, flushed), or a file to create.
    fmt : str
        One of :data:`FORMATS`.
    columns : mapping of str to array
        Equal-length columns, in output order.

    Raises
    ------
    InputError
        For an unknown format.
    """
    if isinstance(out, (str, Path)):
        with open(out, "wb") as handle:
            write_columns(handle, fmt, columns)
        return
    writer = open_writer(fmt, out, list(columns))
    rows = len(next(iter(columns.values()))) if columns else 0
    for start in range(0, rows, WRITE_ROWS):
        writer.write({k: v[start : start + WRITE_ROWS] for k, v in columns.items()})
    writer.close()


def write_parts(
    out: BinaryIO | str | Path,
    fmt: str,
    parts: Sequence[tuple[str, Mapping[str, np.ndarray | Sequence]]],
    *,
    key: str = "signal",
) -> None:
    """Write several sets of columns as one table in long form: a first column ``key``.

    Each part's rows follow the previous part's, with ``key`` holding the part's
    name; the other columns are those of the parts (the same names, in the same
    order). With one part this is :func:`write_columns` of its columns, without
    ``key``.

    Parameters
    ----------
    out : binary file, str or Path
        A stream (left open, flushed), or a file to create.
    fmt : str
        One of :data:`FORMATS`.
    parts : sequence of (str, mapping of str to array)
        Each part's name and its equal-length columns.
    key : str
        The name of the first column.

    Raises
    ------
    InputError
        For an unknown format.
    ValueError
        If the parts do not have the same columns, or there is none.
    """
    if not parts:
        raise ValueError("nothing to write: no parts")
    if len(parts) == 1:
        write_columns(out, fmt, parts[0][1])
        return
    if isinstance(out, (str, Path)):
        with open(out, "wb") as handle:
            write_parts(handle, fmt, parts, key=key)
        return
    names = list(parts[0][1])
    if any(list(columns) != names for _, columns in parts):
        raise ValueError(f"the parts do not all have the columns {', '.join(names)}")
    writer: RowWriter = (
        ParquetWriter(out, [key, *names], key)
        if fmt == "parquet"
        else open_writer(fmt, out, [key, *names])
    )
    for name, columns in parts:
        rows = len(next(iter(columns.values()))) if columns else 0
        if fmt == "parquet":  # a row group per part, its name repeated in C, not per row
            writer.write({key: _repeated(name, rows), **columns})
            continue
        for start in range(0, rows, WRITE_ROWS):
            block = {k: v[start : start + WRITE_ROWS] for k, v in columns.items()}
            count = len(next(iter(block.values())))
            writer.write({key: np.full(count, name, dtype=object), **block})
    writer.close()
