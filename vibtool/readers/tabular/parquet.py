"""Apache Parquet logs, read with pyarrow."""

from __future__ import annotations

import io
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ...errors import InputError, VibtoolWarning, quote
from ...observer.budget import free_memory, size_text
from ...series.columns import unique_names
from ..base import BaseReader, DamagedLogError, read_as, source_name

if TYPE_CHECKING:
    import pandas as pd
    import pyarrow as pa

#: The longest text cell kept, in bytes: no number, time or name comes near it.
MAX_CELL_BYTES = 1 << 16
#: Parquet files start (and end) with these four bytes.
MAGIC = b"PAR1"
#: Bytes a row takes once read, per column (the Arrow table and the frame made of it,
#: 8 bytes a cell each) and in all (the signal's time and value, the observer's outputs).
_ROW_BYTES_PER_COLUMN, _ROW_BYTES = 16, 80
#: What pyarrow's pandas reconstruction raises on pandas metadata that does not fit the
#: file, besides its own ArrowException.
_METADATA_ERRORS = (KeyError, IndexError, TypeError, ValueError, AttributeError)


class ParquetReader(BaseReader):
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
        try:
            # ParquetFile, not read_table: the same table without importing pyarrow.dataset
            parquet = pq.ParquetFile(
                str(source) if isinstance(source, Path) else io.BytesIO(source.read())
            )
            _check_room(parquet.metadata, name)
            table = _text_columns(parquet.read(), name)
            frame = _to_pandas(table, name)
        except (pa.ArrowException, OSError) as exc:
            text = f"{name} is not a readable Parquet file (truncated or damaged): {exc}"
            raise self._damaged(source, text) from exc
        # pandas stores a named index (often the time) in metadata; to_pandas hides
        # it from the columns, where column selection needs it.
        if frame.index.name is not None or frame.index.nlevels > 1:
            frame = frame.reset_index()
        if not frame.columns.is_unique:  # Parquet allows a name twice; a column is named once
            frame.columns = unique_names(frame.columns)
        return frame

    def _damaged(self, source: Path | BinaryIO, text: str) -> DamagedLogError:
        shown = text if len(text) <= 300 else quote(text, 300)
        return DamagedLogError(f"{shown} ({read_as(self, source)})")


def _is_text(type_: pa.DataType) -> bool:
    import pyarrow as pa

    kinds = (pa.types.is_string, pa.types.is_large_string, pa.types.is_binary)
    return any(
        kind(type_) for kind in (*kinds, pa.types.is_large_binary, pa.types.is_fixed_size_binary)
    )


def _check_room(metadata: pa.parquet.FileMetaData, name: str) -> None:
    """Refuse rows that would not fit in memory, before decoding them: a megabyte of Parquet
    can declare billions of equal values, and reading them would end the process unexplained."""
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


def _text_columns(table: pa.Table, name: str) -> pa.Table:
    """Binary columns as text (writers that do not mark strings UTF-8 store them so, and pandas
    would fail on bytes that are not UTF-8); text columns whose cells are longer than a log's
    may be (images, blobs) left out with a warning: a few kilobytes of Parquet can hold
    gigabytes of such text for pandas to copy."""
    import pyarrow as pa
    import pyarrow.compute as pc

    left: list[str] = []
    for i in reversed(range(table.num_columns)):
        field, column = table.schema.field(i), table.column(i)
        if not _is_text(field.type):
            continue
        if pa.types.is_fixed_size_binary(field.type):
            longest = field.type.byte_width if len(table) else None
        else:
            longest = pc.max(pc.binary_length(column)).as_py()
        if longest is not None and longest > MAX_CELL_BYTES:
            left.append(f"{quote(field.name)} ({longest} bytes)")
            table = table.remove_column(i)
        elif not pa.types.is_string(field.type) and not pa.types.is_large_string(field.type):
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
