"""Apache Parquet logs, read with pyarrow.

Column names are read as robot logs write them
(:data:`~vibtool.readers.tabular.dialects.LOG_NAMING`), as in CSV logs.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ...errors import InputError
from ...series.builder import signal_from_frame
from ...series.request import Signal, SignalRequest
from ..base import TableReader, source_name
from .dialects import LOG_NAMING

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["MAGIC", "ParquetReader"]

#: Parquet files start (and end) with these four bytes.
MAGIC = b"PAR1"


class ParquetReader(TableReader):
    """Reader for Parquet files."""

    name = "parquet"
    suffixes = (".parquet", ".pq")

    def sniff(self, head: bytes) -> bool:
        """True if ``head`` starts with the Parquet magic ``PAR1``."""
        return head[:4] == MAGIC

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """Read every column; a stored pandas index becomes ordinary columns.

        Raises
        ------
        InputError
            If the file cannot be read or is not valid Parquet.
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        name = source_name(source)
        try:
            table = pq.read_table(str(source) if isinstance(source, Path) else source)
        except (pa.ArrowException, OSError) as exc:
            raise InputError(f"{name} is not a readable Parquet file: {exc}") from exc
        frame = table.to_pandas()
        # pandas stores a named index (often the time) in metadata; to_pandas hides
        # it from the columns, where column selection needs it.
        if frame.index.name is not None or frame.index.nlevels > 1:
            frame = frame.reset_index()
        return frame

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read the table, then pick and check the signal (see ``signal_from_frame``)."""
        frame = self.read_table(source)
        return signal_from_frame(frame, request, source=source_name(source), naming=LOG_NAMING)
