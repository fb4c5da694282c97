"""Apache Parquet logs, read with pyarrow."""

from __future__ import annotations

import io
import json
import warnings
from collections.abc import Sequence
from contextlib import AbstractContextManager
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from ...errors import InputError, VibtoolWarning, arg, quote
from ...observer.budget import free_memory, size_text
from ...series.columns import header_columns, unique_names
from ...series.request import Signal, SignalRequest
from ...series.whole import signal_from_plain
from ..base import (
    DamagedLogError,
    SignalOutcome,
    SignalStream,
    TableReader,
    read_as,
    source_name,
)
from .dialects import LOG_NAMING
from .text import MAX_CELL_BYTES

if TYPE_CHECKING:
    import pandas as pd
    import pyarrow as pa

__all__ = ["MAGIC", "ParquetReader"]

#: Parquet files start (and end) with these four bytes.
MAGIC = b"PAR1"
#: Bytes a row takes once read, per column (the Arrow table and the frame made of it,
#: 8 bytes a cell each) and in all (the signal's time and value, the observer's outputs).
_ROW_BYTES_PER_COLUMN, _ROW_BYTES = 16, 80
#: What pyarrow's pandas reconstruction raises on pandas metadata that does not fit the
#: file, besides its own ArrowException.
_METADATA_ERRORS = (KeyError, IndexError, TypeError, ValueError, AttributeError)


class ParquetReader(TableReader):
    """Reader for Parquet files."""

    name = "parquet"
    kind = "Parquet"
    magic = MAGIC
    suffixes = (".parquet", ".pq")

    def sniff(self, head: bytes) -> bool:
        """True if ``head`` starts with the Parquet magic ``PAR1``."""
        return head[:4] == MAGIC

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """Read every column; a stored pandas index becomes ordinary columns."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        name = source_name(source)
        data = source if isinstance(source, Path) else io.BytesIO(source.read())
        try:
            _check_ends(data, name)
            # ParquetFile, not read_table: the same table without importing pyarrow.dataset
            parquet = pq.ParquetFile(str(data) if isinstance(data, Path) else data)
            _check_room(parquet.metadata, name)
            table = _text_columns(_without_long_text(parquet.read(), name))
            frame = _to_pandas(table, name)
        except (pa.ArrowException, OSError) as exc:
            text = f"{name} is not a readable Parquet file: {exc}"
            raise self._damaged(source, text) from exc
        except DamagedLogError as exc:
            raise self._damaged(source, exc.args[0]) from exc
        # pandas stores a named index (often the time) in metadata; to_pandas hides
        # it from the columns, where column selection needs it.
        if frame.index.name is not None or frame.index.nlevels > 1:
            frame = frame.reset_index()
        if not frame.columns.is_unique:  # Parquet allows a name twice; a column is named once
            frame.columns = unique_names(frame.columns)
        return frame

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """One signal of float columns without pandas (its import is most of a large read),
        else the signals of the whole table."""
        if len(requests) == 1 and isinstance(source, Path):
            signal = _plain_signal(source, requests[0])
            if signal is not None:
                return [SignalOutcome(signal=signal)]
        return super().read_signal_outcomes(source, requests)

    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> AbstractContextManager[SignalStream]:
        """Always raises: a stream reads CSV (a Parquet file's index is at its end)."""
        raise InputError(
            f"{label} is Parquet; {arg('stream', True)} reads CSV: run without {arg('stream', True)}"
        )

    def _damaged(self, source: Path | BinaryIO, text: str) -> DamagedLogError:
        shown = text if len(text) <= 300 else quote(text, 300)
        return DamagedLogError(f"{shown} ({read_as(self, source)})")


def _plain_signal(path: Path, request: SignalRequest) -> Signal | None:
    """The signal of a file whose time and signal columns are floats, all finite, read
    alone; None where the whole table must decide (or say what is wrong, in its order)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    name = source_name(path)
    try:
        _check_ends(path, name)
        parquet = pq.ParquetFile(str(path))
        _check_room(parquet.metadata, name)
        schema = parquet.schema_arrow
        names = schema.names
        # pandas' own layout of the columns, as written: anything else is the table's to
        # warn about (see _to_pandas)
        pandas = json.loads((schema.metadata or {}).get(b"pandas", b"{}"))
        index = pandas.get("index_columns", [])
        layout = [c.get("name") if isinstance(c, dict) else c for c in pandas.get("columns", [])]
        table_decides = not all(isinstance(i, dict) for i in index)
        table_decides |= not all(c is None or c in names for c in layout)
        texts = [pa.types.is_string, pa.types.is_large_string, pa.types.is_binary]
        texts += [pa.types.is_large_binary, pa.types.is_fixed_size_binary]
        has_text = any(is_text(f.type) for f in schema for is_text in texts)
        if table_decides or has_text or len(set(names)) != len(names):
            return None
        signal, time = header_columns(names, request, source=name, naming=LOG_NAMING)
        others = [n for n in names if n != time]
        signal = signal or (others[0] if len(others) == 1 else None)
        used = [n for n in (time, signal) if n is not None]
        floats: dict[object, np.dtype] = {
            pa.float32(): np.dtype(np.float32),
            pa.float64(): np.dtype(np.float64),
        }
        if signal is None or not all(schema.field(n).type in floats for n in used):
            return None
        table = parquet.read(columns=used)
        read = [_floats(table.column(n), floats[schema.field(n).type]) for n in used]
        arrays = [a for a in read if a is not None and a.size and np.isfinite(a).all()]
        if len(arrays) != len(used):
            return None
        times = arrays[0] if time is not None else None
        return signal_from_plain(names, times, arrays[-1], request, source=name, naming=LOG_NAMING)
    except (pa.ArrowException, OSError, InputError, DamagedLogError, *_METADATA_ERRORS):
        return None


def _floats(column: pa.ChunkedArray, dtype: np.dtype) -> np.ndarray | None:
    """A float column without nulls as float64, from its buffers: pyarrow's ``to_numpy``
    imports pandas."""
    if column.null_count:
        return None
    parts = [
        np.frombuffer(
            c.buffers()[1], dtype=dtype, count=len(c), offset=c.offset * c.type.byte_width
        )
        for c in column.chunks
    ]
    return np.concatenate(parts or [np.empty(0, dtype)]).astype(np.float64, copy=False)


def _check_ends(data: Path | BinaryIO, name: str) -> None:
    """Refuse a file that does not end with ``PAR1``: pyarrow's error does not say it is cut."""
    handle = data.open("rb") if isinstance(data, Path) else data
    try:
        size = handle.seek(0, io.SEEK_END)
        handle.seek(max(size - len(MAGIC), 0))
        tail = handle.read()
        handle.seek(0)
    finally:
        if handle is not data:
            handle.close()
    if size < 12 or tail != MAGIC:  # the magic, a 4-byte footer length, the magic
        raise DamagedLogError(
            f"{name} is not a readable Parquet file: it is {size} bytes and does not end with "
            f"{MAGIC.decode()} as every Parquet file does, so it is truncated (a copy or a write "
            f"cut off) or another format"
        )


def _check_room(metadata: pa.parquet.FileMetaData, name: str) -> None:
    """Refuse rows that would not fit in memory once decoded, before decoding them: Parquet
    holds a long run of equal values in a few bytes, so a megabyte can declare billions of
    rows, and reading them would end the process instead of saying why."""
    rows, columns = metadata.num_rows, metadata.num_columns
    need = rows * (columns * _ROW_BYTES_PER_COLUMN + _ROW_BYTES)
    free = free_memory()
    if free is not None and need > free:
        raise InputError(
            f"{name} holds {rows:,} rows of {columns} column(s): reading and observing them "
            f"takes about {size_text(need)}, more than the {size_text(free)} of memory this "
            f"process can use; read it on a machine with more memory, or split it into "
            f"shorter logs"
        )


def _without_long_text(table: pa.Table, name: str) -> pa.Table:
    """``table`` without its text and binary columns whose cells are longer than a log's
    may be (images, blobs), with a warning: no number is that long, and a few kilobytes
    of Parquet can hold gigabytes of such text for pandas to copy."""
    import pyarrow as pa
    import pyarrow.compute as pc

    texts = [pa.types.is_string, pa.types.is_large_string]
    texts += [pa.types.is_binary, pa.types.is_large_binary]
    left: list[str] = []
    for i in reversed(range(table.num_columns)):
        field = table.schema.field(i)
        longest = None
        if pa.types.is_fixed_size_binary(field.type):
            longest = field.type.byte_width if len(table) else None
        elif any(test(field.type) for test in texts):
            longest = pc.max(pc.binary_length(table.column(i))).as_py()
        if longest is not None and longest > MAX_CELL_BYTES:
            left.append(f"{quote(field.name)} ({longest} bytes)")
            table = table.remove_column(i)
    if left:
        more = f" and {len(left) - 3} more" if len(left) > 3 else ""
        warnings.warn(
            f"{name}: left out the column(s) {', '.join(reversed(left[-3:]))}{more}, whose cells "
            f"are longer than the {MAX_CELL_BYTES} bytes a log's cell may hold: no number is "
            f"that long",
            VibtoolWarning,
            stacklevel=4,
        )
    return table


def _text_columns(table: pa.Table) -> pa.Table:
    """Binary columns as text: writers that do not mark strings UTF-8 store them so, and
    pandas would decode their bytes later, failing on any that are not UTF-8."""
    import pyarrow as pa

    binary = (pa.types.is_binary, pa.types.is_large_binary, pa.types.is_fixed_size_binary)
    for i, field in enumerate(table.schema):
        if any(test(field.type) for test in binary):
            column = table.column(i)
            if pa.types.is_fixed_size_binary(field.type):
                column = column.cast(pa.binary())
            try:  # valid UTF-8, as nearly always: checked and cast in one pass
                text = column.cast(pa.string())
            except pa.ArrowInvalid:  # else cell by cell, the bad bytes replaced
                cells = column.to_pylist()
                text = pa.array(
                    [None if b is None else b.decode("utf-8", "replace") for b in cells]
                )
            table = table.set_column(i, field.name, text)
    return table


def _to_pandas(table: pa.Table, name: str) -> pd.DataFrame:
    """The table as a DataFrame; damaged pandas metadata is left out, with a warning."""
    import pyarrow as pa

    metadata = table.schema.metadata or {}
    if b"pandas" in metadata:
        try:
            return table.to_pandas()
        except (pa.ArrowException, *_METADATA_ERRORS) as exc:
            # if the columns themselves are damaged, reading them without it says so
            warnings.warn(
                f"{name}: the pandas metadata in its schema is damaged ({type(exc).__name__}: "
                f"{quote(str(exc))}); read the columns as stored, without the index and column "
                f"types pandas recorded",
                VibtoolWarning,
                stacklevel=4,
            )
        rest = {k: v for k, v in metadata.items() if k != b"pandas"}
        table = table.replace_schema_metadata(rest or None)
    return table.to_pandas()
