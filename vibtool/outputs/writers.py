"""Writers of columns: CSV, JSON, Parquet and a terminal table, chunk by chunk (one chunk or
many, the same bytes). Floats are written as ``repr`` writes them; a CSV chunk of floats only
is formatted in C (``_vibtool_observer.csv_rows``: the same bytes, five times faster)."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO, TypeGuard

import numpy as np

from _vibtool_observer import csv_rows as _csv_rows

if TYPE_CHECKING:
    import pyarrow.parquet as pq

__all__ = ["FORMATS", "SUFFIX_FORMATS", "RowWriter", "open_writer", "write_columns", "write_parts"]

#: Formats of columns: files and pipes take all but ``table``, which is for a terminal.
FORMATS = ("csv", "json", "parquet", "table")
#: The format of a columns file by its suffix.
SUFFIX_FORMATS = {".csv": "csv", ".json": "json", ".parquet": "parquet", ".pq": "parquet"}
#: Rows formatted at a time when writing whole columns (bounds the text in memory).
WRITE_ROWS = 1 << 16

Columns = Mapping[str, np.ndarray | Sequence]


_FLOATS = (np.dtype(np.float64), np.dtype(np.float32))


def _is_floats(column: np.ndarray | Sequence) -> TypeGuard[np.ndarray]:
    return isinstance(column, np.ndarray) and column.ndim == 1 and column.dtype in _FLOATS


def _cells(column: np.ndarray | Sequence) -> list:
    # tolist() turns float64 into Python floats, whose repr round-trips
    return column.tolist() if isinstance(column, np.ndarray) else list(column)


def _float_texts(column: np.ndarray) -> list[str]:
    """``repr`` of each value, formatted once a run of equal bits (a flag, an index at rest):
    ``-0.0`` and ``0.0``, and NaNs, keep their own text."""
    values = np.ascontiguousarray(column, dtype=np.float64)
    if values.size > 1:
        bits = values.view(np.int64)
        starts = np.flatnonzero(bits[1:] != bits[:-1]) + 1
        if 4 * starts.size < values.size:
            starts = np.concatenate(([0], starts))
            texts = np.array(list(map(float.__repr__, values[starts].tolist())), dtype=object)
            return np.repeat(texts, np.diff(np.append(starts, values.size))).tolist()
    return list(map(float.__repr__, values.tolist()))


def _csv_cell(text: str) -> str:
    if any(c in text for c in ',"\r\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


def _csv_texts(column: np.ndarray | Sequence) -> list[str]:
    if _is_floats(column):
        return _float_texts(column)
    cells = _cells(column)
    if cells and isinstance(cells[0], float):  # a column is formatted as its first cell is
        return list(map(repr, cells))
    if cells and isinstance(cells[0], str) and any(_csv_cell(v) is not v for v in set(cells)):
        cells = [_csv_cell(v) for v in cells]
    return list(map(str, cells))


def _json_cell(value: object) -> str:
    if isinstance(value, float):
        # JSON has no inf or NaN: null, rather than a file json.load rejects
        return repr(value) if math.isfinite(value) else "null"
    return json.dumps(str(value), ensure_ascii=False)


def _json_texts(column: np.ndarray | Sequence) -> list[str]:
    if not _is_floats(column):
        return [_json_cell(v) for v in _cells(column)]
    texts = _float_texts(column)
    for k in np.flatnonzero(~np.isfinite(column)).tolist():
        texts[k] = "null"
    return texts


class CsvWriter:
    """Comma-separated rows with a header line."""

    def __init__(self, out: BinaryIO, names: Sequence[str]) -> None:
        self._out = out
        out.write((",".join(names) + "\n").encode())

    def write(self, columns: Columns) -> None:
        values = list(columns.values())
        if values and all(map(_is_floats, values)):
            self._out.write(_csv_rows([np.ascontiguousarray(c, dtype=np.float64) for c in values]))
            return
        cols = [_csv_texts(c) for c in values]
        if cols and cols[0]:
            self._out.write(("\n".join(map(",".join, zip(*cols))) + "\n").encode())

    def close(self) -> None:
        self._out.flush()


class JsonWriter:
    """A JSON array of row objects, written incrementally."""

    def __init__(self, out: BinaryIO, names: Sequence[str]) -> None:
        self._out = out
        # one %-format a row, of the cells' texts
        self._row = "{" + ", ".join(f'"{n}": '.replace("%", "%%") + "%s" for n in names) + "}"
        self._first = True
        out.write(b"[")

    def write(self, columns: Columns) -> None:
        cols = [_json_texts(c) for c in columns.values()]
        text = ",\n".join(map(self._row.__mod__, zip(*cols))) if cols else ""
        if text:
            self._out.write((("\n" if self._first else ",\n") + text).encode())
            self._first = False

    def close(self) -> None:
        self._out.write(b"\n]\n")
        self._out.flush()


def _arrow_array(column: np.ndarray | Sequence):
    """``column`` as a pyarrow array, float64 from its buffer (``pa.array`` imports pandas)."""
    import pyarrow as pa

    if isinstance(column, pa.Array):
        return column
    values = np.asarray(column)
    if values.dtype != np.float64:
        return pa.array(values)
    values = np.ascontiguousarray(values)
    return pa.Array.from_buffers(pa.float64(), values.size, [None, pa.py_buffer(values)])


def _repeated(text: str, rows: int):
    """``text`` ``rows`` times as a dictionary array from buffers (``pa.repeat`` imports pandas)."""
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
    """A Parquet row group per chunk; the column ``key`` is dictionary-encoded, read as text."""

    def __init__(self, out: BinaryIO, names: Sequence[str], key: str | None = None) -> None:
        self._out = out
        self._names = list(names)
        self._key = key
        self._writer: pq.ParquetWriter | None = None

    def write(self, columns: Columns) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_arrays([_arrow_array(c) for c in columns.values()], list(columns))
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

    def write(self, columns: Columns) -> None:
        text = "".join(
            "".join(f"{v:>14.6g}" if isinstance(v, float) else f"{v!s:>14}" for v in row) + "\n"
            for row in zip(*map(_cells, columns.values()))
        )
        self._out.write(text.encode())

    def close(self) -> None:
        self._out.flush()


#: A writer of rows given as equal-length columns; ``close`` finishes the document.
RowWriter = CsvWriter | JsonWriter | ParquetWriter | TableWriter
_WRITERS: dict[str, Callable[[BinaryIO, Sequence[str]], RowWriter]] = {
    "csv": CsvWriter,
    "json": JsonWriter,
    "parquet": ParquetWriter,
    "table": TableWriter,
}


def open_writer(fmt: str, out: BinaryIO, names: Sequence[str]) -> RowWriter:
    """A writer of ``fmt`` (one of :data:`FORMATS`) on the binary stream ``out``, whose header
    is ``names``: ``write`` each chunk of columns, then ``close``."""
    return _WRITERS[fmt](out, names)


def write_columns(out: BinaryIO | str | Path, fmt: str, columns: Columns) -> None:
    """Write whole, equal-length ``columns`` in ``fmt`` to a stream (left open, flushed) or a
    new file, :data:`WRITE_ROWS` rows at a time: the bytes of writing them chunk by chunk."""
    write_parts(out, fmt, [("", columns)])


def write_parts(
    out: BinaryIO | str | Path,
    fmt: str,
    parts: Sequence[tuple[str, Columns]],
    *,
    key: str = "signal",
) -> None:
    """Write sets of columns (the same names) as one table in long form, a first column ``key``
    holding each part's name; one part as :func:`write_columns` writes it, without ``key``."""
    if isinstance(out, (str, Path)):
        with open(out, "wb") as handle:
            write_parts(handle, fmt, parts, key=key)
        return
    names = list(parts[0][1])
    keyed = len(parts) > 1
    header = [key, *names] if keyed else names
    writer: RowWriter = (
        ParquetWriter(out, header, key if keyed else None)
        if fmt == "parquet"
        else open_writer(fmt, out, header)
    )
    for name, columns in parts:
        rows = len(next(iter(columns.values()))) if columns else 0
        if keyed and fmt == "parquet":  # a row group per part, its name repeated in C
            writer.write({key: _repeated(name, rows), **columns})
            continue
        for start in range(0, rows, WRITE_ROWS):
            block = {k: v[start : start + WRITE_ROWS] for k, v in columns.items()}
            if keyed:
                count = len(next(iter(block.values())))
                block = {key: np.full(count, name, dtype=object), **block}
            writer.write(block)
    writer.close()
